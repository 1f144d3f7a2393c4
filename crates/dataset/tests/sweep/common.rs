//! Helpers: a small grid, a fake runner that returns a well-formed run record
//! without simulating, and readers of a sweep folder.

use std::path::Path;

use granclust_dataset::grid::{Grid, GridPoint};
use granclust_dataset::plan::Plan;
use serde_json::json;

/// 3 N × 10 A × 1 θ = 30 points.
pub const GRID_30: &str = r#"
name = "test-30"
[axes]
n_particles = [100, 200, 300]
amplitude_mm = { start = 1.0, step = 0.5, count = 10 }
phase_shift_pi = [1.0]
[protocol]
periods = 3
transient = 1
frames_per_period = 12
"#;

/// Plans `grid` into `dir` and returns the plan.
pub fn plan(dir: &Path, grid: &str) -> Plan {
    let g = Grid::from_toml(grid, "test.toml").expect("valid test grid");
    let plan = Plan::from_grid(&g, "test.toml", grid);
    plan.write(dir).expect("plan written");
    plan
}

/// A run record as `run_point` writes it, with made-up criteria: cluster when
/// A ≥ 3 mm (KS) and when N ≥ 200 (caging).
pub fn fake_record(p: &GridPoint) -> serde_json::Value {
    let c = &p.config;
    let ks = if c.amplitude_mm >= 3.0 {
        "cluster"
    } else {
        "gas"
    };
    let caging = if c.n_particles >= 200 {
        "cluster"
    } else {
        "gas"
    };
    json!({
        "config": c,
        "seed": c.seed,
        "version": "0.0.0+test",
        "dt": 1e-6,
        "collision_time": 2e-4,
        "steps": 1000,
        "wall_seconds": 0.01,
        "fill_fraction": granclust_dataset::grid::fill_fraction(c.n_particles),
        "delta_min": 0.2 - 0.05 * c.amplitude_mm,
        "delta_min_phase": 1.5,
        "delta_min_fixed": 0.1,
        "phi_caged": c.n_particles as f64 * 1e-4,
        "phi_caged_phase": 3.0,
        "state_ks": ks,
        "state_caging": caging,
        "delta": [0.1, 0.2],
    })
}

/// Names of the files in `DIR/points`, sorted.
pub fn point_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("points"))
        .expect("points folder")
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    names
}

/// Plan indices of the finished point files (`NNNNN.json`).
pub fn done_indices(dir: &Path) -> Vec<usize> {
    point_files(dir)
        .iter()
        .filter(|n| n.len() == "00000.json".len() && n.ends_with(".json"))
        .map(|n| n[..5].parse().unwrap())
        .collect()
}
