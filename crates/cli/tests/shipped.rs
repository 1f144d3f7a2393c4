//! The shipped dataset and bundle (`scripts/ship-dataset.sh`): the CSV is what `sweep collect`
//! makes of the committed point records, the bundle was trained on that CSV, and `predict` loads
//! it by default. They guard against a CSV or bundle left stale when points are added.

use std::path::{Path, PathBuf};
use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped_csv() -> PathBuf {
    repo().join("data/vipgran-693.csv")
}

/// The CSV `granclust sweep collect` makes of the committed point records now.
fn collect_shipped_records() -> String {
    let dir = tempfile::tempdir().unwrap();
    let fresh = dir.path().join("fresh.csv");
    crate::succeed(
        granclust()
            .args(["sweep", "collect", "--dir"])
            .arg(repo().join("data/sweeps/vipgran-693"))
            .arg("--out")
            .arg(&fresh),
    );
    std::fs::read_to_string(&fresh).unwrap()
}

#[test]
fn shipped_dataset_rows_are_what_collect_makes_of_their_point_records() {
    let fresh = collect_shipped_records();
    let shipped = std::fs::read_to_string(shipped_csv()).unwrap();
    let fresh_rows: std::collections::HashSet<&str> = fresh.lines().collect();
    let shipped_rows: Vec<&str> = shipped.lines().collect();
    assert!(shipped_rows.len() > 1, "the shipped CSV has no rows");
    assert_eq!(shipped_rows[0], fresh.lines().next().unwrap(), "header");
    // Points finished after the CSV was shipped may exist (a sweep in progress); every shipped
    // row must still be exactly its record's row.
    for row in &shipped_rows {
        assert!(
            fresh_rows.contains(row),
            "shipped row not produced by its point record: {row}"
        );
    }
}

/// The first N (increasing) at A = `amplitude` mm, θ = π whose `column` is below 0, over the
/// grid's own runs (the first row of each point; the replica seeds follow in plan order).
fn first_ks_cluster(csv: &str, column: &str, amplitude: f64) -> Option<(u64, f64)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cn, ca, ct, cv) = (
        col("n_particles"),
        col("amplitude_mm"),
        col("phase_shift_pi"),
        col(column),
    );
    let mut seen = std::collections::HashSet::new();
    let mut points: Vec<(u64, f64)> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| c[ca].parse::<f64>().unwrap() == amplitude && c[ct] == "1.0")
        .filter(|c| seen.insert(c[cn].to_string()))
        .map(|c| (c[cn].parse().unwrap(), c[cv].parse().unwrap()))
        .collect();
    points.sort_by_key(|p| p.0);
    points.into_iter().find(|p| p.1 < 0.0)
}

#[test]
fn collect_writes_both_ks_estimators_and_the_frame_wise_one_gives_the_papers_transitions() {
    // The reference study at θ = π: "a transition … for 3700 particles happens at A ≈ 2 mm.
    // With A ≈ 5 mm, the same transition occurs already at a fill fraction of 2.7 %"
    // (N = 1834). Re-derived from the committed records' per-period series.
    let csv = collect_shipped_records();
    let (n2, d2) = first_ks_cluster(&csv, "delta_min_frame", 2.0).unwrap();
    let (n5, d5) = first_ks_cluster(&csv, "delta_min_frame", 5.0).unwrap();
    assert_eq!(
        (n2, n5),
        (3738, 1834),
        "frame-wise: {d2} at A = 2 mm, {d5} at 5 mm"
    );
    assert!(
        (d2 + 0.0013).abs() < 5e-5 && (d5 + 0.0010).abs() < 5e-5,
        "{d2} {d5}"
    );
    // The phase-averaged δmin (what the dataset shipped first) puts them much later.
    assert_eq!(first_ks_cluster(&csv, "delta_min", 2.0).unwrap().0, 4881);
    assert_eq!(first_ks_cluster(&csv, "delta_min", 5.0).unwrap().0, 2595);
}

#[test]
fn shipped_bundle_was_trained_on_the_shipped_dataset() {
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(repo().join("data/models/manifest.json")).unwrap())
            .unwrap();
    let bytes = std::fs::read(shipped_csv()).unwrap();
    let rows = String::from_utf8_lossy(&bytes).lines().count() - 1;
    assert_eq!(
        manifest["dataset"]["fnv1a64"].as_str().unwrap(),
        granclust_ml::table::fnv1a64(&bytes),
        "data/models was trained on another CSV: rerun scripts/ship-dataset.sh"
    );
    assert_eq!(manifest["dataset"]["rows"].as_u64().unwrap() as usize, rows);
}

#[test]
fn predict_loads_the_shipped_bundle_by_default_and_names_its_dataset() {
    let output = crate::succeed(granclust().env_remove("GRANCLUST_MODELS").args([
        "predict",
        "--particles",
        "3000",
        "--amplitude-mm",
        "4",
        "--phase-pi",
        "1",
    ]));
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("data/models"), "{text}");
    assert!(text.contains("trained on data/vipgran-693.csv"), "{text}");
    for criterion in ["ks", "caging"] {
        assert!(
            text.lines()
                .any(|l| l.trim_start().starts_with(criterion) && l.contains("P(cluster)")),
            "{criterion}: {text}"
        );
    }
}

#[test]
fn predict_warns_exactly_where_a_criterions_regressor_and_classifier_disagree() {
    // A grid across the boundaries of both criteria (at N = 3000, A = 4 mm, θ = π the
    // shipped ks models disagree).
    let dir = tempfile::tempdir().unwrap();
    let grid = dir.path().join("grid.csv");
    let mut csv = String::from("n_particles,amplitude_mm,phase_shift_pi\n");
    for n in [1834, 2500, 3000, 3700, 5643] {
        for a in [2.0, 3.0, 4.0, 5.0] {
            for p in [0.0, 0.5, 1.0] {
                csv.push_str(&format!("{n},{a},{p}\n"));
            }
        }
    }
    std::fs::write(&grid, csv).unwrap();
    let output = crate::succeed(
        granclust()
            .env_remove("GRANCLUST_MODELS")
            .args(["predict", "--json", "--grid"])
            .arg(&grid),
    );
    let answers: Vec<serde_json::Value> = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(answers.len(), 60);
    for a in &answers {
        let warnings: Vec<&str> = a["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w.as_str().unwrap())
            .collect();
        for c in a["criteria"].as_array().unwrap() {
            let id = c["criterion"].as_str().unwrap().to_lowercase();
            let disagree = c["state_from_regressor"] != c["state_from_classifier"];
            let warned = warnings
                .iter()
                .any(|w| w.starts_with(&format!("{id}: the regressor gives")));
            assert_eq!(warned, disagree, "{id} at {a}");
        }
    }
}

#[test]
fn the_compiled_in_bundle_answers_as_the_repository_s_data_models_does() {
    // An installed binary answers without its clone: run it from an empty folder, with no
    // bundle named, and compare with the repository's bundle named explicitly.
    let dir = tempfile::tempdir().unwrap();
    let points = [
        "--particles",
        "5000",
        "--amplitude-mm",
        "4.5",
        "--phase-pi",
        "0.8",
        "--json",
    ];
    let built_in = crate::succeed(
        granclust()
            .env_remove("GRANCLUST_MODELS")
            .current_dir(dir.path())
            .arg("predict")
            .args(points),
    );
    let named = crate::succeed(
        granclust()
            .arg("predict")
            .args(points)
            .arg("--models")
            .arg(repo().join("data/models")),
    );
    assert!(!built_in.stdout.is_empty());
    assert_eq!(
        String::from_utf8_lossy(&built_in.stdout),
        String::from_utf8_lossy(&named.stdout)
    );
}

#[test]
fn predict_ends_quietly_when_its_reader_closes_the_pipe() {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    // Enough points that the output outgrows the pipe's buffer (64 kB) many times.
    let dir = tempfile::tempdir().unwrap();
    let grid = dir.path().join("points.csv");
    let mut csv = String::from("n_particles,amplitude_mm,phase_shift_pi\n");
    for i in 0..3000 {
        csv.push_str(&format!(
            "{},{},{}\n",
            1834 + i,
            2.0 + (i % 30) as f64 * 0.1,
            1.0
        ));
    }
    std::fs::write(&grid, csv).unwrap();
    let mut child = granclust()
        .env_remove("GRANCLUST_MODELS")
        .arg("predict")
        .arg("--grid")
        .arg(&grid)
        .arg("--json")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut head = [0u8; 100];
    child.stdout.take().unwrap().read_exact(&mut head).unwrap();
    // The read end is dropped here, as `| head -c 100` does.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.signal(), Some(13), "{:?}: {stderr}", out.status);
}

#[test]
fn a_study_of_the_shipped_dataset_counts_one_run_per_grid_point_unless_told_otherwise() {
    // The reference study's test-set populations: 385 KS points (θ/π ∈ {0, .25, .5, .75, 1})
    // and 693 caging points; the 54 replica runs join only with --with-replicas.
    let dir = tempfile::tempdir().unwrap();
    let rows_used = |extra: &[&str]| -> Vec<(String, u64)> {
        let out = dir.path().join(format!("study{}", extra.len()));
        crate::succeed(
            granclust()
                .args(["study", "--dataset"])
                .arg(shipped_csv())
                .arg("--out")
                .arg(&out)
                .args(["--quiet", "--no-report", "--splits", "interpolation"])
                .args(extra),
        );
        let results: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
        results["criteria"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["criterion"].as_str().unwrap().to_string(),
                    c["rows_used"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    let expect = |ks: u64, caging: u64| -> Vec<(String, u64)> {
        [
            ("ks", ks),
            ("ks_frame", ks),
            ("caging", caging),
            ("caging_frame", caging),
        ]
        .map(|(c, n)| (c.to_string(), n))
        .to_vec()
    };
    assert_eq!(rows_used(&[]), expect(385, 693));
    assert_eq!(rows_used(&["--with-replicas"]), expect(439, 747));
}

/// `report --explore DIR --dataset CSV` draws the reference dataset's own boundary beside the
/// explored map's where its runs fill a grid of the map's axes: the 15 Hz dataset's 6 × 7 grid at
/// θ = π in the 30 Hz slice's box (N ≤ 3738), one solid green line per criterion.
#[test]
fn an_explored_map_draws_the_reference_datasets_boundary_beside_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    crate::succeed(
        granclust()
            .args(["report", "--explore"])
            .arg(repo().join("data/explore/slice-30hz"))
            .arg("--dataset")
            .arg(shipped_csv())
            .arg("--out")
            .arg(&out),
    );
    let md = std::fs::read_to_string(out.join("index.md")).unwrap();
    assert!(md.contains("its measured values on its 6 × 7 grid"), "{md}");
    let svg = std::fs::read_to_string(out.join("figures/explore-map.svg")).unwrap();
    assert_eq!(
        svg.matches("stroke=\"#00783C\"").count(),
        2,
        "one line per panel"
    );
}
