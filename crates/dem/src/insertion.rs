//! Random non-overlapping insertion (random sequential addition) of N beads in the
//! cell at t = 0, and random initial velocities; everything from one seeded
//! Xoshiro256++ stream, so a seed gives the same packing on any machine.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::config::{SimConfig, piston_positions};
use crate::error::ConfigError;
use crate::neighbours::CellGrid;

/// Random trials allowed per bead before insertion gives up.
pub const TRIALS_PER_PARTICLE: u64 = 2000;

/// Initial state from insertion: positions and velocities (SoA, m and m/s).
#[derive(Debug, Clone)]
pub struct InitialState {
    /// Positions (m).
    pub pos: [Vec<f64>; 3],
    /// Velocities (m/s).
    pub vel: [Vec<f64>; 3],
}

/// Places `n_particles` beads uniformly at random in the cell at rest (t = 0), at
/// least one radius from every wall, no two closer than d; velocity components
/// uniform in ±`initial_speed`.
pub fn insert(c: &SimConfig) -> Result<InitialState, ConfigError> {
    let n = c.n_particles;
    let d = c.material.diameter;
    let r = 0.5 * d;
    let (xl, xr) = piston_positions(c, 0.0);
    let lo = [xl + r, -0.5 * c.cell.ly + r, -0.5 * c.cell.lz + r];
    let hi = [xr - r, 0.5 * c.cell.ly - r, 0.5 * c.cell.lz - r];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(c.seed);
    let mut grid = CellGrid::new(lo, hi, d);
    let mut pos: [Vec<f64>; 3] = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    let max_trials = TRIALS_PER_PARTICLE * n as u64;
    let mut trials = 0u64;
    // Re-bin every `rebin` insertions; beads placed since the last binning are checked directly.
    let rebin = 64usize;
    let mut binned = 0usize;
    let d2 = d * d;
    while pos[0].len() < n {
        if trials >= max_trials {
            return Err(ConfigError::InsertionFailed {
                placed: pos[0].len(),
                n,
                attempts: trials,
            });
        }
        trials += 1;
        let p = [
            rng.random_range(lo[0]..hi[0]),
            rng.random_range(lo[1]..hi[1]),
            rng.random_range(lo[2]..hi[2]),
        ];
        let mut ok = true;
        grid.for_each_near(p, |j| {
            let j = j as usize;
            if j < binned {
                let (dx, dy, dz) = (pos[0][j] - p[0], pos[1][j] - p[1], pos[2][j] - p[2]);
                if dx * dx + dy * dy + dz * dz < d2 {
                    ok = false;
                }
            }
        });
        if ok {
            for j in binned..pos[0].len() {
                let (dx, dy, dz) = (pos[0][j] - p[0], pos[1][j] - p[1], pos[2][j] - p[2]);
                if dx * dx + dy * dy + dz * dz < d2 {
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            for a in 0..3 {
                pos[a].push(p[a]);
            }
            if pos[0].len() - binned >= rebin {
                grid.bin(&pos[0], &pos[1], &pos[2]);
                binned = pos[0].len();
            }
        }
    }
    let v0 = c.initial_speed;
    let mut vel: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    if v0 > 0.0 {
        for i in 0..n {
            for v in vel.iter_mut() {
                v[i] = rng.random_range(-v0..v0);
            }
        }
    }
    Ok(InitialState { pos, vel })
}
