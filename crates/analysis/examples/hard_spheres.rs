//! Seeded hard-sphere frames for benchmarks: random sequential insertion of non-overlapping
//! beads (a cell grid of side `d` makes each try O(1)). Shared by `benches/` and `examples/`.
#![allow(dead_code)]

use granclust_analysis::{Frame, Walls};

/// Owned bead arrays.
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

/// splitmix64: a seeded stream of uniform f64 in [0, 1).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` beads of diameter `d` (m), centres at least `d/2` from every wall and `d` apart.
pub fn insert(n: usize, w: Walls, d: f64, seed: u64) -> Beads {
    let mut rng = SplitMix(seed);
    let lo = [w.x_lo + d / 2.0, w.y_lo + d / 2.0, w.z_lo + d / 2.0];
    let hi = [w.x_hi - d / 2.0, w.y_hi - d / 2.0, w.z_hi - d / 2.0];
    let dims: Vec<usize> = (0..3)
        .map(|a| ((hi[a] - lo[a]) / d).ceil() as usize + 1)
        .collect();
    let mut grid: Vec<Vec<usize>> = vec![vec![]; dims[0] * dims[1] * dims[2]];
    let (mut x, mut y, mut z): (Vec<f64>, Vec<f64>, Vec<f64>) = (vec![], vec![], vec![]);
    let cell = |p: [f64; 3]| -> [usize; 3] { [0, 1, 2].map(|a| ((p[a] - lo[a]) / d) as usize) };
    while x.len() < n {
        let p = [0, 1, 2].map(|a| lo[a] + rng.next() * (hi[a] - lo[a]));
        let c = cell(p);
        let mut free = true;
        'scan: for i in c[0].saturating_sub(1)..(c[0] + 2).min(dims[0]) {
            for j in c[1].saturating_sub(1)..(c[1] + 2).min(dims[1]) {
                for k in c[2].saturating_sub(1)..(c[2] + 2).min(dims[2]) {
                    for &q in &grid[(i * dims[1] + j) * dims[2] + k] {
                        let d2 =
                            (x[q] - p[0]).powi(2) + (y[q] - p[1]).powi(2) + (z[q] - p[2]).powi(2);
                        if d2 < d * d {
                            free = false;
                            break 'scan;
                        }
                    }
                }
            }
        }
        if free {
            grid[(c[0] * dims[1] + c[1]) * dims[2] + c[2]].push(x.len());
            x.push(p[0]);
            y.push(p[1]);
            z.push(p[2]);
        }
    }
    Beads {
        x,
        y,
        z,
        r: vec![d / 2.0; n],
    }
}

#[allow(dead_code)]
fn main() {}
