//! `granclust simulate --shape spherocylinder`: a short rod run writes an OVITO dump and a record
//! carrying the shape and the cost; `[physics] shape` selects rods too; bad rod input exits 2 at
//! once naming the value, the range and the fix.

use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

fn refused(args: &[&str], wanted: &[&str]) {
    let out = granclust().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for w in wanted {
        assert!(err.contains(w), "{args:?}: {w:?} not in {err}");
    }
}

#[test]
fn a_rod_run_writes_an_ovito_dump_and_a_record_with_the_shape() {
    let dir = tempfile::tempdir().unwrap();
    let (dump, out) = (dir.path().join("rods.dump"), dir.path().join("rods.json"));
    crate::succeed(granclust().args([
        "simulate",
        "--shape",
        "spherocylinder",
        "--aspect-ratio",
        "3",
        "--rods",
        "60",
        "--amplitude-mm",
        "3",
        "--periods",
        "1",
        "--frames-per-period",
        "4",
        "--dump-every",
        "2",
        "--quiet",
        "--dump",
        dump.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(record["shape"]["kind"], "spherocylinder");
    assert_eq!(record["shape"]["aspect_ratio"], 3.0);
    assert_eq!(record["n_rods"], 60);
    assert!(record["wall_seconds"].as_f64().unwrap() > 0.0);
    assert!(record["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    let text = std::fs::read_to_string(&dump).unwrap();
    // Frames at t = 0 and after frames 2 and 4.
    assert_eq!(text.matches("ITEM: TIMESTEP").count(), 3);
    assert!(text.contains(
        "ITEM: ATOMS id type x y z vx vy vz radius quatw quati quatj quatk shapex shapey shapez"
    ));
    // `analyze` reads the dump back as rods: the shape, and at the last frame (the run's end)
    // the orientational order the record holds.
    let analysed = dir.path().join("analysed.json");
    crate::succeed(granclust().args([
        "analyze",
        dump.to_str().unwrap(),
        "--amplitude-mm",
        "3",
        "--phase-pi",
        &record["phase_shift_pi"].to_string(),
        "--frames-per-period",
        "4",
        "--out",
        analysed.to_str().unwrap(),
    ]));
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&analysed).unwrap()).unwrap();
    assert_eq!(a["rods"], 60);
    assert!((a["shape"]["aspect_ratio"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    assert!(
        a.get("delta_min").is_none(),
        "rods of ℓ > 1 get no bead criteria"
    );
    let frames = a["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    let last = &frames[2];
    for (key, rec) in [
        ("order_along_drive", "order_along_drive"),
        ("nematic_order", "nematic_order"),
    ] {
        let (got, want) = (last[key].as_f64().unwrap(), record[rec].as_f64().unwrap());
        assert!(
            (got - want).abs() < 1e-9,
            "{key}: dump {got}, record {want}"
        );
    }
    // A freshly inserted isotropic set of 60 rods is far from aligned.
    assert!(frames[0]["nematic_order"].as_f64().unwrap() < 0.5);
    // The per-bead Voronoi table has no rod form: refused, exit 2.
    refused(
        &[
            "analyze",
            dump.to_str().unwrap(),
            "--amplitude-mm",
            "3",
            "--phase-pi",
            &record["phase_shift_pi"].to_string(),
            "--frames-per-period",
            "4",
            "--per-particle",
            dir.path().join("pp.csv").to_str().unwrap(),
        ],
        &["--per-particle", "rod"],
    );
    // The same rods without their orientation columns: refused (exit 2), naming the columns.
    let no_axes: String = text
        .lines()
        .map(|line| {
            let cells: Vec<&str> = line.split(' ').collect();
            if line.starts_with("ITEM: ATOMS") {
                line.replace(" quatw quati quatj quatk", "")
            } else if cells.len() == 16 {
                [&cells[..9], &cells[13..]].concat().join(" ")
            } else {
                line.to_string()
            }
        })
        .map(|l| l + "\n")
        .collect();
    let stripped = dir.path().join("no-axes.dump");
    std::fs::write(&stripped, no_axes).unwrap();
    refused(
        &[
            "analyze",
            stripped.to_str().unwrap(),
            "--amplitude-mm",
            "3",
            "--phase-pi",
            "1",
            "--frames-per-period",
            "4",
        ],
        &["no orientation columns", "quatw quati quatj quatk"],
    );
}

#[test]
fn physics_shape_selects_rods_and_an_unknown_shape_key_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("rods.toml");
    std::fs::write(
        &good,
        "[physics]\nfrequency_hz = 15.0\nshape = { kind = \"spherocylinder\", aspect_ratio = 2.0 }\n",
    )
    .unwrap();
    let out = dir.path().join("r.json");
    crate::succeed(granclust().args([
        "simulate",
        "--physics",
        good.to_str().unwrap(),
        "--rods",
        "20",
        "--periods",
        "1",
        "--frames-per-period",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(record["shape"]["aspect_ratio"], 2.0);
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "[physics]\nshape = { kind = \"spherocylinder\", aspect = 2.0 }\n",
    )
    .unwrap();
    refused(
        &["simulate", "--physics", bad.to_str().unwrap()],
        &[
            "shape",
            "aspect",
            "kind = \"spherocylinder\", aspect_ratio = 5.0",
        ],
    );
}

#[test]
fn bad_rod_input_exits_2_naming_value_range_and_fix() {
    let rods = ["simulate", "--shape", "spherocylinder", "--periods", "1"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        rods.iter().copied().chain(extra.iter().copied()).collect()
    };
    refused(
        &with(&["--aspect-ratio", "0.5"]),
        &["shape.aspect_ratio = 0.5", "[1, 50]"],
    );
    refused(&with(&["--aspect-ratio", "1e9"]), &["[1, 50]"]);
    refused(
        &with(&["--aspect-ratio", "20", "--amplitude-mm", "3"]),
        &["shape.aspect_ratio = 20", "ℓ ≤ 15"],
    );
    refused(
        &with(&[
            "--aspect-ratio",
            "5",
            "--rods",
            "5000",
            "--amplitude-mm",
            "3",
        ]),
        &[
            "n_particles = 5000",
            "insertable maximum 0.20",
            "use at most",
        ],
    );
    refused(&with(&[]), &["--aspect-ratio"]);
    refused(&["simulate", "--shape", "cube"], &["cube"]);
    refused(
        &["simulate", "--aspect-ratio", "5"],
        &["--shape spherocylinder"],
    );
}

#[test]
fn rods_of_aspect_ratio_one_carry_the_bead_criteria() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l1.json");
    crate::succeed(granclust().args([
        "simulate",
        "--shape",
        "spherocylinder",
        "--aspect-ratio",
        "1",
        "--rods",
        "300",
        "--periods",
        "2",
        "--transient",
        "1",
        "--frames-per-period",
        "6",
        "--caging-every",
        "1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let delta = record["delta_min"].as_f64().expect("δmin at ℓ = 1");
    // 300 beads in a gas: the profile is flat, δmin positive; no bead caged.
    assert!(delta > 0.0 && delta < 0.5, "{delta}");
    assert_eq!(record["phi_caged"].as_f64(), Some(0.0));
    // The KS test of the rods' own profile (each rod's volume per slice, granclust_rods::slab)
    // is, at ℓ = 1, the beads' KS test of the same frames: the same δmin to round-off.
    let rod_delta = record["ks"]["delta_min"]
        .as_f64()
        .expect("the rods' KS at ℓ = 1");
    assert!(
        (rod_delta - delta).abs() < 1e-9,
        "rod profile {rod_delta} vs beads {delta}"
    );
    // Other aspect ratios carry no bead criteria.
    let out3 = dir.path().join("l3.json");
    crate::succeed(granclust().args([
        "simulate",
        "--shape",
        "spherocylinder",
        "--aspect-ratio",
        "3",
        "--rods",
        "30",
        "--periods",
        "1",
        "--frames-per-period",
        "2",
        "--quiet",
        "--out",
        out3.to_str().unwrap(),
    ]));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out3).unwrap()).unwrap();
    assert!(record.get("delta_min").is_none());
    // No analysed period (the transient of 60 outlasts the run): no KS either.
    assert!(record.get("ks").is_none());
    // With analysed periods, rods of ℓ = 3 get the KS criterion of their profile.
    let out3 = dir.path().join("l3-ks.json");
    crate::succeed(granclust().args([
        "simulate",
        "--shape",
        "spherocylinder",
        "--aspect-ratio",
        "3",
        "--rods",
        "200",
        "--periods",
        "2",
        "--transient",
        "1",
        "--frames-per-period",
        "6",
        "--quiet",
        "--out",
        out3.to_str().unwrap(),
    ]));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out3).unwrap()).unwrap();
    let ks = &record["ks"];
    assert_eq!(ks["delta"].as_array().map(Vec::len), Some(6));
    let d = ks["delta_min"].as_f64().unwrap();
    assert!(d.is_finite() && d <= ks["delta"][0].as_f64().unwrap());
    assert!(
        ks["delta_min_frame"].as_f64().unwrap() <= d + 1e-12,
        "a frame is at most its average"
    );
    assert_eq!(ks["state_ks"], if d < 0.0 { "cluster" } else { "gas" });
}

/// `analyze` of a rod run's dump (every frame) finds the run's own KS criterion of the rods'
/// packing profile: the same δmin, fixed-window and frame-wise δmin (the dump keeps the centres
/// and quaternions to the last bit; the axes from the quaternions differ by round-off only).
#[test]
fn analyze_of_a_rod_dump_gives_the_runs_ks_criterion() {
    let dir = tempfile::tempdir().unwrap();
    let (dump, out) = (dir.path().join("r.dump"), dir.path().join("r.json"));
    crate::succeed(granclust().args([
        "simulate",
        "--shape",
        "spherocylinder",
        "--aspect-ratio",
        "3",
        "--rods",
        "150",
        "--amplitude-mm",
        "4",
        "--phase-pi",
        "0.5",
        "--periods",
        "3",
        "--transient",
        "1",
        "--frames-per-period",
        "6",
        "--dump-every",
        "1",
        "--quiet",
        "--dump",
        dump.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    let analysed = dir.path().join("a.json");
    crate::succeed(granclust().args([
        "analyze",
        dump.to_str().unwrap(),
        "--amplitude-mm",
        "4",
        "--phase-pi",
        "0.5",
        "--frames-per-period",
        "6",
        "--transient-periods",
        "1",
        "--out",
        analysed.to_str().unwrap(),
    ]));
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (run, a) = (read(&out), read(&analysed));
    for key in ["delta_min", "delta_min_fixed", "delta_min_frame"] {
        let (x, y) = (
            run["ks"][key].as_f64().unwrap(),
            a["ks"][key].as_f64().unwrap(),
        );
        assert!((x - y).abs() < 1e-12, "{key}: run {x}, analyze {y}");
    }
    assert_eq!(run["ks"]["state_ks"], a["ks"]["state_ks"]);
    // The nematic profile too (the axes from the dump's quaternions differ by round-off only).
    let (rn, an) = (&run["nematic_profile"], &a["nematic_profile"]);
    assert_eq!(rn["slabs"], 10);
    assert_eq!(rn["rods_per_frame"], an["rods_per_frame"]);
    let flat = |v: &serde_json::Value| -> Vec<Option<f64>> {
        v["s"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|row| row.as_array().unwrap().iter().map(|x| x.as_f64()))
            .collect()
    };
    let (rs, as_) = (flat(rn), flat(an));
    assert_eq!(rs.len(), 6 * 10);
    for (x, y) in rs.iter().zip(&as_) {
        match (x, y) {
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-9, "S: run {x}, analyze {y}"),
            _ => assert_eq!(x, y),
        }
    }
    // Caging on set-Voronoi cells, on every analysed frame (--caging-every 1): the frames from
    // t = 1 period to the end, 2 × 6 + 1 = 13.
    let caging = &a["caging"];
    assert_eq!(caging["frames"], 13);
    let shares: Vec<f64> = a["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["caged_share"].as_f64())
        .collect();
    assert_eq!(shares.len(), 13);
    let (phi, frame) = (
        caging["phi_caged"].as_f64().unwrap(),
        caging["phi_caged_frame"].as_f64().unwrap(),
    );
    let max = shares.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(
        frame, max,
        "the frame-wise φcaged is the largest frame share"
    );
    assert!(
        (0.0..=frame).contains(&phi),
        "a phase mean {phi} ≤ the largest frame {frame}"
    );
    // Thresholds at the ends: every rod has a packing fraction in (0, 1), so all are caged at
    // Tcaged = 10⁻⁶ (the allowed range is open at 0) and none at Tcaged = 0.999.
    for (threshold, want) in [("0.000001", 1.0), ("0.999", 0.0)] {
        let at = dir.path().join(format!("t{threshold}.json"));
        crate::succeed(granclust().args([
            "analyze",
            dump.to_str().unwrap(),
            "--amplitude-mm",
            "4",
            "--phase-pi",
            "0.5",
            "--frames-per-period",
            "6",
            "--transient-periods",
            "1",
            "--caging-every",
            "2",
            "--caged-threshold",
            threshold,
            "--out",
            at.to_str().unwrap(),
        ]));
        let c = &read(&at)["caging"];
        assert_eq!(c["phi_caged"].as_f64().unwrap(), want, "Tcaged {threshold}");
        // Periods 1 and 3 of the analysed ones (0 and 2 counted from the transient's end).
        assert_eq!(
            c["frames"], 7,
            "caging every 2nd period: frames 6 … 11 and 18"
        );
    }
    refused(
        &[
            "analyze",
            dump.to_str().unwrap(),
            "--amplitude-mm",
            "4",
            "--phase-pi",
            "0.5",
            "--frames-per-period",
            "6",
            "--surface-spacing",
            "1.5",
        ],
        &["--surface-spacing 1.5", "0 < f ≤ 1", "use 0.5"],
    );
}

/// A rod run written as the rod tracks of ANP-Granular/ParticleTracking (its CSV form: an unnamed
/// index column, the tips x1 … z2, other columns, `frame`, `particle`, blank lines between rows),
/// in mm about another origin, and read back with `analyze --format rod-tracks` gives the
/// criteria of the run's own dump: KS, the nematic profile and caging, to round-off.
#[test]
fn rod_tracks_csv_round_trips_to_the_criteria_of_the_dump() {
    let dir = tempfile::tempdir().unwrap();
    let dump = rods_of_four_dump(dir.path(), 120);
    let frames: Vec<_> = granclust_analysis::dump::open(dump.to_str().unwrap())
        .unwrap()
        .map(|f| f.unwrap())
        .collect();
    let steps_per_frame = frames[1].timestep - frames[0].timestep;
    // ℓ = 4, d = 1 mm: the tips are the axis ends ± r, 2 mm from the centre.
    let (tip, origin) = (2.0, glam::DVec3::new(10.0, 20.0, 30.0));
    let mut csv = String::from(",x1,y1,z1,x2,y2,z2,x,y,z,l,seen_gp3,frame,particle\r\n\r\n");
    let mut row = 0;
    for d in &frames {
        let q = d.orientation.as_ref().unwrap();
        for i in 0..d.len() {
            let u = glam::DQuat::from_xyzw(q[1][i], q[2][i], q[3][i], q[0][i]).normalize()
                * glam::DVec3::Z;
            let c = glam::DVec3::new(d.x[i], d.y[i], d.z[i]) * 1e3 + origin;
            let (a, b) = (c - tip * u, c + tip * u);
            csv.push_str(&format!(
                "{row},{},{},{},{},{},{},{},{},{},{},1,{},{}\r\n\r\n",
                a.x,
                a.y,
                a.z,
                b.x,
                b.y,
                b.z,
                c.x,
                c.y,
                c.z,
                2.0 * tip,
                d.timestep / steps_per_frame,
                d.id[i] - 1
            ));
            row += 1;
        }
    }
    let tracks = dir.path().join("rods_df.csv");
    std::fs::write(&tracks, csv).unwrap();
    let analyse = |args: &[&str], out: &str| -> serde_json::Value {
        let out = dir.path().join(out);
        let mut all: Vec<&str> = args.to_vec();
        all.extend([
            "--amplitude-mm",
            "4",
            "--phase-pi",
            "1",
            "--frames-per-period",
            "4",
            "--transient-periods",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        crate::succeed(granclust().args(&all));
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
    };
    let a = analyse(&["analyze", dump.to_str().unwrap()], "d.json");
    let b = analyse(
        &[
            "analyze",
            tracks.to_str().unwrap(),
            "--format",
            "rod-tracks",
            "--rod-diameter-mm",
            "1",
            "--frame-rate-hz",
            "60",
            "--length-unit-m",
            "0.001",
            "--track-origin",
            "10",
            "20",
            "30",
        ],
        "t.json",
    );
    assert_eq!(a["rods"], 120);
    assert_eq!(a["rods"], b["rods"]);
    assert_eq!(a["frames"].as_array().unwrap().len(), 5);
    assert_eq!(
        a["frames"].as_array().unwrap().len(),
        b["frames"].as_array().unwrap().len()
    );
    same_rod_criteria(&a, &b, "tracks");
    close(&a["nematic_order_mean"], &b["nematic_order_mean"], "S mean");
    assert_eq!(
        a["nematic_profile"]["rods_per_frame"],
        b["nematic_profile"]["rods_per_frame"]
    );
    // A frame with a rod missing is refused, naming the frame and the counts.
    let partial = dir.path().join("partial.csv");
    let text = std::fs::read_to_string(&tracks).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.remove(2); // the first rod of frame 0
    std::fs::write(&partial, lines.join("\n")).unwrap();
    refused(
        &[
            "analyze",
            partial.to_str().unwrap(),
            "--format",
            "rod-tracks",
            "--rod-diameter-mm",
            "1",
            "--frame-rate-hz",
            "60",
            "--amplitude-mm",
            "4",
            "--phase-pi",
            "1",
            "--frames-per-period",
            "4",
        ],
        &[
            "frame 1 has 120 complete rods, frame 0 has 119",
            "needs every rod in every frame",
        ],
    );
    refused(
        &[
            "analyze",
            tracks.to_str().unwrap(),
            "--format",
            "rod-tracks",
            "--frame-rate-hz",
            "60",
            "--amplitude-mm",
            "4",
            "--phase-pi",
            "1",
            "--frames-per-period",
            "4",
        ],
        &["--rod-diameter-mm"],
    );
}

/// A rod run written as a LIGGGHTS `fix multisphere` dump (each rod a chain of 9 equal spheres
/// on its axis with `id_multisphere`, the spheres' velocities those of a rigid body spinning at
/// ω = (40, −25, 60) rad/s, the atoms in reverse order) gives the criteria of the run's own dump:
/// KS, the nematic profile, caging and the translational energy, to round-off.
#[test]
fn a_multisphere_dump_of_rod_chains_gives_the_criteria_of_the_rods() {
    let dir = tempfile::tempdir().unwrap();
    let dump = rods_of_four_dump(dir.path(), 100);
    let (r, half, spheres) = (0.5e-3, 1.5e-3, 9);
    let omega = glam::DVec3::new(40.0, -25.0, 60.0);
    let mut text = String::new();
    for item in granclust_analysis::dump::open(dump.to_str().unwrap()).unwrap() {
        let d = item.unwrap();
        let q = d.orientation.as_ref().unwrap();
        let v = d.velocity.as_ref().unwrap();
        text.push_str(&format!(
            "ITEM: TIMESTEP\n{}\nITEM: TIME\n{:e}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n",
            d.timestep,
            d.time.unwrap(),
            d.len() * spheres
        ));
        for [lo, hi] in d.box_bounds {
            text.push_str(&format!("{lo:e} {hi:e}\n"));
        }
        text.push_str("ITEM: ATOMS id type id_multisphere x y z vx vy vz radius\n");
        for i in (0..d.len()).rev() {
            let u = glam::DQuat::from_xyzw(q[1][i], q[2][i], q[3][i], q[0][i]).normalize()
                * glam::DVec3::Z;
            let c = glam::DVec3::new(d.x[i], d.y[i], d.z[i]);
            let vc = glam::DVec3::new(v[0][i], v[1][i], v[2][i]);
            for k in (0..spheres).rev() {
                let s = -half + 2.0 * half * k as f64 / (spheres - 1) as f64;
                let (p, w) = (c + s * u, vc + omega.cross(s * u));
                text.push_str(&format!(
                    "{} 1 {} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {r:e}\n",
                    d.id[i] as usize * spheres + k,
                    d.id[i],
                    p.x,
                    p.y,
                    p.z,
                    w.x,
                    w.y,
                    w.z
                ));
            }
        }
    }
    let ms = dir.path().join("ms.dump");
    std::fs::write(&ms, text).unwrap();
    let analyse = |file: &std::path::Path, out: &str| -> serde_json::Value {
        let out = dir.path().join(out);
        crate::succeed(granclust().args([
            "analyze",
            file.to_str().unwrap(),
            "--amplitude-mm",
            "4",
            "--phase-pi",
            "1",
            "--frames-per-period",
            "4",
            "--transient-periods",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]));
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
    };
    let (a, b) = (analyse(&dump, "d.json"), analyse(&ms, "m.json"));
    assert_eq!(b["rods"], 100);
    same_rod_criteria(&a, &b, "multisphere");
    let (fa, fb) = (
        a["frames"].as_array().unwrap(),
        b["frames"].as_array().unwrap(),
    );
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(fb) {
        close(
            &x["translational_energy"],
            &y["translational_energy"],
            "energy",
        );
    }
}

/// A run of 2 periods (1 transient) of `rods` rods of ℓ = 4 at A = 4 mm, θ = π, 4 frames a
/// period, dumped at every frame into `dir`.
fn rods_of_four_dump(dir: &std::path::Path, rods: usize) -> std::path::PathBuf {
    let dump = dir.join("r.dump");
    let rods = rods.to_string();
    crate::succeed(granclust().args([
        "simulate",
        "--shape",
        "spherocylinder",
        "--aspect-ratio",
        "4",
        "--rods",
        &rods,
        "--amplitude-mm",
        "4",
        "--periods",
        "2",
        "--transient",
        "1",
        "--frames-per-period",
        "4",
        "--dump-every",
        "1",
        "--quiet",
        "--dump",
        dump.to_str().unwrap(),
    ]));
    dump
}

/// `x` and `y` equal to 10⁻⁹ relative (10⁻¹² absolute near 0).
fn close(x: &serde_json::Value, y: &serde_json::Value, what: &str) {
    let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
    assert!(
        (x - y).abs() < 1e-9 * x.abs().max(1e-3),
        "{what}: {x} against {y}"
    );
}

/// Two analyses of the same rods (`analyze --out`) give the same shape, KS, caging and nematic
/// order; `other` names the second source in failures.
fn same_rod_criteria(a: &serde_json::Value, b: &serde_json::Value, other: &str) {
    close(
        &a["shape"]["aspect_ratio"],
        &b["shape"]["aspect_ratio"],
        &format!("ℓ, {other}"),
    );
    for key in ["delta_min", "delta_min_fixed", "delta_min_frame"] {
        close(&a["ks"][key], &b["ks"][key], &format!("{key}, {other}"));
    }
    for key in ["phi_caged", "phi_caged_frame"] {
        close(
            &a["caging"][key],
            &b["caging"][key],
            &format!("{key}, {other}"),
        );
    }
    close(
        &a["nematic_profile"]["s_densest"],
        &b["nematic_profile"]["s_densest"],
        &format!("S, {other}"),
    );
}

/// A grid with `[physics] shape` runs rods in a sweep: the point record carries the rods'
/// criteria and figures, and the dataset CSV an `aspect_ratio` column; an explore spec takes the
/// key too, and a bad ℓ or a rod too long for the cell is refused at plan time with exit 2.
#[test]
fn a_rod_grid_sweeps_rods_into_a_dataset_with_its_aspect_ratio() {
    let dir = tempfile::tempdir().unwrap();
    let grid = |l: &str, n: &str| {
        format!(
            "name = \"rods\"\n[axes]\nn_particles = [{n}]\namplitude_mm = [3.0]\nphase_shift_pi = [1.0]\n\
             [protocol]\nperiods = 3\ntransient = 1\nframes_per_period = 6\ncaging_every = 1\n\
             [physics]\nshape = {{ kind = \"spherocylinder\", aspect_ratio = {l} }}\n"
        )
    };
    let path = dir.path().join("rods.toml");
    std::fs::write(&path, grid("5.0", "1834")).unwrap();
    let sweep = dir.path().join("sweep");
    let g = path.to_str().unwrap();
    let s = sweep.to_str().unwrap();
    crate::succeed(granclust().args(["sweep", "plan", "--grid", g, "--dir", s]));
    crate::succeed(granclust().args([
        "sweep",
        "run",
        "--dir",
        s,
        "--jobs",
        "1",
        "--threads",
        "1",
        "--no-progress",
    ]));
    let point: serde_json::Value =
        serde_json::from_slice(&std::fs::read(sweep.join("points/00000.json")).unwrap()).unwrap();
    let record = &point["record"];
    assert_eq!(record["config"]["shape"]["aspect_ratio"], 5.0);
    // 1834 beads' fill fraction in rods of ℓ = 5: 262 rods (granclust_rods::config::rods_at_bead_fill).
    assert_eq!(record["rods"]["n_rods"], 262);
    assert!(
        record["delta_min"].is_f64() && record["phi_caged"].is_f64(),
        "{record}"
    );
    // 2 analysed periods, caging on both, at phases 0 and 6 of 6 frames a period (stride 6).
    assert_eq!(record["caged_fraction"].as_array().unwrap().len(), 1);
    assert_eq!(record["series"].as_array().unwrap().len(), 2);
    let csv = dir.path().join("rods.csv");
    crate::succeed(granclust().args([
        "sweep",
        "collect",
        "--dir",
        s,
        "--out",
        csv.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().ends_with(",aspect_ratio"), "{text}");
    assert!(lines.next().unwrap().ends_with(",5.0"), "{text}");

    let other = dir.path().join("other");
    let plan_refused = |l: &str, wanted: &[&str]| {
        std::fs::write(&path, grid(l, "1834")).unwrap();
        refused(
            &[
                "sweep",
                "plan",
                "--grid",
                g,
                "--dir",
                other.to_str().unwrap(),
            ],
            wanted,
        );
    };
    plan_refused("0.5", &["shape.aspect_ratio = 0.5", "[1, 50]"]);
    plan_refused("20.0", &["physics.shape (rods of ℓ = 20", "ℓ ≤ 15"]);
    let spec = dir.path().join("explore.toml");
    std::fs::write(
        &spec,
        "name = \"rods\"\ncriteria = [\"ks\", \"caging\"]\n[axes]\nn_particles = { min = 1834, max = 3738 }\n\
         amplitude_mm = 3.0\nphase_shift_pi = 1.0\n[protocol]\nperiods = 3\ntransient = 1\nframes_per_period = 6\n\
         [physics]\nshape = { kind = \"spherocylinder\", aspect_ratio = 40.0 }\n[explore]\nbudget = 2\ninitial = 2\nbatch = 1\n",
    )
    .unwrap();
    refused(
        &[
            "explore",
            "--spec",
            spec.to_str().unwrap(),
            "--dir",
            other.to_str().unwrap(),
        ],
        &["physics.shape (rods of ℓ = 40"],
    );
}
