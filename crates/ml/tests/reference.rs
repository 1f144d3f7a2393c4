//! Against scikit-learn 1.9.1 / XGBoost 3.2 on `synthetic_693.csv` with the exact split rows of
//! `splits_synthetic_693.json` (`reference/ml/`, produced by `ml_anchor.py`).

use crate::common::{REFERENCE_SPLITS, sklearn_693, study_693};

fn sk_reg<'a>(sk: &'a serde_json::Value, split: &str, model: &str) -> &'a serde_json::Value {
    sk["regression"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["split"] == split && r["model"] == model)
        .unwrap_or_else(|| panic!("no reference row {split} {model}"))
}

fn sk_cls<'a>(sk: &'a serde_json::Value, split: &str, model: &str) -> &'a serde_json::Value {
    sk["classification"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["split"] == split && r["model"] == model)
        .unwrap_or_else(|| panic!("no reference row {split} {model}"))
}

/// Prints our numbers beside scikit-learn's (run with `--nocapture`).
#[test]
fn print_side_by_side() {
    let sk = sklearn_693();
    let study = study_693();
    let c = &study.results.criteria[0];
    let reg_map = [
        ("poly2", "poly2_linreg"),
        ("random_forest", "random_forest"),
        ("svr_eps_default", "svr_rbf_C2"),
        ("svr_eps_scaled", "svr_rbf_C2_eps0.01(extra)"),
        ("gbdt", "xgboost"),
        ("mlp_16_32_16", "mlp_16_32_16"),
    ];
    let cls_map = [
        ("decision_tree", "decision_tree"),
        ("random_forest", "random_forest"),
        ("svc", "svc_rbf_C2_g0.1"),
        ("gbdt", "xgboost"),
        ("mlp_64_32", "mlp_64_32"),
    ];
    for ((sname, _), sr) in REFERENCE_SPLITS.iter().zip(&c.splits) {
        for (ours, theirs) in reg_map {
            let r = sr.regression.iter().find(|r| r.model == ours).unwrap();
            let s = &sk_reg(&sk, sname, theirs)["test"];
            println!(
                "REG {sname:8} {ours:16} rmse {:.5} vs {:.5}  mae {:.5} vs {:.5}  r2 {:.4} vs {:.4}  fit {:.3}s",
                r.test.rmse,
                s["rmse"].as_f64().unwrap(),
                r.test.mae,
                s["mae"].as_f64().unwrap(),
                r.test.r2,
                s["r2"].as_f64().unwrap(),
                r.fit_seconds
            );
        }
        for (ours, theirs) in cls_map {
            let r = sr.classification.iter().find(|r| r.model == ours).unwrap();
            let s = &sk_cls(&sk, sname, theirs)["test"];
            println!(
                "CLS {sname:8} {ours:16} acc {:.4} vs {:.4}  f1 {:.4} vs {:.4}  auc {:.4} vs {:.4}  cm {:?} vs {}  fit {:.3}s",
                r.test.accuracy,
                s["accuracy"].as_f64().unwrap(),
                r.test.f1,
                s["f1"].as_f64().unwrap(),
                r.test.auc,
                s["roc_auc"].as_f64().unwrap(),
                r.test.confusion,
                s["confusion_matrix_[[tn,fp],[fn,tp]]"],
                r.fit_seconds
            );
        }
    }
}

fn ours_reg<'a>(
    sr: &'a granclust_ml::study::SplitResult,
    model: &str,
) -> &'a granclust_ml::study::RegressionResult {
    sr.regression.iter().find(|r| r.model == model).unwrap()
}

fn ours_cls<'a>(
    sr: &'a granclust_ml::study::SplitResult,
    model: &str,
) -> &'a granclust_ml::study::ClassificationResult {
    sr.classification.iter().find(|r| r.model == model).unwrap()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

/// scikit-learn 1.9 passes `LinearRegression(tol=1e-6)` as the SVD cut-off of `lstsq`; with the
/// raw poly-2 design that truncates the fit. Reproducing that solve exactly must give the
/// reference's test metrics to 1e-9 (least squares with a cut-off is deterministic).
#[test]
fn poly2_reproduces_scikit_learn_test_metrics_to_1e_9() {
    use granclust_ml::metrics::RegressionMetrics;
    use granclust_ml::models::poly::{Poly2Sklearn19, SKLEARN19_LSTSQ_COND};
    let sk = sklearn_693();
    let t = crate::common::table_693();
    let y = t.target(granclust_ml::Criterion::Synthetic).unwrap();
    for ((name, _), (_, split)) in REFERENCE_SPLITS
        .iter()
        .zip(crate::common::reference_splits())
    {
        let x: Vec<[f64; 3]> = split.train.iter().map(|&r| t.x[r]).collect();
        let yt: Vec<f64> = split.train.iter().map(|&r| y[r]).collect();
        let m = Poly2Sklearn19::fit(&x, &yt, SKLEARN19_LSTSQ_COND);
        let pred: Vec<f64> = split.test.iter().map(|&r| m.predict_one(&t.x[r])).collect();
        let truth: Vec<f64> = split.test.iter().map(|&r| y[r]).collect();
        let ours = RegressionMetrics::compute(&truth, &pred);
        let theirs = &sk_reg(&sk, name, "poly2_linreg")["test"];
        for (a, b, what) in [
            (ours.rmse, num(&theirs["rmse"]), "rmse"),
            (ours.mae, num(&theirs["mae"]), "mae"),
            (ours.r2, num(&theirs["r2"]), "r2"),
        ] {
            assert!(
                (a - b).abs() < 1e-9,
                "{name} {what}: ours {a:.17} vs scikit-learn {b:.17}"
            );
        }
        assert!(
            m.rank < 9,
            "{name}: the reference fit is truncated (rank {})",
            m.rank
        );
    }
}

/// The study's poly-2 is true least squares: on every split its training RMSE is at most the
/// reference's (truncated) training RMSE, and it equals the un-truncated SVD solve.
#[test]
fn poly2_of_the_study_is_the_least_squares_minimum() {
    use granclust_ml::models::poly::Poly2Sklearn19;
    let sk = sklearn_693();
    let t = crate::common::table_693();
    let y = t.target(granclust_ml::Criterion::Synthetic).unwrap();
    let c = &study_693().results.criteria[0];
    for (((name, _), (_, split)), sr) in REFERENCE_SPLITS
        .iter()
        .zip(crate::common::reference_splits())
        .zip(&c.splits)
    {
        let r = ours_reg(sr, "poly2");
        assert!(r.train.rmse <= num(&sk_reg(&sk, name, "poly2_linreg")["train"]["rmse"]));
        let x: Vec<[f64; 3]> = split.train.iter().map(|&r| t.x[r]).collect();
        let yt: Vec<f64> = split.train.iter().map(|&r| y[r]).collect();
        let full = Poly2Sklearn19::fit(&x, &yt, 0.0);
        for row in &r.test_rows {
            let p = full.predict_one(&row.x);
            assert!(
                (p - row.predicted).abs() < 1e-9 * (1.0 + p.abs()),
                "{name} row {}",
                row.row
            );
        }
    }
}

/// Random forest regressor, 500 trees: the forests draw different bootstrap samples (smartcore's
/// and NumPy's generators), so the mean over trees carries a Monte-Carlo difference of a few
/// per cent of the tree-to-tree scatter: RMSE within 5 % relative, R² within 0.02.
#[test]
fn random_forest_regressor_agrees_with_scikit_learn_within_bootstrap_noise() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let r = ours_reg(sr, "random_forest");
        let s = &sk_reg(&sk, name, "random_forest")["test"];
        assert!(
            (r.test.rmse / num(&s["rmse"]) - 1.0).abs() < 0.05,
            "{name} rmse {}",
            r.test.rmse
        );
        assert_within(r.test.r2, num(&s["r2"]), 0.02, &format!("{name} r2"));
    }
}

/// SVR with ε = 0.1: both solve the same convex ε-SVR dual (C = 2, RBF, γ = scale on standardised
/// inputs) to the stopping tolerance 1e-3: test RMSE within 1 % relative.
#[test]
fn svr_with_default_epsilon_agrees_with_scikit_learn_to_one_percent() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let r = ours_reg(sr, "svr_eps_default");
        let s = &sk_reg(&sk, name, "svr_rbf_C2")["test"];
        assert!(
            (r.test.rmse / num(&s["rmse"]) - 1.0).abs() < 0.01,
            "{name} rmse {}",
            r.test.rmse
        );
    }
}

/// Boosting: forust-ml and XGBoost 3.2 grow the same second-order trees (depth 5, λ = 1) but bin
/// the inputs differently (forust's 256 bins vs XGBoost's quantile sketch) and start from their
/// own base score: regressor test RMSE within 2 % relative; classifier accuracy within 0.01 and
/// AUC within 0.005.
#[test]
fn boosted_trees_agree_with_xgboost() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let r = ours_reg(sr, "gbdt");
        let s = &sk_reg(&sk, name, "xgboost")["test"];
        assert!(
            (r.test.rmse / num(&s["rmse"]) - 1.0).abs() < 0.02,
            "{name} rmse {}",
            r.test.rmse
        );
        let c = ours_cls(sr, "gbdt");
        let s = &sk_cls(&sk, name, "xgboost")["test"];
        assert_classifier_within(name, c, s, 0.01, 0.005);
    }
}

/// SVC (C = 2, γ = 0.1): smartcore's solver makes a fixed number of passes (2 epochs) instead
/// of libsvm's SMO to tol, so decision values differ slightly and rows next to the boundary can
/// flip: accuracy within 0.03 (≤ 4 of 126 test rows), AUC within 0.005 (the ranking barely moves).
#[test]
fn svc_agrees_with_scikit_learn() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let c = ours_cls(sr, "svc");
        let s = &sk_cls(&sk, name, "svc_rbf_C2_g0.1")["test"];
        assert_classifier_within(name, c, s, 0.03, 0.005);
    }
}

/// Random-forest classifier (our CART forest, soft vote as scikit-learn): the bootstrap samples
/// and feature draws come from different generators, so with 200 trees the vote carries
/// Monte-Carlo noise: accuracy within 0.03 (≤ 4 of 126 test rows), AUC within 0.01.
#[test]
fn random_forest_classifier_agrees_with_scikit_learn_within_bootstrap_noise() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let c = ours_cls(sr, "random_forest");
        let s = &sk_cls(&sk, name, "random_forest")["test"];
        assert_classifier_within(name, c, s, 0.03, 0.01);
    }
}

/// Decision tree (our CART: every boundary between distinct values scored, as scikit-learn's
/// best splitter; P(cluster) the leaf's training fraction): the same greedy algorithm, so only
/// the order in which exactly tied splits are met can differ (scikit-learn draws its feature
/// order from its RNG): accuracy and AUC within 0.01 on every split.
#[test]
fn decision_tree_agrees_with_scikit_learn() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let c = ours_cls(sr, "decision_tree");
        let s = &sk_cls(&sk, name, "decision_tree")["test"];
        assert_classifier_within(name, c, s, 0.01, 0.01);
    }
}

/// Finding: smartcore 0.7's `find_best_split` only scores a threshold where the label changes
/// between *consecutive* sorted rows, which on grid data with tied values skips the boundary
/// between two blocks of tied values whenever the rows next to it share a label. On the
/// extrapolation-in-N training rows it therefore splits the root at A ≤ 2.75 mm (Gini gain 0.1237)
/// although A ≤ 3.25 mm gains more (0.1301, scikit-learn's root); with smartcore's tree the test
/// accuracy was 0.833 against scikit-learn's 0.944, which is why the classifiers use our CART
/// (`models/cart.rs`), whose root here is the best split. This guards the diagnosis; when it
/// fails, smartcore has changed.
#[test]
fn smartcore_tree_misses_the_best_gini_split_on_tied_grid_values() {
    let t = crate::common::table_693();
    let split = &crate::common::reference_splits()[1].1;
    let y = t.target(granclust_ml::Criterion::Synthetic).unwrap();
    let x: Vec<[f64; 3]> = split.train.iter().map(|&r| t.x[r]).collect();
    let l: Vec<bool> = split.train.iter().map(|&r| y[r] < 0.0).collect();
    let tree = granclust_ml::models::forest::fit_tree(&x, &l, 5, 0).unwrap();
    assert_eq!(
        tree.depth(),
        5,
        "scikit-learn depth 5 = smartcore max_depth 6"
    );
    let gini = |rows: &[usize]| {
        let p = rows.iter().filter(|&&i| l[i]).count() as f64 / rows.len().max(1) as f64;
        2.0 * p * (1.0 - p)
    };
    let all: Vec<usize> = (0..x.len()).collect();
    let gain = |k: usize, th: f64| {
        let (a, b): (Vec<usize>, Vec<usize>) = all.iter().partition(|&&i| x[i][k] <= th);
        let n = all.len() as f64;
        gini(&all) - a.len() as f64 / n * gini(&a) - b.len() as f64 / n * gini(&b)
    };
    let mut best = 0.0f64;
    for k in 0..3 {
        let mut v: Vec<f64> = x.iter().map(|r| r[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        for w in v.windows(2) {
            best = best.max(gain(k, (w[0] + w[1]) / 2.0));
        }
    }
    let root = &tree.nodes[0];
    let smartcore_gain = gain(root.feature, root.threshold.unwrap());
    assert!(
        smartcore_gain < best - 1e-3,
        "smartcore root gain {smartcore_gain} vs best {best}"
    );
    let ours = granclust_ml::models::cart::fit_tree(&x, &l, 5, 0);
    let ours_gain = gain(ours.nodes[0].feature, ours.nodes[0].threshold.unwrap());
    assert!(
        (ours_gain - best).abs() < 1e-15,
        "CART root gain {ours_gain} vs best {best}"
    );
}

/// Our MLP regressor trains its 300 epochs and keeps the best validation epoch, where
/// scikit-learn's stops after 31–44 epochs on its tolerance: it must not do worse on any split.
#[test]
fn mlp_regressor_trained_for_its_epochs_is_no_worse_than_scikit_learn() {
    let sk = sklearn_693();
    for ((name, _), sr) in REFERENCE_SPLITS
        .iter()
        .zip(&study_693().results.criteria[0].splits)
    {
        let r = ours_reg(sr, "mlp_16_32_16");
        assert!(
            r.test.rmse <= num(&sk_reg(&sk, name, "mlp_16_32_16")["test"]["rmse"]),
            "{name}"
        );
    }
}

/// Asserts |ours − reference| < tol, printing both values and the tolerance.
/// Our classifier's test accuracy and AUC against scikit-learn's test metrics `s`.
fn assert_classifier_within(
    split: &str,
    ours: &granclust_ml::study::ClassificationResult,
    s: &serde_json::Value,
    accuracy_tol: f64,
    auc_tol: f64,
) {
    let what = |m: &str| format!("{split} {m}");
    assert_within(
        ours.test.accuracy,
        num(&s["accuracy"]),
        accuracy_tol,
        &what("acc"),
    );
    assert_within(ours.test.auc, num(&s["roc_auc"]), auc_tol, &what("auc"));
}

fn assert_within(ours: f64, reference: f64, tol: f64, what: &str) {
    assert!(
        (ours - reference).abs() < tol,
        "{what}: ours {ours} vs reference {reference} (tolerance {tol})"
    );
}
