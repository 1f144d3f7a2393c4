//! Shared helpers: reference paths, random frames, owned frame buffers.

use granclust_analysis::{Frame, Walls};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A file of `reference/`, relative to this crate (the repository's own `reference/`, with provenance in its README).
pub fn reference(path: &str) -> String {
    format!("{}/../../reference/{path}", env!("CARGO_MANIFEST_DIR"))
}

/// Owned arrays of a frame.
#[derive(Clone, Debug)]
pub struct Beads {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub r: Vec<f64>,
}

impl Beads {
    pub fn frame(&self, time: f64, walls: Walls) -> Frame<'_> {
        Frame {
            time,
            x: &self.x,
            y: &self.y,
            z: &self.z,
            radius: &self.r,
            walls,
        }
    }
}

/// The VIP-Gran cell at rest (m).
pub const CELL: [f64; 3] = granclust_cell::CELL_M;
/// Bead radius (m).
pub const RADIUS: f64 = 5e-4;

pub fn rest_walls() -> Walls {
    Walls::piston_law(0.0, CELL, 0.0, 15.0, 0.0)
}

/// `n` centres uniform in the walls (overlaps allowed), radius [`RADIUS`].
pub fn uniform_beads(n: usize, walls: Walls, seed: u64) -> Beads {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut draw = |lo: f64, hi: f64| {
        (0..n)
            .map(|_| rng.random_range(lo..hi))
            .collect::<Vec<f64>>()
    };
    let x = draw(walls.x_lo, walls.x_hi);
    let y = draw(walls.y_lo, walls.y_hi);
    let z = draw(walls.z_lo, walls.z_hi);
    Beads {
        x,
        y,
        z,
        r: vec![RADIUS; n],
    }
}
