//! CART classification trees (Gini, binary splits at midpoints between distinct values), grown
//! here for the decision tree and the random-forest classifier.
//!
//! Why not smartcore's: smartcore 0.7's `find_best_split` only scores a threshold where the
//! label changes between *consecutive* rows of the sorted order. On grid data (many rows share
//! each value of N, A and θ) that skips the boundary between two blocks of tied values whenever
//! the two rows next to it happen to share a label, so it misses the best Gini split (on the
//! reference's extrapolation-in-N rows: root A ≤ 2.75 mm with gain 0.1237 instead of
//! A ≤ 3.25 mm with 0.1301; test accuracy 0.833 against scikit-learn's 0.944). These trees score
//! every boundary between distinct values, as scikit-learn's `BestSplitter` does (Breiman et al.
//! 1984), and keep leaf class fractions, so P(cluster) is scikit-learn's `predict_proba`.

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::models::forest::{FlatNode, FlatTree};

/// Two values closer than this are the same value for a split (scikit-learn's `FEATURE_THRESHOLD`).
pub const FEATURE_THRESHOLD: f64 = 1e-7;

/// How to grow one tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CartParams {
    /// Maximum depth (levels of splits, scikit-learn's convention).
    pub max_depth: usize,
    /// Features tried per split (scikit-learn's `max_features`; more are tried while none of the
    /// drawn ones can split the node).
    pub max_features: usize,
}

fn gini(cluster_w: f64, total_w: f64) -> f64 {
    if total_w <= 0.0 {
        return 0.0;
    }
    let p = cluster_w / total_w;
    2.0 * p * (1.0 - p)
}

/// Grows a tree on rows with weights `w` (bootstrap counts; 1 for a plain tree).
pub fn grow(
    x: &[[f64; 3]],
    y: &[bool],
    w: &[f64],
    p: CartParams,
    rng: &mut Xoshiro256PlusPlus,
) -> FlatTree {
    let rows: Vec<usize> = (0..x.len()).filter(|&i| w[i] > 0.0).collect();
    let mut tree = FlatTree { nodes: Vec::new() };
    grow_node(&mut tree, x, y, w, rows, 0, p, rng);
    tree
}

fn grow_node(
    tree: &mut FlatTree,
    x: &[[f64; 3]],
    y: &[bool],
    w: &[f64],
    rows: Vec<usize>,
    depth: usize,
    p: CartParams,
    rng: &mut Xoshiro256PlusPlus,
) -> usize {
    let wt: f64 = rows.iter().map(|&r| w[r]).sum();
    let wc: f64 = rows.iter().filter(|&&r| y[r]).map(|&r| w[r]).sum();
    let frac = if wt > 0.0 { wc / wt } else { 0.0 };
    let idx = tree.nodes.len();
    tree.nodes.push(FlatNode {
        feature: 0,
        threshold: None,
        left: None,
        right: None,
        // argmax of the class fractions; a tie goes to the first class (gas), as in scikit-learn.
        cluster: frac > 0.5,
        p_cluster: frac,
    });
    if depth >= p.max_depth || rows.len() < 2 || wc <= 0.0 || wc >= wt {
        return idx;
    }
    let parent = gini(wc, wt);
    let mut features = [0usize, 1, 2];
    features.shuffle(rng);
    let mut best: Option<(f64, usize, f64)> = None;
    let mut visited = 0;
    let mut order = rows.clone();
    for &k in &features {
        if visited >= p.max_features && best.is_some() {
            break;
        }
        order.sort_by(|&a, &b| x[a][k].total_cmp(&x[b][k]));
        if x[order[order.len() - 1]][k] <= x[order[0]][k] + FEATURE_THRESHOLD {
            continue; // constant in this node
        }
        visited += 1;
        let (mut lw, mut lc) = (0.0, 0.0);
        for i in 0..order.len() - 1 {
            let r = order[i];
            lw += w[r];
            if y[r] {
                lc += w[r];
            }
            let (a, b) = (x[r][k], x[order[i + 1]][k]);
            if b <= a + FEATURE_THRESHOLD {
                continue;
            }
            let (rw, rc) = (wt - lw, wc - lc);
            let gain = parent - lw / wt * gini(lc, lw) - rw / wt * gini(rc, rw);
            if best.is_none_or(|(g, _, _)| gain > g) {
                let mid = a / 2.0 + b / 2.0;
                best = Some((gain, k, if mid >= b { a } else { mid }));
            }
        }
    }
    let Some((_, k, threshold)) = best else {
        return idx;
    };
    let (left, right): (Vec<usize>, Vec<usize>) =
        rows.into_iter().partition(|&r| x[r][k] <= threshold);
    let li = grow_node(tree, x, y, w, left, depth + 1, p, rng);
    let ri = grow_node(tree, x, y, w, right, depth + 1, p, rng);
    let n = &mut tree.nodes[idx];
    n.feature = k;
    n.threshold = Some(threshold);
    n.left = Some(li);
    n.right = Some(ri);
    idx
}

/// A decision tree (all three features tried at every split; the seed only orders the features,
/// which breaks exact ties in gain).
pub fn fit_tree(x: &[[f64; 3]], y: &[bool], max_depth: usize, seed: u64) -> FlatTree {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    grow(
        x,
        y,
        &vec![1.0; x.len()],
        CartParams {
            max_depth,
            max_features: 3,
        },
        &mut rng,
    )
}

/// A random-forest classifier (Breiman 2001): bootstrap samples, `max_features` features drawn
/// per split, P(cluster) = mean of the trees' leaf class fractions (scikit-learn's soft vote).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forest {
    /// The trees.
    pub trees: Vec<FlatTree>,
}

impl Forest {
    /// Grows `n_trees` trees of depth `max_depth` with `max_features` features per split, seeded.
    pub fn fit(
        x: &[[f64; 3]],
        y: &[bool],
        n_trees: usize,
        max_depth: usize,
        max_features: usize,
        seed: u64,
    ) -> Forest {
        let n = x.len();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let trees = (0..n_trees)
            .map(|_| {
                let mut w = vec![0.0; n];
                for _ in 0..n {
                    w[rng.random_range(0..n)] += 1.0;
                }
                grow(
                    x,
                    y,
                    &w,
                    CartParams {
                        max_depth,
                        max_features,
                    },
                    &mut rng,
                )
            })
            .collect();
        Forest { trees }
    }

    /// P(cluster) of one row: the mean leaf fraction over the trees.
    pub fn proba_one(&self, x: &[f64; 3]) -> f64 {
        let s: f64 = self.trees.iter().map(|t| t.predict_one(x).1).sum();
        s / self.trees.len().max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_finds_the_split_between_tied_blocks() {
        // x0 takes two values with mixed labels inside each block; the best split is between the
        // blocks even though the rows on either side of the boundary share a label.
        let x: Vec<[f64; 3]> = [1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0]
            .iter()
            .map(|&v| [v, 0.0, 0.0])
            .collect();
        let y = [false, false, false, true, true, true, true, false];
        let t = fit_tree(&x, &y, 1, 0);
        assert_eq!(t.nodes[0].threshold, Some(1.5));
        assert_eq!(t.predict_one(&[1.0, 0.0, 0.0]), (false, 0.25));
        assert_eq!(t.predict_one(&[2.0, 0.0, 0.0]), (true, 0.75));
    }

    #[test]
    fn tree_respects_max_depth_and_stops_on_pure_nodes() {
        let x: Vec<[f64; 3]> = (0..64)
            .map(|i| [f64::from(i), f64::from(i % 7), 0.0])
            .collect();
        let y: Vec<bool> = (0..64).map(|i| (i / 3) % 2 == 0).collect();
        assert_eq!(fit_tree(&x, &y, 4, 0).depth(), 4);
        let pure = vec![true; 64];
        assert_eq!(fit_tree(&x, &pure, 4, 0).nodes.len(), 1);
    }
}
