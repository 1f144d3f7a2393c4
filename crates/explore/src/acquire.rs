//! The criteria as level sets, the surrogate of each, and the straddle acquisition.
//!
//! A state is the side of a threshold the criterion's value lies on (SPEC §2):
//! KS: cluster when δmin < 0; caging: cluster when φcaged > 0.05. With a GP posterior
//! N(μ, σ²) of the (transformed) value at a point, the probability that the predicted
//! state is wrong is `P(wrong) = Φ(−|μ − t| / σ)` (the level-set view of Bryan et al.,
//! NIPS 2005, "straddle"; Gotovos et al., IJCAI 2013, LSE). A round runs the candidates
//! where it is largest, a batch at a time: after each pick every other candidate's score
//! is multiplied by `1 − ρ(x, x_pick)`, ρ the fitted kernel's correlation, so that one
//! batch holds no near-copies (a point correlated with a chosen one would teach little
//! more; the scale of "near" is the length-scale the data chose).

use serde::{Deserialize, Serialize};

use crate::gp::{FitOptions, Gp, GpError, Hyper, Posterior};

/// The caging threshold φc of SPEC §2 (cluster when φcaged > φc).
pub const CAGING_THRESHOLD: f64 = granclust_criteria::CAGING.threshold;
/// P(wrong) above which a point counts as uncertain (the band of the map). Default 5 %.
pub const UNCERTAIN_P: f64 = 0.05;

/// Which criterion: an entry of `granclust_criteria::ALL` (by its index), whose column,
/// threshold and side the table holds, so a criterion added there is explored with no code
/// here. Written in files by its id (`ks`, `caging`, `transport`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Criterion(u8);

#[allow(non_upper_case_globals)]
impl Criterion {
    /// Kolmogorov–Smirnov δmin, phase-averaged: cluster when δmin < 0.
    pub const Ks: Criterion = Criterion::of(&granclust_criteria::KS);
    /// δmin, frame-wise (the minimum over every analysed frame): cluster when < 0.
    pub const KsFrame: Criterion = Criterion::of(&granclust_criteria::KS_FRAME);
    /// Voronoi caging φcaged, phase-averaged: cluster when φcaged > 0.05.
    pub const Caging: Criterion = Criterion::of(&granclust_criteria::CAGING);
    /// φcaged, frame-wise (the maximum over every Voronoi frame): cluster when > 0.05.
    pub const CagingFrame: Criterion = Criterion::of(&granclust_criteria::CAGING_FRAME);

    /// The criterion of an entry of the table (by its id).
    pub const fn of(d: &granclust_criteria::Definition) -> Criterion {
        let mut i = 0;
        while i < granclust_criteria::ALL.len() {
            let (a, b) = (granclust_criteria::ALL[i].id.as_bytes(), d.id.as_bytes());
            if a.len() == b.len() {
                let mut k = 0;
                while k < a.len() && a[k] == b[k] {
                    k += 1;
                }
                if k == a.len() {
                    return Criterion(i as u8);
                }
            }
            i += 1;
        }
        panic!("a criterion that is not in granclust_criteria::ALL")
    }

    /// Every criterion, in report order (the table's).
    pub fn all() -> impl Iterator<Item = Criterion> {
        (0..granclust_criteria::ALL.len()).map(|i| Criterion(i as u8))
    }

    /// Its index in the table of criteria (and in [`Criterion::all`]).
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// Its entry in the table of criteria.
    pub fn definition(self) -> &'static granclust_criteria::Definition {
        &granclust_criteria::ALL[self.0 as usize]
    }

    /// Its name as the CLI and the spec write it (`ks`, `ks_frame`, `caging`, `caging_frame`).
    pub fn name(self) -> &'static str {
        self.definition().id
    }

    /// Its value's column in a dataset CSV and field in a run record.
    pub fn column(self) -> &'static str {
        self.definition().column
    }

    /// Parses a name (or a column) of the table of criteria.
    pub fn parse(text: &str) -> Option<Self> {
        granclust_criteria::find(text).map(Criterion::of)
    }

    /// The value the surrogate models: the criterion's value itself. A warped caging
    /// target, log(φcaged + ε) for ε = 0.003, 0.01, 0.03 and 0.1, mapped worse than the
    /// raw φcaged at 100 runs on the shipped dataset (selection seeds 100–103,
    /// docs/explore.md), so none is applied; this is the one place to add one.
    pub fn transform(self, value: f64) -> f64 {
        value
    }

    /// The threshold in transformed units.
    pub fn threshold(self) -> f64 {
        self.transform(self.definition().threshold)
    }

    /// Whether a transformed value is a cluster.
    pub fn is_cluster(self, transformed: f64) -> bool {
        match self.definition().side {
            granclust_criteria::Side::Below => transformed < self.threshold(),
            granclust_criteria::Side::Above => transformed > self.threshold(),
        }
    }

    /// True when the cluster side is above the threshold (caging).
    pub fn cluster_above(self) -> bool {
        self.definition().side == granclust_criteria::Side::Above
    }
}

impl Serialize for Criterion {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Criterion {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let id = String::deserialize(d)?;
        granclust_criteria::ALL
            .iter()
            .find(|c| c.id == id)
            .map(Criterion::of)
            .ok_or_else(|| {
                serde::de::Error::custom(format!(
                    "unknown criterion {id:?}: known are {}",
                    granclust_criteria::ids()
                ))
            })
    }
}

/// Standard normal CDF Φ(x), from erfc (Numerical Recipes 2nd ed. §6.2, Chebyshev fit,
/// fractional error < 1.2e-7).
pub fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// P(wrong) = Φ(−|μ − t| / σ) of one posterior; 0 where σ = 0 and μ ≠ t.
pub fn p_wrong(post: Posterior, threshold: f64) -> f64 {
    let gap = (post.mean - threshold).abs();
    if post.sd > 0.0 {
        normal_cdf(-gap / post.sd)
    } else if gap > 0.0 {
        0.0
    } else {
        0.5
    }
}

/// Which uncertainty decides P(wrong).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Uncertainty {
    /// The state of the latent mean value alone: σ = σf(x). Default: on the shipped
    /// dataset it maps better than `run` at every budget (docs/explore.md).
    #[default]
    Latent,
    /// The state of a new run at the point: the latent SD and the fitted seed-to-seed
    /// noise together, σ² = σf(x)² + σn².
    Run,
}

impl Uncertainty {
    /// Parses `run` or `latent`.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "run" => Some(Self::Run),
            "latent" => Some(Self::Latent),
            _ => None,
        }
    }
}

/// One criterion's fitted surrogate.
#[derive(Clone, Debug)]
pub struct Surrogate {
    /// The criterion.
    pub criterion: Criterion,
    /// The GP of its transformed value.
    pub gp: Gp,
    /// Which uncertainty its P(wrong) uses.
    pub uncertainty: Uncertainty,
}

/// How a surrogate is fitted.
#[derive(Clone, Debug)]
pub struct SurrogateOptions {
    /// Noise SD of the raw criterion value (seed to seed), the centre of the noise prior.
    pub noise_sd: Option<f64>,
    /// Random restarts of the hyper-parameter fit.
    pub restarts: usize,
    /// Seed of the restarts.
    pub seed: u64,
    /// Which uncertainty decides P(wrong).
    pub uncertainty: Uncertainty,
    /// Each training point's own standard error of the raw value, where the run knows it
    /// (a `stop = "decided"` run's `stop_decision`); empty or all `None`: the fitted noise
    /// alone at every point.
    pub known_error: Vec<Option<f64>>,
}

/// The extra error variance of a run whose own standard error is `known` (raw units), over
/// the noise of a full-protocol run, whose SD is `full_run_sd` (the seed-to-seed SD the
/// noise prior is centred on): `max(known² − full_run_sd², 0)`; 0 without a known error.
///
/// Why the excess and not the whole known variance: the fitted σn² already stands for the
/// noise of a full run (seed to seed, its prior centred there), and a decided run's error,
/// `max(SD60·√(60/k), batch means)`, *includes* that noise; adding it whole would count the
/// seed-to-seed part twice, and a decided run that went its full 60 periods would weigh less
/// than a full-protocol run of the same length. With the excess, the k-period run carries
/// σn² + SD60²·(60/k − 1): the full run's noise plus the scatter of a k-period average over
/// the 60-period one, which is the model of the oracle's `--stop decided` too.
pub fn extra_noise_var(known: Option<f64>, full_run_sd: Option<f64>) -> f64 {
    match known {
        Some(s) if s.is_finite() => {
            let r = full_run_sd.unwrap_or(0.0);
            (s * s - r * r).max(0.0)
        }
        _ => 0.0,
    }
}

/// The extra error variances of points with `known` errors (see [`extra_noise_var`]);
/// empty when no point knows its error, so that the GP is exactly the homoscedastic one.
/// The surrogate's target is the raw value ([`Criterion::transform`] is the identity); a
/// warped target would need the error carried through the warp's derivative.
pub fn extra_noise_vars(known: &[Option<f64>], full_run_sd: Option<f64>) -> Vec<f64> {
    if known.iter().all(Option::is_none) {
        return Vec::new();
    }
    known
        .iter()
        .map(|&k| extra_noise_var(k, full_run_sd))
        .collect()
}

impl Surrogate {
    /// Fits the surrogate of `criterion` to raw values at unit-cube points.
    pub fn fit(
        criterion: Criterion,
        x: &[Vec<f64>],
        raw: &[f64],
        options: &SurrogateOptions,
        warm: Option<Hyper>,
    ) -> Result<Self, GpError> {
        let y: Vec<f64> = raw.iter().map(|&v| criterion.transform(v)).collect();
        let fit = FitOptions {
            noise_sd: options.noise_sd,
            restarts: options.restarts,
            seed: options.seed,
            warm,
            extra_noise_var: extra_noise_vars(&options.known_error, options.noise_sd),
            ..FitOptions::default()
        };
        Ok(Self {
            criterion,
            gp: Gp::fit(x, &y, &fit)?,
            uncertainty: options.uncertainty,
        })
    }

    /// A surrogate with fixed hyper-parameters conditioned on raw values at unit-cube
    /// points, each with its known error where given (the noise model of [`Surrogate::fit`]:
    /// the extra variance over a full run of SD `full_run_sd`).
    pub fn condition(
        criterion: Criterion,
        x: &[Vec<f64>],
        raw: &[f64],
        known_error: &[Option<f64>],
        full_run_sd: Option<f64>,
        hyper: Hyper,
        uncertainty: Uncertainty,
    ) -> Result<Self, GpError> {
        let y: Vec<f64> = raw.iter().map(|&v| criterion.transform(v)).collect();
        let extra = extra_noise_vars(known_error, full_run_sd);
        Ok(Self {
            criterion,
            gp: Gp::condition_noisy(x, &y, hyper, &extra)?,
            uncertainty,
        })
    }

    /// Posterior of the latent value (transformed units) at each point.
    pub fn predict(&self, points: &[Vec<f64>]) -> Vec<Posterior> {
        self.gp.predict(points)
    }

    /// The posterior whose SD decides P(wrong): the latent one, or with the noise added.
    pub fn decision_posterior(&self, post: Posterior) -> Posterior {
        match self.uncertainty {
            Uncertainty::Latent => post,
            Uncertainty::Run => Posterior {
                mean: post.mean,
                sd: post.sd.hypot(self.gp.noise_sd()),
            },
        }
    }

    /// Predicted state (true = cluster) and P(wrong) at each point.
    pub fn states(&self, points: &[Vec<f64>]) -> Vec<(bool, f64)> {
        let posts: Vec<Posterior> = self
            .predict(points)
            .into_iter()
            .map(|p| self.decision_posterior(p))
            .collect();
        states(self.criterion, &posts)
    }
}

/// The predicted state (true = cluster) and P(wrong) of each posterior.
pub fn states(criterion: Criterion, posts: &[Posterior]) -> Vec<(bool, f64)> {
    let t = criterion.threshold();
    posts
        .iter()
        .map(|p| (criterion.is_cluster(p.mean), p_wrong(*p, t)))
        .collect()
}

/// Share of the points where any criterion's P(wrong) exceeds `level`.
pub fn uncertain_share(per_criterion: &[Vec<(bool, f64)>], level: f64) -> f64 {
    let m = per_criterion.first().map_or(0, Vec::len);
    if m == 0 {
        return 0.0;
    }
    let count = (0..m)
        .filter(|&j| per_criterion.iter().any(|s| s[j].1 > level))
        .count();
    count as f64 / m as f64
}

/// How a batch is scored and picked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Acquisition {
    /// Pointwise straddle: a candidate's P(wrong), the largest over the criteria. Default.
    #[default]
    Straddle,
    /// Pointwise straddle with the criteria's P(wrong) summed (the expected number of wrong
    /// states at the candidate) instead of their largest.
    Sum,
    /// Integrated: the expected reduction of the summed P(wrong) over the candidate set (every
    /// criterion) that a run at the candidate would bring, believed as a kriging believer run
    /// (Bect et al. 2012 in spirit: an integrated, one-step-lookahead misclassification
    /// criterion instead of the pointwise one).
    Integrated,
}

impl Acquisition {
    /// Parses `straddle`, `sum` or `integrated`.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "straddle" => Some(Self::Straddle),
            "sum" => Some(Self::Sum),
            "integrated" => Some(Self::Integrated),
            _ => None,
        }
    }
}

/// The most candidates the integrated criterion integrates over and picks from (the most
/// uncertain ones): its cost grows with their square.
pub const INTEGRATED_MAX_CANDIDATES: usize = 1500;

/// Candidates closer than this (unit cube, per √dim) to a pick of the same batch are
/// never picked with it: no batch of near-copies, whatever the noise.
pub const MIN_BATCH_DISTANCE: f64 = 0.02;
/// Candidates whose P(wrong) is below this take no part in a batch (they are settled).
const SETTLED_P: f64 = 1e-6;

/// Picks `batch` candidates greedily by P(wrong), as a *kriging believer* batch
/// (Ginsbourger, Le Riche & Carraro 2010): after each pick every candidate's variance
/// is the posterior's conditioned on noisy runs at the picks so far (the mean is kept,
/// as if each run returned its predicted value), `σ²_B(x) = σ²(x) − cᵀ (C + σn² I)⁻¹ c`
/// with `c` the posterior covariances between x and the picks and `C` among the picks,
/// and its P(wrong) is recomputed. A pick thus settles its neighbours by as much as one
/// run there would: much where the noise is small against the latent SD, little where
/// it is not (there a nearby run is worth doing too). Besides, no two picks of one batch
/// lie within [`MIN_BATCH_DISTANCE`]·√dim of each other. `posts[k][j]` is criterion k's
/// latent posterior at candidate j; `available[j] == false` excludes candidate j (already
/// run, in the retrospective mode). Returns candidate indices in pick order.
///
/// The noise model is the surrogate's own: `c` and `C` come from its posterior, which
/// weighs each finished run by σn² plus its known extra variance; a pick is believed to be a
/// run with the fitted σn² alone, since its own error is known only once it ran, and where
/// picks lie (P(wrong) large, the mean near the threshold) a `stop = "decided"` run goes its
/// full length, its error that of a full run (no extra variance).
///
/// A first version multiplied each score by `1 − ρ(x, pick)`, the kernel correlation:
/// where the fit finds an axis irrelevant (φcaged against θ, ℓ ≈ 20 box widths) that
/// allowed one pick per N in a batch, and it mapped caging worse than no penalty at
/// all on the shipped dataset (docs/explore.md).
pub fn select_batch(
    surrogates: &[Surrogate],
    candidates: &[Vec<f64>],
    posts: &[Vec<Posterior>],
    available: &[bool],
    batch: usize,
) -> Vec<usize> {
    select_batch_with(
        Acquisition::Straddle,
        surrogates,
        candidates,
        posts,
        available,
        batch,
    )
}

/// P(wrong) of `sur`'s decision at a latent posterior of `mean` and variance `var` (a variance
/// reduced below 0 by conditioning counts as 0).
fn p_wrong_at(sur: &Surrogate, mean: f64, var: f64) -> f64 {
    let p = Posterior {
        mean,
        sd: var.max(0.0).sqrt(),
    };
    p_wrong(sur.decision_posterior(p), sur.criterion.threshold())
}

/// [`select_batch`] under a chosen [`Acquisition`].
pub fn select_batch_with(
    acquisition: Acquisition,
    surrogates: &[Surrogate],
    candidates: &[Vec<f64>],
    posts: &[Vec<Posterior>],
    available: &[bool],
    batch: usize,
) -> Vec<usize> {
    if acquisition == Acquisition::Integrated {
        return select_integrated(surrogates, candidates, posts, available, batch);
    }
    let sum = acquisition == Acquisition::Sum;
    let m = candidates.len();
    let score_of = p_wrong_at;
    let mut score: Vec<Vec<f64>> = surrogates
        .iter()
        .zip(posts)
        .map(|(s, ps)| {
            ps.iter()
                .map(|p| score_of(s, p.mean, p.sd * p.sd))
                .collect()
        })
        .collect();
    let best_score = |score: &Vec<Vec<f64>>, j: usize| {
        if sum {
            score.iter().map(|s| s[j]).sum()
        } else {
            score.iter().map(|s| s[j]).fold(0.0, f64::max)
        }
    };
    let active: Vec<usize> = (0..m)
        .filter(|&j| available[j] && best_score(&score, j) > SETTLED_P)
        .collect();
    let dim = candidates.first().map_or(1, Vec::len).max(1);
    let min_d2 = MIN_BATCH_DISTANCE * MIN_BATCH_DISTANCE * dim as f64;
    let mut excluded = vec![false; m];
    let mut picks: Vec<usize> = Vec::with_capacity(batch);
    // cov[k][q][a]: criterion k's posterior covariance between active candidate a and pick q.
    let mut cov: Vec<Vec<Vec<f64>>> = vec![Vec::new(); surrogates.len()];
    for _ in 0..batch {
        let pick = (0..m)
            .filter(|&j| available[j] && !excluded[j])
            .max_by(|&a, &b| {
                best_score(&score, a)
                    .total_cmp(&best_score(&score, b))
                    .then(b.cmp(&a))
            });
        let Some(pick) = pick else { break };
        picks.push(pick);
        for j in 0..m {
            let d2: f64 = candidates[j]
                .iter()
                .zip(&candidates[pick])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            if d2 < min_d2 {
                excluded[j] = true;
            }
        }
        let act: Vec<&[f64]> = active.iter().map(|&j| candidates[j].as_slice()).collect();
        for (k, sur) in surrogates.iter().enumerate() {
            cov[k].push(sur.gp.posterior_cov(&act, &candidates[pick]));
            let noise_var = sur.gp.noise_sd().powi(2);
            // A = C + σn² I over the picks, and its Cholesky factor.
            let b = picks.len();
            let pos: Vec<Option<usize>> =
                picks.iter().map(|p| active.binary_search(p).ok()).collect();
            let mut a = vec![0.0; b * b];
            for q in 0..b {
                for r in 0..b {
                    a[q * b + r] = match pos[r] {
                        Some(ar) => cov[k][q][ar],
                        // A settled pick (only when every candidate is settled): its
                        // covariances are taken as nil.
                        None => 0.0,
                    };
                }
                a[q * b + q] = a[q * b + q].max(0.0) + noise_var + 1e-12;
            }
            // Symmetrise (the two triangles come from different solves).
            for q in 0..b {
                for r in 0..q {
                    let v = 0.5 * (a[q * b + r] + a[r * b + q]);
                    a[q * b + r] = v;
                    a[r * b + q] = v;
                }
            }
            if !crate::gp::cholesky(&mut a, b) {
                continue;
            }
            for (ai, &j) in active.iter().enumerate() {
                let mut c: Vec<f64> = (0..b).map(|q| cov[k][q][ai]).collect();
                crate::gp::solve_lower(&a, b, &mut c);
                let reduction: f64 = c.iter().map(|v| v * v).sum();
                let p = posts[k][j];
                score[k][j] = score_of(sur, p.mean, p.sd * p.sd - reduction);
            }
        }
    }
    picks
}

/// The integrated batch ([`Acquisition::Integrated`]): over the set S of the (at most
/// [`INTEGRATED_MAX_CANDIDATES`]) available candidates with the largest P(wrong), each
/// candidate x scores `Σ_k Σ_{j ∈ S} [P_k(wrong_j) − P_k(wrong_j | a run at x)]`, the run
/// believed as in [`select_batch`] (the posterior variance at j less `c_jx² / (σ_x² + σn²)`,
/// the mean kept); the best is picked, S's covariances are conditioned on it (a rank-one
/// update), and so on. Same distance rule between picks.
fn select_integrated(
    surrogates: &[Surrogate],
    candidates: &[Vec<f64>],
    posts: &[Vec<Posterior>],
    available: &[bool],
    batch: usize,
) -> Vec<usize> {
    let m = candidates.len();
    let p_of = p_wrong_at;
    let score0: Vec<f64> = (0..m)
        .map(|j| {
            surrogates
                .iter()
                .zip(posts)
                .map(|(s, ps)| p_of(s, ps[j].mean, ps[j].sd * ps[j].sd))
                .sum()
        })
        .collect();
    let mut set: Vec<usize> = (0..m)
        .filter(|&j| available[j] && score0[j] > SETTLED_P)
        .collect();
    set.sort_by(|&a, &b| score0[b].total_cmp(&score0[a]).then(a.cmp(&b)));
    set.truncate(INTEGRATED_MAX_CANDIDATES);
    set.sort_unstable();
    if set.is_empty() {
        return select_batch(surrogates, candidates, posts, available, batch);
    }
    let s = set.len();
    let pts: Vec<&[f64]> = set.iter().map(|&j| candidates[j].as_slice()).collect();
    // cov[k]: criterion k's posterior covariance over S (s × s, target units²).
    let mut cov: Vec<Vec<f64>> = surrogates
        .iter()
        .map(|sur| {
            let mut c = vec![0.0; s * s];
            for (b, p) in pts.iter().enumerate() {
                let col = sur.gp.posterior_cov(&pts, p);
                for a in 0..s {
                    c[a * s + b] = col[a];
                }
            }
            c
        })
        .collect();
    let noise: Vec<f64> = surrogates.iter().map(|s| s.gp.noise_sd().powi(2)).collect();
    let dim = candidates.first().map_or(1, Vec::len).max(1);
    let min_d2 = MIN_BATCH_DISTANCE * MIN_BATCH_DISTANCE * dim as f64;
    let mut excluded = vec![false; s];
    let mut picks = Vec::with_capacity(batch);
    for _ in 0..batch {
        let mut best: Option<(usize, f64)> = None;
        for x in 0..s {
            if excluded[x] {
                continue;
            }
            let mut gain = 0.0;
            for (k, sur) in surrogates.iter().enumerate() {
                let c = &cov[k];
                let denom = c[x * s + x].max(0.0) + noise[k];
                if denom <= 0.0 {
                    continue;
                }
                for j in 0..s {
                    let cj = c[j * s + x];
                    let var = c[j * s + j];
                    let mean = posts[k][set[j]].mean;
                    gain += p_of(sur, mean, var) - p_of(sur, mean, var - cj * cj / denom);
                }
            }
            if best.is_none_or(|(_, g)| gain > g) {
                best = Some((x, gain));
            }
        }
        let Some((x, _)) = best else { break };
        picks.push(set[x]);
        for (j, e) in excluded.iter_mut().enumerate() {
            let d2: f64 = pts[j]
                .iter()
                .zip(pts[x])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            if d2 < min_d2 {
                *e = true;
            }
        }
        for (k, c) in cov.iter_mut().enumerate() {
            let denom = c[x * s + x].max(0.0) + noise[k];
            let col: Vec<f64> = (0..s).map(|j| c[j * s + x]).collect();
            for a in 0..s {
                for b in 0..s {
                    c[a * s + b] -= col[a] * col[b] / denom;
                }
            }
        }
    }
    picks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_matches_tabulated_values() {
        // Abramowitz & Stegun table 26.1: Φ(1) = 0.8413447461, Φ(1.96) = 0.9750021048.
        assert!((normal_cdf(1.0) - 0.841_344_746_1).abs() < 2e-7);
        assert!((normal_cdf(-1.96) - (1.0 - 0.975_002_104_8)).abs() < 2e-7);
        assert!((normal_cdf(0.0) - 0.5).abs() < 2e-7);
    }

    #[test]
    fn states_follow_the_spec_thresholds() {
        assert!(Criterion::Ks.is_cluster(Criterion::Ks.transform(-0.01)));
        assert!(!Criterion::Ks.is_cluster(Criterion::Ks.transform(0.01)));
        assert!(Criterion::Caging.is_cluster(Criterion::Caging.transform(0.06)));
        assert!(!Criterion::Caging.is_cluster(Criterion::Caging.transform(0.04)));
        assert!(!Criterion::Caging.is_cluster(Criterion::Caging.transform(0.0)));
    }
}
