//! `granclust sweep compare`: the protocol study's table from two dataset CSVs.

use std::path::Path;
use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

const HEADER: &str = "n_particles,amplitude_mm,phase_shift_pi,fill_fraction,delta_min,\
delta_min_phase,delta_min_fixed,phi_caged,phi_caged_phase,state_ks,state_caging,label_ks,\
label_caging,seed,dt,periods,transient,frames_per_period,version,wall_seconds";

/// A dataset of one point with three seeds: δmin = base + (−0.01, 0, +0.01), φcaged 0.3.
fn write_dataset(path: &Path, delta_base: f64, periods: u32) {
    let mut text = String::from(HEADER) + "\n";
    for (seed, d) in [(1, -0.01), (2, 0.0), (3, 0.01)] {
        let delta = delta_base + d;
        text += &format!(
            "5643,5,1,0.082,{delta},0,{delta},0.3,0,cluster,cluster,1,1,{seed},5.5e-6,{periods},{},60,v,10\n",
            periods / 2
        );
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn compare_flags_a_shift_beyond_the_seed_scatter_and_passes_one_within() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("full.csv");
    let near = dir.path().join("near.csv");
    let far = dir.path().join("far.csv");
    write_dataset(&reference, -0.05, 120);
    write_dataset(&near, -0.045, 20); // Δ = +0.005 < SD 0.01
    write_dataset(&far, -0.02, 20); // Δ = +0.03 > SD 0.01
    let out = granclust()
        .args(["sweep", "compare", "--reference"])
        .arg(&reference)
        .arg("--candidate")
        .arg(&near)
        .arg("--candidate")
        .arg(&far)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("60 + 60 periods"), "{text}");
    let sections: Vec<&str> = text.split("### ").collect();
    assert_eq!(sections.len(), 3, "{text}");
    assert!(
        sections[1].contains("1 of 1 points agree"),
        "{}",
        sections[1]
    );
    assert!(sections[1].contains("+0.0050"), "{}", sections[1]);
    assert!(
        sections[2].contains("0 of 1 points agree"),
        "{}",
        sections[2]
    );
    assert!(sections[2].contains("**no**"), "{}", sections[2]);
}

#[test]
fn compare_of_a_file_that_is_not_a_dataset_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "a,b\n1,2\n").unwrap();
    let out = granclust()
        .args(["sweep", "compare", "--reference"])
        .arg(&bad)
        .arg("--candidate")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv") && err.contains("sweep collect"),
        "{err}"
    );
}

/// A grid that the engine would refuse point by point (A = 16 mm at θ = π brings the pistons
/// within 8 mm, below the 10 d rule) is refused at plan time, before a run or a Slurm array is
/// started, with the largest amplitude allowed at that θ.
#[test]
fn plan_refuses_an_amplitude_the_engine_refuses_naming_the_largest_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let grid = dir.path().join("wide.toml");
    let quick = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/quick.toml"),
    )
    .unwrap();
    assert!(quick.contains("amplitude_mm = [2.0, 3.0]"));
    std::fs::write(
        &grid,
        quick.replace("amplitude_mm = [2.0, 3.0]", "amplitude_mm = [16.0]"),
    )
    .unwrap();
    let out = granclust()
        .args(["sweep", "plan", "--grid"])
        .arg(&grid)
        .arg("--dir")
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("axes.amplitude_mm: A = 16 mm at θ/π = 1")
            && err.contains("the largest amplitude allowed at θ/π = 1 is 15.000 mm"),
        "{err}"
    );
    assert!(
        !dir.path().join("s").join("plan.json").exists(),
        "a refused grid was planned"
    );
}
