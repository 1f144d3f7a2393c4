//! Packing profile: exact sphere–slab volumes, the uniform lattice (Dmax = 0) and all beads in
//! one slice (Dmax known exactly).

use std::f64::consts::PI;

use granclust_analysis::{
    Walls, kolmogorov_critical_value, ks_delta, packing_profile, sphere_slab_volume,
};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::common::{Beads, CELL, RADIUS, rest_walls};

#[test]
fn sphere_slab_volumes_sum_to_the_sphere_volume_at_random_offsets() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    for _ in 0..10_000 {
        let r = rng.random_range(1e-4..2e-3);
        let c = rng.random_range(-1e-3..1e-3);
        let width = rng.random_range(1e-4..3e-3);
        let start = c - r - rng.random_range(0.0..width);
        let (mut sum, mut lo) = (0.0, start);
        while lo < c + r {
            sum += sphere_slab_volume(c, r, lo, lo + width);
            lo += width;
        }
        let full = 4.0 / 3.0 * PI * r * r * r;
        assert!(
            ((sum - full) / full).abs() < 1e-12,
            "r {r} c {c} width {width}: {sum} vs {full}"
        );
    }
}

#[test]
fn profile_material_sums_to_the_bead_volume_for_beads_straddling_slices() {
    let walls = rest_walls();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let n = 500;
    let margin = RADIUS;
    let x: Vec<f64> = (0..n)
        .map(|_| rng.random_range(walls.x_lo + margin..walls.x_hi - margin))
        .collect();
    let beads = Beads {
        x,
        y: vec![0.0; n],
        z: vec![0.0; n],
        r: vec![RADIUS; n],
    };
    let f = beads.frame(0.0, walls);
    let k = 40;
    let p = packing_profile(&f, walls.x_lo, walls.x_hi, k);
    let slice_volume = walls.volume() / k as f64;
    let material: f64 = p.iter().map(|phi| phi * slice_volume).sum();
    let want = n as f64 * 4.0 / 3.0 * PI * RADIUS.powi(3);
    assert!(
        ((material - want) / want).abs() < 1e-12,
        "{material} vs {want}"
    );
}

/// Beads at the slice centres of a 1 mm lattice (one layer per slice), 1 mm beads.
fn lattice(walls: Walls, k: usize) -> Beads {
    let width = (walls.x_hi - walls.x_lo) / k as f64;
    let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
    for i in 0..k {
        for j in 0..30 {
            for l in 0..30 {
                x.push(walls.x_lo + (i as f64 + 0.5) * width);
                y.push(walls.y_lo + (j as f64 + 0.5) * 1e-3);
                z.push(walls.z_lo + (l as f64 + 0.5) * 1e-3);
            }
        }
    }
    let n = x.len();
    Beads {
        x,
        y,
        z,
        r: vec![RADIUS; n],
    }
}

#[test]
fn uniform_lattice_has_dmax_zero() {
    let walls = rest_walls();
    let beads = lattice(walls, 40);
    let p = packing_profile(&beads.frame(0.0, walls), walls.x_lo, walls.x_hi, 40);
    // Each slice holds 900 whole beads: φ = 900 (π/6 mm³) / (1 × 30 × 30 mm³) = π/6.
    for phi in &p {
        assert!((phi - PI / 6.0).abs() < 1e-12, "{phi}");
    }
    let r = ks_delta(&p, 0.05);
    assert!(r.d_max < 1e-14, "Dmax {}", r.d_max);
    assert!((r.threshold - kolmogorov_critical_value(0.05) / 40f64.sqrt()).abs() < 1e-15);
}

#[test]
fn lattice_shifted_by_a_fraction_of_a_slice_keeps_a_uniform_interior() {
    // A 1 mm lattice shifted by 0.3 mm inside a gap of 41 mm, 41 slices: every slice except the
    // two at the ends holds exactly one bead's worth of material, split between two beads.
    let walls = Walls {
        x_lo: -0.0205,
        x_hi: 0.0205,
        ..rest_walls()
    };
    let k = 41;
    let n = 40;
    let x: Vec<f64> = (0..n)
        .map(|i| walls.x_lo + 1e-3 * (i as f64 + 1.3))
        .collect();
    let beads = Beads {
        x,
        y: vec![0.0; n],
        z: vec![0.0; n],
        r: vec![RADIUS; n],
    };
    let p = packing_profile(&beads.frame(0.0, walls), walls.x_lo, walls.x_hi, k);
    let one = 4.0 / 3.0 * PI * RADIUS.powi(3) / (1e-3 * walls.cross_section());
    for phi in &p[1..k - 1] {
        assert!(((phi - one) / one).abs() < 1e-10, "{phi} vs {one}");
    }
}

#[test]
fn all_beads_in_one_slice_give_the_exact_dmax() {
    let walls = rest_walls();
    let k = 40;
    let j0 = 10;
    let width = CELL[0] / k as f64;
    let n = 200;
    let centre = walls.x_lo + (j0 as f64 + 0.5) * width;
    let beads = Beads {
        x: vec![centre; n],
        y: vec![0.0; n],
        z: vec![0.0; n],
        r: vec![1e-4; n],
    };
    let p = packing_profile(&beads.frame(0.0, walls), walls.x_lo, walls.x_hi, k);
    let r = ks_delta(&p, 0.05);
    // F = 0 below edge j0, 1 from edge j0 + 1: Dmax = max(j0/k, 1 − (j0 + 1)/k) = 0.725.
    let want = f64::max(j0 as f64 / k as f64, 1.0 - (j0 + 1) as f64 / k as f64);
    assert!((r.d_max - want).abs() < 1e-15, "{} vs {want}", r.d_max);
    assert_eq!(r.argmax_slice, j0);
    assert!(r.delta < 0.0);
}
