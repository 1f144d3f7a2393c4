//! XGBoost-style gradient-boosted trees fitted by forust-ml 0.8 (second-order boosting, L2 on the
//! leaf weights λ = 1 and min child weight 1 as in XGBoost's defaults, histogram splits with 256
//! bins). `set_parallel(false)`: deterministic and faster at this data size. forust's `Matrix` is
//! **column-major**; its log-loss output is **log-odds**, turned into P(cluster) by the logistic
//! function.
//!
//! After fitting, the trees are copied into a compact [`Booster`] (struct of arrays: feature,
//! threshold-or-leaf-value, children). It predicts the same sum in the same order as forust's
//! `GradientBooster::predict` (checked bit for bit by a test), without building a matrix view
//! and a vector per tree (forust: ~130 µs per point for 600 trees), and its JSON is a few times
//! smaller than forust's, which stores ~15 fields per node.

use forust_ml::objective::ObjectiveType;
use forust_ml::{GradientBooster, Matrix};
use serde::{Deserialize, Serialize};

use crate::MlError;

/// XGBoost's default L2 penalty on leaf weights (`reg_lambda = 1`).
pub const XGB_L2: f32 = 1.0;
/// `left[i]` of a leaf (no node has the root as a child).
const LEAF: u32 = 0;

/// A fitted booster (regression: the target; classification: log-odds of cluster).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Booster {
    /// Initial prediction.
    pub base_score: f64,
    /// Index of each tree's root in the node arrays.
    pub roots: Vec<u32>,
    /// Split feature of each node (0 = N, 1 = A, 2 = θ/π).
    pub feature: Vec<u8>,
    /// Split threshold (go left when x < threshold), or the leaf weight.
    pub value: Vec<f64>,
    /// Left child (0 for a leaf).
    pub left: Vec<u32>,
    /// Right child.
    pub right: Vec<u32>,
}

fn column_major(x: &[[f64; 3]]) -> Vec<f64> {
    (0..3).flat_map(|k| x.iter().map(move |r| r[k])).collect()
}

/// Fits forust's booster: `iterations` trees of depth `depth`, learning rate `lr`; `log_loss`
/// selects the logistic objective (labels 0/1 in `y`), otherwise squared error.
pub fn fit_forust(
    x: &[[f64; 3]],
    y: &[f64],
    log_loss: bool,
    iterations: usize,
    depth: usize,
    lr: f32,
    seed: u64,
) -> Result<GradientBooster, MlError> {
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
    Ok(gb)
}

/// forust's own prediction (for the equivalence test).
pub fn forust_predict(gb: &GradientBooster, x: &[[f64; 3]]) -> Vec<f64> {
    let data = column_major(x);
    gb.predict(&Matrix::new(&data, x.len(), 3), false)
}

impl Booster {
    /// Fits with forust (see [`fit_forust`]) and compacts the trees.
    pub fn fit(
        x: &[[f64; 3]],
        y: &[f64],
        log_loss: bool,
        iterations: usize,
        depth: usize,
        lr: f32,
        seed: u64,
    ) -> Result<Booster, MlError> {
        Booster::from_forust(&fit_forust(x, y, log_loss, iterations, depth, lr, seed)?)
    }

    /// Copies forust's trees (the ones its `predict` uses). Inputs are validated finite, so the
    /// missing-value branches are never taken and are not kept.
    pub fn from_forust(gb: &GradientBooster) -> Result<Booster, MlError> {
        let n_trees = gb.prediction_iteration.unwrap_or(gb.trees.len());
        let mut b = Booster {
            base_score: gb.base_score,
            roots: Vec::with_capacity(n_trees),
            feature: Vec::new(),
            value: Vec::new(),
            left: Vec::new(),
            right: Vec::new(),
        };
        for tree in &gb.trees[..n_trees] {
            if tree.nodes.is_empty() {
                return Err(MlError::model("gbdt", "empty tree"));
            }
            // Depth-first copy; children are written after their parent, so no child index is
            // ever the root's, and LEAF (0) can mark leaves.
            let root = b.value.len();
            b.roots.push(root as u32);
            let mut stack = vec![(0usize, root)];
            b.feature.push(0);
            b.value.push(0.0);
            b.left.push(LEAF);
            b.right.push(LEAF);
            while let Some((src, dst)) = stack.pop() {
                let node = &tree.nodes[src];
                if node.is_leaf {
                    b.value[dst] = f64::from(node.weight_value);
                    continue;
                }
                let feature = u8::try_from(node.split_feature)
                    .map_err(|_| MlError::model("gbdt", "feature index out of range"))?;
                b.feature[dst] = feature;
                b.value[dst] = node.split_value;
                for (child, is_left) in [(node.left_child, true), (node.right_child, false)] {
                    let at = b.value.len();
                    b.feature.push(0);
                    b.value.push(0.0);
                    b.left.push(LEAF);
                    b.right.push(LEAF);
                    if is_left {
                        b.left[dst] = at as u32;
                    } else {
                        b.right[dst] = at as u32;
                    }
                    stack.push((child, at));
                }
            }
        }
        Ok(b)
    }

    /// Raw output per row: the base score plus every tree's leaf weight, in tree order.
    pub fn raw(&self, x: &[[f64; 3]]) -> Vec<f64> {
        x.iter()
            .map(|r| {
                let mut p = self.base_score;
                for &root in &self.roots {
                    let mut i = root as usize;
                    while self.left[i] != LEAF {
                        i = if r[usize::from(self.feature[i])] < self.value[i] {
                            self.left[i]
                        } else {
                            self.right[i]
                        } as usize;
                    }
                    p += self.value[i];
                }
                p
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_trees_predict_bit_for_bit_as_forust() {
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
        let gb = fit_forust(&x, &y, false, 50, 5, 0.1, 0).unwrap();
        assert_eq!(
            Booster::from_forust(&gb).unwrap().raw(&x),
            forust_predict(&gb, &x)
        );
        let lab: Vec<f64> = y.iter().map(|v| f64::from(u8::from(*v > 0.3))).collect();
        let gc = fit_forust(&x, &lab, true, 50, 5, 0.1, 0).unwrap();
        assert_eq!(
            Booster::from_forust(&gc).unwrap().raw(&x),
            forust_predict(&gc, &x)
        );
    }
}
