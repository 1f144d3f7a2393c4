//! Caging on an FCC lattice whose interior Voronoi cells are known exactly: rhombic dodecahedra
//! of volume a³/4 (4 points per conventional cube a³).
//!
//! The lattice, shifted by a/4, fills the box [0, n a]³ with every point a/4 or more from the
//! walls (meshless_voronoi refuses generators exactly on a wall, see `voronoi.rs`). A point whose
//! coordinates all lie in [3a/4, (n − 3/4) a] has its 12 nearest neighbours present and its
//! dodecahedron (reaching ±a/2 along the axes) inside the box, so its cell is exactly a³/4. The
//! cells of the outer layer are not: those beads get a small radius so that the caged fraction is
//! known exactly — (interior beads) / N.

use std::f64::consts::PI;

use granclust_analysis::{Walls, caged_fraction, local_packing_fractions, voronoi_volumes};

use crate::common::Beads;

/// Local packing fraction of an interior bead: (4/3 π r³) / (a³/4).
const INTERIOR_PHI: f64 = 0.4;
/// `Tcaged` of SPEC §2.
const T_CAGED: f64 = 0.285;

#[test]
fn fcc_interior_cells_are_a_cubed_over_four_and_the_caged_fraction_is_known() {
    let n = 5;
    let a = 1.2e-3;
    let r_interior = (INTERIOR_PHI * a * a * a / 4.0 / (4.0 / 3.0 * PI)).cbrt();
    let basis = [
        [0.0, 0.0, 0.0],
        [0.0, 0.5, 0.5],
        [0.5, 0.0, 0.5],
        [0.5, 0.5, 0.0],
    ];
    let side = n as f64 * a;
    let (mut x, mut y, mut z, mut r, mut interior) = (vec![], vec![], vec![], vec![], vec![]);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for b in &basis {
                    let p = [i, j, k].map(|c| c as f64);
                    let c = [0, 1, 2].map(|d| (p[d] + b[d] + 0.25) * a);
                    let inside = c.iter().all(|&v| v > 0.5 * a && v < side - 0.5 * a);
                    x.push(c[0]);
                    y.push(c[1]);
                    z.push(c[2]);
                    r.push(if inside { r_interior } else { 0.5 * r_interior });
                    interior.push(inside);
                }
            }
        }
    }
    let beads = Beads { x, y, z, r };
    let walls = Walls {
        x_lo: 0.0,
        x_hi: side,
        y_lo: 0.0,
        y_hi: side,
        z_lo: 0.0,
        z_hi: side,
    };
    let frame = beads.frame(0.0, walls);
    let v = voronoi_volumes(&frame).unwrap();
    let cell = a * a * a / 4.0;
    let inner = interior.iter().filter(|&&i| i).count();
    assert!(
        inner > 0 && inner < v.len(),
        "{inner} interior points of {}",
        v.len()
    );
    for (i, (&vol, &inside)) in v.iter().zip(&interior).enumerate() {
        if inside {
            assert!(
                ((vol - cell) / cell).abs() < 1e-12,
                "interior point {i}: {vol} vs a³/4 = {cell}"
            );
        }
    }
    let phi = local_packing_fractions(&frame, &v);
    for (p, &inside) in phi.iter().zip(&interior) {
        if inside {
            assert!((p - INTERIOR_PHI).abs() < 1e-12);
        } else {
            assert!(*p < T_CAGED, "outer bead with local packing fraction {p}");
        }
    }
    let caged = caged_fraction(&frame, &v, T_CAGED);
    assert_eq!(caged, inner as f64 / v.len() as f64);
    assert_eq!(caged_fraction(&frame, &v, INTERIOR_PHI + 1e-9), 0.0);
}

/// FCC points with conventional cube `a` filling [0, n a]³, points on the walls included.
fn fcc_on_walls(n: usize, a: f64, r: f64) -> Beads {
    let basis = [
        [0.0, 0.0, 0.0],
        [0.0, 0.5, 0.5],
        [0.5, 0.0, 0.5],
        [0.5, 0.5, 0.0],
    ];
    let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                for b in &basis {
                    let p = [i as f64 + b[0], j as f64 + b[1], k as f64 + b[2]];
                    if p.iter().all(|&c| c <= n as f64) {
                        x.push(p[0] * a);
                        y.push(p[1] * a);
                        z.push(p[2] * a);
                    }
                }
            }
        }
    }
    let len = x.len();
    Beads {
        x,
        y,
        z,
        r: vec![r; len],
    }
}

#[test]
fn fcc_with_walls_through_lattice_planes_has_every_cell_known() {
    // The walls x, y, z = 0 and n a are mirror planes of the lattice through lattice points:
    // a cell is a³/4 inside, halved on a wall, quartered on an edge, an eighth in a corner.
    // Interior local packing fraction 0.2: free; every cut cell (≥ 0.4) is caged.
    let n = 4;
    let r: f64 = 5e-4;
    let a = (4.0 * 4.0 / 3.0 * PI * r.powi(3) / 0.2).cbrt();
    let beads = fcc_on_walls(n, a, r);
    let side = n as f64 * a;
    let walls = Walls {
        x_lo: 0.0,
        x_hi: side,
        y_lo: 0.0,
        y_hi: side,
        z_lo: 0.0,
        z_hi: side,
    };
    let frame = beads.frame(0.0, walls);
    let v = voronoi_volumes(&frame).unwrap();
    let full = a * a * a / 4.0;
    let mut touching = 0;
    for i in 0..v.len() {
        let walls_hit = [beads.x[i], beads.y[i], beads.z[i]]
            .iter()
            .filter(|&&c| c == 0.0 || c == side)
            .count();
        let want = full / f64::from(1u32 << walls_hit);
        assert!(
            ((v[i] - want) / want).abs() < 1e-12,
            "point {i} on {walls_hit} walls: {} vs {want}",
            v[i]
        );
        touching += usize::from(walls_hit > 0);
    }
    let caged = caged_fraction(&frame, &v, T_CAGED);
    assert_eq!(caged, touching as f64 / v.len() as f64);
    assert!(touching > 0 && touching < v.len());
}
