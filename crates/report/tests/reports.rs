//! The report builders on synthetic inputs shaped like the other stages' files.

use std::path::Path;

use granclust_report::gallery::{reference_a_values_mm, reference_n_values, synthetic_delta_min};
use granclust_report::{
    FrameInput, GridPredictor, PistonSource, StudyReportInput, write_frame_snapshot,
    write_run_report, write_study_report, write_study_report_with,
};
use serde_json::json;

/// A dataset CSV over the reference (N, A) grid at θ/π ∈ {0.5, 1}, δmin from the synthetic field.
fn write_dataset(path: &Path) {
    let mut csv = String::from(
        "n_particles,amplitude_mm,phase_shift_pi,fill_fraction,delta_min,phi_caged,seed,dt,periods,transient,frames_per_period,version,wall_seconds\n",
    );
    for t in [0.5, 1.0] {
        for a in reference_a_values_mm() {
            for n in reference_n_values() {
                let d = synthetic_delta_min(n, a);
                csv += &format!(
                    "{n},{a},{t},0.05,{d},{},1,1e-6,20,10,30,0.1.0+test,12.5\n",
                    (0.05 - d).max(0.0)
                );
            }
        }
    }
    std::fs::write(path, csv).unwrap();
}

/// A results.json shaped like granclust-ml's `StudyResults` (format 1), with one regressor and
/// two classifiers on the extrapolation-in-N split; one AUC is NaN (written as null).
fn write_results(path: &Path, dataset: &str) {
    let mut test_rows = vec![];
    for a in reference_a_values_mm() {
        for n in [5262.0, 5643.0] {
            let d = synthetic_delta_min(n, a);
            test_rows.push(json!({"row": 0, "x": [n, a, 1.0], "truth": d, "predicted": d + 0.01}));
        }
    }
    let classifier = |name: &str, auc: serde_json::Value| {
        json!({
            "model": name, "name": name, "settings": "", "fit_seconds": 0.1, "predict_seconds": 0.0, "train_accuracy": 1.0,
            "val": null, "info": {}, "test_rows": [],
            "test": {"accuracy": 0.9, "precision": 0.8, "recall": 1.0, "f1": 0.89, "auc": auc,
                     "confusion": {"tp": 8, "fp": 2, "tn": 3, "fn_": 1},
                     "roc": [{"fpr": 0.0, "tpr": 0.0, "threshold": null}, {"fpr": 0.2, "tpr": 0.9, "threshold": 0.5}, {"fpr": 1.0, "tpr": 1.0, "threshold": 0.0}]}
        })
    };
    let results = json!({
        "format_version": 1,
        "granclust_version": "0.1.0",
        "dataset": {"path": dataset, "fnv1a64": "abc", "rows": 154, "schema": "granclust"},
        "config": {"criteria": ["ks"], "splits": ["extrapolation-n"], "seed": 0, "all_rows": false},
        "wall_seconds": 3.5,
        "some_future_field": [1, 2, 3],
        "criteria": [{
            "criterion": "ks", "target": "delta_min", "rule": "delta_min < 0", "rows_used": 154, "rows_note": "all rows",
            "noise_floor": {"sigma": 0.004, "replicated_points": 3, "rows": 9},
            "splits": [{
                "split": "extrapolation-n", "sizes": [120, 14, 28], "test_cluster_fraction": 0.6,
                "regression": [{
                    "model": "rf", "name": "random forest", "settings": "500 trees", "fit_seconds": 0.2, "predict_seconds": 0.0,
                    "train": {"rmse": 0.01, "mae": 0.01, "r2": 0.9}, "val": null, "info": {},
                    "test": {"rmse": 0.01, "mae": 0.01, "r2": 0.95}, "test_rows": test_rows
                }],
                "classification": [classifier("decision tree", json!(0.85)), classifier("SVC", serde_json::Value::Null)],
                "best_regressor": {"model": "rf", "name": "random forest", "reason": "lowest validation RMSE (0.01)"},
                "best_classifier": null
            }]
        }]
    });
    std::fs::write(path, serde_json::to_string_pretty(&results).unwrap()).unwrap();
}

#[test]
fn study_report_links_every_figure_it_lists_and_embeds_every_png() {
    let dir = tempfile::tempdir().unwrap();
    write_dataset(&dir.path().join("dataset.csv"));
    write_results(&dir.path().join("results.json"), "dataset.csv");
    let out = dir.path().join("report");
    let input = StudyReportInput {
        results: dir.path().join("results.json"),
        dataset: None,
        phase_pi: 1.0,
        commands: vec!["granclust report --results study --out report".into()],
        answer: vec![],
        explorer: None,
    };
    let (doc, files) = write_study_report(&input, &out).unwrap();
    let html = std::fs::read_to_string(&files.html).unwrap();
    let md = std::fs::read_to_string(&files.markdown).unwrap();
    let figures: Vec<_> = doc.figures().collect();
    // 1 parity + ROC + confusion + map.
    assert_eq!(
        figures.len(),
        4,
        "{:?}",
        figures.iter().map(|f| &f.files.png).collect::<Vec<_>>()
    );
    assert_eq!(
        html.matches("src=\"data:image/png;base64,").count(),
        figures.len()
    );
    for f in &figures {
        assert!(f.files.png.is_file() && f.files.svg.is_file());
        let png = f
            .files
            .png
            .strip_prefix(&out)
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        let svg = f
            .files
            .svg
            .strip_prefix(&out)
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        assert!(
            md.contains(&format!("]({png})")),
            "index.md does not link {png}"
        );
        assert!(
            md.contains(&format!("]({svg})")),
            "index.md does not link {svg}"
        );
        assert!(
            html.contains(&format!("href=\"{svg}\"")),
            "index.html does not link {svg}"
        );
    }
    // The SPEC §4 tables, the best model with its reason, the noise floor, the protocol, the command.
    for needle in [
        "| Model | RMSE | MAE | R² |",
        "| Model | Accuracy | Precision | Recall | F1 | AUC |",
        "| Model | TP | FP | TN | FN |",
        "Best: random forest — lowest validation RMSE (0.01)",
        "σ = 0.00400",
        "frames per period = 30",
        "granclust report --results study --out report",
        "--dataset dataset.csv --out ",
        " --criteria ks --splits extrapolation-n --seed 0\n",
        "| SVC | 0.9000 | 0.8000 | 1.0000 | 0.8900 | — |",
    ] {
        assert!(md.contains(needle), "index.md lacks {needle:?}");
    }
    assert!(out.join("figures/ks-extrapolation-n-map.png").is_file());
}

#[test]
fn run_report_draws_the_profile_of_a_run_record() {
    let dir = tempfile::tempdir().unwrap();
    let profile: Vec<Vec<f64>> = (0..6)
        .map(|j| {
            (0..40)
                .map(|s| 0.02 + 0.01 * ((s + j) % 7) as f64)
                .collect()
        })
        .collect();
    let run = json!({
        "config": {"n_particles": 2214, "amplitude_mm": 3.0, "phase_shift_pi": 1.0, "frequency_hz": 15.0, "periods": 4,
                   "transient": 2, "frames_per_period": 6, "dt_s": null, "seed": 7, "caging_every": 1, "gravity": [0.0, 0.0, 0.0]},
        "seed": 7, "version": "0.1.0+abc", "dt": 2e-6, "collision_time": 3e-4, "steps": 10, "wall_seconds": 1.0,
        "criteria_seconds": 0.1, "particle_steps_per_second": 1e6, "threads": 1, "fill_fraction": 0.032,
        "delta_min": 0.05, "delta_min_phase": 1.0, "delta_min_fixed": 0.04, "phi_caged": 0.0, "phi_caged_phase": 0.0,
        "state_ks": "gas", "state_caging": "gas", "delta": [0.1, 0.05], "delta_fixed": [], "caged_fraction": [0.0, 0.0],
        "profile": profile, "frames": [],
        "series": [{"period": 0, "delta_min": 0.02, "caged_mean": 0.01, "caged_max": 0.03},
                   {"period": 1, "delta_min": -0.01, "caged_mean": null, "caged_max": null}],
        "prefixes": [{"periods": 1, "delta_min": 0.03, "delta_min_fixed": 0.03, "phi_caged": 0.02}]
    });
    let path = dir.path().join("run.json");
    std::fs::write(&path, run.to_string()).unwrap();
    let out = dir.path().join("out");
    let (doc, files) = write_run_report(&path, &out, vec![]).unwrap();
    assert_eq!(doc.figures().count(), 3);
    // The criteria per period: two dots a panel (the series) and the line of the prefix and the
    // whole window (black, 2 points each).
    let per = std::fs::read_to_string(out.join("figures/criteria-per-period.svg")).unwrap();
    assert!(
        per.contains("period since the start of the excitation"),
        "{per}"
    );
    assert_eq!(
        per.matches("fill=\"#1F77B4\"").count(),
        3,
        "3 finite per-period values"
    );
    let svg = std::fs::read_to_string(out.join("figures/criteria-vs-phase.svg")).unwrap();
    assert!(
        svg.contains("δ(ψ) = T − Dmax(ψ) (dimensionless)")
            && svg.contains("threshold: cluster above 0.05")
    );
    assert!(out.join("figures/profile.png").is_file() && out.join("figures/profile.svg").is_file());
    let md = std::fs::read_to_string(files.markdown).unwrap();
    assert!(md.contains("| δmin (KS) | 0.05000 |"), "{md}");
    // A record without stored frame-wise values: they come from its per-period series.
    assert!(
        md.contains("| δmin, frame-wise (ks_frame) | -0.01000 | — | cluster |"),
        "{md}"
    );
    assert!(
        md.contains("| φcaged, frame-wise (caging_frame) | 0.03000 | — | gas |"),
        "{md}"
    );
    assert!(
        !per.contains("grey: the transient"),
        "no transient watch in a full run"
    );

    // A decided run: its transient's own δmin in grey (3 periods, one NaN-free each), the
    // analysis from period 3, where its test ended the transient.
    let mut decided = run.clone();
    decided["stopped_after"] = json!(2);
    decided["stop_decision"] = json!({"periods": 2, "transient": {"periods": 3, "stationary": true,
        "tests": [[3, 0.5]], "delta_min": [0.01, 0.02, 0.015]}});
    let path = dir.path().join("decided.json");
    std::fs::write(&path, decided.to_string()).unwrap();
    let out = dir.path().join("decided");
    write_run_report(&path, &out, vec![]).unwrap();
    let per = std::fs::read_to_string(out.join("figures/criteria-per-period.svg")).unwrap();
    assert!(per.contains("grey: transient periods"), "{per}");
    assert_eq!(
        per.matches("fill=\"#828282\"").count(),
        3,
        "the 3 transient periods"
    );
    assert_eq!(per.matches("fill=\"#1F77B4\"").count(), 3);
}

#[test]
fn frame_snapshot_reads_a_dump_frame_and_the_per_particle_packing() {
    let dir = tempfile::tempdir().unwrap();
    let dump = dir.path().join("run.dump");
    let mut text = String::new();
    for step in [0, 100] {
        text += &format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff ff\n-0.022 0.022\n-0.015 0.015\n-0.015 0.015\nITEM: ATOMS id type x y z radius\n"
        );
        text +=
            "1 1 0.0 0.0 0.0 0.0005\n2 1 0.001 0.001 0.0 0.0005\n3 1 -0.01 0.005 0.005 0.0005\n";
    }
    std::fs::write(&dump, text).unwrap();
    let csv = dir.path().join("particles.csv");
    std::fs::write(&csv, "id,cell_volume,local_packing_fraction,caged\n1,1.0e-9,0.52,1\n2,1.5e-9,0.35,1\n3,5e-9,0.1,0\n").unwrap();
    let input = FrameInput {
        dump: &dump,
        frame: 1,
        per_particle: Some(&csv),
        radius: 0.5e-3,
        pistons: PistonSource::BoxBounds,
    };
    let files = write_frame_snapshot(&input, dir.path()).unwrap();
    assert!(files.png.ends_with("figures/snapshot-frame-1.png"));
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(svg.contains("frame 1 (step 100)"));
    // 3 beads × 2 views, each a filled disc and an outline.
    assert_eq!(svg.matches("<circle").count(), 12);
}

#[test]
fn study_report_rejects_a_file_that_is_not_results_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("results.json");
    std::fs::write(&path, "[1, 2]").unwrap();
    let input = StudyReportInput {
        results: path,
        dataset: None,
        phase_pi: 1.0,
        commands: vec![],
        answer: vec![],
        explorer: None,
    };
    let err = write_study_report(&input, &dir.path().join("out")).unwrap_err();
    assert!(err.is_bad_input(), "{err}");
}

/// A stand-in for the model bundle: one model, the synthetic field shifted by 0.01, fitted on
/// the extrapolation-in-N split of the KS criterion only.
struct ShiftedField;

impl GridPredictor for ShiftedField {
    fn predict(
        &self,
        criterion: &str,
        split: &str,
        points: &[[f64; 3]],
    ) -> Option<Vec<(String, Vec<f64>)>> {
        (criterion == "ks" && split == "extrapolation-n").then(|| {
            vec![(
                "shifted field".to_string(),
                points
                    .iter()
                    .map(|p| synthetic_delta_min(p[0], p[1]) + 0.01)
                    .collect(),
            )]
        })
    }
}

#[test]
fn phase_map_uses_full_grid_predictions_where_the_predictor_has_them() {
    let dir = tempfile::tempdir().unwrap();
    write_dataset(&dir.path().join("dataset.csv"));
    write_results(&dir.path().join("results.json"), "dataset.csv");
    let input = StudyReportInput {
        results: dir.path().join("results.json"),
        dataset: None,
        phase_pi: 1.0,
        commands: vec![],
        answer: vec![],
        explorer: None,
    };
    let out = dir.path().join("report");
    let (doc, _) = write_study_report_with(&input, &out, Some(&ShiftedField)).unwrap();
    let map = doc
        .figures()
        .find(|f| f.files.png.ends_with("ks-extrapolation-n-map.png"))
        .unwrap();
    assert!(map.caption.contains("on the whole grid"), "{}", map.caption);
    let svg = std::fs::read_to_string(&map.files.svg).unwrap();
    assert!(svg.contains("shifted field"));
    // Without a predictor the same map falls back to the test rows.
    let (doc, _) = write_study_report(&input, &dir.path().join("plain")).unwrap();
    let map = doc
        .figures()
        .find(|f| f.files.png.ends_with("ks-extrapolation-n-map.png"))
        .unwrap();
    assert!(
        map.caption.contains("at the test points"),
        "{}",
        map.caption
    );
}

#[test]
fn study_report_reads_a_real_results_json_of_granclust_study() {
    let manifest = env!("CARGO_MANIFEST_DIR");
    let results = Path::new(manifest).join("tests/data/study_synthetic_385_extrapolation_n.json");
    let dataset = Path::new(manifest).join("../../reference/ml/synthetic_385.csv");
    let dir = tempfile::tempdir().unwrap();
    let input = StudyReportInput {
        results,
        dataset: Some(dataset),
        phase_pi: 1.0,
        commands: vec![],
        answer: vec![],
        explorer: None,
    };
    let (doc, files) = write_study_report(&input, dir.path()).unwrap();
    let stems: Vec<String> = doc
        .figures()
        .map(|f| {
            f.files
                .png
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    // Two regressors' parity plots, the ROC curves, the confusion tables and the phase map.
    assert_eq!(stems.len(), 5, "{stems:?}");
    assert!(
        stems.contains(&"synthetic-extrapolation-n-map.png".to_string()),
        "{stems:?}"
    );
    assert!(
        stems.contains(&"synthetic-extrapolation-n-roc.png".to_string()),
        "{stems:?}"
    );
    let md = std::fs::read_to_string(files.markdown).unwrap();
    assert!(md.contains("results.json format 1"));
    assert!(
        md.contains("Best: "),
        "the study's best-model selection is missing"
    );
    assert!(
        md.contains("--criteria y --splits interpolation,extrapolation-n,extrapolation-a --seed 0")
    );
}
