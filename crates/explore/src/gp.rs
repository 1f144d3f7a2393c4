//! Gaussian-process regression (Rasmussen & Williams 2006, ch. 2 and 5) with an
//! anisotropic Matérn 5/2 kernel and a fitted noise term:
//!
//! `k(x, x') = σf² (1 + √5 r + 5r²/3) exp(−√5 r)`, `r² = Σ_d (x_d − x'_d)² / ℓ_d²`,
//! `y_i = f(x_i) + ε_i`, `ε_i ~ N(0, σn² + s_i²)`.
//!
//! σn² is the fitted noise term, common to every point; s_i² ≥ 0 is a known extra error
//! variance of point i (zero unless given: [`FitOptions::extra_noise_var`],
//! [`Gp::condition_noisy`]). The two add on the diagonal of the kernel matrix, so
//! that a point with a large known error pulls the posterior less. The caller decides what
//! s_i² is; the explorer gives a run the part of its own standard error beyond that of a
//! full-protocol run ([`crate::acquire::extra_noise_var`]), so that σn² keeps meaning
//! the noise of a full run and a run without a known error (or with the full run's) is
//! modelled exactly as without this term (the same floating-point operations: no term
//! at all is added where no extra variance is given). s_i² does not depend on the
//! hyper-parameters, so the gradient of the marginal likelihood keeps its form (∂K/∂log σn²
//! = σn² I).
//!
//! The targets are standardised (mean 0, SD 1) before the fit; the inputs are the unit
//! cube of the box ([`crate::domain`]). The hyper-parameters θ = (log ℓ_1..ℓ_D, log σf²,
//! log σn²) maximise the log marginal likelihood plus an optional log-normal prior on the
//! noise variance (the seed-to-seed noise floor of a dataset is its natural centre), by
//! BFGS on the analytic gradient (R&W eq. 5.9) from a few starts.
//!
//! Why our own code and no crate: `egobox-gp` (linfa + ndarray) and `friedrich`
//! (nalgebra) fit Kriging / GP models, but neither takes a prior on the noise term, and
//! the acquisition needs the posterior variance at 20 000 candidates per round, which
//! here is one blocked multi-right-hand-side triangular solve over a Cholesky factor of
//! at most a few hundred points (the whole GP is this file); neither crate was in the
//! build tree, and each would add its linear-algebra stack's build time for that.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// √5, of the Matérn 5/2 kernel.
const SQRT_5: f64 = 2.236_067_977_499_79;
/// Jitter added to the kernel matrix's diagonal (standardised units) for a stable Cholesky.
const JITTER: f64 = 1e-10;
/// Bounds of the log hyper-parameters: ℓ ∈ [0.02, 20] (unit cube), σf² ∈ [1e-3, 1e2],
/// σn² ∈ [1e-6, 1] (standardised targets). Outside, a quadratic penalty pulls back.
const LOG_LS_BOUNDS: (f64, f64) = (-3.912_023, 2.995_732);
const LOG_SF2_BOUNDS: (f64, f64) = (-6.907_755, 4.605_170);
const LOG_SN2_BOUNDS: (f64, f64) = (-13.815_511, 0.0);
/// Weight of the out-of-bounds penalty.
const BOUND_PENALTY: f64 = 100.0;
/// Candidates per block of the posterior solve (fits the factor's rows in cache).
const PREDICT_BLOCK: usize = 256;

/// Why a fit failed.
#[derive(Debug, Error)]
pub enum GpError {
    /// No training points.
    #[error("a Gaussian process needs at least one training point")]
    Empty,
    /// A target is NaN or infinite.
    #[error("training target #{0} is not finite")]
    NotFinite(usize),
    /// The kernel matrix is not positive definite at any start.
    #[error("the kernel matrix is not positive definite for any start of the fit")]
    NotPositiveDefinite,
    /// The known extra noise variances do not fit the training points.
    #[error("{0}")]
    ExtraNoise(String),
}

/// The hyper-parameters (natural logs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hyper {
    /// log ℓ_d per input axis (unit cube).
    pub log_length: Vec<f64>,
    /// log σf² (standardised targets).
    pub log_signal_var: f64,
    /// log σn² (standardised targets).
    pub log_noise_var: f64,
}

impl Hyper {
    /// The kernel k(a, b) in standardised units (σf² at a = b).
    fn kernel(&self) -> impl Fn(&[f64], &[f64]) -> f64 + '_ {
        let inv_l2: Vec<f64> = self.log_length.iter().map(|l| (-2.0 * l).exp()).collect();
        let sf2 = self.log_signal_var.exp();
        move |a: &[f64], b: &[f64]| {
            let r2: f64 = a
                .iter()
                .zip(b)
                .zip(&inv_l2)
                .map(|((x, y), w)| (x - y) * (x - y) * w)
                .sum();
            sf2 * matern52(r2.sqrt())
        }
    }

    fn to_vec(&self) -> Vec<f64> {
        let mut v = self.log_length.clone();
        v.push(self.log_signal_var);
        v.push(self.log_noise_var);
        v
    }
    fn from_vec(v: &[f64]) -> Self {
        let d = v.len() - 2;
        Self {
            log_length: v[..d].to_vec(),
            log_signal_var: v[d],
            log_noise_var: v[d + 1],
        }
    }
}

/// How to fit.
#[derive(Clone, Debug)]
pub struct FitOptions {
    /// Seed-to-seed noise SD of the target (its own units), the centre of a log-normal
    /// prior on σn; `None`: no prior (maximum likelihood).
    pub noise_sd: Option<f64>,
    /// SD of that prior in log σn² (natural log). Default: 1 (a factor e² ≈ 7 in variance).
    pub noise_prior_log_sd: f64,
    /// Random starts beside the default one, in a cold fit (none with a warm start). Default: 2.
    pub restarts: usize,
    /// BFGS iterations per start. Default: 80.
    pub max_iter: usize,
    /// Seed of the random starts.
    pub seed: u64,
    /// A previous fit's hyper-parameters to start from (same dimension), if any: then the
    /// only start.
    pub warm: Option<Hyper>,
    /// Known extra error variance of each training point (target units², on top of the
    /// fitted σn²); empty: none at any point.
    pub extra_noise_var: Vec<f64>,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            noise_sd: None,
            noise_prior_log_sd: 1.0,
            restarts: 2,
            max_iter: 80,
            seed: 0,
            warm: None,
            extra_noise_var: Vec::new(),
        }
    }
}

/// A fitted GP.
#[derive(Clone, Debug)]
pub struct Gp {
    /// The hyper-parameters.
    pub hyper: Hyper,
    /// Log marginal likelihood at the optimum (standardised targets).
    pub log_marginal_likelihood: f64,
    x: Vec<f64>,
    n: usize,
    d: usize,
    chol: Vec<f64>,
    alpha: Vec<f64>,
    y_mean: f64,
    y_sd: f64,
    /// Known extra error variance per training point (target units²); empty: none.
    extra: Vec<f64>,
}

/// Posterior of the latent f at one point: mean and SD (target units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Posterior {
    /// Predictive mean of f.
    pub mean: f64,
    /// Predictive SD of f (the noise term excluded).
    pub sd: f64,
}

fn flatten(x: &[Vec<f64>]) -> (Vec<f64>, usize) {
    let d = x.first().map_or(0, Vec::len);
    (x.iter().flat_map(|p| p.iter().copied()).collect(), d)
}

/// The noise on the diagonal of point i: σn² (+ its known extra variance s_i², where
/// given) + the jitter. Without extra variances the sum is the one of the homoscedastic GP.
fn diagonal_noise(sn2: f64, extra: &[f64], i: usize) -> f64 {
    match extra.get(i) {
        Some(&s2) => sn2 + s2 + JITTER,
        None => sn2 + JITTER,
    }
}

/// Checks the extra variances: none, or one finite non-negative value per point.
fn check_extra(extra: &[f64], n: usize) -> Result<(), GpError> {
    if extra.is_empty() {
        return Ok(());
    }
    if extra.len() != n {
        return Err(GpError::ExtraNoise(format!(
            "{} extra noise variances for {n} training points",
            extra.len()
        )));
    }
    match extra.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        Some(i) => Err(GpError::ExtraNoise(format!(
            "the extra noise variance of point #{i} is {}; give a finite value ≥ 0",
            extra[i]
        ))),
        None => Ok(()),
    }
}

/// Matérn 5/2 correlation at scaled distance r: (1 + √5 r + 5r²/3) e^{−√5 r}.
pub fn matern52(r: f64) -> f64 {
    let s = SQRT_5 * r;
    (1.0 + s + s * s / 3.0) * (-s).exp()
}

/// In-place Cholesky factor (lower, row-major) of the n × n matrix `a`; false if not PD.
pub(crate) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut s = a[j * n + j];
        for k in 0..j {
            s -= a[j * n + k] * a[j * n + k];
        }
        if !(s > 0.0 && s.is_finite()) {
            return false;
        }
        let l = s.sqrt();
        a[j * n + j] = l;
        for i in j + 1..n {
            let mut t = a[i * n + j];
            for k in 0..j {
                t -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = t / l;
        }
        for k in j + 1..n {
            a[j * n + k] = 0.0;
        }
    }
    true
}

/// K⁻¹ = L⁻ᵀ L⁻¹ (row-major, full) from the Cholesky factor: the triangular inverse
/// (n³/6) and the product (n³/6 with symmetry).
fn inverse_from_factor(l: &[f64], n: usize) -> Vec<f64> {
    // m = L⁻¹, lower triangular, row by row: m_i = (e_i − Σ_{k<i} l_ik m_k) / l_ii, an
    // axpy over contiguous rows.
    let mut m = vec![0.0; n * n];
    for i in 0..n {
        let (done, rest) = m.split_at_mut(i * n);
        let row = &mut rest[..n];
        row[i] = 1.0;
        for k in 0..i {
            let lik = l[i * n + k];
            let src = &done[k * n..k * n + k + 1];
            for (r, s) in row[..=k].iter_mut().zip(src) {
                *r -= lik * s;
            }
        }
        let inv = 1.0 / l[i * n + i];
        row[..=i].iter_mut().for_each(|r| *r *= inv);
    }
    // K⁻¹ = mᵀ m: the lower triangle accumulated row k of m at a time, then mirrored.
    let mut kinv = vec![0.0; n * n];
    for k in 0..n {
        let mk = &m[k * n..k * n + k + 1];
        for i in 0..=k {
            let a = mk[i];
            let dst = &mut kinv[i * n..i * n + i + 1];
            for (d, b) in dst.iter_mut().zip(&mk[..=i]) {
                *d += a * b;
            }
        }
    }
    for i in 0..n {
        for j in 0..i {
            kinv[j * n + i] = kinv[i * n + j];
        }
    }
    kinv
}

/// Solves L z = b (L lower, row-major) in place.
pub(crate) fn solve_lower(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Solves Lᵀ z = b in place.
fn solve_upper_t(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// The objective of the fit: negative log marginal likelihood minus the log prior, and
/// its gradient in θ; `None` where the kernel matrix is not positive definite.
struct Objective<'a> {
    x: &'a [f64],
    y: &'a [f64],
    n: usize,
    d: usize,
    /// (centre, SD) of the prior on log σn².
    noise_prior: Option<(f64, f64)>,
    /// Known extra error variance per point (standardised units); empty: none.
    extra: &'a [f64],
}

impl Objective<'_> {
    fn squared_diffs(&self, i: usize, j: usize, inv_l2: &[f64], diff2: &mut [f64]) -> f64 {
        let mut r2 = 0.0;
        for k in 0..self.d {
            let t = self.x[i * self.d + k] - self.x[j * self.d + k];
            diff2[k] = t * t * inv_l2[k];
            r2 += diff2[k];
        }
        r2
    }

    /// (f, ∇f) at θ.
    fn eval(&self, theta: &[f64]) -> Option<(f64, Vec<f64>)> {
        self.eval_with(theta, true)
    }

    /// f at θ alone (a line-search trial: no K⁻¹, the gradient's n³/2).
    fn value(&self, theta: &[f64]) -> Option<f64> {
        self.eval_with(theta, false).map(|(f, _)| f)
    }

    fn eval_with(&self, theta: &[f64], want_grad: bool) -> Option<(f64, Vec<f64>)> {
        let (n, d) = (self.n, self.d);
        let h = Hyper::from_vec(theta);
        let inv_l2: Vec<f64> = h.log_length.iter().map(|l| (-2.0 * l).exp()).collect();
        let sf2 = h.log_signal_var.exp();
        let sn2 = h.log_noise_var.exp();
        let mut k = vec![0.0; n * n];
        let mut diff2 = vec![0.0; d];
        for i in 0..n {
            for j in 0..=i {
                let r2 = self.squared_diffs(i, j, &inv_l2, &mut diff2);
                let v = sf2 * matern52(r2.sqrt());
                k[i * n + j] = v;
                k[j * n + i] = v;
            }
            k[i * n + i] += diagonal_noise(sn2, self.extra, i);
        }
        let mut l = k;
        if !cholesky(&mut l, n) {
            return None;
        }
        let mut alpha = self.y.to_vec();
        solve_lower(&l, n, &mut alpha);
        let quad: f64 = alpha.iter().map(|a| a * a).sum();
        solve_upper_t(&l, n, &mut alpha);
        let log_det: f64 = (0..n).map(|i| l[i * n + i].ln()).sum::<f64>() * 2.0;
        let lml = -0.5 * quad - 0.5 * log_det - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
        if !want_grad {
            return Some((-lml + self.penalties(theta, None), Vec::new()));
        }

        let kinv = inverse_from_factor(&l, n);
        // ∂LML/∂θ_p = ½ tr((ααᵀ − K⁻¹) ∂K/∂θ_p), W symmetric: sum over i ≥ j.
        let mut grad = vec![0.0; d + 2];
        for i in 0..n {
            for j in 0..=i {
                let w = alpha[i] * alpha[j] - kinv[i * n + j];
                let w = if i == j { 0.5 * w } else { w };
                let r2 = self.squared_diffs(i, j, &inv_l2, &mut diff2);
                let r = r2.sqrt();
                let e = (-SQRT_5 * r).exp();
                let kf = sf2 * (1.0 + SQRT_5 * r + 5.0 * r2 / 3.0) * e;
                let dl = sf2 * (5.0 / 3.0) * (1.0 + SQRT_5 * r) * e;
                for kk in 0..d {
                    grad[kk] += w * dl * diff2[kk];
                }
                grad[d] += w * kf;
                if i == j {
                    grad[d + 1] += w * sn2;
                }
            }
        }
        let mut g: Vec<f64> = grad.iter().map(|v| -v).collect();
        let f = -lml + self.penalties(theta, Some(&mut g));
        Some((f, g))
    }

    /// The noise prior's and the bounds' share of f (and of ∇f, when given).
    fn penalties(&self, theta: &[f64], mut g: Option<&mut Vec<f64>>) -> f64 {
        let d = self.d;
        let mut f = 0.0;
        if let Some((mu, s)) = self.noise_prior {
            let t = theta[d + 1] - mu;
            f += 0.5 * t * t / (s * s);
            if let Some(g) = g.as_deref_mut() {
                g[d + 1] += t / (s * s);
            }
        }
        for (p, &v) in theta.iter().enumerate() {
            let (lo, hi) = if p < d {
                LOG_LS_BOUNDS
            } else if p == d {
                LOG_SF2_BOUNDS
            } else {
                LOG_SN2_BOUNDS
            };
            let excess = if v < lo {
                v - lo
            } else if v > hi {
                v - hi
            } else {
                0.0
            };
            f += 0.5 * BOUND_PENALTY * excess * excess;
            if let Some(g) = g.as_deref_mut() {
                g[p] += BOUND_PENALTY * excess;
            }
        }
        f
    }
}

/// BFGS with a backtracking (Armijo) line search; steps capped at 2 in every log
/// coordinate. Returns the best θ and f found.
fn bfgs(obj: &Objective, theta0: Vec<f64>, max_iter: usize) -> Option<(Vec<f64>, f64)> {
    let p = theta0.len();
    let (mut f, mut g) = obj.eval(&theta0)?;
    let mut x = theta0;
    let mut h = identity(p);
    for _ in 0..max_iter {
        let mut dir: Vec<f64> = (0..p)
            .map(|i| -(0..p).map(|j| h[i * p + j] * g[j]).sum::<f64>())
            .collect();
        let mut slope: f64 = dir.iter().zip(&g).map(|(a, b)| a * b).sum();
        if slope >= 0.0 {
            h = identity(p);
            dir = g.iter().map(|v| -v).collect();
            slope = -g.iter().map(|v| v * v).sum::<f64>();
        }
        let big = dir.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if big > 2.0 {
            dir.iter_mut().for_each(|v| *v *= 2.0 / big);
            slope *= 2.0 / big;
        }
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let trial: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a + t * b).collect();
            if obj
                .value(&trial)
                .is_some_and(|ft| ft <= f + 1e-4 * t * slope)
                && let Some((ft, gt)) = obj.eval(&trial)
            {
                accepted = Some((trial, ft, gt));
                break;
            }
            t *= 0.5;
        }
        let Some((xn, fn_, gn)) = accepted else { break };
        let s: Vec<f64> = xn.iter().zip(&x).map(|(a, b)| a - b).collect();
        let yv: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy: f64 = s.iter().zip(&yv).map(|(a, b)| a * b).sum();
        // A change of 1e-6 relative in the objective (≈ 1e-4 nats at a few hundred runs)
        // moves no prediction that matters.
        let done = (f - fn_).abs() < 1e-6 * (1.0 + f.abs());
        x = xn;
        f = fn_;
        g = gn;
        if sy > 1e-12 {
            // H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ.
            let rho = 1.0 / sy;
            let hy: Vec<f64> = (0..p)
                .map(|i| (0..p).map(|j| h[i * p + j] * yv[j]).sum())
                .collect();
            let yhy: f64 = yv.iter().zip(&hy).map(|(a, b)| a * b).sum();
            for i in 0..p {
                for j in 0..p {
                    h[i * p + j] += -rho * (hy[i] * s[j] + s[i] * hy[j])
                        + (rho * rho * yhy + rho) * s[i] * s[j];
                }
            }
        }
        if done || g.iter().fold(0.0_f64, |m, v| m.max(v.abs())) < 1e-5 {
            break;
        }
    }
    Some((x, f))
}

fn identity(p: usize) -> Vec<f64> {
    let mut h = vec![0.0; p * p];
    for i in 0..p {
        h[i * p + i] = 1.0;
    }
    h
}

impl Gp {
    /// Fits the hyper-parameters to `(x, y)` (x in the unit cube) and conditions on them.
    pub fn fit(x: &[Vec<f64>], y: &[f64], options: &FitOptions) -> Result<Self, GpError> {
        if x.is_empty() {
            return Err(GpError::Empty);
        }
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(GpError::NotFinite(i));
        }
        let n = y.len();
        check_extra(&options.extra_noise_var, n)?;
        let y_mean = y.iter().sum::<f64>() / n as f64;
        let var = y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / n as f64;
        let y_sd = if var > 0.0 { var.sqrt() } else { 1.0 };
        let ys: Vec<f64> = y.iter().map(|v| (v - y_mean) / y_sd).collect();
        let extra_std: Vec<f64> = options
            .extra_noise_var
            .iter()
            .map(|v| v / (y_sd * y_sd))
            .collect();
        let (xf, d) = flatten(x);
        let noise_prior = options
            .noise_sd
            .filter(|s| *s > 0.0)
            .map(|s| (2.0 * (s / y_sd).ln(), options.noise_prior_log_sd));
        let obj = Objective {
            x: &xf,
            y: &ys,
            n,
            d,
            noise_prior,
            extra: &extra_std,
        };
        // A warm start (the previous round's optimum, which a few more runs move little)
        // is refined alone; a cold fit tries the default start and `restarts` random ones.
        let mut starts = Vec::new();
        if let Some(w) = options.warm.as_ref().filter(|w| w.log_length.len() == d) {
            starts.push(w.to_vec());
        }
        let cold = starts.is_empty();
        let default_noise = noise_prior.map_or((0.01_f64).ln(), |(mu, _)| mu);
        let mut v = vec![(0.3_f64).ln(); d];
        v.push(0.0);
        v.push(default_noise.clamp(LOG_SN2_BOUNDS.0, LOG_SN2_BOUNDS.1));
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(options.seed);
        let restarts = if cold { options.restarts } else { 0 };
        if cold {
            starts.push(v);
        }
        for _ in 0..restarts {
            let mut v: Vec<f64> = (0..d)
                .map(|_| rng.random_range((0.05_f64).ln()..(2.0_f64).ln()))
                .collect();
            v.push(rng.random_range(-1.0..1.0));
            v.push(rng.random_range((1e-4_f64).ln()..(0.1_f64).ln()));
            starts.push(v);
        }
        let mut best: Option<(Vec<f64>, f64)> = None;
        for s in starts {
            if let Some((t, f)) = bfgs(&obj, s, options.max_iter)
                && best.as_ref().is_none_or(|(_, bf)| f < *bf)
            {
                best = Some((t, f));
            }
        }
        let (theta, _) = best.ok_or(GpError::NotPositiveDefinite)?;
        Self::condition_noisy(x, y, Hyper::from_vec(&theta), &options.extra_noise_var)
    }

    /// Conditions a GP with fixed hyper-parameters on `(x, y)` (targets standardised
    /// inside, as in [`Gp::fit`]).
    pub fn condition(x: &[Vec<f64>], y: &[f64], hyper: Hyper) -> Result<Self, GpError> {
        Self::condition_noisy(x, y, hyper, &[])
    }

    /// [`Gp::condition`] with a known extra error variance per point (target units²,
    /// added to σn² on the diagonal; empty: none).
    pub fn condition_noisy(
        x: &[Vec<f64>],
        y: &[f64],
        hyper: Hyper,
        extra_noise_var: &[f64],
    ) -> Result<Self, GpError> {
        if x.is_empty() {
            return Err(GpError::Empty);
        }
        let n = y.len();
        let y_mean = y.iter().sum::<f64>() / n as f64;
        let var = y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / n as f64;
        let y_sd = if var > 0.0 { var.sqrt() } else { 1.0 };
        Self::condition_scaled_noisy(x, y, hyper, y_mean, y_sd, extra_noise_var)
    }

    /// Conditions on `(x, y)` with the targets standardised by the given mean and SD.
    pub fn condition_scaled(
        x: &[Vec<f64>],
        y: &[f64],
        hyper: Hyper,
        y_mean: f64,
        y_sd: f64,
    ) -> Result<Self, GpError> {
        Self::condition_scaled_noisy(x, y, hyper, y_mean, y_sd, &[])
    }

    /// [`Gp::condition_scaled`] with a known extra error variance per point (target units²).
    pub fn condition_scaled_noisy(
        x: &[Vec<f64>],
        y: &[f64],
        hyper: Hyper,
        y_mean: f64,
        y_sd: f64,
        extra_noise_var: &[f64],
    ) -> Result<Self, GpError> {
        let n = y.len();
        check_extra(extra_noise_var, n)?;
        let extra_std: Vec<f64> = extra_noise_var.iter().map(|v| v / (y_sd * y_sd)).collect();
        let ys: Vec<f64> = y.iter().map(|v| (v - y_mean) / y_sd).collect();
        let (xf, d) = flatten(x);
        let sn2 = hyper.log_noise_var.exp();
        let mut l = vec![0.0; n * n];
        {
            let k = hyper.kernel();
            for i in 0..n {
                for j in 0..=i {
                    let v = k(&xf[i * d..(i + 1) * d], &xf[j * d..(j + 1) * d]);
                    l[i * n + j] = v;
                    l[j * n + i] = v;
                }
                l[i * n + i] += diagonal_noise(sn2, &extra_std, i);
            }
        }
        if !cholesky(&mut l, n) {
            return Err(GpError::NotPositiveDefinite);
        }
        let mut alpha = ys.clone();
        solve_lower(&l, n, &mut alpha);
        let quad: f64 = alpha.iter().map(|a| a * a).sum();
        solve_upper_t(&l, n, &mut alpha);
        let log_det: f64 = (0..n).map(|i| l[i * n + i].ln()).sum::<f64>() * 2.0;
        let lml = -0.5 * quad - 0.5 * log_det - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
        Ok(Self {
            hyper,
            log_marginal_likelihood: lml,
            x: xf,
            n,
            d,
            chol: l,
            alpha,
            y_mean,
            y_sd,
            extra: extra_noise_var.to_vec(),
        })
    }

    /// The known extra error variance of training point i (target units²; 0 where none).
    pub fn extra_noise_var(&self, i: usize) -> f64 {
        self.extra.get(i).copied().unwrap_or(0.0)
    }

    /// Length-scales ℓ_d (unit cube).
    pub fn length_scales(&self) -> Vec<f64> {
        self.hyper.log_length.iter().map(|l| l.exp()).collect()
    }

    /// Noise SD σn in target units.
    pub fn noise_sd(&self) -> f64 {
        (0.5 * self.hyper.log_noise_var).exp() * self.y_sd
    }

    /// Signal SD σf in target units.
    pub fn signal_sd(&self) -> f64 {
        (0.5 * self.hyper.log_signal_var).exp() * self.y_sd
    }

    /// Kernel correlation k(a, b) / σf² between two unit-cube points.
    pub fn correlation(&self, a: &[f64], b: &[f64]) -> f64 {
        self.hyper.kernel()(a, b) / self.signal_var()
    }

    /// Signal variance σf² (standardised units).
    fn signal_var(&self) -> f64 {
        self.hyper.log_signal_var.exp()
    }

    /// Posterior covariance of f between each of `points` and `p` (target units²):
    /// `k(x, p) − k*(x)ᵀ K⁻¹ k*(p)`.
    pub fn posterior_cov(&self, points: &[&[f64]], p: &[f64]) -> Vec<f64> {
        let (n, d) = (self.n, self.d);
        let k = self.hyper.kernel();
        let mut w: Vec<f64> = (0..n).map(|i| k(&self.x[i * d..(i + 1) * d], p)).collect();
        solve_lower(&self.chol, n, &mut w);
        solve_upper_t(&self.chol, n, &mut w);
        let scale = self.y_sd * self.y_sd;
        points
            .iter()
            .map(|x| {
                let kx: f64 = (0..n)
                    .map(|i| k(&self.x[i * d..(i + 1) * d], x) * w[i])
                    .sum();
                scale * (k(x, p) - kx)
            })
            .collect()
    }

    /// Posterior of f at every point of `points` (unit cube): one blocked triangular
    /// solve L V = K* over [`PREDICT_BLOCK`] candidates at a time, the blocks in parallel
    /// (each block's arithmetic is the same on any thread count).
    pub fn predict(&self, points: &[Vec<f64>]) -> Vec<Posterior> {
        use rayon::prelude::*;
        points
            .par_chunks(PREDICT_BLOCK)
            .flat_map_iter(|block| self.predict_block(block))
            .collect()
    }

    fn predict_block(&self, block: &[Vec<f64>]) -> Vec<Posterior> {
        let (n, d) = (self.n, self.d);
        let k = self.hyper.kernel();
        let sf2 = self.signal_var();
        let b = block.len();
        let mut v = vec![0.0; n * b];
        for i in 0..n {
            let xi = &self.x[i * d..(i + 1) * d];
            for (j, p) in block.iter().enumerate() {
                v[i * b + j] = k(xi, p);
            }
        }
        let mut mean = vec![0.0; b];
        for i in 0..n {
            let a = self.alpha[i];
            for (m, k) in mean.iter_mut().zip(&v[i * b..(i + 1) * b]) {
                *m += a * k;
            }
        }
        // Forward substitution on b right-hand sides at once: row i of V.
        for i in 0..n {
            let (done, rest) = v.split_at_mut(i * b);
            let row = &mut rest[..b];
            let li = &self.chol[i * n..i * n + i];
            // Four earlier rows at a time: one pass over `row` per four (memory-bound).
            let mut k = 0;
            while k + 4 <= i {
                let (l0, l1, l2, l3) = (li[k], li[k + 1], li[k + 2], li[k + 3]);
                let s0 = &done[k * b..(k + 1) * b];
                let s1 = &done[(k + 1) * b..(k + 2) * b];
                let s2 = &done[(k + 2) * b..(k + 3) * b];
                let s3 = &done[(k + 3) * b..(k + 4) * b];
                for j in 0..b {
                    row[j] -= (l0 * s0[j] + l1 * s1[j]) + (l2 * s2[j] + l3 * s3[j]);
                }
                k += 4;
            }
            for (kk, &l) in li.iter().enumerate().skip(k) {
                let src = &done[kk * b..(kk + 1) * b];
                for (r, s) in row.iter_mut().zip(src) {
                    *r -= l * s;
                }
            }
            let inv = 1.0 / self.chol[i * n + i];
            row.iter_mut().for_each(|r| *r *= inv);
        }
        let mut var = vec![sf2; b];
        for i in 0..n {
            for (s, r) in var.iter_mut().zip(&v[i * b..(i + 1) * b]) {
                *s -= r * r;
            }
        }
        (0..b)
            .map(|j| Posterior {
                mean: self.y_mean + self.y_sd * mean[j],
                sd: self.y_sd * var[j].max(0.0).sqrt(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Five points in 2-D and their values, the data of the objective tests below.
    const X: [f64; 10] = [0.1, 0.2, 0.5, 0.9, 0.3, 0.7, 0.8, 0.1, 0.6, 0.4];
    const Y: [f64; 5] = [0.3, -1.0, 0.5, 1.2, -0.4];

    fn objective(extra: &[f64]) -> Objective<'_> {
        Objective {
            x: &X,
            y: &Y,
            n: 5,
            d: 2,
            noise_prior: Some((-3.0, 1.0)),
            extra,
        }
    }

    fn check_gradient(extra: &[f64]) {
        let obj = objective(extra);
        let theta = vec![-0.7, 0.2, 0.3, -2.5];
        let (_, g) = obj.eval(&theta).unwrap();
        for p in 0..4 {
            let mut a = theta.clone();
            let mut b = theta.clone();
            a[p] += 1e-6;
            b[p] -= 1e-6;
            let fd = (obj.eval(&a).unwrap().0 - obj.eval(&b).unwrap().0) / 2e-6;
            assert!(
                (fd - g[p]).abs() < 1e-5 * (1.0 + fd.abs()),
                "θ{p}: {fd} vs {}",
                g[p]
            );
        }
    }

    #[test]
    fn gradient_of_the_fit_objective_matches_finite_differences() {
        check_gradient(&[]);
    }

    #[test]
    fn gradient_with_known_errors_per_point_matches_finite_differences() {
        // Extra variances of the order of σn² = e^−2.5 ≈ 0.08 and above, one point without.
        check_gradient(&[0.0, 0.05, 0.4, 0.01, 1.5]);
    }

    #[test]
    fn known_errors_change_the_objective_and_zero_errors_do_not() {
        let theta = vec![-0.7, 0.2, 0.3, -2.5];
        let none = objective(&[]).eval(&theta).unwrap();
        let zeros = objective(&[0.0; 5]).eval(&theta).unwrap();
        assert_eq!(none.0.to_bits(), zeros.0.to_bits());
        assert_eq!(none.1, zeros.1);
        let some = objective(&[0.0, 0.0, 0.5, 0.0, 0.0]).eval(&theta).unwrap();
        assert!((some.0 - none.0).abs() > 1e-3);
    }

    #[test]
    fn cholesky_reproduces_a_known_factor() {
        // [[4, 2], [2, 3]] = L Lᵀ with L = [[2, 0], [1, √2]].
        let mut a = vec![4.0, 2.0, 2.0, 3.0];
        assert!(cholesky(&mut a, 2));
        let want = [2.0, 0.0, 1.0, 2f64.sqrt()];
        for (g, w) in a.iter().zip(want) {
            assert!((g - w).abs() < 1e-15);
        }
        assert!(!cholesky(&mut [1.0, 2.0, 2.0, 1.0], 2));
    }
}
