//! Trees from smartcore 0.7: the random-forest regressor, and the smartcore classification tree
//! (kept to document its split finder; the study's classifiers are grown by `cart.rs`), plus
//! [`FlatTree`], the stored form of a classification tree.
//!
//! Depth convention: smartcore counts the root as level 1 and splits a node only while
//! `level < max_depth` (`tree/base_tree.rs`, `decision_tree_classifier.rs`), so smartcore
//! `max_depth(d + 1)` grows the `d` levels of splits of scikit-learn's `max_depth = d`. Every depth
//! below is given in scikit-learn's convention and passed as `d + SMARTCORE_DEPTH_OFFSET`.
//!
//! smartcore's `RandomForestClassifier` has no `predict_proba` and its trees miss splits on grid
//! data (see `cart.rs`), so the random-forest *classifier* is our own CART forest, whose P(cluster)
//! is the mean leaf class fraction (scikit-learn's soft vote).

use serde::{Deserialize, Serialize};
use smartcore::ensemble::random_forest_regressor::{
    RandomForestRegressor, RandomForestRegressorParameters,
};
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::tree::decision_tree_classifier::{
    DecisionTreeClassifier, DecisionTreeClassifierParameters,
};

use crate::MlError;

/// smartcore `max_depth` = scikit-learn `max_depth` + this (the root is level 1 in smartcore).
pub const SMARTCORE_DEPTH_OFFSET: u16 = 1;

/// smartcore's tree classifier on f64 inputs with i32 labels (0 = gas, 1 = cluster).
pub type Tree = DecisionTreeClassifier<f64, i32, DenseMatrix<f64>, Vec<i32>>;
/// smartcore's forest regressor on f64 inputs.
pub type ForestRegressor = RandomForestRegressor<f64, f64, DenseMatrix<f64>, Vec<f64>>;

/// Rows as a smartcore matrix.
pub fn matrix(x: &[[f64; 3]]) -> Result<DenseMatrix<f64>, MlError> {
    DenseMatrix::new(x.len(), 3, x.iter().flatten().copied().collect(), false)
        .map_err(|e| MlError::model("matrix", e))
}

/// Labels as smartcore classes.
pub fn classes(y: &[bool]) -> Vec<i32> {
    y.iter().map(|&c| i32::from(c)).collect()
}

/// Fits a random-forest regressor with `trees` trees of scikit-learn depth `depth`, all three
/// features tried at every split (scikit-learn's regressor default `max_features = 1.0`).
pub fn fit_forest_regressor(
    x: &[[f64; 3]],
    y: &[f64],
    trees: usize,
    depth: u16,
    seed: u64,
) -> Result<ForestRegressor, MlError> {
    let params = RandomForestRegressorParameters::default()
        .with_n_trees(trees)
        .with_max_depth(depth + SMARTCORE_DEPTH_OFFSET)
        .with_m(3)
        .with_seed(seed);
    RandomForestRegressor::fit(&matrix(x)?, &y.to_vec(), params)
        .map_err(|e| MlError::model("random_forest", e))
}

/// Predicts with a forest regressor.
pub fn predict_forest_regressor(m: &ForestRegressor, x: &[[f64; 3]]) -> Result<Vec<f64>, MlError> {
    m.predict(&matrix(x)?)
        .map_err(|e| MlError::model("random_forest", e))
}

/// One node of a [`FlatTree`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlatNode {
    /// Split feature (0 = N, 1 = A, 2 = θ/π); unused in a leaf.
    pub feature: usize,
    /// Go to `left` when `x[feature] <= threshold`; `None` in a leaf.
    pub threshold: Option<f64>,
    /// Child for `x <= threshold`.
    pub left: Option<usize>,
    /// Child for `x > threshold`.
    pub right: Option<usize>,
    /// Majority class of the leaf is cluster.
    pub cluster: bool,
    /// P(cluster) of the leaf (see [`FlatTree::from_smartcore`]).
    pub p_cluster: f64,
}

/// A fitted classification tree, taken out of smartcore's model (through its serde form) so that
/// it can carry leaf class fractions and be evaluated without building a matrix.
///
/// Why: smartcore 0.7's `DecisionTreeClassifier::predict_proba` returns a **one-hot** vector of
/// the leaf's majority class (`predict_proba_for_row`), which makes its ROC curve a single step
/// (an AUC below the reference's). scikit-learn returns the leaf's class fractions; so do we.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlatTree {
    /// Nodes, root first.
    pub nodes: Vec<FlatNode>,
}

#[derive(Deserialize)]
struct RawNode {
    output: usize,
    split_feature: usize,
    split_value: Option<f64>,
    true_child: Option<usize>,
    false_child: Option<usize>,
}

#[derive(Deserialize)]
struct RawTree {
    nodes: Vec<RawNode>,
    classes: Vec<i32>,
}

impl FlatTree {
    /// Converts a fitted smartcore tree; the leaves' P(cluster) is 1 or 0 by their majority class
    /// until [`FlatTree::set_leaf_fractions`] is called.
    pub fn from_smartcore(tree: &Tree) -> Result<FlatTree, MlError> {
        let err = |e: &dyn std::fmt::Display| MlError::model("tree", e);
        let raw: RawTree = serde_json::from_value(serde_json::to_value(tree).map_err(|e| err(&e))?)
            .map_err(|e| err(&e))?;
        let nodes = raw
            .nodes
            .into_iter()
            .map(|n| {
                let cluster = raw.classes.get(n.output) == Some(&1);
                let leaf = n.true_child.is_none() && n.false_child.is_none();
                FlatNode {
                    feature: n.split_feature,
                    threshold: if leaf { None } else { n.split_value },
                    left: n.true_child,
                    right: n.false_child,
                    cluster,
                    p_cluster: f64::from(u8::from(cluster)),
                }
            })
            .collect();
        Ok(FlatTree { nodes })
    }

    /// The leaf a row falls in.
    pub fn leaf(&self, x: &[f64; 3]) -> usize {
        let mut i = 0;
        loop {
            let n = &self.nodes[i];
            match (n.threshold, n.left, n.right) {
                (Some(t), Some(l), Some(r)) => i = if x[n.feature] <= t { l } else { r },
                _ => return i,
            }
        }
    }

    /// Sets each leaf's P(cluster) to the cluster fraction of the training rows that reach it
    /// (scikit-learn's `predict_proba` of an unweighted tree).
    pub fn set_leaf_fractions(&mut self, x: &[[f64; 3]], y: &[bool]) {
        let mut counts = vec![(0usize, 0usize); self.nodes.len()];
        for (r, &c) in x.iter().zip(y) {
            let l = self.leaf(r);
            counts[l].0 += usize::from(c);
            counts[l].1 += 1;
        }
        for (n, (c, t)) in self.nodes.iter_mut().zip(counts) {
            if n.threshold.is_none() && t > 0 {
                n.p_cluster = c as f64 / t as f64;
            }
        }
    }

    /// Depth in scikit-learn's convention (levels of splits; a lone leaf has depth 0).
    pub fn depth(&self) -> usize {
        fn go(t: &FlatTree, i: usize) -> usize {
            match (t.nodes[i].left, t.nodes[i].right) {
                (Some(l), Some(r)) if t.nodes[i].threshold.is_some() => 1 + go(t, l).max(go(t, r)),
                _ => 0,
            }
        }
        go(self, 0)
    }

    /// (majority class is cluster, P(cluster)) of the row's leaf.
    pub fn predict_one(&self, x: &[f64; 3]) -> (bool, f64) {
        let n = &self.nodes[self.leaf(x)];
        (n.cluster, n.p_cluster)
    }
}

/// Fits smartcore's Gini decision tree of scikit-learn depth `depth` (leaves carry the training
/// rows' cluster fraction). Not used by the study: kept for the test that documents its split finder.
pub fn fit_tree(x: &[[f64; 3]], y: &[bool], depth: u16, seed: u64) -> Result<FlatTree, MlError> {
    let mut params =
        DecisionTreeClassifierParameters::default().with_max_depth(depth + SMARTCORE_DEPTH_OFFSET);
    params.seed = Some(seed);
    let tree = DecisionTreeClassifier::fit(&matrix(x)?, &classes(y), params)
        .map_err(|e| MlError::model("decision_tree", e))?;
    let mut flat = FlatTree::from_smartcore(&tree)?;
    flat.set_leaf_fractions(x, y);
    Ok(flat)
}
