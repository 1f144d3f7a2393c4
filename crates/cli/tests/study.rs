//! `granclust study` → `granclust predict` end to end on the synthetic reference
//! set of `reference/ml/` (not physics: a smooth target crossing zero).

use std::path::{Path, PathBuf};
use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

fn synthetic_385() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/ml/synthetic_385.csv")
}

#[test]
fn study_writes_tables_bundle_and_report_that_predict_loads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let output = crate::succeed(
        granclust()
            .args([
                "study",
                "--quiet",
                "--splits",
                "interpolation,extrapolation-n",
            ])
            .arg("--dataset")
            .arg(synthetic_385())
            .arg("--out")
            .arg(&out),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    // The SPEC §4 table headers are printed.
    assert!(
        stdout.contains("RMSE") && stdout.contains("MAE"),
        "{stdout}"
    );
    assert!(
        stdout.contains("Precision") && stdout.contains("AUC"),
        "{stdout}"
    );
    for file in [
        "results.json",
        "results.md",
        "models/manifest.json",
        "report/index.html",
        "report/explorer.html",
    ] {
        let path = out.join(file);
        assert!(
            std::fs::metadata(&path)
                .map(|m| m.len() > 0)
                .unwrap_or(false),
            "{} missing or empty",
            path.display()
        );
    }
    // The report opens with the answer and links the explorer, which is one file under 3 MB.
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    let answer = html
        .find("The answer: phase maps")
        .expect("an answer section");
    let first_table = html.find("<table").unwrap_or(usize::MAX);
    assert!(answer < first_table, "the answer comes before the tables");
    assert!(html.contains("<a href=\"explorer.html\">"));
    assert!(
        std::fs::metadata(out.join("report/explorer.html"))
            .unwrap()
            .len()
            < 3_000_000
    );

    let output = crate::succeed(
        granclust()
            .args([
                "predict",
                "--particles",
                "4000",
                "--amplitude-mm",
                "3",
                "--phase-pi",
                "0.5",
                "--json",
            ])
            .arg("--models")
            .arg(&out),
    );
    let answer: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("predict --json prints JSON");
    let text = answer.to_string();
    assert!(text.contains("cluster") || text.contains("gas"), "{text}");

    // A value outside any sane range is refused with exit code 2, naming it.
    let output = granclust()
        .args([
            "predict",
            "--particles",
            "4000",
            "--amplitude-mm",
            "300",
            "--phase-pi",
            "0.5",
        ])
        .arg("--models")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("300"));
}

#[test]
fn study_refuses_a_dataset_with_a_missing_column_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("bad.csv");
    std::fs::write(&csv, "N,A,y\n1834,2.0,0.1\n2214,2.5,-0.1\n").unwrap();
    let output = granclust()
        .args(["study", "--quiet"])
        .arg("--dataset")
        .arg(&csv)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("theta"));
}

/// A dataset CSV of rods for the plumbing of `study` and `predict` (not physics): the shipped
/// bead dataset's rows at θ/π ∈ {0.5, 1} with an `aspect_ratio` column of `l`, as `sweep
/// collect` writes it for rod runs.
fn rod_csv(dir: &Path, name: &str, l: &[&str]) -> PathBuf {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/vipgran-693.csv");
    let text = std::fs::read_to_string(shipped).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let theta = header
        .split(',')
        .position(|c| c == "phase_shift_pi")
        .unwrap();
    let mut out = format!("{header},aspect_ratio\n");
    let rows = lines.filter(|r| ["0.5", "1.0"].contains(&r.split(',').nth(theta).unwrap()));
    for (k, row) in rows.enumerate() {
        out.push_str(&format!("{row},{}\n", l[k % l.len()]));
    }
    let path = dir.join(name);
    std::fs::write(&path, out).unwrap();
    path
}

#[test]
fn a_rod_dataset_is_studied_and_predict_answers_for_its_aspect_ratio_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rods");
    crate::succeed(
        granclust()
            .args(["study", "--quiet", "--splits", "interpolation"])
            .arg("--dataset")
            .arg(rod_csv(dir.path(), "rods.csv", &["5.0"]))
            .arg("--out")
            .arg(&out),
    );
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("models/manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["dataset"]["aspect_ratio"], 5.0);
    let point = [
        "predict",
        "--particles",
        "4000",
        "--amplitude-mm",
        "3",
        "--phase-pi",
        "1",
    ];
    let output = crate::succeed(
        granclust()
            .args(point)
            .args(["--aspect-ratio", "5"])
            .arg("--models")
            .arg(&out),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("rods of ℓ = 5") && stdout.contains("P(cluster)"),
        "{stdout}"
    );
    // Beads (no --aspect-ratio), another ℓ, and rods against the shipped bead bundle: exit 2,
    // naming both shapes and the fix.
    for (extra, models, expect) in [
        (vec![], Some(&out), "add --aspect-ratio 5"),
        (vec!["--aspect-ratio", "3"], Some(&out), "rods of ℓ = 3"),
        (vec!["--aspect-ratio", "5"], None, "trained on beads"),
    ] {
        let mut cmd = granclust();
        cmd.args(point).args(&extra).env_remove("GRANCLUST_MODELS");
        if let Some(m) = models {
            cmd.arg("--models").arg(m);
        }
        let output = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(expect), "{extra:?}: {stderr}");
    }
    // The bead dataset against the rod bundle in a report: exit 2, naming the mismatch.
    let beads = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/vipgran-693.csv");
    let output = granclust()
        .args(["report", "--results"])
        .arg(&out)
        .arg("--dataset")
        .arg(&beads)
        .arg("--out")
        .arg(dir.path().join("report"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("are beads") && stderr.contains("ℓ = 5"),
        "{stderr}"
    );
    // Rows of two aspect ratios are two datasets.
    let output = granclust()
        .args(["study", "--quiet"])
        .arg("--dataset")
        .arg(rod_csv(dir.path(), "mixed.csv", &["5.0", "3.0"]))
        .arg("--out")
        .arg(dir.path().join("mixed"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("rows of different particles"), "{stderr}");
}

/// A criterion with one state in every row (the rods' frame-wise KS: negative in every run) is
/// left out of a default study with a note; named with --criteria it stays an error (exit 2).
#[test]
fn a_criterion_of_one_state_is_left_out_of_a_default_study_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let csv = rod_csv(dir.path(), "rods.csv", &["5.0"]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (value, label) = (col("delta_min_frame"), col("label_ks_frame"));
    let mut out = header.join(",") + "\n";
    for line in lines {
        let mut cells: Vec<String> = line.split(',').map(String::from).collect();
        cells[value] = "-0.05".into();
        cells[label] = "1".into();
        out += &(cells.join(",") + "\n");
    }
    std::fs::write(&csv, out).unwrap();
    let output = crate::succeed(
        granclust()
            .args(["study", "--quiet", "--splits", "interpolation"])
            .arg("--dataset")
            .arg(&csv)
            .arg("--out")
            .arg(dir.path().join("s")),
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("criterion ks_frame left out") && stderr.contains("is cluster"),
        "{stderr}"
    );
    let results = std::fs::read_to_string(dir.path().join("s/results.json")).unwrap();
    assert!(!results.contains("\"ks_frame\"") && results.contains("\"caging\""));
    let output = granclust()
        .args([
            "study",
            "--quiet",
            "--splits",
            "interpolation",
            "--criteria",
            "ks_frame",
        ])
        .arg("--dataset")
        .arg(&csv)
        .arg("--out")
        .arg(dir.path().join("t"))
        .output()
        .unwrap();
    assert_eq!(
        output.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}
