//! Standardisation z = (x − mean) / std per input column (scikit-learn `StandardScaler`: population
//! standard deviation, a constant column is left unscaled).

use serde::{Deserialize, Serialize};

/// Per-column mean and standard deviation of the training inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    /// Column means.
    pub mean: [f64; 3],
    /// Column standard deviations (ddof = 0; 1 where a column is constant).
    pub std: [f64; 3],
}

impl Standardizer {
    /// Fits on training rows.
    pub fn fit(x: &[[f64; 3]]) -> Standardizer {
        let n = x.len().max(1) as f64;
        let mut mean = [0.0; 3];
        let mut std = [0.0; 3];
        for k in 0..3 {
            mean[k] = x.iter().map(|r| r[k]).sum::<f64>() / n;
            let var = x.iter().map(|r| (r[k] - mean[k]).powi(2)).sum::<f64>() / n;
            std[k] = if var > 0.0 { var.sqrt() } else { 1.0 };
        }
        Standardizer { mean, std }
    }

    /// Scales one row.
    pub fn apply(&self, x: &[f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| (x[k] - self.mean[k]) / self.std[k])
    }

    /// Scales many rows.
    pub fn apply_all(&self, x: &[[f64; 3]]) -> Vec<[f64; 3]> {
        x.iter().map(|r| self.apply(r)).collect()
    }
}

/// Standardisation of a scalar target (used by the MLP regressor, whose loss is then in units of
/// the target's standard deviation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetScaler {
    /// Mean of the training target.
    pub mean: f64,
    /// Standard deviation of the training target (1 if constant).
    pub std: f64,
}

impl TargetScaler {
    /// Fits on training targets.
    pub fn fit(y: &[f64]) -> TargetScaler {
        let n = y.len().max(1) as f64;
        let mean = y.iter().sum::<f64>() / n;
        let var = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        TargetScaler {
            mean,
            std: if var > 0.0 { var.sqrt() } else { 1.0 },
        }
    }
}
