//! Bounded Voronoi volumes against voro++ (`reference/voronoi/voronoi_ref.csv`, pyvoro-rimoli
//! 1.4.1), and the volume sum on random frames.

use granclust_analysis::{
    AnalysisError, Frame, VOLUME_SUM_TOLERANCE, Walls, volume_sum_error, voronoi_volumes,
    voronoi_volumes_meshless,
};

use crate::common::{rest_walls, uniform_beads};

/// Per-cell tolerance: voro++ changes the last bits with its block size, so compare relatively.
const PER_CELL_TOL: f64 = 1e-12;

#[test]
fn voronoi_volumes_match_voropp_per_cell() {
    let text = std::fs::read_to_string(crate::common::reference("voronoi/voronoi_ref.csv"))
        .expect("voronoi_ref.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cx, cy, cz, cv) = (col("x"), col("y"), col("z"), col("volume_voropp"));
    let (mut x, mut y, mut z, mut want) = (vec![], vec![], vec![], vec![]);
    for line in lines.filter(|l| !l.is_empty()) {
        let f: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        x.push(f[cx]);
        y.push(f[cy]);
        z.push(f[cz]);
        want.push(f[cv]);
    }
    assert_eq!(x.len(), 200);
    // The reference is in mm: walls ±20 × ±15 × ±15 mm; radius irrelevant for volumes.
    let r = vec![0.5; x.len()];
    let walls = Walls {
        x_lo: -20.0,
        x_hi: 20.0,
        y_lo: -15.0,
        y_hi: 15.0,
        z_lo: -15.0,
        z_hi: 15.0,
    };
    let frame = Frame {
        time: 0.0,
        x: &x,
        y: &y,
        z: &z,
        radius: &r,
        walls,
    };
    for (name, got) in [
        ("clipped", voronoi_volumes(&frame).unwrap()),
        ("meshless", voronoi_volumes_meshless(&frame).unwrap()),
    ] {
        let mut worst = 0.0_f64;
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            let rel = ((g - w) / w).abs();
            worst = worst.max(rel);
            assert!(
                rel <= PER_CELL_TOL,
                "{name}, cell {i}: {g} mm³ vs voro++ {w} mm³ (rel {rel:e})"
            );
        }
        let sum: f64 = got.iter().sum();
        assert!(
            ((sum - 36000.0) / 36000.0).abs() <= VOLUME_SUM_TOLERANCE,
            "{name}: sum {sum}"
        );
        eprintln!("voro++ reference, {name}: worst relative difference per cell {worst:e}");
    }
}

#[test]
fn voronoi_cells_fill_the_walls_on_random_frames() {
    for (seed, n) in [(1, 1834), (2, 5643)] {
        let walls = Walls {
            x_lo: -0.017,
            x_hi: 0.023,
            ..rest_walls()
        };
        let beads = uniform_beads(n, walls, seed);
        let frame = beads.frame(0.0, walls);
        let v = voronoi_volumes(&frame).unwrap();
        let err = volume_sum_error(&frame, &v);
        assert!(
            err <= VOLUME_SUM_TOLERANCE,
            "N = {n}: relative error of the sum {err:e}"
        );
        assert!(v.iter().all(|&c| c > 0.0));
        // Two independent implementations agree cell by cell.
        let m = voronoi_volumes_meshless(&frame).unwrap();
        let worst = v
            .iter()
            .zip(&m)
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= PER_CELL_TOL,
            "N = {n}: clipped vs meshless {worst:e}"
        );
        eprintln!("N = {n}: clipped vs meshless, worst relative difference per cell {worst:e}");
    }
}

#[test]
fn bead_outside_the_walls_is_refused_before_the_tessellation() {
    let walls = rest_walls();
    let mut beads = uniform_beads(100, walls, 3);
    beads.x[42] = walls.x_hi + 1e-6;
    let err = voronoi_volumes(&beads.frame(0.0, walls))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bead 42") && err.contains("outside the walls"),
        "{err}"
    );
}

#[test]
fn degenerate_frames_are_errors_not_panics() {
    // Coincident centres: both backends refuse the frame.
    let walls = rest_walls();
    let mut twins = uniform_beads(50, walls, 5);
    (twins.x[1], twins.y[1], twins.z[1]) = (twins.x[0], twins.y[0], twins.z[0]);
    let f = twins.frame(0.0, walls);
    assert!(matches!(
        voronoi_volumes(&f),
        Err(AnalysisError::VoronoiVolumeSum { .. })
    ));
    assert!(matches!(
        voronoi_volumes_meshless(&f),
        Err(AnalysisError::VoronoiFailed { .. })
    ));
    // A cubic lattice with points exactly on the walls: meshless_voronoi 0.7.2 asserts
    // ("Degenerate 3-plane intersection"), which becomes an error; the clipping backend gives
    // the exact cells (1, halved on a face, quartered on an edge, an eighth in a corner).
    let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
    for i in 0..=3 {
        for j in 0..=3 {
            for k in 0..=3 {
                x.push(f64::from(i));
                y.push(f64::from(j));
                z.push(f64::from(k));
            }
        }
    }
    let r = vec![0.1; x.len()];
    let walls = Walls {
        x_lo: 0.0,
        x_hi: 3.0,
        y_lo: 0.0,
        y_hi: 3.0,
        z_lo: 0.0,
        z_hi: 3.0,
    };
    let frame = Frame {
        time: 0.0,
        x: &x,
        y: &y,
        z: &z,
        radius: &r,
        walls,
    };
    match voronoi_volumes_meshless(&frame) {
        Ok(v) => assert!(volume_sum_error(&frame, &v) <= VOLUME_SUM_TOLERANCE),
        Err(e) => assert!(matches!(e, AnalysisError::VoronoiFailed { .. }), "{e}"),
    }
    let v = voronoi_volumes(&frame).unwrap();
    for i in 0..v.len() {
        let on_walls = [x[i], y[i], z[i]]
            .iter()
            .filter(|&&c| c == 0.0 || c == 3.0)
            .count();
        let want = 1.0 / f64::from(1u32 << on_walls);
        assert!((v[i] - want).abs() < 1e-14, "point {i}: {} vs {want}", v[i]);
    }
}
