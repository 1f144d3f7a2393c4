//! Support-vector machines with an RBF kernel, fitted by smartcore 0.7 (SMO), evaluated here.
//!
//! smartcore's fitted `SVR`/`SVC` borrow their parameters and do not deserialise into a usable
//! model, so after fitting the support vectors `x_i`, weights `w_i` and bias `b` are read from the
//! fitted model's serde form into a [`KernelMachine`], which evaluates
//! `f(x) = b + Σ_i w_i exp(−γ |x − x_i|²)` — the same sum smartcore's `predict_for_row` computes
//! (checked by a unit test) — and is what the bundle stores.

use serde::{Deserialize, Serialize};
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::svm::Kernels;
use smartcore::svm::svc::{SVC, SVCParameters};
use smartcore::svm::svr::{SVR, SVRParameters};

use crate::MlError;
use crate::models::forest::{classes, matrix};
use crate::scaling::Standardizer;

/// Stopping tolerance of the SMO solver (scikit-learn's default `tol = 1e-3`).
pub const SMO_TOL: f64 = 1e-3;

/// An RBF kernel expansion on standardised inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KernelMachine {
    /// Input standardisation (scikit-learn `StandardScaler` in the reference pipeline).
    pub scaler: Standardizer,
    /// RBF width γ (1/unit², on standardised inputs).
    pub gamma: f64,
    /// Support vectors (standardised).
    pub support: Vec<[f64; 3]>,
    /// Their weights.
    pub weights: Vec<f64>,
    /// Bias.
    pub bias: f64,
}

impl KernelMachine {
    /// The decision value / regression output for one raw input row.
    pub fn decision_one(&self, x: &[f64; 3]) -> f64 {
        let z = self.scaler.apply(x);
        let mut f = self.bias;
        for (s, w) in self.support.iter().zip(&self.weights) {
            let d2 = (z[0] - s[0]).powi(2) + (z[1] - s[1]).powi(2) + (z[2] - s[2]).powi(2);
            f += w * (-self.gamma * d2).exp();
        }
        f
    }
}

#[derive(Deserialize)]
struct FittedParts {
    instances: Option<Vec<Vec<f64>>>,
    w: Option<Vec<f64>>,
    b: Option<f64>,
}

fn parts_to_machine(
    model: &str,
    value: serde_json::Value,
    scaler: Standardizer,
    gamma: f64,
) -> Result<KernelMachine, MlError> {
    let parts: FittedParts = serde_json::from_value(value).map_err(|e| MlError::model(model, e))?;
    let (Some(inst), Some(w), Some(b)) = (parts.instances, parts.w, parts.b) else {
        return Err(MlError::model(model, "fitted SVM lacks support vectors"));
    };
    let support = inst
        .iter()
        .map(|v| match v.as_slice() {
            [a, b, c] => Ok([*a, *b, *c]),
            _ => Err(MlError::model(model, "support vector of wrong length")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(KernelMachine {
        scaler,
        gamma,
        support,
        weights: w,
        bias: b,
    })
}

/// scikit-learn's `gamma = "scale"`: 1 / (n_features · Var(X)), X the (standardised) training
/// inputs, the variance taken over all their entries.
pub fn gamma_scale(z: &[[f64; 3]]) -> f64 {
    let n = (z.len() * 3) as f64;
    let mean = z.iter().flatten().sum::<f64>() / n;
    let var = z.iter().flatten().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    if var > 0.0 { 1.0 / (3.0 * var) } else { 1.0 }
}

/// Fits an ε-SVR with an RBF kernel (γ = "scale") on standardised inputs.
pub fn fit_svr(x: &[[f64; 3]], y: &[f64], c: f64, eps: f64) -> Result<KernelMachine, MlError> {
    let scaler = Standardizer::fit(x);
    let z = scaler.apply_all(x);
    let gamma = gamma_scale(&z);
    let params = SVRParameters::default()
        .with_c(c)
        .with_eps(eps)
        .with_tol(SMO_TOL)
        .with_kernel(Kernels::rbf().with_gamma(gamma));
    let m = matrix(&z)?;
    let yv = y.to_vec();
    let svr: SVR<f64, DenseMatrix<f64>, Vec<f64>> =
        SVR::fit(&m, &yv, &params).map_err(|e| MlError::model("svr", e))?;
    let value = serde_json::to_value(&svr).map_err(|e| MlError::model("svr", e))?;
    parts_to_machine("svr", value, scaler, gamma)
}

/// A fitted SVC with a Platt sigmoid for P(cluster).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlattSvc {
    /// The decision function (cluster when > 0).
    pub machine: KernelMachine,
    /// Platt's A in P(cluster) = 1 / (1 + exp(A f + B)).
    pub platt_a: f64,
    /// Platt's B.
    pub platt_b: f64,
}

impl PlattSvc {
    /// P(cluster) for a decision value.
    pub fn proba_of(&self, f: f64) -> f64 {
        1.0 / (1.0 + (self.platt_a * f + self.platt_b).exp())
    }
}

/// Fits a C-SVC with an RBF kernel of width `gamma` on standardised inputs, then Platt's sigmoid on
/// the training decision values (scikit-learn fits it by internal 5-fold CV instead; the sigmoid
/// is monotone, so the ROC curve and AUC do not depend on it).
pub fn fit_svc(
    x: &[[f64; 3]],
    y: &[bool],
    c: f64,
    gamma: f64,
    seed: u64,
) -> Result<PlattSvc, MlError> {
    let scaler = Standardizer::fit(x);
    let z = scaler.apply_all(x);
    let params: SVCParameters<f64, i32, DenseMatrix<f64>, Vec<i32>> = SVCParameters::default()
        .with_c(c)
        .with_tol(SMO_TOL)
        .with_kernel(Kernels::rbf().with_gamma(gamma))
        .with_seed(Some(seed));
    let m = matrix(&z)?;
    let yv = classes(y);
    let svc = SVC::fit(&m, &yv, &params).map_err(|e| MlError::model("svc", e))?;
    let value = serde_json::to_value(&svc).map_err(|e| MlError::model("svc", e))?;
    let machine = parts_to_machine("svc", value, scaler, gamma)?;
    let f: Vec<f64> = x.iter().map(|r| machine.decision_one(r)).collect();
    let (platt_a, platt_b) = platt(&f, y);
    Ok(PlattSvc {
        machine,
        platt_a,
        platt_b,
    })
}

/// Platt scaling (Platt 1999; the Newton method with backtracking of Lin, Lin & Weng 2007,
/// "A note on Platt's probabilistic outputs for support vector machines"): fits A, B of
/// P(y = 1 | f) = 1 / (1 + exp(A f + B)) with Platt's smoothed targets.
pub fn platt(f: &[f64], y: &[bool]) -> (f64, f64) {
    const MAX_ITER: usize = 100;
    const MIN_STEP: f64 = 1e-10;
    const SIGMA: f64 = 1e-12;
    const EPS: f64 = 1e-5;
    let prior1 = y.iter().filter(|&&c| c).count() as f64;
    let prior0 = y.len() as f64 - prior1;
    let hi = (prior1 + 1.0) / (prior1 + 2.0);
    let lo = 1.0 / (prior0 + 2.0);
    let t: Vec<f64> = y.iter().map(|&c| if c { hi } else { lo }).collect();
    let (mut a, mut b) = (0.0, ((prior0 + 1.0) / (prior1 + 1.0)).ln());
    let fval_of = |a: f64, b: f64| -> f64 {
        f.iter()
            .zip(&t)
            .map(|(&fi, &ti)| {
                let fa = fi * a + b;
                if fa >= 0.0 {
                    ti * fa + (1.0 + (-fa).exp()).ln()
                } else {
                    (ti - 1.0) * fa + (1.0 + fa.exp()).ln()
                }
            })
            .sum()
    };
    let mut fval = fval_of(a, b);
    for _ in 0..MAX_ITER {
        let (mut h11, mut h22, mut h21, mut g1, mut g2) = (SIGMA, SIGMA, 0.0, 0.0, 0.0);
        for (&fi, &ti) in f.iter().zip(&t) {
            let fa = fi * a + b;
            let (p, q) = if fa >= 0.0 {
                let e = (-fa).exp();
                (e / (1.0 + e), 1.0 / (1.0 + e))
            } else {
                let e = fa.exp();
                (1.0 / (1.0 + e), e / (1.0 + e))
            };
            let d2 = p * q;
            h11 += fi * fi * d2;
            h22 += d2;
            h21 += fi * d2;
            let d1 = ti - p;
            g1 += fi * d1;
            g2 += d1;
        }
        if g1.abs() < EPS && g2.abs() < EPS {
            break;
        }
        let det = h11 * h22 - h21 * h21;
        let da = -(h22 * g1 - h21 * g2) / det;
        let db = -(-h21 * g1 + h11 * g2) / det;
        let gd = g1 * da + g2 * db;
        let mut step = 1.0;
        while step >= MIN_STEP {
            let (na, nb) = (a + step * da, b + step * db);
            let nf = fval_of(na, nb);
            if nf < fval + 1e-4 * step * gd {
                a = na;
                b = nb;
                fval = nf;
                break;
            }
            step /= 2.0;
        }
        if step < MIN_STEP {
            break;
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> (Vec<[f64; 3]>, Vec<f64>) {
        let x: Vec<[f64; 3]> = (0..60)
            .map(|i| {
                let t = i as f64;
                [1834.0 + 63.0 * t, 2.0 + (t * 0.37) % 3.0, (t * 0.61) % 1.0]
            })
            .collect();
        let y = x
            .iter()
            .map(|r| {
                0.1 - 0.1 * (r[0] / 5643.0) * (5.0 / r[1])
                    + 0.015 * (r[2] * std::f64::consts::PI).cos()
            })
            .collect();
        (x, y)
    }

    #[test]
    fn kernel_machine_reproduces_smartcore_svr_predictions() {
        let (x, y) = data();
        let km = fit_svr(&x, &y, 2.0, 0.01).unwrap();
        let z = km.scaler.apply_all(&x);
        let params = SVRParameters::default()
            .with_c(2.0)
            .with_eps(0.01)
            .with_tol(SMO_TOL)
            .with_kernel(Kernels::rbf().with_gamma(km.gamma));
        let m = matrix(&z).unwrap();
        let yv = y.clone();
        let svr: SVR<f64, DenseMatrix<f64>, Vec<f64>> = SVR::fit(&m, &yv, &params).unwrap();
        let theirs = svr.predict(&m).unwrap();
        for (r, t) in x.iter().zip(theirs) {
            assert!((km.decision_one(r) - t).abs() < 1e-12);
        }
    }

    #[test]
    fn kernel_machine_reproduces_smartcore_svc_decisions() {
        let (x, y) = data();
        let lab: Vec<bool> = y.iter().map(|v| *v < 0.0).collect();
        let svc = fit_svc(&x, &lab, 2.0, 0.1, 7).unwrap();
        let z = svc.machine.scaler.apply_all(&x);
        let params: SVCParameters<f64, i32, DenseMatrix<f64>, Vec<i32>> = SVCParameters::default()
            .with_c(2.0)
            .with_tol(SMO_TOL)
            .with_kernel(Kernels::rbf().with_gamma(0.1))
            .with_seed(Some(7));
        let m = matrix(&z).unwrap();
        let yv = classes(&lab);
        let theirs = SVC::fit(&m, &yv, &params).unwrap();
        let d = theirs.decision_function(&m).unwrap();
        for (r, t) in x.iter().zip(d) {
            assert!((svc.machine.decision_one(r) - t).abs() < 1e-12);
        }
        // Platt's sigmoid rises with the decision value (A < 0).
        assert!(svc.platt_a < 0.0);
    }
}
