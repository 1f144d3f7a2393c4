//! `granclust simulate` end to end: the live criteria equal the criteria that
//! `granclust analyze` computes from the run's own dump, and bad input exits
//! with 2 leaving no file behind.

use std::path::Path;
use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("parse json")
}

#[test]
fn simulate_dump_round_trips_through_analyze_to_identical_criteria() {
    let dir = tempfile::tempdir().unwrap();
    let run_json = dir.path().join("run.json");
    let dump = dir.path().join("run.dump");
    let status = granclust()
        .args([
            "simulate",
            "--particles",
            "300",
            "--amplitude-mm",
            "2",
            "--phase-pi",
            "0.5",
            "--periods",
            "3",
            "--transient",
            "1",
            "--frames-per-period",
            "12",
            "--quiet",
        ])
        .arg("--dump")
        .arg(&dump)
        .arg("--out")
        .arg(&run_json)
        .status()
        .unwrap();
    assert!(status.success());
    let live = read_json(&run_json);
    for key in [
        "config",
        "seed",
        "version",
        "dt",
        "steps",
        "wall_seconds",
        "particle_steps_per_second",
        "periods",
        "dynamics",
        "immobile_layers",
        "transport_ratio",
        "delta",
        "caged_fraction",
        "profile",
    ] {
        assert!(live.get(key).is_some(), "run.json lacks `{key}`");
    }
    // The machine's CPU shares over the run, beside its cost (Linux).
    if std::path::Path::new("/proc/stat").exists() {
        crate::assert_cpu_shares(&live["host_cpu_percent"]);
    }
    // One health entry per analysed period (two), not per frame; the dynamics saw all 24.
    assert!(live.get("frames").is_none());
    assert_eq!(live["periods"].as_array().unwrap().len(), 2);
    assert_eq!(live["dynamics"]["frames"], 2 * 12);
    assert_eq!(live["profile"].as_array().unwrap().len(), 12);

    let dt = live["dt"].as_f64().unwrap();
    // Once with the time step given, once with the frames' `ITEM: TIME`, which the dump
    // carries so that `analyze` needs no --timestep.
    let timestep = ["--timestep".to_string(), format!("{dt:e}")];
    for (run, extra) in [("timestep", &timestep[..]), ("item-time", &[][..])] {
        let analyzed_json = dir.path().join(format!("analyzed-{run}.json"));
        let status = granclust()
            .arg("analyze")
            .arg(&dump)
            .args([
                "--amplitude-mm",
                "2",
                "--phase-pi",
                "0.5",
                "--frames-per-period",
                "12",
                "--transient-periods",
                "1",
            ])
            .args(extra)
            .arg("--out")
            .arg(&analyzed_json)
            .status()
            .unwrap();
        assert!(status.success(), "{run}");
        let analyzed = read_json(&analyzed_json);
        // The dump carries full-precision positions and TIMESTEP × δt (= TIME) is the
        // frame's time, so the criteria must agree to round-off.
        for key in [
            "delta_min",
            "delta_min_phase",
            "delta_min_fixed",
            "phi_caged",
            "phi_caged_phase",
        ] {
            let (a, b) = (live[key].as_f64().unwrap(), analyzed[key].as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + a.abs()),
                "{run}: {key}: live {a} vs analyze {b}"
            );
        }
        assert_eq!(live["state_ks"], analyzed["state_ks"], "{run}");
        assert_eq!(live["state_caging"], analyzed["state_caging"], "{run}");
        // The dump's velocities give the same dynamic observables as the live run, except
        // what needs the contact list (the collision rate) or spins (the dump has neither).
        let (ld, ad) = (&live["dynamics"], &analyzed["dynamics"]);
        for key in [
            "temperature_slab",
            "kurtosis_x",
            "displacement_histogram",
            "immobile_layers",
            "transport_ratio_enskog",
            "collision_rate_enskog",
        ] {
            // The bead mass of `analyze` comes from the dump's mean radius: equal to round-off.
            let close =
                |a: &serde_json::Value, b: &serde_json::Value| match (a.as_f64(), b.as_f64()) {
                    (Some(a), Some(b)) => (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
                    _ => a == b,
                };
            let same = match (ld[key].as_array(), ad[key].as_array()) {
                (Some(a), Some(b)) => {
                    a.len() == b.len() && a.iter().zip(b).all(|(a, b)| close(a, b))
                }
                _ => close(&ld[key], &ad[key]),
            };
            assert!(
                same,
                "{run}: dynamics.{key}: live {} vs analyze {}",
                ld[key], ad[key]
            );
        }
        assert!(ld["collision_rate"].is_array() && ad.get("collision_rate").is_none());
        assert!(ld["immobile_layers"].as_f64().is_some());
    }
}

#[test]
fn simulate_bad_input_exits_2_names_the_value_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.json");
    let cases: [(&[&str], &str); 5] = [
        (&["--particles", "0"], "0"),
        (&["--amplitude-mm", "-1"], "-1"),
        (&["--amplitude-mm", "16"], "16"),
        (&["--dt", "1e-3"], "0.001"),
        (&["--no-such-flag"], "--no-such-flag"),
    ];
    for (args, named) in cases {
        let output = granclust()
            .arg("simulate")
            .args(["--periods", "2", "--transient", "1"])
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(named),
            "{args:?}: message does not name the value: {stderr}"
        );
        assert!(!out.exists(), "{args:?} left {} behind", out.display());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{args:?} left a temporary file behind"
        );
    }
}

/// Runs `cmd` and fails the test, naming `what` and the error, unless it succeeds.
fn succeeds(cmd: &mut Command, what: &str) {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A record's fields that say what the run cost and on what, not what it computed (the
/// results do not depend on the thread count).
const COST: [&str; 4] = [
    "wall_seconds",
    "criteria_seconds",
    "particle_steps_per_second",
    "threads",
];

fn without_cost(mut record: serde_json::Value) -> serde_json::Value {
    let map = record.as_object_mut().expect("a record is an object");
    map.retain(|k, _| !COST.contains(&k.as_str()) && !k.starts_with("host"));
    record
}

/// `simulate --set material.shear_modulus=…` (and the same key in a `--physics` file) gives the
/// record of the one-point grid with that material, field for field but the cost: a single run of
/// any physics needs no grid.
#[test]
fn simulate_with_set_physics_equals_the_one_point_grid_with_that_material() {
    let dir = tempfile::tempdir().unwrap();
    let quick = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/quick.toml"),
    )
    .unwrap();
    let grid = quick
        .replace("n_particles = [200, 400]", "n_particles = [200]")
        .replace("amplitude_mm = [2.0, 3.0]", "amplitude_mm = [2.0]")
        .replace(
            "[physics]\nfrequency_hz = 15.0",
            "[physics]\nfrequency_hz = 15.0\nmaterial = { shear_modulus = 1.923e6 }",
        );
    assert!(grid.contains("shear_modulus") && grid.contains("n_particles = [200]"));
    let grid_path = dir.path().join("one.toml");
    std::fs::write(&grid_path, &grid).unwrap();
    let sweep = dir.path().join("s");
    for args in [
        vec!["sweep", "plan", "--grid", grid_path.to_str().unwrap()],
        vec!["sweep", "run", "--jobs", "1", "--no-progress"],
    ] {
        succeeds(
            granclust().args(&args).arg("--dir").arg(&sweep),
            &format!("{args:?}"),
        );
    }
    let point = read_json(&sweep.join("points").join("00000.json"));
    let expected = without_cost(point["record"].clone());
    let seed = expected["config"]["seed"].as_u64().unwrap().to_string();
    let physics_file = dir.path().join("physics.toml");
    std::fs::write(
        &physics_file,
        "[physics]\nmaterial = { shear_modulus = 1.923e6 }\n",
    )
    .unwrap();
    for physics in [
        vec![
            "--set".to_string(),
            "material.shear_modulus=1.923e6".to_string(),
        ],
        vec!["--physics".to_string(), physics_file.display().to_string()],
    ] {
        let run_json = dir.path().join("run.json");
        let mut simulate = granclust();
        simulate
            .args([
                "simulate",
                "--particles",
                "200",
                "--amplitude-mm",
                "2",
                "--phase-pi",
                "1",
                "--periods",
                "3",
                "--transient",
                "1",
                "--frames-per-period",
                "12",
                "--caging-every",
                "1",
                "--threads",
                "1",
                "--quiet",
                "--seed",
                &seed,
            ])
            .args(&physics)
            .arg("--out")
            .arg(&run_json);
        succeeds(&mut simulate, &format!("{physics:?}"));
        let got = without_cost(read_json(&run_json));
        assert_eq!(got["config"], expected["config"], "{physics:?}");
        assert_eq!(got, expected, "{physics:?}");
    }
}

/// An unknown key of the physics table is bad input naming the key and the table's keys.
#[test]
fn simulate_set_of_an_unknown_key_exits_2_naming_the_keys() {
    let out = granclust()
        .args([
            "simulate",
            "--particles",
            "10",
            "--periods",
            "2",
            "--transient",
            "1",
        ])
        .args(["--quiet", "--set", "material.shear=1e6"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("shear") && err.contains("material.*"), "{err}");
}

/// A run's prefix snapshots are the criteria a shorter run of the same seed finds: the record of
/// 1 + 20 periods holds, after 10 analysed periods, exactly the δmin, fixed-window δmin and
/// φcaged of the run of 1 + 10 periods (the engine is deterministic, so the shorter run is a
/// prefix of the longer).
#[test]
fn prefix_criteria_equal_the_shorter_run_of_the_same_seed() {
    let dir = tempfile::tempdir().unwrap();
    let run = |periods: &str, out: &str| -> serde_json::Value {
        let path = dir.path().join(out);
        crate::succeed(granclust().args([
            "simulate",
            "--particles",
            "80",
            "--amplitude-mm",
            "3",
            "--phase-pi",
            "1",
            "--periods",
            periods,
            "--transient",
            "1",
            "--frames-per-period",
            "12",
            "--caging-every",
            "3",
            "--seed",
            "5",
            "--threads",
            "1",
            "--quiet",
            "--out",
            path.to_str().unwrap(),
        ]));
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    };
    let long = run("21", "long.json");
    let short = run("11", "short.json");
    let prefixes = long["prefixes"].as_array().expect("prefixes");
    assert_eq!(
        prefixes.len(),
        1,
        "one prefix (10 periods) shorter than 20: {prefixes:?}"
    );
    let p = &prefixes[0];
    assert_eq!(p["periods"], 10);
    for key in ["delta_min", "delta_min_fixed", "phi_caged"] {
        assert_eq!(p[key], short[key], "{key}");
    }
    // The shorter run has no prefix shorter than itself.
    assert!(short.get("prefixes").is_none());
}

/// `simulate --stop decided` on a dense, caged gas stops after 10 analysed periods and says so,
/// in its print and in the record; a grid with `[protocol] stop = "decided"` plans runs that
/// carry the rule.
#[test]
fn simulate_stop_decided_stops_when_both_criteria_are_decided_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.json");
    let o = granclust()
        .args([
            "simulate",
            "--particles",
            "300",
            "--amplitude-mm",
            "1",
            "--periods",
            "30",
            "--transient",
            "0",
            "--frames-per-period",
            "12",
            "--caging-every",
            "1",
            "--set",
            "cell.lx=0.012",
            "--set",
            "cell.ly=0.008",
            "--set",
            "cell.lz=0.008",
            "--stop",
            "decided",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("stopped after 10 of 30 analysed periods"),
        "{text}"
    );
    let r = read_json(&out);
    assert_eq!(r["stopped_after"], 10);
    assert!(
        text.contains("± ") && text.contains("3 standard errors"),
        "{text}"
    );
    assert_eq!(r["stop_decision"]["periods"], 10);
    assert_eq!(r["stop_decision"]["decided"], true);
    assert_eq!(r["config"]["stop"], "decided");
    assert_eq!(r["series"].as_array().unwrap().len(), 10);

    let grid = dir.path().join("g.toml");
    std::fs::write(
        &grid,
        "name = \"stop\"\n[axes]\nn_particles = [400]\namplitude_mm = [2.0]\nphase_shift_pi = [1.0]\n\
         [protocol]\nperiods = 3\ntransient = 1\nframes_per_period = 4\nstop = \"decided\"\n",
    )
    .unwrap();
    let plan_dir = dir.path().join("sweep");
    let o = granclust()
        .args([
            "sweep",
            "plan",
            "--grid",
            grid.to_str().unwrap(),
            "--dir",
            plan_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = read_json(&plan_dir.join("plan.json"));
    assert_eq!(plan["points"][0]["config"]["stop"], "decided");
    // Two analysed periods cannot decide (the first check is at 10): the run goes its length,
    // and `sweep status` counts the runs that stopped early.
    let d = plan_dir.to_str().unwrap();
    let run = granclust()
        .args([
            "sweep",
            "run",
            "--dir",
            d,
            "--no-progress",
            "--threads",
            "1",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let st = granclust()
        .args(["sweep", "status", "--dir", d])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&st.stdout);
    assert!(
        text.contains("stopped early (stop = \"decided\")  0 of 1")
            && text.contains("3 of the full protocols' 3 periods (100 %)"),
        "{text}"
    );
}
