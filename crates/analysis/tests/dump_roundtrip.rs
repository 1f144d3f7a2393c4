//! A dump written in `granclust simulate --dump` format and read back gives the same criteria,
//! bit for bit, as the frames fed directly (full-precision parsing).

use std::f64::consts::PI;
use std::fmt::Write;

use granclust_analysis::dump::DumpReader;
use granclust_analysis::{CriteriaAccumulator, CriteriaConfig, Frame, Walls};

use crate::common::{CELL, uniform_beads};

#[test]
fn dump_round_trip_gives_identical_criteria() {
    let (f, a, theta, dt) = (15.0, 0.003, 0.5 * PI, 1.0e-6);
    let phases = 4;
    // 1/(F·phases) = 1/60 s = 16666.67 steps: frame steps are rounded, so the times are not on
    // the phase grid exactly, as in a real run.
    let steps_per_frame = 1.0 / (f * phases as f64 * dt);
    let cfg = CriteriaConfig {
        phases,
        slices: 10,
        ..Default::default()
    };
    let mut direct = CriteriaAccumulator::new(cfg.clone()).unwrap();
    let mut text = String::new();
    for n in 0..2 * phases {
        let step = (n as f64 * steps_per_frame).round() as u64;
        let t = step as f64 * dt;
        let w = Walls::piston_law(t, CELL, a, f, theta);
        let beads = uniform_beads(300, w, n as u64);
        direct
            .add_frame(n / phases, n % phases, &beads.frame(t, w))
            .unwrap();
        write!(
            text,
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n{:?} {:?}\n{:?} {:?}\n{:?} {:?}\nITEM: ATOMS id type x y z vx vy vz radius\n",
            beads.x.len(), w.x_lo, w.x_hi, w.y_lo, w.y_hi, w.z_lo, w.z_hi
        )
        .unwrap();
        for i in 0..beads.x.len() {
            writeln!(
                text,
                "{} 1 {:?} {:?} {:?} 0 0 0 {:?}",
                i + 1,
                beads.x[i],
                beads.y[i],
                beads.z[i],
                beads.r[i]
            )
            .unwrap();
        }
    }
    let mut read = CriteriaAccumulator::new(cfg).unwrap();
    for (n, frame) in DumpReader::new(text.as_bytes(), "mem.dump").enumerate() {
        let d = frame.unwrap();
        let t = d.timestep as f64 * dt;
        let w = Walls::piston_law(t, CELL, a, f, theta);
        let radius = d.radius.as_ref().unwrap();
        let frame = Frame {
            time: t,
            x: &d.x,
            y: &d.y,
            z: &d.z,
            radius,
            walls: w,
        };
        read.add_frame(n / phases, n % phases, &frame).unwrap();
    }
    assert_eq!(direct.finish().unwrap(), read.finish().unwrap());
}
