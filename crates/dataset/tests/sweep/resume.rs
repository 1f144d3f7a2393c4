//! Resume, skip, kill -9 and failure behaviour of `sweep::run`, with a fake runner.

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use granclust_dataset::collect::{self, COLUMNS};
use granclust_dataset::grid::GridPoint;
use granclust_dataset::plan::Status;
use granclust_dataset::store::{self, PointState};
use granclust_dataset::sweep::{self, PointEvent, RunOptions, Selection};

use super::common::{GRID_30, done_indices, fake_record, plan, point_files};

/// Environment variable that turns [`helper_process_for_the_kill_test`] into a sweep.
const HELPER_DIR_ENV: &str = "GRANCLUST_TEST_KILL_HELPER_DIR";
/// How long the helper's fake runner takes per point (ms): long enough to be killed mid-point.
const HELPER_POINT_MS: u64 = 40;
/// Guard against a hung child (not a timing assertion).
const HANG_GUARD: Duration = Duration::from_secs(120);

fn options(jobs: usize) -> RunOptions {
    RunOptions {
        jobs,
        threads: jobs,
    }
}

fn quiet(_: PointEvent) {}

/// Runs the selection with a recording fake runner; returns the indices it ran.
fn run_recording(dir: &Path, selection: Selection, jobs: usize) -> BTreeSet<usize> {
    let ran = Mutex::new(BTreeSet::new());
    let runner = |p: &GridPoint| {
        assert!(
            ran.lock().unwrap().insert(p.index),
            "point {} run twice",
            p.index
        );
        Ok(fake_record(p))
    };
    sweep::run(dir, selection, options(jobs), &runner, &quiet).expect("sweep runs");
    ran.into_inner().unwrap()
}

#[test]
fn finished_points_are_skipped_and_a_rerun_runs_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = plan(tmp.path(), GRID_30);
    let first = run_recording(tmp.path(), Selection::Index(7), 1);
    assert_eq!(first, BTreeSet::from([7]));
    let all = run_recording(tmp.path(), Selection::All, 3);
    assert_eq!(all.len(), 29);
    assert!(!all.contains(&7));
    assert_eq!(
        done_indices(tmp.path()),
        (0..plan.points.len()).collect::<Vec<_>>()
    );
    assert!(run_recording(tmp.path(), Selection::All, 2).is_empty());
    // Nothing but the finished files is left behind (no locks, no temp files).
    assert_eq!(point_files(tmp.path()).len(), 30);
}

#[test]
fn shards_partition_the_plan() {
    let tmp = tempfile::tempdir().unwrap();
    plan(tmp.path(), GRID_30);
    let mut union = BTreeSet::new();
    for shard in 0..4 {
        let ran = run_recording(tmp.path(), Selection::Shard { shard, count: 4 }, 2);
        assert!(ran.iter().all(|i| i % 4 == shard));
        assert!(union.is_disjoint(&ran));
        union.extend(ran);
    }
    assert_eq!(union, (0..30).collect());
}

#[test]
fn failed_points_write_their_error_and_are_retried() {
    let tmp = tempfile::tempdir().unwrap();
    plan(tmp.path(), GRID_30);
    let failing = |p: &GridPoint| {
        if p.index % 10 == 3 {
            Err(format!("instability at step 42 (point {})", p.index))
        } else if p.index == 29 {
            panic!("a runner bug")
        } else {
            Ok(fake_record(p))
        }
    };
    let summary = sweep::run(tmp.path(), Selection::All, options(2), &failing, &quiet).unwrap();
    assert_eq!(summary.failed, [3, 13, 23, 29]);
    assert_eq!(summary.finished.len(), 26);
    let st = Status::read(tmp.path()).unwrap();
    assert_eq!(st.counts(), (26, 0, 4, 0, 0));
    let PointState::Failed(f) = &st.states[13] else {
        panic!("point 13 should be failed: {:?}", st.states[13])
    };
    assert_eq!(f.error, "instability at step 42 (point 13)");
    let PointState::Failed(f) = &st.states[29] else {
        panic!("point 29 should be failed")
    };
    assert!(f.error.contains("panicked: a runner bug"), "{}", f.error);
    // The next run retries exactly the failures, and success clears their errors.
    assert_eq!(
        run_recording(tmp.path(), Selection::All, 2),
        BTreeSet::from([3, 13, 23, 29])
    );
    assert_eq!(Status::read(tmp.path()).unwrap().counts(), (30, 0, 0, 0, 0));
    assert_eq!(point_files(tmp.path()).len(), 30);
}

#[test]
fn a_runner_returning_another_config_fails_the_point_instead_of_writing_it() {
    let tmp = tempfile::tempdir().unwrap();
    plan(tmp.path(), GRID_30);
    let wrong = |p: &GridPoint| {
        let mut r = fake_record(p);
        r["config"]["seed"] = serde_json::json!(1);
        Ok(r)
    };
    let s = sweep::run(tmp.path(), Selection::Index(0), options(1), &wrong, &quiet).unwrap();
    assert_eq!(s.failed, [0]);
    assert!(done_indices(tmp.path()).is_empty());
}

#[test]
fn collect_writes_the_spec_columns_one_row_per_finished_point_in_plan_order() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = plan(tmp.path(), GRID_30);
    run_recording(tmp.path(), Selection::Shard { shard: 0, count: 2 }, 2);
    let out = tmp.path().join("dataset.csv");
    let partial = collect::collect(tmp.path(), &out).unwrap();
    assert_eq!((partial.rows, partial.missing.len()), (15, 15));
    run_recording(tmp.path(), Selection::All, 2);
    let full = collect::collect(tmp.path(), &out).unwrap();
    assert_eq!((full.rows, full.missing.len()), (30, 0));

    let mut reader = csv::Reader::from_path(&out).unwrap();
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        COLUMNS
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 30);
    for (row, p) in rows.iter().zip(&plan.points) {
        let get = |name: &str| &row[COLUMNS.iter().position(|c| *c == name).unwrap()];
        assert_eq!(get("n_particles"), p.config.n_particles.to_string());
        assert_eq!(
            get("amplitude_mm").parse::<f64>().unwrap(),
            p.config.amplitude_mm
        );
        assert_eq!(get("seed"), p.config.seed.to_string());
        let label_ks = if p.config.amplitude_mm >= 3.0 {
            "1"
        } else {
            "0"
        };
        assert_eq!(get("label_ks"), label_ks);
        assert_eq!(
            get("state_ks"),
            if label_ks == "1" { "cluster" } else { "gas" }
        );
        assert_eq!(
            (get("periods"), get("transient"), get("frames_per_period")),
            ("3", "1", "12")
        );
        assert_eq!(get("version"), "0.0.0+test");
    }
    // No temp file left next to the CSV.
    let stray = std::fs::read_dir(tmp.path())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".tmp")
        })
        .count();
    assert_eq!(stray, 0);
}

/// Not a test of its own: when [`HELPER_DIR_ENV`] is set, this runs a slow fake
/// sweep of that folder in a child process, which the kill test kills with SIGKILL.
#[test]
fn helper_process_for_the_kill_test() {
    let Ok(dir) = std::env::var(HELPER_DIR_ENV) else {
        return;
    };
    let runner = |p: &GridPoint| {
        std::thread::sleep(Duration::from_millis(HELPER_POINT_MS));
        Ok(fake_record(p))
    };
    let _ = sweep::run(Path::new(&dir), Selection::All, options(2), &runner, &quiet);
}

#[test]
fn kill_9_loses_only_the_points_in_progress_and_a_rerun_completes_without_duplicates() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let plan = plan(dir, GRID_30);
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "sweep::resume::helper_process_for_the_kill_test",
            "--nocapture",
        ])
        .env(HELPER_DIR_ENV, dir)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("helper process starts");
    let start = Instant::now();
    while done_indices(dir).len() < 6 {
        assert!(
            start.elapsed() < HANG_GUARD,
            "the helper sweep made no progress"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the helper exited before the kill"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();

    // Every file that exists is complete: finished points parse and match the plan.
    let before: BTreeSet<usize> = done_indices(dir).into_iter().collect();
    assert!(
        before.len() >= 6 && before.len() < 30,
        "{} done",
        before.len()
    );
    for &i in &before {
        assert!(store::read_point(dir, &plan.points[i]).unwrap().is_some());
    }
    // What was in progress is marked by stale locks (at most `jobs` of them).
    let st = Status::read(dir).unwrap();
    let (done, running, failed, missing, corrupt) = st.counts();
    assert_eq!((done, running, failed, corrupt), (before.len(), 0, 0, 0));
    assert_eq!(missing, 30 - before.len());
    let interrupted = st
        .states
        .iter()
        .filter(|s| matches!(s, PointState::Missing { interrupted: true }))
        .count();
    assert!(interrupted <= 2, "{interrupted} stale locks for 2 jobs");

    // The rerun runs exactly the points not done, once each.
    let ran = run_recording(dir, Selection::All, 2);
    let expected: BTreeSet<usize> = (0..30).filter(|i| !before.contains(i)).collect();
    assert_eq!(ran, expected);
    assert_eq!(done_indices(dir), (0..30).collect::<Vec<_>>());
    assert_eq!(point_files(dir).len(), 30, "{:?}", point_files(dir));
    let out = dir.join("d.csv");
    assert_eq!(collect::collect(dir, &out).unwrap().rows, 30);
}
