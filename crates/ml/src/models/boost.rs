//! XGBoost-style gradient-boosted trees from forust-ml 0.8 (second-order boosting, L2 on the leaf
//! weights λ = 1 and min child weight 1 as in XGBoost's defaults, histogram splits with 256 bins).
//! `set_parallel(false)`: deterministic and faster at this data size. forust's `Matrix` is
//! **column-major**; its log-loss `predict` returns **log-odds**, turned into P(cluster) by the
//! logistic function.

use forust_ml::objective::ObjectiveType;
use forust_ml::{GradientBooster, Matrix};
use serde::{Deserialize, Serialize};

use crate::MlError;

/// XGBoost's default L2 penalty on leaf weights (`reg_lambda = 1`).
pub const XGB_L2: f32 = 1.0;

/// A fitted booster (regression: the target; classification: log-odds of cluster).
#[derive(Serialize, Deserialize)]
#[serde(transparent)]
pub struct Booster(pub Box<GradientBooster>);

impl std::fmt::Debug for Booster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Booster({} trees)", self.0.trees.len())
    }
}

fn column_major(x: &[[f64; 3]]) -> Vec<f64> {
    (0..3).flat_map(|k| x.iter().map(move |r| r[k])).collect()
}

impl Booster {
    /// Fits `iterations` trees of depth `depth` with learning rate `lr`; `log_loss` selects the
    /// logistic objective (labels 0/1 in `y`), otherwise squared error.
    pub fn fit(
        x: &[[f64; 3]],
        y: &[f64],
        log_loss: bool,
        iterations: usize,
        depth: usize,
        lr: f32,
        seed: u64,
    ) -> Result<Booster, MlError> {
        let objective = if log_loss {
            ObjectiveType::LogLoss
        } else {
            ObjectiveType::SquaredLoss
        };
        let mut gb = GradientBooster::default()
            .set_objective_type(objective)
            .set_iterations(iterations)
            .set_max_depth(depth)
            .set_learning_rate(lr)
            .set_l2(XGB_L2)
            .set_parallel(false)
            .set_seed(seed);
        let data = column_major(x);
        let m = Matrix::new(&data, x.len(), 3);
        gb.fit_unweighted(&m, y, None)
            .map_err(|e| MlError::model("gbdt", e))?;
        Ok(Booster(Box::new(gb)))
    }

    /// Raw output per row (target, or log-odds): the base score plus every tree's leaf weight,
    /// walked row by row (`Tree::predict_row_from_row_slice`). Same sum, in the same order, as
    /// forust's `GradientBooster::predict`, which costs ~130 µs per call for 600 trees because
    /// it builds a matrix view and a vector per tree; this walk takes a few µs.
    pub fn raw(&self, x: &[[f64; 3]]) -> Vec<f64> {
        let gb = &self.0;
        let n_trees = gb.prediction_iteration.unwrap_or(gb.trees.len());
        x.iter()
            .map(|r| {
                let mut p = gb.base_score;
                for t in &gb.trees[..n_trees] {
                    p += t.predict_row_from_row_slice(r, &gb.missing);
                }
                p
            })
            .collect()
    }

    /// forust's own prediction (for the equivalence test).
    pub fn raw_forust(&self, x: &[[f64; 3]]) -> Vec<f64> {
        let data = column_major(x);
        self.0.predict(&Matrix::new(&data, x.len(), 3), false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_walk_equals_forust_predict() {
        let x: Vec<[f64; 3]> = (0..80)
            .map(|i| {
                let t = f64::from(i);
                [1834.0 + 47.0 * t, 2.0 + (t * 0.37) % 3.0, (t * 0.61) % 1.0]
            })
            .collect();
        let y: Vec<f64> = x
            .iter()
            .map(|r| 1e-5 * r[0] - 0.02 * r[1] + r[2] * r[2])
            .collect();
        let b = Booster::fit(&x, &y, false, 50, 5, 0.1, 0).unwrap();
        assert_eq!(b.raw(&x), b.raw_forust(&x));
        let lab: Vec<f64> = y.iter().map(|v| f64::from(u8::from(*v > 0.3))).collect();
        let c = Booster::fit(&x, &lab, true, 50, 5, 0.1, 0).unwrap();
        assert_eq!(c.raw(&x), c.raw_forust(&x));
    }
}
