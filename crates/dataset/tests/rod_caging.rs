//! Set-Voronoi caging of rods (`granclust_dataset::rods::set_voronoi_packing`): at ℓ = 1 the
//! surface-sampled cells converge to the beads' Voronoi cells of the centres (the exact
//! set-Voronoi cells of equal balls); at ℓ = 3 rods on a lattice fill their lattice cells, and
//! the caged share of a shaken lattice with vacancies settles as the surface spacing shrinks.

use glam::DVec3;
use granclust_analysis::{Frame, Walls, voronoi_volumes};
use granclust_dataset::record::RunConfig;
use granclust_dataset::rods::{caged_share, rod_ends, set_voronoi_packing, setup};
use granclust_rods::RodWorld;

/// The rods of a fresh insertion: `n` rods of aspect ratio `l` in the VIP-Gran cell.
fn inserted(l: f64, n: usize) -> (Vec<(DVec3, DVec3)>, f64, [f64; 6]) {
    let cfg = RunConfig {
        n_particles: n,
        amplitude_mm: 2.5,
        phase_shift_pi: 1.0,
        seed: 20261224,
        ..RunConfig::default()
    };
    let world = RodWorld::new(setup(&cfg, 1, l, Some(n)).expect("a valid rod setup"))
        .expect("the rods insert");
    let walls = world.walls_at(world.time());
    (rod_ends(&world), world.setup().shape.radius, walls)
}

/// Equal balls: the set-Voronoi cell is the Voronoi cell of the centres, and the sampled cell
/// tends to it. The error is the sampling's: a surface point is at most ~h/2 from the surface
/// point nearest the bisector, so each face moves by O(h²/d) and the volume by O(h²).
#[test]
fn ball_cells_converge_to_the_voronoi_cells_of_the_centres() {
    let (ends, r, walls) = inserted(1.0, 600);
    let centres: Vec<DVec3> = ends.iter().map(|(a, _)| *a).collect();
    let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        centres.iter().map(|p| p.x).collect(),
        centres.iter().map(|p| p.y).collect(),
        centres.iter().map(|p| p.z).collect(),
    );
    let radius = vec![r; centres.len()];
    let exact = voronoi_volumes(&Frame {
        time: 0.0,
        x: &x,
        y: &y,
        z: &z,
        radius: &radius,
        walls: Walls::from_array(walls),
    })
    .expect("the centres' Voronoi cells");
    let ball = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let mut errors = Vec::new();
    for div in [1.0, 2.0, 4.0] {
        let phi = set_voronoi_packing(0.0, &ends, r, walls, r / div).expect("set-Voronoi cells");
        let worst = phi
            .iter()
            .zip(&exact)
            .map(|(p, v)| ((ball / p - v) / v).abs())
            .fold(0.0, f64::max);
        eprintln!("h = r/{div}: largest relative cell error {worst:.3e}");
        errors.push(worst);
    }
    assert!(
        errors[1] < errors[0] && errors[2] < errors[1],
        "the error shrinks with the spacing: {errors:?}"
    );
    assert!(
        errors[2] < 5e-3,
        "cells within 0.5 % at h = r/4: {errors:?}"
    );
}

/// Rods of ℓ = 3 standing along z on a square lattice of pitch `a` in x, y and `c` in z, the
/// walls half a pitch outside the outer rods; each rod moved by at most `shift` · d, tilted by
/// at most `tilt` rad and left out with probability `vacancy` (a fixed pseudo-random sequence).
fn lattice(shift: f64, tilt: f64, vacancy: f64) -> (Vec<(DVec3, DVec3)>, f64, [f64; 6], f64) {
    let (d, l) = (1e-3, 3.0);
    let (r, length) = (0.5 * d, (l - 1.0) * d);
    let (a, c, nx, nz) = (1.25 * d, 3.3 * d, 8, 3);
    let mut state = 20261224_u64;
    let mut unit = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut ends = Vec::new();
    for i in 0..nx {
        for j in 0..nx {
            for k in 0..nz {
                let centre = DVec3::new(
                    (i as f64 + 0.5) * a + shift * d * (2.0 * unit() - 1.0),
                    (j as f64 + 0.5) * a + shift * d * (2.0 * unit() - 1.0),
                    (k as f64 + 0.5) * c + shift * d * (2.0 * unit() - 1.0),
                );
                let (t, phi) = (tilt * unit(), std::f64::consts::TAU * unit());
                let u = DVec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos());
                if unit() >= vacancy {
                    ends.push((centre - 0.5 * length * u, centre + 0.5 * length * u));
                }
            }
        }
    }
    let walls = [0.0, nx as f64 * a, 0.0, nx as f64 * a, 0.0, nz as f64 * c];
    let rod = std::f64::consts::PI * r * r * (length + 4.0 / 3.0 * r);
    (ends, r, walls, rod / (a * a * c))
}

/// A perfect lattice of aligned rods: the exact set-Voronoi cell of every rod is its lattice
/// cell a × a × c (the bisector of two translated rods is their mid-plane, and the walls are
/// half a pitch out), so every rod's packing is V_rod / (a² c) = 0.4062; the sampled cells
/// approach it as the spacing shrinks.
#[test]
fn rods_on_a_lattice_fill_their_lattice_cells() {
    let (ends, r, walls, exact) = lattice(0.0, 0.0, 0.0);
    let mut errors = Vec::new();
    for div in [1.0, 2.0, 4.0] {
        let phi = set_voronoi_packing(0.0, &ends, r, walls, r / div).expect("set-Voronoi cells");
        let worst = phi
            .iter()
            .map(|p| ((p - exact) / exact).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "lattice, h = r/{div}: largest relative packing error {worst:.3e} (exact {exact:.4})"
        );
        errors.push(worst);
    }
    assert!(
        errors[2] < errors[0],
        "the error shrinks with the spacing: {errors:?}"
    );
    assert!(
        errors[2] < 5e-3,
        "packing within 0.5 % at h = r/4: {errors:?}"
    );
}

/// The same lattice shaken (shifts ≤ 0.05 d, tilts ≤ 0.03 rad, no overlaps) with 30 % of the
/// rods removed: rods beside a vacancy have larger cells, so some rods are caged and some not;
/// the caged share at spacing r/2 and r/4 agrees within one rod in a hundred.
#[test]
fn rod_caged_share_settles_as_the_spacing_shrinks() {
    let (ends, r, walls, _) = lattice(0.05, 0.03, 0.3);
    let mut shares = Vec::new();
    for div in [1.0, 2.0, 4.0] {
        let phi = set_voronoi_packing(0.0, &ends, r, walls, r / div).expect("set-Voronoi cells");
        let mean = phi.iter().sum::<f64>() / phi.len() as f64;
        let share = caged_share(&phi, 0.285);
        eprintln!(
            "{} rods, h = r/{div}: caged share {share:.4}, mean local packing {mean:.4}",
            ends.len()
        );
        shares.push(share);
    }
    assert!(
        (0.1..0.9).contains(&shares[2]),
        "the frame has caged and free rods: {shares:?}"
    );
    assert!(
        (shares[2] - shares[1]).abs() <= 0.01,
        "caged share at r/2 and r/4: {shares:?}"
    );
}

#[test]
fn a_spacing_out_of_range_is_refused_with_the_fix() {
    let (ends, r, walls) = inserted(2.0, 50);
    for h in [0.0, -1e-4, 2.0 * r, f64::NAN] {
        let e = set_voronoi_packing(0.0, &ends, r, walls, h).unwrap_err();
        assert!(e.contains("need 0 < spacing ≤ the rod radius"), "{e}");
    }
}

/// Rods of ℓ = 1 in a run take the beads' cells exactly (`rod_packing`): the caged share of a
/// frame is the beads' caged fraction of the same centres (SPEC §2), to the last bit.
#[test]
fn rods_of_aspect_ratio_one_give_the_beads_caged_fraction_exactly() {
    let (ends, r, walls) = inserted(1.0, 1500);
    let packing = granclust_dataset::rods::rod_packing(0.0, &ends, r, walls, r).unwrap();
    let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        ends.iter().map(|e| e.0.x).collect(),
        ends.iter().map(|e| e.0.y).collect(),
        ends.iter().map(|e| e.0.z).collect(),
    );
    let radii = vec![r; ends.len()];
    let frame = Frame {
        time: 0.0,
        x: &x,
        y: &y,
        z: &z,
        radius: &radii,
        walls: Walls::from_array(walls),
    };
    let volumes = voronoi_volumes(&frame).unwrap();
    for threshold in [0.1, 0.2, 0.285] {
        let beads = granclust_analysis::caged_fraction(&frame, &volumes, threshold);
        assert_eq!(
            caged_share(&packing, threshold),
            beads,
            "threshold {threshold}"
        );
    }
}
