//! The study's tables in the form of SPEC §4, as Markdown (printed and written to `results.md`).

use std::fmt::Write;

use crate::study::{CriterionResult, SplitResult, StudyResults};

fn f(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".into()
    }
}

fn split_tables(out: &mut String, c: &CriterionResult, s: &SplitResult) {
    let [ntr, nva, nte] = s.sizes;
    let _ = writeln!(
        out,
        "### {} — split `{}` (train {ntr}, validation {nva}, test {nte}; {:.1} % of the test rows are clusters)\n",
        c.criterion.id(),
        s.split.id(),
        100.0 * s.test_cluster_fraction
    );
    let floor = c.noise_floor.map(|n| n.sigma);
    let _ = writeln!(
        out,
        "Model | RMSE | MAE | R² | RMSE / noise floor | val RMSE | fit (ms) | notes\n---|---|---|---|---|---|---|---"
    );
    for r in &s.regression {
        let ratio = floor.map_or("—".into(), |fl| f(r.test.rmse / fl, 2));
        let mut notes = Vec::new();
        if let Some(t) = &r.info.training {
            notes.push(format!("kept epoch {}/{}", t.best_epoch, t.epochs));
        }
        if let Some(e) = r.info.svr_eps {
            notes.push(format!("ε = {e:.3e}"));
        }
        let _ = writeln!(
            out,
            "{} | {} | {} | {} | {} | {} | {:.1} | {}",
            r.name,
            f(r.test.rmse, 5),
            f(r.test.mae, 5),
            f(r.test.r2, 4),
            ratio,
            r.val.map_or("—".into(), |v| f(v.rmse, 5)),
            1e3 * r.fit_seconds,
            notes.join("; ")
        );
    }
    let _ = writeln!(
        out,
        "\nNoise floor of {}: {}\n",
        c.target,
        match c.noise_floor {
            Some(n) => format!(
                "σ_seed = {:.5} (pooled over {} replicated points, {} rows)",
                n.sigma, n.replicated_points, n.rows
            ),
            None => "none (no replicated points in the dataset)".into(),
        }
    );
    match &s.best_regressor {
        Some(b) => {
            let _ = writeln!(out, "**Best regressor: {}** — {}.\n", b.name, b.reason);
        }
        None => {
            let _ = writeln!(out, "Best regressor: not chosen (no validation set).\n");
        }
    }
    let _ = writeln!(
        out,
        "Model | Accuracy | Precision | Recall | F1 | AUC | val accuracy | fit (ms)\n---|---|---|---|---|---|---|---"
    );
    for r in &s.classification {
        let _ = writeln!(
            out,
            "{} | {} | {} | {} | {} | {} | {} | {:.1}",
            r.name,
            f(r.test.accuracy, 4),
            f(r.test.precision, 4),
            f(r.test.recall, 4),
            f(r.test.f1, 4),
            f(r.test.auc, 4),
            r.val.as_ref().map_or("—".into(), |v| f(v.accuracy, 4)),
            1e3 * r.fit_seconds
        );
    }
    let one_class = s.test_cluster_fraction == 0.0 || s.test_cluster_fraction == 1.0;
    let _ = writeln!(
        out,
        "\nBaseline: the constant classifier that answers the training rows' majority class scores accuracy {} on these test rows.{}",
        f(s.baseline_accuracy, 4),
        if one_class {
            " **The test rows hold one class only**: accuracy, precision, recall and F1 cannot tell the models apart here, and AUC is undefined."
        } else {
            ""
        }
    );
    out.push('\n');
    match &s.best_classifier {
        Some(b) => {
            let _ = writeln!(out, "**Best classifier: {}** — {}.\n", b.name, b.reason);
        }
        None => {
            let _ = writeln!(out, "Best classifier: not chosen (no validation set).\n");
        }
    }
    let _ = writeln!(out, "Model | TP | FP | TN | FN\n---|---|---|---|---");
    for r in &s.classification {
        let m = &r.test.confusion;
        let _ = writeln!(
            out,
            "{} | {} | {} | {} | {}",
            r.name, m.tp, m.fp, m.tn, m.fn_
        );
    }
    out.push('\n');
    if let Some(b) = &s.best_classifier {
        let _ = writeln!(
            out,
            "**Best by confusion matrix: {}** — fewest validation misclassifications (FP + FN), the same choice as above.\n",
            b.name
        );
    }
}

/// Renders every table of a study as Markdown.
pub fn markdown(results: &StudyResults) -> String {
    let mut out = String::new();
    let d = &results.dataset;
    let _ = writeln!(
        out,
        "# granclust study\n\nDataset `{}` ({} rows, FNV-1a 64 {}), seed {}, granclust {}; wall time {:.2} s.\nCluster = positive class. Best models are chosen on the validation set; the test set is touched once.\n",
        d.path,
        d.rows,
        d.fnv1a64,
        results.config.seed,
        results.granclust_version,
        results.wall_seconds
    );
    for c in &results.criteria {
        let _ = writeln!(
            out,
            "## {} — {} rows ({})\n",
            c.criterion.title(),
            c.rows_used,
            c.rows_note
        );
        for s in &c.splits {
            split_tables(&mut out, c, s);
        }
    }
    out
}
