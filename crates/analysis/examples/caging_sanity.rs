//! Caging sanity of `reference/README.md` with seeded hard spheres (1 mm, random
//! sequential insertion): N = 5643 uniform in the cell at rest, and 60 % of them in the slab
//! |x| < 4 mm with the rest uniform outside it. Prints the caged fractions (Tcaged = 0.285).

#[path = "hard_spheres.rs"]
mod hard_spheres;

use granclust_analysis::{Walls, caged_fraction, voronoi_volumes};

fn main() {
    let walls = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
    for seed in [1, 2, 3] {
        let gas = hard_spheres::insert(5643, walls, 1e-3, seed);
        let f = gas.frame(0.0, walls);
        let c = caged_fraction(&f, &voronoi_volumes(&f).unwrap(), 0.285);
        // Slab: 3386 centres in |x| < 4 mm (insertion keeps centres d/2 inside its walls), 2257
        // in the rest. The three sets are inserted apart: beads of different sets may overlap
        // near |x| = 4 mm.
        let slab_walls = Walls {
            x_lo: -0.0045,
            x_hi: 0.0045,
            ..walls
        };
        let slab = hard_spheres::insert(3386, slab_walls, 1e-3, 100 + seed);
        let left = hard_spheres::insert(
            1128,
            Walls {
                x_hi: -0.004,
                ..walls
            },
            1e-3,
            200 + seed,
        );
        let right = hard_spheres::insert(
            1129,
            Walls {
                x_lo: 0.004,
                ..walls
            },
            1e-3,
            300 + seed,
        );
        let mut all = slab;
        for o in [left, right] {
            all.x.extend(o.x);
            all.y.extend(o.y);
            all.z.extend(o.z);
            all.r.extend(o.r);
        }
        let f = all.frame(0.0, walls);
        let v = voronoi_volumes(&f).unwrap();
        let caged_all = caged_fraction(&f, &v, 0.285);
        let slab_caged = (0..3386)
            .filter(|&i| granclust_analysis::is_caged(5e-4, v[i], 0.285))
            .count();
        println!(
            "seed {seed}: uniform gas caged {:.4} %; slab case caged {:.3} % of all, {:.3} % of the slab's beads",
            100.0 * c,
            100.0 * caged_all,
            100.0 * slab_caged as f64 / 3386.0
        );
    }
}
