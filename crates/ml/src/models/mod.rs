//! The ten models of SPEC §4 (plus the scaled-ε SVR) and the one registration point: the
//! `RegressorKind` / `ClassifierKind` enums and the `match` in `fit`.
//!
//! How to add a model: (1) add a variant to the kind enum with its id, name and settings;
//! (2) add a variant to `Regressor`/`Classifier` holding the fitted state (serde, for the bundle);
//! (3) add its arms to `fit` and `predict`.

pub mod boost;
pub mod cart;
pub mod forest;
pub mod mlp;
pub mod poly;
pub mod svm;

use serde::{Deserialize, Serialize};

use crate::MlError;
use crate::scaling::{Standardizer, TargetScaler};
use boost::Booster;
use cart::Forest;
use forest::{FlatTree, ForestRegressor};
use mlp::{Loss, Mlp, TrainConfig, TrainLog, sigmoid};
use poly::Poly2;
use svm::{KernelMachine, PlattSvc};

/// Random-forest regressor: number of trees (SPEC §4).
pub const RF_REG_TREES: usize = 500;
/// Random-forest regressor: scikit-learn max depth (SPEC §4).
pub const RF_REG_DEPTH: u16 = 4;
/// SVR / SVC penalty C (SPEC §4).
pub const SVM_C: f64 = 2.0;
/// SVR ε of the paper's toolkit (scikit-learn default).
pub const SVR_DEFAULT_EPS: f64 = 0.1;
/// The scaled SVR: ε = this × the standard deviation of the training target.
pub const SVR_EPS_PER_TARGET_STD: f64 = 0.1;
/// Boosted regressor: trees, depth, learning rate (SPEC §4).
pub const GB_REG: (usize, usize, f32) = (600, 5, 0.01);
/// MLP regressor: hidden widths, Adam learning rate, batch, epochs (SPEC §4).
pub const MLP_REG: ([usize; 3], f64, usize, usize) = ([16, 32, 16], 1e-4, 8, 300);
/// Decision tree: scikit-learn max depth (SPEC §4).
pub const DT_DEPTH: u16 = 5;
/// Random-forest classifier: trees and scikit-learn max depth (SPEC §4).
pub const RF_CLS: (u16, u16) = (200, 5);
/// Random-forest classifier: features tried per split (scikit-learn's `"sqrt"`: ⌊√3⌋ = 1).
pub const RF_CLS_MAX_FEATURES: usize = 1;
/// SVC RBF width γ on standardised inputs (SPEC §4).
pub const SVC_GAMMA: f64 = 0.1;
/// Boosted classifier: trees, depth, learning rate (SPEC §4).
pub const GB_CLS: (usize, usize, f32) = (200, 5, 0.01);
/// MLP classifier: hidden widths (SPEC §4); Adam learning rate, batch (capped at the set size)
/// and epochs are scikit-learn's `MLPClassifier` defaults, as in the reference run.
pub const MLP_CLS: ([usize; 2], f64, usize, usize) = ([64, 32], 1e-3, 200, 200);

/// The regressors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegressorKind {
    /// Degree-2 polynomial, least squares.
    Poly2,
    /// Random forest, 500 trees, depth 4.
    RandomForest,
    /// RBF SVR, C = 2, ε = 0.1 (the toolkit default of the paper).
    SvrDefaultEps,
    /// RBF SVR, C = 2, ε = 0.1 × std of the training target.
    SvrScaledEps,
    /// Gradient-boosted trees, 600 × depth 5, lr 0.01.
    Gbdt,
    /// MLP 16-32-16.
    Mlp,
}

impl RegressorKind {
    /// All regressors, in table order.
    pub const ALL: [RegressorKind; 6] = [
        RegressorKind::Poly2,
        RegressorKind::RandomForest,
        RegressorKind::SvrDefaultEps,
        RegressorKind::SvrScaledEps,
        RegressorKind::Gbdt,
        RegressorKind::Mlp,
    ];

    /// Stable id (files, `--model`).
    pub fn id(self) -> &'static str {
        match self {
            RegressorKind::Poly2 => "poly2",
            RegressorKind::RandomForest => "random_forest",
            RegressorKind::SvrDefaultEps => "svr_eps_default",
            RegressorKind::SvrScaledEps => "svr_eps_scaled",
            RegressorKind::Gbdt => "gbdt",
            RegressorKind::Mlp => "mlp_16_32_16",
        }
    }

    /// Table name.
    pub fn name(self) -> &'static str {
        match self {
            RegressorKind::Poly2 => "Polynomial regression (degree 2)",
            RegressorKind::RandomForest => "Random forest",
            RegressorKind::SvrDefaultEps => "SVR (ε=0.1, toolkit default)",
            RegressorKind::SvrScaledEps => "SVR (ε = 0.1 × target std)",
            RegressorKind::Gbdt => "Gradient-boosted trees",
            RegressorKind::Mlp => "Neural network 16-32-16",
        }
    }

    /// Hyper-parameters in words.
    pub fn settings(self) -> String {
        match self {
            RegressorKind::Poly2 => "degree 2, least squares (Householder QR)".into(),
            RegressorKind::RandomForest => format!(
                "smartcore, {RF_REG_TREES} trees, max depth {RF_REG_DEPTH} (smartcore max_depth {}), all 3 features per split",
                RF_REG_DEPTH + forest::SMARTCORE_DEPTH_OFFSET
            ),
            RegressorKind::SvrDefaultEps => {
                format!(
                    "smartcore, RBF, C = {SVM_C}, ε = {SVR_DEFAULT_EPS}, γ = scale, standardised"
                )
            }
            RegressorKind::SvrScaledEps => format!(
                "smartcore, RBF, C = {SVM_C}, ε = {SVR_EPS_PER_TARGET_STD} × std(train target), γ = scale, standardised"
            ),
            RegressorKind::Gbdt => format!(
                "forust-ml, {} trees, max depth {}, learning rate {}, L2 {}",
                GB_REG.0,
                GB_REG.1,
                GB_REG.2,
                boost::XGB_L2
            ),
            RegressorKind::Mlp => format!(
                "hand-written, 16-32-16 ReLU + linear, MSE, Adam lr {}, batch {}, {} epochs, best validation epoch kept, inputs and target standardised",
                MLP_REG.1, MLP_REG.2, MLP_REG.3
            ),
        }
    }

    /// Parses an id.
    pub fn parse(name: &str) -> Option<RegressorKind> {
        RegressorKind::ALL.into_iter().find(|k| k.id() == name)
    }
}

/// The classifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassifierKind {
    /// Decision tree, depth 5.
    DecisionTree,
    /// Random forest, 200 trees, depth 5.
    RandomForest,
    /// RBF SVC, C = 2, γ = 0.1.
    Svc,
    /// Gradient-boosted trees, 200 × depth 5, lr 0.01, log-loss.
    Gbdt,
    /// MLP 64-32.
    Mlp,
}

impl ClassifierKind {
    /// All classifiers, in table order.
    pub const ALL: [ClassifierKind; 5] = [
        ClassifierKind::DecisionTree,
        ClassifierKind::RandomForest,
        ClassifierKind::Svc,
        ClassifierKind::Gbdt,
        ClassifierKind::Mlp,
    ];

    /// Stable id (files, `--model`).
    pub fn id(self) -> &'static str {
        match self {
            ClassifierKind::DecisionTree => "decision_tree",
            ClassifierKind::RandomForest => "random_forest",
            ClassifierKind::Svc => "svc",
            ClassifierKind::Gbdt => "gbdt",
            ClassifierKind::Mlp => "mlp_64_32",
        }
    }

    /// Table name.
    pub fn name(self) -> &'static str {
        match self {
            ClassifierKind::DecisionTree => "Decision tree",
            ClassifierKind::RandomForest => "Random forest",
            ClassifierKind::Svc => "SVC",
            ClassifierKind::Gbdt => "Gradient-boosted trees",
            ClassifierKind::Mlp => "Neural network 64-32",
        }
    }

    /// Hyper-parameters in words, with how P(cluster) is obtained.
    pub fn settings(self) -> String {
        match self {
            ClassifierKind::DecisionTree => format!(
                "CART (granclust, not smartcore: see models/cart.rs), Gini, max depth {DT_DEPTH}; P = cluster fraction of the training rows in the leaf"
            ),
            ClassifierKind::RandomForest => format!(
                "CART forest (granclust), {} trees, max depth {}, bootstrap, {RF_CLS_MAX_FEATURES} feature per split; P = mean leaf cluster fraction (scikit-learn's soft vote)",
                RF_CLS.0, RF_CLS.1
            ),
            ClassifierKind::Svc => format!(
                "smartcore, RBF, C = {SVM_C}, γ = {SVC_GAMMA}, standardised; P = Platt sigmoid fitted on training decision values"
            ),
            ClassifierKind::Gbdt => format!(
                "forust-ml, {} trees, max depth {}, learning rate {}, log-loss; P = logistic(log-odds)",
                GB_CLS.0, GB_CLS.1, GB_CLS.2
            ),
            ClassifierKind::Mlp => format!(
                "hand-written, 64-32 ReLU + sigmoid, BCE on logits, Adam lr {}, batch {}, {} epochs, best validation epoch kept, standardised",
                MLP_CLS.1, MLP_CLS.2, MLP_CLS.3
            ),
        }
    }

    /// Parses an id.
    pub fn parse(name: &str) -> Option<ClassifierKind> {
        ClassifierKind::ALL.into_iter().find(|k| k.id() == name)
    }
}

/// Extra facts from fitting (for the results file).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FitInfo {
    /// The MLP's kept epoch and losses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub training: Option<TrainLog>,
    /// The SVR's ε in the target's unit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub svr_eps: Option<f64>,
}

/// A fitted regressor.
#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Regressor {
    /// Degree-2 polynomial.
    Poly2(Poly2),
    /// smartcore forest.
    RandomForest(ForestRegressor),
    /// RBF SVR.
    Svr(KernelMachine),
    /// forust booster.
    Gbdt(Booster),
    /// MLP on standardised inputs and target.
    Mlp {
        /// Input standardisation.
        scaler: Standardizer,
        /// Target standardisation.
        target: TargetScaler,
        /// The net.
        net: Mlp,
    },
}

fn population_std(y: &[f64]) -> f64 {
    TargetScaler::fit(y).std
}

impl Regressor {
    /// Fits `kind` on the training rows; the validation rows pick the MLP's epoch.
    pub fn fit(
        kind: RegressorKind,
        x: &[[f64; 3]],
        y: &[f64],
        x_val: &[[f64; 3]],
        y_val: &[f64],
        seed: u64,
    ) -> Result<(Regressor, FitInfo), MlError> {
        let mut info = FitInfo::default();
        let model =
            match kind {
                RegressorKind::Poly2 => Regressor::Poly2(Poly2::fit(x, y)?),
                RegressorKind::RandomForest => Regressor::RandomForest(
                    forest::fit_forest_regressor(x, y, RF_REG_TREES, RF_REG_DEPTH, seed)?,
                ),
                RegressorKind::SvrDefaultEps | RegressorKind::SvrScaledEps => {
                    let eps = if kind == RegressorKind::SvrDefaultEps {
                        SVR_DEFAULT_EPS
                    } else {
                        SVR_EPS_PER_TARGET_STD * population_std(y)
                    };
                    info.svr_eps = Some(eps);
                    Regressor::Svr(svm::fit_svr(x, y, SVM_C, eps)?)
                }
                RegressorKind::Gbdt => Regressor::Gbdt(Booster::fit(
                    x, y, false, GB_REG.0, GB_REG.1, GB_REG.2, seed,
                )?),
                RegressorKind::Mlp => {
                    let scaler = Standardizer::fit(x);
                    let target = TargetScaler::fit(y);
                    let scale_t = |v: &[f64]| -> Vec<f64> {
                        v.iter().map(|t| (t - target.mean) / target.std).collect()
                    };
                    let cfg = TrainConfig {
                        hidden: MLP_REG.0.to_vec(),
                        loss: Loss::Mse,
                        lr: MLP_REG.1,
                        batch: MLP_REG.2,
                        epochs: MLP_REG.3,
                        seed,
                    };
                    let (net, log) = Mlp::train(
                        &cfg,
                        &scaler.apply_all(x),
                        &scale_t(y),
                        &scaler.apply_all(x_val),
                        &scale_t(y_val),
                    );
                    info.training = Some(log);
                    Regressor::Mlp {
                        scaler,
                        target,
                        net,
                    }
                }
            };
        Ok((model, info))
    }

    /// Predicts the target for each row.
    pub fn predict(&self, x: &[[f64; 3]]) -> Result<Vec<f64>, MlError> {
        Ok(match self {
            Regressor::Poly2(p) => x.iter().map(|r| p.predict_one(r)).collect(),
            Regressor::RandomForest(f) => forest::predict_forest_regressor(f, x)?,
            Regressor::Svr(k) => x.iter().map(|r| k.decision_one(r)).collect(),
            Regressor::Gbdt(b) => b.raw(x),
            Regressor::Mlp {
                scaler,
                target,
                net,
            } => x
                .iter()
                .map(|r| net.forward(&scaler.apply(r)) * target.std + target.mean)
                .collect(),
        })
    }
}

/// A fitted classifier.
#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Classifier {
    /// CART tree with leaf class fractions.
    DecisionTree(FlatTree),
    /// Random forest of CART trees (soft vote).
    RandomForest(Forest),
    /// RBF SVC with Platt sigmoid.
    Svc(PlattSvc),
    /// forust booster (log-odds).
    Gbdt(Booster),
    /// MLP on standardised inputs (logit output).
    Mlp {
        /// Input standardisation.
        scaler: Standardizer,
        /// The net.
        net: Mlp,
    },
}

/// One classified row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassOutput {
    /// Predicted cluster (label 1)?
    pub cluster: bool,
    /// P(cluster) (see the model's settings for how it is obtained).
    pub p_cluster: f64,
}

/// P(cluster) at and above which a probabilistic model predicts cluster.
pub const DECISION_PROBABILITY: f64 = 0.5;

impl Classifier {
    /// Fits `kind` on the training rows (labels: cluster = true); the validation rows pick the
    /// MLP's epoch.
    pub fn fit(
        kind: ClassifierKind,
        x: &[[f64; 3]],
        y: &[bool],
        x_val: &[[f64; 3]],
        y_val: &[bool],
        seed: u64,
    ) -> Result<(Classifier, FitInfo), MlError> {
        let mut info = FitInfo::default();
        let as_f = |v: &[bool]| -> Vec<f64> { v.iter().map(|&c| f64::from(u8::from(c))).collect() };
        let model = match kind {
            ClassifierKind::DecisionTree => {
                Classifier::DecisionTree(cart::fit_tree(x, y, usize::from(DT_DEPTH), seed))
            }
            ClassifierKind::RandomForest => Classifier::RandomForest(Forest::fit(
                x,
                y,
                usize::from(RF_CLS.0),
                usize::from(RF_CLS.1),
                RF_CLS_MAX_FEATURES,
                seed,
            )),
            ClassifierKind::Svc => Classifier::Svc(svm::fit_svc(x, y, SVM_C, SVC_GAMMA, seed)?),
            ClassifierKind::Gbdt => Classifier::Gbdt(Booster::fit(
                x,
                &as_f(y),
                true,
                GB_CLS.0,
                GB_CLS.1,
                GB_CLS.2,
                seed,
            )?),
            ClassifierKind::Mlp => {
                let scaler = Standardizer::fit(x);
                let cfg = TrainConfig {
                    hidden: MLP_CLS.0.to_vec(),
                    loss: Loss::BceLogits,
                    lr: MLP_CLS.1,
                    batch: MLP_CLS.2,
                    epochs: MLP_CLS.3,
                    seed,
                };
                let (net, log) = Mlp::train(
                    &cfg,
                    &scaler.apply_all(x),
                    &as_f(y),
                    &scaler.apply_all(x_val),
                    &as_f(y_val),
                );
                info.training = Some(log);
                Classifier::Mlp { scaler, net }
            }
        };
        Ok((model, info))
    }

    /// Classifies each row.
    pub fn predict(&self, x: &[[f64; 3]]) -> Result<Vec<ClassOutput>, MlError> {
        let from_p = |p: f64| ClassOutput {
            cluster: p >= DECISION_PROBABILITY,
            p_cluster: p,
        };
        Ok(match self {
            Classifier::DecisionTree(t) => x
                .iter()
                .map(|r| {
                    let (cluster, p_cluster) = t.predict_one(r);
                    ClassOutput { cluster, p_cluster }
                })
                .collect(),
            Classifier::RandomForest(f) => x
                .iter()
                .map(|r| f.proba_one(r))
                .map(|p| ClassOutput {
                    // argmax of the mean class fractions; a tie goes to gas, as in scikit-learn.
                    cluster: p > DECISION_PROBABILITY,
                    p_cluster: p,
                })
                .collect(),
            Classifier::Svc(s) => x
                .iter()
                .map(|r| {
                    let f = s.machine.decision_one(r);
                    ClassOutput {
                        cluster: f > 0.0,
                        p_cluster: s.proba_of(f),
                    }
                })
                .collect(),
            Classifier::Gbdt(b) => b.raw(x).into_iter().map(|o| from_p(sigmoid(o))).collect(),
            Classifier::Mlp { scaler, net } => x
                .iter()
                .map(|r| from_p(sigmoid(net.forward(&scaler.apply(r)))))
                .collect(),
        })
    }
}

/// Structural checks of a model read from a file, so that a corrupt or hand-edited bundle is
/// refused with a message instead of panicking (an index out of range) or looping forever (a
/// cycle in a tree) at prediction time. Each check is what the model's `predict` relies on.
pub mod check {
    use super::*;

    /// Largest layer width a saved net may have (the study's are at most 64).
    const MAX_LAYER_WIDTH: usize = 1 << 12;

    /// A tree whose node `i` has children `(l, r)`: both in `(i, len)` (children follow their
    /// parent, so a walk from the root ends) and a split feature below 3.
    fn tree_links(
        len: usize,
        nodes: impl Iterator<Item = (Option<usize>, Option<usize>, usize)>,
    ) -> Result<(), String> {
        if len == 0 {
            return Err("a tree has no node".into());
        }
        for (i, (l, r, feature)) in nodes.enumerate() {
            match (l, r) {
                (None, None) => {}
                (Some(l), Some(r)) => {
                    if !(i < l && l < len && i < r && r < len) {
                        return Err(format!(
                            "tree node {i} has children {l} and {r}; they must lie in ({i}, {len})"
                        ));
                    }
                    if feature >= 3 {
                        return Err(format!(
                            "tree node {i} splits on feature {feature}; there are 3 (N, A, θ/π)"
                        ));
                    }
                }
                _ => return Err(format!("tree node {i} has one child; a split needs two")),
            }
        }
        Ok(())
    }

    /// A [`FlatTree`] (decision tree, random-forest member).
    pub fn flat_tree(t: &FlatTree) -> Result<(), String> {
        tree_links(
            t.nodes.len(),
            t.nodes.iter().map(|n| match n.threshold {
                Some(_) => (n.left, n.right, n.feature),
                None => (None, None, 0),
            }),
        )
    }

    /// A [`Booster`]: equal array lengths, roots and children in range, children after parents.
    pub fn booster(b: &Booster) -> Result<(), String> {
        let len = b.value.len();
        if b.feature.len() != len || b.left.len() != len || b.right.len() != len {
            return Err(format!(
                "booster arrays differ in length: feature {}, value {len}, left {}, right {}",
                b.feature.len(),
                b.left.len(),
                b.right.len()
            ));
        }
        if let Some(r) = b.roots.iter().find(|&&r| r as usize >= len) {
            return Err(format!("booster root {r} is beyond its {len} nodes"));
        }
        tree_links(
            len,
            (0..len).map(|i| match (b.left[i], b.right[i]) {
                (0, _) => (None, None, 0),
                (l, r) => (
                    Some(l as usize),
                    Some(r as usize),
                    usize::from(b.feature[i]),
                ),
            }),
        )
    }

    /// An [`Mlp`]: 3 inputs, 1 output, bounded widths, as many parameters as the layers need.
    pub fn mlp(m: &Mlp) -> Result<(), String> {
        if m.sizes.len() < 2 || m.sizes[0] != 3 || m.sizes[m.sizes.len() - 1] != 1 {
            return Err(format!(
                "net layer sizes {:?}: need 3 inputs first and 1 output last",
                m.sizes
            ));
        }
        if let Some(w) = m.sizes.iter().find(|&&w| w == 0 || w > MAX_LAYER_WIDTH) {
            return Err(format!(
                "net layer width {w}: allowed 1 to {MAX_LAYER_WIDTH}"
            ));
        }
        let need: usize = m.sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        if m.params.len() != need {
            return Err(format!(
                "net has {} parameters; layers {:?} need {need}",
                m.params.len(),
                m.sizes
            ));
        }
        Ok(())
    }

    /// A [`KernelMachine`]: one weight per support vector.
    pub fn kernel(k: &KernelMachine) -> Result<(), String> {
        if k.support.len() != k.weights.len() {
            return Err(format!(
                "{} support vectors but {} weights",
                k.support.len(),
                k.weights.len()
            ));
        }
        Ok(())
    }

    /// smartcore's forest regressor, through its serde form (its fields are private): every
    /// tree's links as in [`tree_links`] and 3 features.
    pub fn smartcore_forest(f: &ForestRegressor) -> Result<(), String> {
        let v = serde_json::to_value(f).map_err(|e| e.to_string())?;
        let forest = &v["forest_regressor"];
        if forest["num_features"] != 3 {
            return Err(format!(
                "forest has num_features {}; the models take 3",
                forest["num_features"]
            ));
        }
        let trees = forest["trees"]
            .as_array()
            .ok_or("forest has no trees array")?;
        if trees.is_empty() {
            return Err("forest has no tree".into());
        }
        let index = |n: &serde_json::Value, key: &str| n[key].as_u64().map(|i| i as usize);
        for t in trees {
            let nodes = t["nodes"].as_array().ok_or("forest tree has no nodes")?;
            let mut links = Vec::with_capacity(nodes.len());
            for n in nodes {
                let (l, r) = (index(n, "true_child"), index(n, "false_child"));
                if l.is_some() && !n["split_value"].is_number() {
                    return Err("forest split node has no split value".into());
                }
                let feature = index(n, "split_feature").unwrap_or(usize::MAX);
                links.push((l, r, feature));
            }
            tree_links(nodes.len(), links.into_iter())?;
        }
        Ok(())
    }

    impl Regressor {
        /// Checks a regressor read from a file (see [the module](self)).
        pub fn check(&self) -> Result<(), String> {
            match self {
                Regressor::Poly2(_) => Ok(()),
                Regressor::RandomForest(f) => smartcore_forest(f),
                Regressor::Svr(k) => kernel(k),
                Regressor::Gbdt(b) => booster(b),
                Regressor::Mlp { net, .. } => mlp(net),
            }
        }
    }

    impl Classifier {
        /// Checks a classifier read from a file (see [the module](self)).
        pub fn check(&self) -> Result<(), String> {
            match self {
                Classifier::DecisionTree(t) => flat_tree(t),
                Classifier::RandomForest(f) => {
                    if f.trees.is_empty() {
                        return Err("forest has no tree".into());
                    }
                    f.trees.iter().try_for_each(flat_tree)
                }
                Classifier::Svc(s) => kernel(&s.machine),
                Classifier::Gbdt(b) => booster(b),
                Classifier::Mlp { net, .. } => mlp(net),
            }
        }
    }
}
