//! Bad input by class (counts, output paths, a folder for a file and a file for a folder, grid
//! TOML, headers that promise more than their file holds): every case exits with 2 at once,
//! before any work, with a message naming the flag or the key. `granclust --version` names the
//! version the records carry.

use std::path::Path;
use std::process::Command;

fn granclust(args: &[&str], dir: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_granclust"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    (out.status.code().unwrap_or(-1), stderr)
}

/// `args` exits with 2 and an error line holding every one of `words`.
fn refused(dir: &Path, args: &[&str], words: &[&str]) {
    let (code, stderr) = granclust(args, dir);
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error"))
        .unwrap_or_default();
    assert_eq!(code, 2, "{args:?}: {stderr}");
    for w in words {
        assert!(line.contains(w), "{args:?}: {w:?} not in {line:?}");
    }
}

const RUN: &[&str] = &[
    "simulate",
    "--particles",
    "60",
    "--amplitude-mm",
    "3",
    "--phase-pi",
    "1",
    "--periods",
    "2",
    "--transient",
    "1",
    "--quiet",
];

fn with(base: &[&'static str], more: &[&'static str]) -> Vec<&'static str> {
    base.iter().chain(more).copied().collect()
}

#[test]
fn counts_beyond_the_machine_or_the_memory_are_refused_at_once() {
    let d = tempfile::tempdir().unwrap();
    refused(
        d.path(),
        &with(RUN, &["--threads", "100000"]),
        &["--threads 100000", "core"],
    );
    refused(
        d.path(),
        &["bench", "--particles", "100", "--threads", "100000"],
        &["--threads 100000"],
    );
    refused(
        d.path(),
        &with(RUN, &["--frames-per-period", "1000000000"]),
        &["phases", "1000000000"],
    );
    refused(
        d.path(),
        &["sweep", "run", "--dir", ".", "--jobs", "0"],
        &["--jobs 0"],
    );
    refused(
        d.path(),
        &["sweep", "run", "--dir", ".", "--jobs", "100000"],
        &["--jobs 100000"],
    );
}

#[test]
fn output_paths_are_checked_before_a_run_starts() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("folder")).unwrap();
    std::fs::write(d.path().join("file"), "x").unwrap();
    refused(
        d.path(),
        &with(RUN, &["--out", "folder"]),
        &["--out folder", "is a folder"],
    );
    refused(
        d.path(),
        &with(RUN, &["--dump", "file/x.dump"]),
        &["--dump", "is a file"],
    );
    refused(
        d.path(),
        &with(RUN, &["--out", "/proc/granclust/run.json"]),
        &["--out", "cannot write"],
    );
    refused(
        d.path(),
        &["study", "--dataset", "folder", "--out", "r"],
        &["--dataset folder", "is a folder"],
    );
    refused(
        d.path(),
        &["report", "--run", "file", "--out", "file"],
        &["--out file", "is a file"],
    );
    refused(
        d.path(),
        &["sweep", "collect", "--dir", "folder", "--out", "folder"],
        &["--out folder", "is a folder"],
    );
    refused(
        d.path(),
        &["sweep", "plan", "--grid", "folder", "--dir", "s"],
        &["--grid folder", "is a folder"],
    );
    // A folder given to analyze: said as such, with the glob of its dumps.
    refused(
        d.path(),
        &[
            "analyze",
            "folder",
            "--amplitude-mm",
            "2",
            "--phase-pi",
            "1",
        ],
        &["folder", "is a folder, not a dump file", "'folder/*.dump'"],
    );
    // Nothing was written by the refused commands.
    let left: Vec<_> = std::fs::read_dir(d.path().join("folder"))
        .unwrap()
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_dump_header_may_not_promise_more_atoms_than_its_file_holds() {
    let d = tempfile::tempdir().unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/n40.dump");
    let text = std::fs::read_to_string(fixture).unwrap().replacen(
        "ITEM: NUMBER OF ATOMS\n40\n",
        "ITEM: NUMBER OF ATOMS\n999999999999\n",
        1,
    );
    std::fs::write(d.path().join("huge.dump"), text).unwrap();
    refused(
        d.path(),
        &[
            "analyze",
            "huge.dump",
            "--amplitude-mm",
            "5",
            "--phase-pi",
            "1",
        ],
        &["NUMBER OF ATOMS is 999999999999", "bytes"],
    );
}

#[test]
fn grid_errors_name_the_file_the_line_the_key_and_the_fix() {
    let d = tempfile::tempdir().unwrap();
    let quick = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/quick.toml");
    let text = std::fs::read_to_string(quick).unwrap();
    std::fs::write(
        d.path().join("g.toml"),
        text.replace("periods = 3", "periodz = 3"),
    )
    .unwrap();
    let (code, stderr) = granclust(
        &["sweep", "plan", "--grid", "g.toml", "--dir", "s"],
        d.path(),
    );
    assert_eq!(code, 2, "{stderr}");
    for w in ["g.toml", "line 19", "periodz", "fix:"] {
        assert!(stderr.contains(w), "{w:?} not in {stderr}");
    }
    assert!(!d.path().join("s").join("plan.json").exists());
}

#[test]
fn version_names_the_commit_the_records_carry() {
    let d = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_granclust"))
        .arg("--version")
        .current_dir(d.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        text.trim(),
        format!("granclust {}", granclust_dataset::version())
    );
    assert!(text.contains('+'), "{text}");
}

/// `report --run` of a shipped sweep point (a point file wraps its record) draws its report.
#[test]
fn report_of_a_shipped_sweep_point_reads_the_record_inside() {
    let d = tempfile::tempdir().unwrap();
    let point = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/sweeps/vipgran-693/points/00690.json")
        .canonicalize()
        .unwrap();
    let (code, stderr) = granclust(
        &["report", "--run", point.to_str().unwrap(), "--out", "r"],
        d.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("profile"), "{stderr}");
    assert!(d.path().join("r").join("index.html").is_file());
}
