//! `granclust explore`: bad specs, resume after kill -9, the check points and the oracle.

use std::path::Path;
use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

/// A seconds-long exploration: N ∈ [200, 400], A ∈ [2, 3] mm at θ = π, 3 periods of
/// 12 frames (the quick grid's protocol), 10 runs in rounds of 4, 3, 3.
const TINY: &str = r#"name = "tiny"
criteria = ["ks", "caging"]
[axes]
n_particles = { min = 200, max = 400 }
amplitude_mm = { min = 2.0, max = 3.0 }
phase_shift_pi = 1.0
[protocol]
periods = 3
transient = 1
frames_per_period = 12
caging_every = 1
[explore]
budget = 10
initial = 4
batch = 3
candidates = 2000
stop_uncertain_share = 0.0
"#;

fn explore_args(spec: &Path, dir: &Path) -> Vec<String> {
    vec![
        "explore".into(),
        "--spec".into(),
        spec.display().to_string(),
        "--dir".into(),
        dir.display().to_string(),
        "--threads".into(),
        "1".into(),
        "--no-progress".into(),
    ]
}

fn bad_spec(replace: (&str, &str)) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("bad.toml");
    assert!(TINY.contains(replace.0), "{}", replace.0);
    std::fs::write(&spec, TINY.replace(replace.0, replace.1)).unwrap();
    let out = granclust()
        .args(explore_args(&spec, &dir.path().join("d")))
        .output()
        .unwrap();
    assert!(
        !dir.path().join("d").exists(),
        "a bad spec created the folder"
    );
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn bad_specs_exit_2_naming_the_key_and_the_fix() {
    let (code, err) = bad_spec(("{ min = 200, max = 400 }", "{ min = 400, max = 200 }"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("axes.n_particles") && err.contains("give min < max"),
        "{err}"
    );
    let (code, err) = bad_spec(("budget = 10", "budget = 3"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("explore.budget = 3") && err.contains("raise budget"),
        "{err}"
    );
    let (code, err) = bad_spec(("batch = 3", "batch = 3\nbatchsize = 4"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unknown field `batchsize`") && err.contains("bad.toml"),
        "{err}"
    );
    assert!(err.contains("line"), "{err}");
    let (code, err) = bad_spec(("batch = 3", "batch = 0"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("explore.batch = 0") && err.contains("at least 1"),
        "{err}"
    );
    let (code, err) = bad_spec((
        "amplitude_mm = { min = 2.0, max = 3.0 }",
        "amplitude_mm = { min = 2.0, max = 30.0 }",
    ));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("amplitude"), "{err}");
}

/// A spec whose amplitude the engine would refuse at every run (A = 16 mm at θ = π: the pistons
/// come within 8 mm, below 10 d) is refused before the first round, naming the largest
/// amplitude allowed at that θ.
#[test]
fn a_spec_the_engine_would_refuse_exits_2_at_plan_time() {
    for amplitude in [
        "amplitude_mm = 16.0",
        "amplitude_mm = { min = 2.0, max = 16.0 }",
    ] {
        let (code, err) = bad_spec(("amplitude_mm = { min = 2.0, max = 3.0 }", amplitude));
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("A = 16 mm at θ/π = 1")
                && err.contains("the largest amplitude allowed at θ/π = 1 is 15.000 mm"),
            "{amplitude}: {err}"
        );
    }
}

/// `granclust report --explore DIR --out OUT`, which must succeed; returns OUT.
fn explore_report(dir: &Path, out: &Path) -> std::path::PathBuf {
    crate::succeed(
        granclust()
            .args(["report", "--explore"])
            .arg(dir)
            .arg("--out")
            .arg(out),
    );
    out.to_path_buf()
}

fn rounds(dir: &Path) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    for k in 0.. {
        let path = dir.join("rounds").join(format!("{k:03}.json"));
        let Ok(text) = std::fs::read_to_string(&path) else {
            break;
        };
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        out.push(serde_json::json!({"indices": v["indices"], "points": v["points"], "stopped": v["stopped"]}));
    }
    out
}

#[test]
fn resume_after_kill_9_proposes_the_rounds_of_an_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    std::fs::write(&spec, TINY).unwrap();
    let whole = tmp.path().join("whole");
    crate::succeed(granclust().args(explore_args(&spec, &whole)));
    let want = rounds(&whole);
    assert_eq!(want.len(), 4, "{want:?}"); // rounds 0, 1, 2 and the final one
    // Killed twice, at a point file and in the middle of the next rounds, then resumed.
    let cut = tmp.path().join("cut");
    for wait_points in [2, 6] {
        let mut child = granclust().args(explore_args(&spec, &cut)).spawn().unwrap();
        let points = cut.join("points");
        let start = std::time::Instant::now();
        let finished = || {
            std::fs::read_dir(&points).map_or(0, |d| {
                d.filter_map(Result::ok)
                    .filter(|e| {
                        let name = e.file_name().to_string_lossy().to_string();
                        name.ends_with(".json") && !name.starts_with('.')
                    })
                    .count()
            })
        };
        while finished() < wait_points && start.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
    }
    crate::succeed(granclust().args(explore_args(&spec, &cut)));
    assert_eq!(rounds(&cut), want);
    // The folder collects into the usual dataset CSV: one row per run.
    let csv = tmp.path().join("cut.csv");
    crate::succeed(
        granclust()
            .args(["sweep", "collect", "--dir"])
            .arg(&cut)
            .arg("--out")
            .arg(&csv),
    );
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 11);
}

#[test]
fn check_points_are_predicted_before_they_run_and_compared_after() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    std::fs::write(&spec, TINY.replace("budget = 10", "budget = 7")).unwrap();
    let dir = tmp.path().join("d");
    let mut args = explore_args(&spec, &dir);
    args.extend(["--check".into(), "3".into()]);
    let out = granclust().args(&args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("check points agree (3 planned)"), "{text}");
    let preds: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("check/predictions.json")).unwrap())
            .unwrap();
    assert_eq!(preds["runs"], 7);
    assert_eq!(preds["points"].as_array().unwrap().len(), 3);
    // The exploration never saw them: its plan still has 7 runs.
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["points"].as_array().unwrap().len(), 7);
    // The report draws the map with its runs and check points.
    let report = explore_report(&dir, &tmp.path().join("report"));
    assert!(report.join("figures/explore-map.png").is_file());
    let md = std::fs::read_to_string(report.join("index.md")).unwrap();
    assert!(md.contains("7 finished runs in 2 rounds"), "{md}");
    assert!(md.contains("Check points: 3 of 3 run"), "{md}");
    // And the interactive page of the surrogates, linked from the report, with the 7 runs.
    let page = std::fs::read_to_string(report.join("explorer.html")).unwrap();
    assert!(page.contains("\"id\":\"gp_mean\"") && page.contains("\"id\":\"gp_p_cluster\""));
    assert_eq!(page.matches("\"x\":[").count(), 7, "one entry per run");
    assert!(md.contains("(explorer.html)"), "{md}");
}

#[test]
fn slurm_mode_writes_the_current_round_as_a_job_array() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    std::fs::write(&spec, TINY).unwrap();
    let dir = tmp.path().join("d");
    let out = crate::succeed(
        granclust()
            .args(["explore", "--spec"])
            .arg(&spec)
            .arg("--dir")
            .arg(&dir)
            .args(["--slurm", "--cpus", "2"]),
    );
    let script = String::from_utf8_lossy(&out.stdout);
    assert!(script.contains("#SBATCH --array=0-3%"), "{script}");
    assert!(script.contains("#SBATCH --cpus-per-task=2"), "{script}");
    assert!(script.contains("sweep run --dir"), "{script}");
    // Nothing ran: the round waits for the array.
    assert!(!dir.join("points/00000.json").exists());
}

#[test]
fn the_oracle_prints_a_learning_curve_beside_random_and_sub_grid_sampling() {
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let out = granclust()
        .args([
            "explore",
            "--oracle",
            shipped,
            "--criterion",
            "ks",
            "--budget",
            "40",
        ])
        .args(["--batch", "10", "--initial", "20", "--seeds", "2", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(
        rows.iter()
            .map(|r| r["runs"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        [20, 30, 40]
    );
    for r in rows {
        for s in ["explore", "random", "subgrid"] {
            let a = r[s]["ks"]["mean"].as_f64().unwrap();
            assert!((0.5..=1.0).contains(&a), "{s}: {a}");
        }
    }
    assert_eq!(v["points"], 693);
    let curve = tempfile::tempdir().unwrap();
    let json = curve.path().join("ks.json");
    std::fs::write(&json, &out.stdout).unwrap();
    crate::succeed(
        granclust()
            .args(["report", "--curve"])
            .arg(&json)
            .arg("--out")
            .arg(curve.path().join("report")),
    );
    assert!(
        curve
            .path()
            .join("report/figures/learning-curve.svg")
            .is_file()
    );
    let bad = granclust()
        .args(["explore", "--oracle", shipped, "--batch", "0"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    for (flag, value) in [("--stop", "sometimes"), ("--acquisition", "best")] {
        let bad = granclust()
            .args(["explore", "--oracle", shipped, flag, value])
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(2), "{flag} {value}");
        assert!(String::from_utf8_lossy(&bad.stderr).contains(flag));
    }
}

#[test]
fn the_oracle_answers_as_decided_runs_and_reports_their_periods() {
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let out = granclust()
        .args(["explore", "--oracle", shipped, "--criterion", "caging"])
        .args(["--budget", "30", "--batch", "10", "--seeds", "2"])
        .args(["--first-seed", "100", "--stop", "decided", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seeds"], serde_json::json!([100, 101]));
    assert_eq!(v["stop"]["z"], 3.0);
    for r in v["rows"].as_array().unwrap() {
        for s in ["explore_periods", "random_periods"] {
            let p = r[s]["mean"].as_f64().unwrap();
            assert!((10.0..=60.0).contains(&p), "{s}: {p}");
        }
    }
}

#[test]
fn collect_refuses_a_run_of_other_physics_in_a_folder() {
    // A run whose record carries another bead material (as copied in from another
    // dataset) does not match the folder's plan: collect refuses and names the mismatch.
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    std::fs::write(&spec, TINY.replace("budget = 10", "budget = 4")).unwrap();
    let dir = tmp.path().join("d");
    crate::succeed(granclust().args(explore_args(&spec, &dir)));
    let point = dir.join("points/00000.json");
    let mut file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&point).unwrap()).unwrap();
    file["record"]["config"]["material"] = serde_json::json!({
        "diameter": 0.002, "density": 2500.0, "youngs_modulus": 5e6, "shear_modulus": 1e6,
        "poisson_ratio": 0.3, "restitution": 0.85, "friction": 0.4
    });
    std::fs::write(&point, serde_json::to_vec(&file).unwrap()).unwrap();
    let out = granclust()
        .args(["sweep", "collect", "--dir"])
        .arg(&dir)
        .arg("--out")
        .arg(tmp.path().join("d.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("does not match") && err.contains("material"),
        "{err}"
    );
    assert!(!tmp.path().join("d.csv").exists());
}

#[test]
fn an_exploration_maps_the_frame_wise_criteria_from_its_runs_own_records() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    std::fs::write(
        &spec,
        TINY.replace("budget = 10", "budget = 7").replace(
            r#"criteria = ["ks", "caging"]"#,
            r#"criteria = ["ks_frame", "caging_frame"]"#,
        ),
    )
    .unwrap();
    let dir = tmp.path().join("d");
    crate::succeed(granclust().args(explore_args(&spec, &dir)));
    // Every run's record carries the frame-wise values the surrogates were fitted to.
    let points: Vec<_> = std::fs::read_dir(dir.join("points"))
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().ends_with(".json"))
        .collect();
    assert_eq!(points.len(), 7);
    for p in points {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.path()).unwrap()).unwrap();
        let r = &v["record"];
        assert!(r["delta_min_frame"].as_f64().unwrap() <= r["delta_min"].as_f64().unwrap());
        assert!(r["phi_caged_frame"].as_f64().unwrap() >= r["phi_caged"].as_f64().unwrap());
    }
    let report = explore_report(&dir, &tmp.path().join("report"));
    let md = std::fs::read_to_string(report.join("index.md")).unwrap();
    assert!(
        md.contains("ks_frame") && md.contains("caging_frame"),
        "{md}"
    );
    let svg = std::fs::read_to_string(report.join("figures/explore-map.svg")).unwrap();
    assert!(
        svg.contains("KS criterion, frame-wise"),
        "the map's panel titles"
    );
    // A name outside the table of criteria is refused at once, naming the known ones.
    let (code, err) = bad_spec((
        r#"criteria = ["ks", "caging"]"#,
        r#"criteria = ["ks_window"]"#,
    ));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("ks_frame") && err.contains("caging_frame"),
        "{err}"
    );
}

/// An explore spec with the rods' aspect ratio as a searched axis: every run is a rod run at its
/// point's ℓ, inside the axis's range; the check points and the map's report follow.
#[test]
fn the_aspect_ratio_of_rods_is_an_axis_explore_searches() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("rods.toml");
    let text = TINY
        .replace("budget = 10", "budget = 5")
        .replace(
            "amplitude_mm = { min = 2.0, max = 3.0 }",
            "amplitude_mm = 2.5\naspect_ratio = { min = 2.0, max = 4.0 }",
        )
        .replace(
            "[explore]",
            "[physics]\nshape = { kind = \"spherocylinder\", aspect_ratio = 3.0 }\n[explore]",
        )
        .replace("batch = 3", "batch = 1");
    std::fs::write(&spec, text).unwrap();
    let dir = tmp.path().join("d");
    let mut args = explore_args(&spec, &dir);
    args.extend(["--check".into(), "2".into()]);
    let out = granclust().args(&args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("check points agree (2 planned)") && stdout.contains("ℓ = "),
        "{stdout}"
    );
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(dir.join("points")).unwrap() {
        let point: serde_json::Value =
            serde_json::from_slice(&std::fs::read(entry.unwrap().path()).unwrap()).unwrap();
        let l = point["record"]["config"]["shape"]["aspect_ratio"]
            .as_f64()
            .unwrap();
        assert!((2.0..=4.0).contains(&l), "ℓ = {l}");
        assert_eq!(point["record"]["rods"]["aspect_ratio"].as_f64(), Some(l));
        seen.push(l);
    }
    assert_eq!(seen.len(), 5);
    seen.dedup();
    assert!(seen.len() > 1, "ℓ is searched: {seen:?}");
    let report = explore_report(&dir, &tmp.path().join("report"));
    let md = std::fs::read_to_string(report.join("index.md")).unwrap();
    // The map is N against ℓ (A and θ fixed); the check table has an ℓ column.
    assert!(
        md.contains("ℓ = 2 … 4 (searched; the map at ℓ = 3)") && md.contains("| ℓ |"),
        "{md}"
    );
    assert!(md.contains("Check points: 2 of 2 run"), "{md}");
    // Without a rod shape the axis is refused, naming the fix.
    std::fs::write(
        &spec,
        TINY.replace(
            "phase_shift_pi = 1.0",
            "phase_shift_pi = 1.0\naspect_ratio = 3.0",
        ),
    )
    .unwrap();
    let out = granclust()
        .args(explore_args(&spec, &tmp.path().join("e")))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("axes.aspect_ratio is for rods") && stderr.contains("spherocylinder"),
        "{stderr}"
    );
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn shipped_slice() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/explore/slice-30hz")
}

/// The shipped 30 Hz folder with its rounds from `from` on removed (and the plan and points
/// cut to the runs before round `from`), proposed again by this build.
fn repropose(dir: &Path, from: usize) -> Vec<granclust_dataset::explore::Round> {
    use granclust_dataset::explore::{self, Explore};
    let shipped = explore::read_rounds(&shipped_slice()).unwrap();
    let keep = shipped[from].runs_before;
    for r in from..shipped.len() {
        std::fs::remove_file(explore::round_path(dir, r)).unwrap();
    }
    let plan_path = dir.join("plan.json");
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_path).unwrap()).unwrap();
    plan["points"].as_array_mut().unwrap().truncate(keep);
    std::fs::write(&plan_path, serde_json::to_vec_pretty(&plan).unwrap()).unwrap();
    for i in keep..shipped.last().unwrap().runs_before {
        std::fs::remove_file(dir.join(format!("points/{i:05}.json"))).unwrap();
    }
    let spec = Explore::from_file(&dir.join("explore.toml")).unwrap();
    let mut out = Vec::new();
    // Proposing round `from` needs only the runs before it; later rounds need their runs,
    // which are put back from the shipped folder when asked for.
    loop {
        match explore::step(dir, &spec).unwrap() {
            explore::Next::Proposed(r) => out.push(r),
            explore::Next::Finished(r) => {
                out.push(r);
                return out;
            }
            explore::Next::Run(indices) => {
                for i in indices {
                    let name = format!("points/{i:05}.json");
                    std::fs::copy(shipped_slice().join(&name), dir.join(&name)).unwrap();
                }
            }
        }
    }
}

/// Every number of `a` within `rel` (relative) of `b`'s, every other value equal.
fn assert_close(a: &serde_json::Value, b: &serde_json::Value, rel: f64, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= rel * x.abs().max(y.abs()) + 1e-15,
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                assert_close(p, q, rel, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, p) in x {
                assert_close(p, &y[k], rel, &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// The shipped live exploration is what this build proposes from its runs: every round after
/// round 0 (the same points, to the bit; the fits and uncertain shares to 1e-9, the shipped
/// rounds being from a build whose likelihood gradient summed in another order) and the map's
/// predictions at the check points. Its runs are full-protocol runs (no stop decision): the
/// per-run noise term adds nothing to them.
#[test]
fn the_shipped_30hz_exploration_is_proposed_again() {
    use granclust_dataset::explore::{self, Explore};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("slice");
    copy_tree(&shipped_slice(), &dir);
    std::fs::remove_dir_all(dir.join("check")).unwrap();
    let shipped = explore::read_rounds(&shipped_slice()).unwrap();
    let again = repropose(&dir, 1);
    assert_eq!(again.len(), shipped.len() - 1);
    for (a, s) in again.iter().zip(&shipped[1..]) {
        assert_eq!(
            (&a.indices, &a.points, a.runs_before, &a.stopped),
            (&s.indices, &s.points, s.runs_before, &s.stopped),
            "round {}",
            s.round
        );
        let (a, s) = (
            serde_json::to_value(a).unwrap(),
            serde_json::to_value(s).unwrap(),
        );
        assert_close(&a, &s, 1e-9, "round");
    }
    let spec = Explore::from_file(&dir.join("explore.toml")).unwrap();
    let preds = explore::plan_check(&dir, &spec, 6).unwrap();
    let text = std::fs::read_to_string(shipped_slice().join("check/predictions.json")).unwrap();
    let want: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_close(
        &serde_json::to_value(&preds).unwrap(),
        &want,
        1e-9,
        "predictions",
    );
}

/// A run's own error (the record's `stop_decision`) enters the map as its noise: the error of a
/// full run (the spec's seed-to-seed SD) changes nothing, a larger one moves the final fit.
#[test]
fn a_decided_runs_own_error_enters_the_surrogate() {
    use granclust_dataset::explore;
    let shipped = explore::read_rounds(&shipped_slice()).unwrap();
    let with_error = |errors: Option<(f64, f64)>| {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("slice");
        copy_tree(&shipped_slice(), &dir);
        std::fs::remove_dir_all(dir.join("check")).unwrap();
        // Run 13 (a caging point near the threshold) gets a stop decision.
        if let Some((delta_min_error, phi_caged_error)) = errors {
            let path = dir.join("points/00013.json");
            let mut point: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            point["record"]["stop_decision"] = serde_json::json!({
                "periods": 20, "delta_min": point["record"]["delta_min"],
                "delta_min_error": delta_min_error, "phi_caged": point["record"]["phi_caged"],
                "phi_caged_error": phi_caged_error, "z": 3.0, "decided": true
            });
            std::fs::write(&path, serde_json::to_vec_pretty(&point).unwrap()).unwrap();
        }
        let again = repropose(&dir, shipped.len() - 1);
        again.last().unwrap().proposal.clone().unwrap()
    };
    let last = with_error(None);
    // The shipped spec's noise_sd_ks / noise_sd_caging: a full run's error, no extra noise.
    assert_eq!(with_error(Some((0.002394, 0.013816))), last);
    let noisy = with_error(Some((0.002394, 0.05)));
    assert_eq!(noisy.fits[0], last.fits[0], "KS keeps the full run's noise");
    assert_ne!(noisy.fits[1], last.fits[1], "caging weighs run 13 less");
}
