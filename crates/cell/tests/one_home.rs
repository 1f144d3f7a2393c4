//! The guard of this crate's purpose: the piston law and the cell size are written here and
//! nowhere else in the code (the Rust crates, the Python package and its tests, the scripts).
//! A second copy makes this test fail with the place; the fix is to ask `granclust_cell`.
//!
//! One copy is allowed on purpose: the engine's validation suite
//! (`crates/dem/src/validation/structure.rs`) checks the engine's pistons against its own
//! independent copy of the law, since a check must not ask the code it checks.

use std::path::Path;
use std::process::Command;

/// Where a second copy may stand: this crate, and the validation suite's deliberate copy.
const ALLOWED: [&str; 2] = [
    ":(exclude)crates/cell/**",
    ":(exclude)crates/dem/src/validation/structure.rs",
];

/// (what, extended regular expression) of each fact that has one home.
const COPIES: [(&str, &str); 6] = [
    (
        "the piston law x(t) = ±Lx/2 + A sin(2πFt [+ θ])",
        r"0\.5 ?\* ?[][A-Za-z0-9_.]+ ?\+ ?[][A-Za-z0-9_.]+ ?\* ?[^;]*sin",
    ),
    (
        "the piston velocity A ω cos(ωt [+ θ])",
        r"\* ?\([A-Za-z_]+ ?\* ?t( ?\+ ?[A-Za-z_.]+)?\)\.cos\(\)",
    ),
    (
        "the cell size 40 × 30 × 30 mm in m",
        r"0\.040?, ?0\.030?, ?0\.030?",
    ),
    (
        "the cell size 40 × 30 × 30 mm in mm",
        r"\b40(\.0)?, ?30(\.0)?, ?30(\.0)?\b",
    ),
    (
        "the cell length Lx = 40 mm",
        r"\b(lx|LX|cell_x_mm)\w*(: f64)? ?[:=] ?(0\.040?|40(\.0)?e-3|40\.0)\b",
    ),
    (
        "the cell width Ly = Lz = 30 mm",
        r"\b(ly|lz|LY|LZ|LYZ|cell_[yz]_mm)\w*(: f64)? ?[:=] ?(0\.030?|30(\.0)?e-3|30\.0)\b",
    ),
];

#[test]
fn the_piston_law_and_the_cell_size_have_one_home() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let inside = Command::new("git")
        .args(["rev-parse", "--is-inside-work-tree"])
        .current_dir(&root)
        .output();
    if !matches!(&inside, Ok(o) if o.status.success()) {
        eprintln!("not a git checkout: the one-home guard has nothing to grep");
        return;
    }
    let mut copies = Vec::new();
    for (what, pattern) in COPIES {
        let out = Command::new("git")
            .args(["grep", "--untracked", "-n", "-E", "-e", pattern])
            .args(["--", "*.rs", "*.py", "*.sh"])
            .args(ALLOWED)
            .current_dir(&root)
            .output()
            .expect("git grep runs");
        // git grep: 0 = found, 1 = nothing found, anything else = an error.
        match out.status.code() {
            Some(1) => {}
            Some(0) => {
                for line in String::from_utf8_lossy(&out.stdout).lines() {
                    copies.push(format!("{what}: {line}"));
                }
            }
            _ => panic!(
                "git grep failed on {pattern}: {}",
                String::from_utf8_lossy(&out.stderr)
            ),
        }
    }
    assert!(
        copies.is_empty(),
        "a second copy of a fact of the cell (use granclust_cell instead):\n{}",
        copies.join("\n")
    );
}
