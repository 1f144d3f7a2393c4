//! [`World`]: owns the whole state (structure of arrays) and advances it with velocity
//! Verlet, translation and rotation:
//!
//! 1. half kick + drift (parallel over beads): v½ = v + F δt/2m, ω½ = ω + T δt/2I, x += v½ δt;
//! 2. Verlet-list rebuild when a bead moved more than skin/2 since the last one;
//! 3. forces at t + δt from x(t+δt), v½, ω½ and the pistons' closed-form position and
//!    velocity (parallel over beads, full neighbour list), then the second half kick.
//!
//! **Determinism**: each bead sums its own forces, over its own neighbour row sorted by
//! id, then the six walls, in a fixed order; a pair force is always evaluated with the
//! lower id as body a, so F_ij = −F_ji bit for bit. Results are therefore bit-identical
//! for any thread count, any Verlet skin, any storage order (the engine renumbers its
//! arrays in cell order at each list build, see `World::pos3`) and any machine with
//! IEEE-754 f64 (no fused multiply-add is requested).

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::config::{SimSetup, piston_positions, piston_velocities};
use crate::contact::{ContactLaw, PairConstants};
use crate::error::{ConfigError, StepError};
use crate::insertion::insert;
use crate::neighbours::{CellGrid, VerletList, split_by};

/// Default largest overlap, as a fraction of d, before a step is declared unstable
/// (the run's own limit is [`crate::SimConfig::max_overlap_fraction`]).
pub const MAX_OVERLAP_FRACTION: f64 = crate::config::DEFAULT_MAX_OVERLAP_FRACTION;
/// Moment of inertia of a solid sphere, I = (2/5) m R².
pub const SPHERE_INERTIA_FACTOR: f64 = 0.4;
/// Blocks of beads per worker thread in the parallel loops. One block per thread keeps
/// each thread on the same part of the arrays at every step (its own cache), and it was
/// the fastest at N = 5643 on 2 cores (`cluster_profile`, THREADS=2, five interleaved
/// runs): 1.17× (clustered state) and 1.05× (gas) the throughput of 4 blocks per thread,
/// 1.01× and 1.04× that of 2.
const BLOCKS_PER_THREAD: usize = 1;

/// The storage is renumbered in cell order at every `RENUMBER_EVERY`-th list build. The
/// renumbering copies about 2 MB at N = 5643; doing it at one build in 16 instead of every
/// build measured 1.03× (gas) and 1.09× (clustered state) the throughput at 2 threads
/// (`cluster_profile`, five interleaved runs; 1 in 4: 1.03× and 1.06×).
const RENUMBER_EVERY: u64 = 16;

/// Names of the six walls, in the order of [`World::walls`].
pub const WALL_NAMES: [&str; 6] = [
    "left piston",
    "right piston",
    "wall y-",
    "wall y+",
    "wall z-",
    "wall z+",
];

/// The simulated cell: beads, walls, neighbour list and contact history.
pub struct World {
    setup: SimSetup,
    pool: std::sync::Arc<rayon::ThreadPool>,
    step: u64,
    /// Positions x(t) (m) as three arrays in id order, for readers ([`World::x`]):
    /// copied from `pos3` at the end of every [`World::advance`]. The force pass neither
    /// reads nor writes it. (The step is bound by
    /// memory traffic on the 2-core machine: writing x and v once per `advance` instead
    /// of every step measured 1.14–1.16× the throughput of `granclust bench` at
    /// N = 5643, bit-identical results.)
    pos: [Vec<f64>; 3],
    /// x(t), one [x, y, z] per bead in storage order: what the force pass reads (a
    /// neighbour's position comes from one cache line instead of three arrays).
    ///
    /// **Storage order.** Every per-bead array of the step (`pos3`, `half`, the wall
    /// histories, `vel_store`, …) is in storage order, which each list build renumbers
    /// in cell order, so that a bead's neighbours sit near it in memory and a worker
    /// thread's block is a compact region of the cell. Bead k of the storage order is
    /// bead `id[k]` of the public arrays. Nothing of the physics depends on the storage
    /// order: a bead sums its pairs in the order of their ids and a pair is evaluated
    /// with the lower id as body a, as before the renumbering.
    pos3: Vec<[f64; 3]>,
    /// x(t + δt), one [x, y, z] per bead, written by the force pass.
    pos3_next: Vec<[f64; 3]>,
    /// Velocities and spins at time() (m/s, rad/s), id order: vx, vy, vz, ωx, ωy, ωz.
    /// Copied from `vel_store` at the end of each [`World::advance`].
    vel: [Vec<f64>; 6],
    /// The same in storage order, written by the last step of each advance only (the
    /// integration itself reads `half`).
    vel_store: [Vec<f64>; 6],
    /// The id of each stored bead (its index in the public arrays).
    id: Vec<u32>,
    /// The storage index of each id.
    slot: Vec<u32>,
    /// Positions in storage order as three arrays, for the list build (scratch).
    list_pos: [Vec<f64>; 3],
    /// v(t − δt/2), ω(t − δt/2): the velocities the contacts at t see.
    half: Vec<[f64; 6]>,
    /// v(t + δt/2), ω(t + δt/2), written by the force pass.
    half_next: Vec<[f64; 6]>,
    /// Tangential history against each of the six walls (m).
    wall_hist: Vec<[[f64; 3]; 6]>,
    /// Bit w set while bead i touches wall w.
    wall_touch: Vec<u8>,
    radius: Vec<f64>,
    /// Bead i is in at least one touching pair at this step: set by the pair pass (for
    /// both beads, from any block: a monotone flag, so the outcome does not depend on
    /// the order), read and cleared by the force pass, which skips the scan of the
    /// neighbour row of a bead without contacts.
    in_contact: Vec<AtomicBool>,
    list: VerletList,
    grid: CellGrid,
    x_ref: Vec<[f64; 3]>,
    /// 1 when bead i may touch a fixed wall (y or z) before the next list build: it was
    /// within R + skin of one at the last build (a bead moves less than the skin between
    /// builds), 0 otherwise.
    near_fixed: Vec<u8>,
    blocks: Vec<usize>,
    /// The pairs that the pair pass tests, [`VerletList::checked_bounds`] of `checked`:
    /// block b's are `up_blocks[2b]..up_blocks[2b + 1]`.
    up_blocks: Vec<usize>,
    /// The leading gap bins of each block that the pair pass tests
    /// ([`VerletList::bins_within`] of `moved`).
    checked: usize,
    /// The largest sum of the two largest displacements since the last list build (m):
    /// no pair's two beads have moved more in all.
    moved: f64,
    rebuilds: u64,
    /// The two largest squared displacements of x(t + δt) since the last list build,
    /// largest first (m²).
    next_disp2: [f64; 2],
    k: Kernel,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("n", &self.len())
            .field("step", &self.step)
            .field("dt", &self.k.dt)
            .finish_non_exhaustive()
    }
}

/// Constants of the force kernel.
#[derive(Debug, Clone, Copy)]
struct Kernel {
    dt: f64,
    r: f64,
    inv_m: f64,
    inv_i: f64,
    mass: f64,
    gravity: [f64; 3],
    pp: PairConstants,
    pw: PairConstants,
    law: ContactLaw,
    max_overlap: f64,
    max_overlap_fraction: f64,
    /// Impact speeds reaching `max_overlap`, bead–bead and bead–wall (m/s).
    limit_speed_pp: f64,
    limit_speed_pw: f64,
    skin: f64,
}

/// Walls at one instant: positions [x_lo, x_hi, y_lo, y_hi, z_lo, z_hi] (m) and the
/// x velocities of the two pistons (m/s).
#[derive(Debug, Clone, Copy)]
struct WallState {
    pos: [f64; 6],
    v_lo: f64,
    v_hi: f64,
}

/// Half a kick: velocity and spin `v` advanced by the force and torque `f` over δt/2
/// (`hv` = δt/(2m), `hw` = δt/(2I)). Written as lanes 0–3 and 4–5, which the compiler
/// turns into one 4-wide and one 2-wide operation (callgrind: 4.7 % fewer instructions
/// in the gas than six scalar lines; the same operations per lane, so the same bits).
#[inline(always)]
fn kick(v: &[f64; 6], f: &[f64; 6], hv: f64, hw: f64) -> [f64; 6] {
    let lo: [f64; 4] = std::array::from_fn(|c| v[c] + [hv, hv, hv, hw][c] * f[c]);
    let hi: [f64; 2] = std::array::from_fn(|c| v[4 + c] + hw * f[4 + c]);
    [lo[0], lo[1], lo[2], lo[3], hi[0], hi[1]]
}

/// The two largest of `top` (largest first) and `d2`; a NaN counts as +∞ (it forces a
/// rebuild and is reported at the next step).
#[inline(always)]
fn top_two(top: [f64; 2], d2: f64) -> [f64; 2] {
    let d2 = if d2.is_nan() { f64::INFINITY } else { d2 };
    if d2 > top[0] {
        [d2, top[0]]
    } else if d2 > top[1] {
        [top[0], d2]
    } else {
        top
    }
}

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn split_each<'a, const K: usize>(
    arrays: &'a mut [Vec<f64>; K],
    bounds: &[usize],
) -> Vec<[&'a mut [f64]; K]> {
    let mut iters: Vec<std::vec::IntoIter<&'a mut [f64]>> = arrays
        .iter_mut()
        .map(|a| split_by(a, bounds).into_iter())
        .collect();
    (1..bounds.len())
        .map(|_| std::array::from_fn(|c| iters[c].next().unwrap_or_default()))
        .collect()
}

/// Mutable view of one block of list rows for the pair pass.
struct PairBlock<'a> {
    /// The block's first pair in [`VerletList::pairs`].
    first: usize,
    hist: &'a mut [[f64; 3]],
    pair_out: &'a mut [[f64; 6]],
    touching: &'a mut [bool],
}

/// Mutable view of one block of beads for the force pass.
struct ForceBlock<'a> {
    first: usize,
    wall_hist: &'a mut [[[f64; 3]; 6]],
    wall_touch: &'a mut [u8],
    vel: [&'a mut [f64]; 6],
    half_next: &'a mut [[f64; 6]],
    pos3_next: &'a mut [[f64; 3]],
}

/// What a block of the force pass reports.
struct BlockOut {
    /// The two largest squared displacements in the block, largest first (m²).
    max_disp2: [f64; 2],
    error: Option<StepError>,
}

impl World {
    /// Inserts the beads at random (no overlap) with random velocities, from the seed.
    pub fn new(setup: SimSetup) -> Result<World, ConfigError> {
        let init = insert(setup.config())?;
        let n = init.pos[0].len();
        let zero = vec![0.0; n];
        let [vx, vy, vz] = init.vel;
        Self::assemble(
            setup,
            init.pos,
            [vx, vy, vz, zero.clone(), zero.clone(), zero],
        )
    }

    /// A world with the given positions (m), velocities (m/s) and spins (rad/s) instead
    /// of a random insertion (for tests and validation). Lengths must equal N.
    pub fn from_state(
        setup: SimSetup,
        pos: &[[f64; 3]],
        vel: &[[f64; 3]],
        spin: &[[f64; 3]],
    ) -> Result<World, ConfigError> {
        let n = setup.config().n_particles;
        if pos.len() != n || vel.len() != n || spin.len() != n {
            return Err(ConfigError::BadState(format!(
                "{} positions, {} velocities, {} spins for n_particles = {n}; give exactly n of each",
                pos.len(),
                vel.len(),
                spin.len()
            )));
        }
        let col = |v: &[[f64; 3]], a: usize| v.iter().map(|p| p[a]).collect::<Vec<f64>>();
        Self::assemble(
            setup,
            [col(pos, 0), col(pos, 1), col(pos, 2)],
            [
                col(vel, 0),
                col(vel, 1),
                col(vel, 2),
                col(spin, 0),
                col(spin, 1),
                col(spin, 2),
            ],
        )
    }

    fn assemble(
        setup: SimSetup,
        pos: [Vec<f64>; 3],
        vel: [Vec<f64>; 6],
    ) -> Result<World, ConfigError> {
        let c = setup.config().clone();
        let threads = setup.threads();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("granclust-dem-{i}"))
            .build()
            .map_err(|e| ConfigError::ThreadPool {
                threads,
                message: e.to_string(),
            })?;
        let pool = std::sync::Arc::new(pool);
        let m = &c.material;
        let r = m.radius();
        let mass = m.mass();
        let n = pos[0].len();
        for i in 0..n {
            for (a, p) in pos.iter().enumerate() {
                if !p[i].is_finite() {
                    return Err(ConfigError::BadState(format!(
                        "particle {i} has a non-finite coordinate {a}; give finite positions"
                    )));
                }
            }
        }
        let skin = c.skin_diameters * m.diameter;
        let k = Kernel {
            dt: setup.dt(),
            r,
            inv_m: 1.0 / mass,
            inv_i: 1.0 / (SPHERE_INERTIA_FACTOR * mass * r * r),
            mass,
            gravity: c.gravity,
            pp: setup.pp,
            pw: setup.pw,
            law: c.contact,
            max_overlap: c.max_overlap_fraction * m.diameter,
            max_overlap_fraction: c.max_overlap_fraction,
            limit_speed_pp: crate::hertz_theory::impact_speed_for_overlap(
                setup.pp.m_eff,
                setup.pp.r_eff,
                setup.pp.y_eff,
                c.max_overlap_fraction * m.diameter,
            ),
            limit_speed_pw: crate::hertz_theory::impact_speed_for_overlap(
                setup.pw.m_eff,
                setup.pw.r_eff,
                setup.pw.y_eff,
                c.max_overlap_fraction * m.diameter,
            ),
            skin,
        };
        let amp = if c.piston_motion == crate::config::PistonMotion::Sinusoidal {
            c.amplitude
        } else {
            0.0
        };
        let lo = [-0.5 * c.cell.lx - amp, -0.5 * c.cell.ly, -0.5 * c.cell.lz];
        let hi = [0.5 * c.cell.lx + amp, 0.5 * c.cell.ly, 0.5 * c.cell.lz];
        let grid = CellGrid::new(lo, hi, 2.0 * r + skin);
        let half: Vec<[f64; 6]> = (0..n).map(|i| std::array::from_fn(|c| vel[c][i])).collect();
        let mut w = World {
            setup,
            pool,
            step: 0,
            pos3: (0..n).map(|i| [pos[0][i], pos[1][i], pos[2][i]]).collect(),
            pos3_next: (0..n).map(|i| [pos[0][i], pos[1][i], pos[2][i]]).collect(),
            list_pos: pos.clone(),
            pos,
            vel_store: vel.clone(),
            vel,
            id: (0..n as u32).collect(),
            slot: (0..n as u32).collect(),
            half_next: half.clone(),
            half,
            wall_hist: vec![[[0.0; 3]; 6]; n],
            wall_touch: vec![0; n],
            in_contact: (0..n).map(|_| AtomicBool::new(false)).collect(),
            radius: vec![r; n],
            list: VerletList::default(),
            grid,
            x_ref: vec![[0.0; 3]; n],
            near_fixed: vec![1; n],
            blocks: Vec::new(),
            up_blocks: Vec::new(),
            checked: usize::MAX,
            moved: 0.0,
            rebuilds: 0,
            next_disp2: [0.0; 2],
            k,
        };
        let pool = std::sync::Arc::clone(&w.pool);
        pool.install(|| w.rebuild());
        // Forces at t = 0: the given velocities stay, the look-ahead x(δt) is computed.
        pool.install(|| w.force_pass(true, true))
            .map_err(|e| ConfigError::BadState(e.to_string()))?;
        w.publish();
        Ok(w)
    }

    fn wall_state(&self, t: f64) -> WallState {
        let c = self.setup.config();
        let (xl, xr) = piston_positions(c, t);
        let (vl, vr) = piston_velocities(c, t);
        WallState {
            pos: [
                xl,
                xr,
                -0.5 * c.cell.ly,
                0.5 * c.cell.ly,
                -0.5 * c.cell.lz,
                0.5 * c.cell.lz,
            ],
            v_lo: vl,
            v_hi: vr,
        }
    }

    /// Copies x(t) from `pos3` and v(t) from `vel_store` into the public arrays, in
    /// id order.
    fn publish(&mut self) {
        for (i, &g) in self.id.iter().enumerate() {
            let g = g as usize;
            for c in 0..3 {
                self.pos[c][g] = self.pos3[i][c];
            }
            for c in 0..6 {
                self.vel[c][g] = self.vel_store[c][i];
            }
        }
    }

    /// Bins the beads, renumbers the storage in cell order (at one build in
    /// [`RENUMBER_EVERY`]), and builds the list.
    fn rebuild(&mut self) {
        let cutoff = 2.0 * self.k.r + self.k.skin;
        let n = self.len();
        for (i, p) in self.pos3.iter().enumerate() {
            for c in 0..3 {
                self.list_pos[c][i] = p[c];
            }
        }
        let [x, y, z] = &self.list_pos;
        self.grid.bin(x, y, z);
        // Stored bead k becomes the k-th of the cell order. Inside a step the look-ahead
        // buffers are stale, but between steps (`rebuild_neighbours`) they hold x(t + δt)
        // and v(t + δt/2): they move too. The `in_contact` flags are all clear here.
        // Renumbering moves every per-bead array; a bead moves about a skin between two
        // builds, so the order stays nearly as local for a few builds (the results do
        // not depend on the storage order).
        if self.rebuilds.is_multiple_of(RENUMBER_EVERY) {
            let order = self.grid.cell_order().to_vec();
            fn permute<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
                *v = order.iter().map(|&o| v[o as usize]).collect();
            }
            // The arrays are independent: one task each, on the pool.
            let order = &order;
            rayon::scope(|sc| {
                sc.spawn(|_| permute(&mut self.pos3, order));
                sc.spawn(|_| permute(&mut self.pos3_next, order));
                sc.spawn(|_| permute(&mut self.half, order));
                sc.spawn(|_| permute(&mut self.half_next, order));
                sc.spawn(|_| permute(&mut self.wall_hist, order));
                sc.spawn(|_| permute(&mut self.wall_touch, order));
                sc.spawn(|_| permute(&mut self.id, order));
                for a in self.vel_store.iter_mut().chain(self.list_pos.iter_mut()) {
                    sc.spawn(move |_| permute(a, order));
                }
            });
            for (k, &g) in self.id.iter().enumerate() {
                self.slot[g as usize] = k as u32;
            }
            self.grid.renumber_in_cell_order();
        }
        let [x, y, z] = &self.list_pos;
        self.list.rebuild(&self.grid, x, y, z, &self.id, cutoff);
        for i in 0..n {
            self.x_ref[i] = self.pos3[i];
        }
        // The displacements of the look-ahead x(t + δt) from the new reference: between
        // steps (`rebuild_neighbours`) the next step's rebuild test and pair count need
        // them; inside a step the force pass that follows overwrites them.
        self.next_disp2 = self
            .pos3_next
            .iter()
            .zip(&self.x_ref)
            .fold([0.0f64; 2], |m, (q, r)| {
                let d2 = (q[0] - r[0]).powi(2) + (q[1] - r[1]).powi(2) + (q[2] - r[2]).powi(2);
                top_two(m, d2)
            });
        // A margin far above the rounding of the distances and of the displacement test.
        let reach = self.k.r + self.k.skin * (1.0 + 1e-9) + 1e-12;
        let walls = self.wall_state(self.time()).pos;
        for (flag, p) in self.near_fixed.iter_mut().zip(&self.pos3) {
            let far = p[1] - walls[2] > reach
                && walls[3] - p[1] > reach
                && p[2] - walls[4] > reach
                && walls[5] - p[2] > reach;
            *flag = u8::from(!far);
        }
        // Blocks balanced on beads + list entries.
        let n = self.len();
        let nb = (self.setup.threads() * BLOCKS_PER_THREAD).clamp(1, n.max(1));
        let total = n + self.list.j.len();
        let mut blocks = vec![0usize];
        let mut i = 0usize;
        for b in 1..nb {
            let target = total * b / nb;
            while i < n && i + self.list.start[i] as usize <= target {
                i += 1;
            }
            blocks.push(i.max(*blocks.last().unwrap_or(&0)));
        }
        blocks.push(n);
        self.blocks = blocks;
        // The pair pass has blocks of its own, of equal numbers of pairs (a pair's work
        // does not depend on which block holds it), each sorted by gap.
        let pairs = self.list.pairs.len();
        let [x, y, z] = &self.list_pos;
        self.list.sort_by_gap(
            x,
            y,
            z,
            2.0 * self.k.r,
            self.k.skin,
            (0..=nb).map(|b| pairs * b / nb).collect(),
        );
        self.moved = 0.0;
        self.checked = usize::MAX;
        self.rebuilds += 1;
    }

    /// Advances one time step δt.
    pub fn step(&mut self) -> Result<(), StepError> {
        self.advance(1)
    }

    /// Advances `steps` time steps (one thread-pool entry for all of them: use this in
    /// loops). Stops at the first unstable step; after an error the positions are those
    /// of that step, and the velocities too when the error is a bead–bead overlap (an
    /// error found in the per-bead pass can leave some velocities one `advance` old).
    pub fn advance(&mut self, steps: u64) -> Result<(), StepError> {
        let pool = std::sync::Arc::clone(&self.pool);
        let out = pool.install(|| {
            for s in 0..steps {
                self.step_inner(s + 1 == steps)?;
            }
            Ok(())
        });
        self.publish();
        out
    }

    /// Runs `f` on the engine's thread pool (the run's `threads`), so that the rayon work
    /// inside it, such as the live criteria's Voronoi cells, uses those threads and no
    /// others (rayon's global pool has one thread per core).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
    }

    /// One step; `store_vel`: also write v(t) (the last step of an `advance`).
    fn step_inner(&mut self, store_vel: bool) -> Result<(), StepError> {
        std::mem::swap(&mut self.pos3, &mut self.pos3_next);
        std::mem::swap(&mut self.half, &mut self.half_next);
        self.step += 1;
        // A pair outside the list (farther than 2R + skin at the build) can touch only
        // once the displacements of its two beads add up to more than the skin: rebuild
        // when the two largest do (a NaN is stored as ∞, so it rebuilds too).
        let [d1, d2] = self.next_disp2;
        let moved = d1.sqrt() + d2.sqrt();
        if moved > self.k.skin {
            self.rebuild();
        } else {
            self.moved = self.moved.max(moved);
        }
        self.force_pass(false, store_vel)
    }

    /// Forces at time() from x(t), v(t − δt/2); then v(t) (stored when `store_vel`; kept
    /// as given when `initial`), v(t + δt/2) and the look-ahead x(t + δt).
    fn force_pass(&mut self, initial: bool, store_vel: bool) -> Result<(), StepError> {
        let walls = self.wall_state(self.time());
        // Only the pairs that may touch: the leading gap bins of each block.
        let checked = self.list.bins_within(self.moved);
        if checked != self.checked {
            self.up_blocks = self.list.checked_bounds(checked);
            self.checked = checked;
        }
        let bounds = &self.blocks;
        let pair_bounds = &self.up_blocks;
        let ctx = ForceCtx {
            k: self.k,
            step: self.step,
            walls,
            initial,
            store_vel: false,
            id: &self.id,
            pos3: &self.pos3,
            half: &self.half,
            x_ref: &self.x_ref,
            near_fixed: &self.near_fixed,
            start: &self.list.start,
            upper: &self.list.upper,
            pair: &self.list.pair,
            pairs: &self.list.pairs,
            pair_out: &[],
            touching: &[],
            in_contact: &self.in_contact,
        };
        // Pass 1: every touching pair once (body a = the lower id), among the pairs that
        // may touch.
        let pair_blocks: Vec<PairBlock> = split_by(&mut self.list.hist, pair_bounds)
            .into_iter()
            .zip(split_by(&mut self.list.pair_out, pair_bounds))
            .zip(split_by(&mut self.list.touching, pair_bounds))
            .enumerate()
            // Slices 2b are block b's tested pairs, slices 2b + 1 the untested ones.
            .filter(|(bi, _)| bi % 2 == 0)
            .map(|(bi, ((hist, pair_out), touching))| PairBlock {
                first: pair_bounds[bi],
                hist,
                pair_out,
                touching,
            })
            .collect();
        let pair_errors: Vec<Option<StepError>> = pair_blocks
            .into_par_iter()
            .map(|b| ctx.run_pairs(b))
            .collect();
        // Pass 2: each bead sums its pairs (in row order) and walls, then kicks and drifts.
        let whs = split_by(&mut self.wall_hist, bounds);
        let wts = split_by(&mut self.wall_touch, bounds);
        let hns = split_by(&mut self.half_next, bounds);
        let vels = split_each(&mut self.vel_store, bounds);
        let p3s = split_by(&mut self.pos3_next, bounds);
        let blocks: Vec<ForceBlock> = whs
            .into_iter()
            .zip(wts)
            .zip(hns)
            .zip(vels)
            .zip(p3s)
            .enumerate()
            .map(
                |(bi, ((((wall_hist, wall_touch), half_next), vel), pos3_next))| ForceBlock {
                    first: bounds[bi],
                    wall_hist,
                    wall_touch,
                    vel,
                    half_next,
                    pos3_next,
                },
            )
            .collect();
        // v(t) is stored at the last step, and at any step whose pair pass found an error.
        let store_vel = store_vel || initial || pair_errors.iter().any(Option::is_some);
        let ctx = ForceCtx {
            pair_out: &self.list.pair_out,
            touching: &self.list.touching,
            store_vel,
            ..ctx
        };
        let outs: Vec<BlockOut> = blocks
            .into_par_iter()
            .map(|b| match (ctx.initial, ctx.store_vel) {
                (false, false) => ctx.run_block::<false, false>(b),
                (false, true) => ctx.run_block::<false, true>(b),
                (true, _) => ctx.run_block::<true, true>(b),
            })
            .collect();
        self.next_disp2 = outs.iter().fold([0.0f64; 2], |m, o| {
            top_two(top_two(m, o.max_disp2[0]), o.max_disp2[1])
        });
        let first_pair_error = pair_errors.into_iter().flatten().next();
        match first_pair_error.or_else(|| outs.into_iter().find_map(|o| o.error)) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Simulated time t = step_count · δt (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.k.dt
    }
    /// Steps done since t = 0.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Number of beads N.
    pub fn len(&self) -> usize {
        self.pos[0].len()
    }
    /// True when there are no beads (never, for a validated setup).
    pub fn is_empty(&self) -> bool {
        self.pos[0].is_empty()
    }
    /// Positions x (m).
    pub fn x(&self) -> &[f64] {
        &self.pos[0]
    }
    /// Positions y (m).
    pub fn y(&self) -> &[f64] {
        &self.pos[1]
    }
    /// Positions z (m).
    pub fn z(&self) -> &[f64] {
        &self.pos[2]
    }
    /// Velocities vx (m/s) at time().
    pub fn vx(&self) -> &[f64] {
        &self.vel[0]
    }
    /// Velocities vy (m/s) at time().
    pub fn vy(&self) -> &[f64] {
        &self.vel[1]
    }
    /// Velocities vz (m/s) at time().
    pub fn vz(&self) -> &[f64] {
        &self.vel[2]
    }
    /// Angular velocities (ωx, ωy, ωz) (rad/s) at time().
    pub fn spin(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.vel[3], &self.vel[4], &self.vel[5])
    }
    /// Radii (m).
    pub fn radius(&self) -> &[f64] {
        &self.radius
    }
    /// The validated setup.
    pub fn setup(&self) -> &SimSetup {
        &self.setup
    }
    /// The ids of the beads in the Verlet-list row of bead `i` (ascending).
    pub fn neighbours(&self, i: usize) -> &[u32] {
        let k = self.slot[i] as usize;
        &self.list.jid[self.list.start[k] as usize..self.list.start[k + 1] as usize]
    }
    /// Cutoff 2R + skin of the last list build (m).
    pub fn neighbour_cutoff(&self) -> f64 {
        self.list.cutoff
    }
    /// Number of Verlet-list builds so far (including the initial one).
    pub fn rebuild_count(&self) -> u64 {
        self.rebuilds
    }
    /// Forces the Verlet list to be rebuilt now (tests).
    pub fn rebuild_neighbours(&mut self) {
        let pool = std::sync::Arc::clone(&self.pool);
        pool.install(|| self.rebuild());
    }
    /// Pistons (x_left = x2(t), x_right = x1(t)) (m), closed form at time().
    pub fn pistons(&self) -> (f64, f64) {
        piston_positions(self.setup.config(), self.time())
    }
    /// Piston velocities (v_left, v_right) (m/s), closed form at time().
    pub fn piston_velocities(&self) -> (f64, f64) {
        piston_velocities(self.setup.config(), self.time())
    }
    /// Walls [x_lo, x_hi, y_lo, y_hi, z_lo, z_hi] (m) at time().
    pub fn walls(&self) -> [f64; 6] {
        self.wall_state(self.time()).pos
    }
    /// Kinetic energy, translational + rotational: Σ ½ m v² + ½ I ω² (J).
    pub fn kinetic_energy(&self) -> f64 {
        let i_m = SPHERE_INERTIA_FACTOR * self.k.mass * self.k.r * self.k.r;
        let mut e = 0.0;
        for i in 0..self.len() {
            let v = |c: usize| self.vel[c][i];
            let v2 = v(0) * v(0) + v(1) * v(1) + v(2) * v(2);
            let w2 = v(3) * v(3) + v(4) * v(4) + v(5) * v(5);
            e += 0.5 * self.k.mass * v2 + 0.5 * i_m * w2;
        }
        e
    }
    /// Elastic energy stored in the normal Hertz springs, Σ (2/5) kn δ^{5/2} over
    /// contacts (pairs once, walls) (J). The tangential springs are not included.
    pub fn elastic_energy(&self) -> f64 {
        let mut e = 0.0;
        self.for_each_overlap(|o| {
            let pc = if o.wall.is_some() {
                &self.k.pw
            } else {
                &self.k.pp
            };
            e += crate::contact::normal::hertz::hertz_energy(pc, o.delta);
        });
        e
    }
    /// Largest current overlap (m), over pairs and walls; 0 when nothing touches.
    pub fn max_overlap(&self) -> f64 {
        let mut m = 0.0f64;
        self.for_each_overlap(|o| m = m.max(o.delta));
        m
    }
    /// Number of current contacts (pairs once, plus bead–wall contacts).
    pub fn contact_count(&self) -> usize {
        let mut c = 0;
        self.for_each_overlap(|_| c += 1);
        c
    }

    /// Every current overlap: pairs (i < j) from the Verlet list, then walls.
    pub fn for_each_overlap(&self, mut f: impl FnMut(Overlap)) {
        let walls = self.walls();
        let d = 2.0 * self.k.r;
        let [x, y, z] = &self.pos;
        for i in 0..self.len() {
            // Bead i (an id) and its neighbours of higher id, in id order.
            let k = self.slot[i] as usize;
            let (u, e) = (self.list.upper[k] as usize, self.list.start[k + 1] as usize);
            for &j in &self.list.jid[u..e] {
                let j = j as usize;
                let (dx, dy, dz) = (x[j] - x[i], y[j] - y[i], z[j] - z[i]);
                let r2 = dx * dx + dy * dy + dz * dz;
                if r2 < d * d {
                    f(Overlap {
                        i,
                        j: Some(j),
                        wall: None,
                        delta: d - r2.sqrt(),
                    });
                }
            }
            let p = [x[i], y[i], z[i]];
            for (w, &wp) in walls.iter().enumerate() {
                let dist = if w.is_multiple_of(2) {
                    p[w / 2] - wp
                } else {
                    wp - p[w / 2]
                };
                if dist < self.k.r {
                    f(Overlap {
                        i,
                        j: None,
                        wall: Some(w),
                        delta: self.k.r - dist,
                    });
                }
            }
        }
    }

    /// Pair forces of every current particle–particle contact as evaluated by the
    /// kernel (without updating the history): (i, j, force on i from j) for every
    /// ordered entry (i, j) of the list (diagnostic for Newton's third law).
    pub fn pair_forces(&self) -> Vec<(usize, usize, [f64; 3])> {
        let ctx = ForceCtx {
            k: self.k,
            step: self.step,
            walls: self.wall_state(self.time()),
            initial: false,
            store_vel: false,
            id: &self.id,
            pos3: &self.pos3,
            half: &self.half,
            x_ref: &self.x_ref,
            near_fixed: &self.near_fixed,
            start: &self.list.start,
            upper: &self.list.upper,
            pair: &self.list.pair,
            pairs: &self.list.pairs,
            pair_out: &self.list.pair_out,
            touching: &self.list.touching,
            in_contact: &self.in_contact,
        };
        let mut out = Vec::new();
        for g in 0..self.len() {
            let k = self.slot[g] as usize;
            for q in self.list.start[k] as usize..self.list.start[k + 1] as usize {
                let h = self.list.jid[q] as usize;
                let mut xi = self.list.hist[self.list.pair[q] as usize];
                if let Some((f, _t, _d)) = ctx.pair(k, self.list.j[q] as usize, &mut xi) {
                    out.push((g, h, f));
                }
            }
        }
        out
    }

    /// Writes one frame as LAMMPS text dump (`ITEM: TIME`, `ITEM: TIMESTEP`, `NUMBER OF ATOMS`,
    /// `BOX BOUNDS ff ff ff` = the walls at time(), `ATOMS id type x y z vx vy vz radius`),
    /// SI units, shortest round-trip precision; ids are 1-based, type 1.
    pub fn write_lammps_dump(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        crate::dump::write_frame(
            w,
            self.time(),
            self.step,
            self.walls(),
            [&self.pos[0], &self.pos[1], &self.pos[2]],
            [&self.vel[0], &self.vel[1], &self.vel[2]],
            &self.radius,
        )
    }
}

/// A current overlap, from [`World::for_each_overlap`].
#[derive(Debug, Clone, Copy)]
pub struct Overlap {
    /// Bead index.
    pub i: usize,
    /// Other bead (pairs, i < j).
    pub j: Option<usize>,
    /// Wall index in [`WALL_NAMES`] order.
    pub wall: Option<usize>,
    /// Overlap δ (m).
    pub delta: f64,
}

/// Read-only context of the force pass.
struct ForceCtx<'a> {
    k: Kernel,
    step: u64,
    walls: WallState,
    initial: bool,
    /// Write v(t) into `vel_store` (the last step of an advance).
    store_vel: bool,
    /// The id of each stored bead.
    id: &'a [u32],
    pos3: &'a [[f64; 3]],
    half: &'a [[f64; 6]],
    x_ref: &'a [[f64; 3]],
    near_fixed: &'a [u8],
    start: &'a [u32],
    upper: &'a [u32],
    pair: &'a [u32],
    pairs: &'a [[u32; 2]],
    pair_out: &'a [[f64; 6]],
    touching: &'a [bool],
    in_contact: &'a [AtomicBool],
}

impl ForceCtx<'_> {
    /// Pair (i, j) evaluated with a = min(i, j) as body a: returns (force on i,
    /// torque on i, overlap), or None (and clears the history) when not touching.
    #[inline(always)]
    fn pair(&self, i: usize, j: usize, xi: &mut [f64; 3]) -> Option<([f64; 3], [f64; 3], f64)> {
        let k = &self.k;
        let (a, b) = if self.id[i] < self.id[j] {
            (i, j)
        } else {
            (j, i)
        };
        let (dv, r2) = self.separation(a, b);
        let d = 2.0 * k.r;
        if r2 >= d * d {
            if *xi != [0.0; 3] {
                *xi = [0.0; 3];
            }
            return None;
        }
        Some(self.pair_contact(i, a, b, dv, r2, xi))
    }

    #[inline(never)]
    fn pair_contact(
        &self,
        i: usize,
        a: usize,
        b: usize,
        dv: [f64; 3],
        r2: f64,
        xi: &mut [f64; 3],
    ) -> ([f64; 3], [f64; 3], f64) {
        let k = &self.k;
        let rr = r2.sqrt();
        let delta = 2.0 * k.r - rr;
        let inv = 1.0 / rr;
        let n = [dv[0] * inv, dv[1] * inv, dv[2] * inv];
        let ha = &self.half[a];
        let hb = &self.half[b];
        let ws = [
            k.r * ha[3] + k.r * hb[3],
            k.r * ha[4] + k.r * hb[4],
            k.r * ha[5] + k.r * hb[5],
        ];
        let rot = cross(ws, n);
        let v_rel = [
            ha[0] - hb[0] + rot[0],
            ha[1] - hb[1] + rot[1],
            ha[2] - hb[2] + rot[2],
        ];
        let out = k.law.force(&k.pp, delta, n, v_rel, xi, k.dt);
        let torque = cross([k.r * n[0], k.r * n[1], k.r * n[2]], out.f_t);
        let f = if i == a {
            out.force
        } else {
            [-out.force[0], -out.force[1], -out.force[2]]
        };
        (f, torque, delta)
    }

    /// Contact of bead i with wall `wi` at distance `dist` < R from it.
    #[inline(never)]
    fn wall_contact(
        &self,
        i: usize,
        wi: usize,
        dist: f64,
        xi: &mut [f64; 3],
    ) -> ([f64; 3], [f64; 3], f64) {
        let k = &self.k;
        let w = &self.walls;
        let h = &self.half[i];
        let axis = wi / 2;
        let delta = k.r - dist;
        let mut n = [0.0; 3];
        n[axis] = if wi.is_multiple_of(2) { -1.0 } else { 1.0 };
        let mut vw = [0.0; 3];
        if wi == 0 {
            vw[0] = w.v_lo;
        } else if wi == 1 {
            vw[0] = w.v_hi;
        }
        let rot = cross([k.r * h[3], k.r * h[4], k.r * h[5]], n);
        let v_rel = [
            h[0] - vw[0] + rot[0],
            h[1] - vw[1] + rot[1],
            h[2] - vw[2] + rot[2],
        ];
        let out = k.law.force(&k.pw, delta, n, v_rel, xi, k.dt);
        let tq = cross([k.r * n[0], k.r * n[1], k.r * n[2]], out.f_t);
        (out.force, tq, delta)
    }

    /// The first problem of bead i, if any (cold path: re-derives what the hot loop flagged).
    #[cold]
    fn diagnose(&self, i: usize, f: [f64; 6], v: [f64; 6]) -> Option<StepError> {
        let k = &self.k;
        let p = self.pos3[i];
        let particle = self.id[i] as usize;
        let step = self.step;
        if !p.iter().all(|c| c.is_finite()) {
            return Some(StepError::NotFinite {
                step,
                particle,
                quantity: "position",
            });
        }
        for wi in 0..6usize {
            let axis = wi / 2;
            let dist = if wi.is_multiple_of(2) {
                p[axis] - self.walls.pos[wi]
            } else {
                self.walls.pos[wi] - p[axis]
            };
            if dist < 0.0 {
                return Some(StepError::OutsideCell {
                    step,
                    particle,
                    x: p[0],
                    y: p[1],
                    z: p[2],
                });
            }
            if k.r - dist > k.max_overlap {
                return Some(StepError::Overlap {
                    step,
                    particle,
                    other: WALL_NAMES[wi].to_string(),
                    overlap: k.r - dist,
                    limit: k.max_overlap,
                    fraction: k.max_overlap_fraction,
                    impact_speed: k.limit_speed_pw,
                });
            }
        }
        if !f.iter().all(|c| c.is_finite()) {
            return Some(StepError::NotFinite {
                step,
                particle,
                quantity: "force",
            });
        }
        if !v.iter().all(|c| c.is_finite()) {
            return Some(StepError::NotFinite {
                step,
                particle,
                quantity: "velocity",
            });
        }
        None
    }

    fn run_pairs(&self, b: PairBlock) -> Option<StepError> {
        let mut error = None;
        let d2 = 4.0 * self.k.r * self.k.r;
        let pairs = &self.pairs[b.first..b.first + b.touching.len()];
        for (l, &[i, j]) in pairs.iter().enumerate() {
            // Here id(i) < id(j), so i is body a (as in `pair`).
            let (i, j) = (i as usize, j as usize);
            if self.separation(i, j).1 >= d2 {
                // Contact closed (or never opened): delete its history.
                if b.touching[l] {
                    b.hist[l] = [0.0; 3];
                    b.touching[l] = false;
                }
                continue;
            }
            // Out of line: a few pairs in a hundred touch, and the loop keeps more of
            // its values in registers without this code (callgrind: 3.8 % fewer
            // instructions in the clustered state, 1.6 % in the gas, than inline).
            let e = self.touching_pair(i, j, &mut b.hist[l], &mut b.pair_out[l]);
            b.touching[l] = true;
            if error.is_none() {
                error = e;
            }
        }
        error
    }

    /// The vector from bead i to bead j and its squared length.
    #[inline(always)]
    fn separation(&self, i: usize, j: usize) -> ([f64; 3], f64) {
        let [xi, yi, zi] = self.pos3[i];
        let pj = &self.pos3[j];
        let dv = [pj[0] - xi, pj[1] - yi, pj[2] - zi];
        (dv, dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2])
    }

    /// The touching pair (i, j), id(i) < id(j): its force on i and the torques into
    /// `out`, both beads flagged in contact; an overlap above the limit is returned.
    #[inline(never)]
    fn touching_pair(
        &self,
        i: usize,
        j: usize,
        hist: &mut [f64; 3],
        out: &mut [f64; 6],
    ) -> Option<StepError> {
        let (dv, r2) = self.separation(i, j);
        let (f, t, delta) = self.pair_contact(i, i, j, dv, r2, hist);
        *out = [f[0], f[1], f[2], t[0], t[1], t[2]];
        // Relaxed: the join between the two passes orders these stores.
        self.in_contact[i].store(true, Ordering::Relaxed);
        self.in_contact[j].store(true, Ordering::Relaxed);
        (delta > self.k.max_overlap).then(|| StepError::Overlap {
            step: self.step,
            particle: self.id[i] as usize,
            other: format!("particle {}", self.id[j]),
            overlap: delta,
            limit: self.k.max_overlap,
            fraction: self.k.max_overlap_fraction,
            impact_speed: self.k.limit_speed_pp,
        })
    }

    /// The force and torque on bead i (storage index), a bead with touching pairs
    /// (`contact`) or near a wall (`near_wall`) or touching one at the last step: `g6`
    /// plus its pairs (in row order) and walls; and the deepest wall overlap. Updates the
    /// bead's wall histories and touch bits.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn bead_forces(
        &self,
        i: usize,
        contact: bool,
        near_wall: bool,
        g6: [f64; 6],
        wall_hist: &mut [[f64; 3]; 6],
        wall_touch: &mut u8,
    ) -> ([f64; 6], f64) {
        let k = &self.k;
        let w = &self.walls;
        let p = self.pos3[i];
        let mut f = g6;
        // A bead without touching pairs adds nothing: skip its row.
        if contact {
            let (s, u, e) = (
                self.start[i] as usize,
                self.upper[i] as usize,
                self.start[i + 1] as usize,
            );
            // Row order (sorted by j): the lower neighbours' pairs, seen from body b…
            for q in s..u {
                let m = self.pair[q] as usize;
                if self.touching[m] {
                    let po = &self.pair_out[m];
                    for c in 0..3 {
                        f[c] -= po[c];
                        f[3 + c] += po[3 + c];
                    }
                }
            }
            // …then the upper ones, from body a.
            for q in u..e {
                let m = self.pair[q] as usize;
                if self.touching[m] {
                    let po = &self.pair_out[m];
                    for c in 0..3 {
                        f[c] += po[c];
                        f[3 + c] += po[3 + c];
                    }
                }
            }
        }
        // The six walls: lo walls (even index) push +axis, hi walls push −axis.
        let mut max_wall = f64::NEG_INFINITY;
        let mut touch = 0u8;
        if near_wall {
            for wi in 0..6usize {
                let axis = wi / 2;
                let dist = if wi.is_multiple_of(2) {
                    p[axis] - w.pos[wi]
                } else {
                    w.pos[wi] - p[axis]
                };
                if dist < k.r {
                    touch |= 1 << wi;
                    let (fw, tw, delta) = self.wall_contact(i, wi, dist, &mut wall_hist[wi]);
                    for c in 0..3 {
                        f[c] += fw[c];
                        f[3 + c] += tw[c];
                    }
                    max_wall = max_wall.max(delta);
                }
            }
        }
        let gone = *wall_touch & !touch;
        if gone != 0 {
            for wi in 0..6usize {
                if gone & (1 << wi) != 0 {
                    wall_hist[wi] = [0.0; 3];
                }
            }
        }
        *wall_touch = touch;
        (f, max_wall)
    }

    /// The bead pass over one block; `INITIAL`: keep the given v(t) (the first force
    /// evaluation); `STORE_VEL`: write v(t) (constants, so that the loop has no test of
    /// them).
    // `!(s <= m)` is meant: it is true for a NaN.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn run_block<const INITIAL: bool, const STORE_VEL: bool>(&self, b: ForceBlock) -> BlockOut {
        let k = &self.k;
        let w = &self.walls;
        let mut error: Option<StepError> = None;
        let mut max_disp2 = [0.0f64; 2];
        let [bvx, bvy, bvz, bwx, bwy, bwz] = b.vel;
        let hv = 0.5 * k.dt * k.inv_m;
        let hw = 0.5 * k.dt * k.inv_i;
        let g = [
            k.mass * k.gravity[0],
            k.mass * k.gravity[1],
            k.mass * k.gravity[2],
        ];
        // The block's slices of the per-bead inputs, cut once (the loop then indexes
        // them without bounds checks: equal lengths are asserted here).
        let n = b.wall_touch.len();
        let range = b.first..b.first + n;
        let (pos3, half, x_ref) = (
            &self.pos3[range.clone()],
            &self.half[range.clone()],
            &self.x_ref[range.clone()],
        );
        let near_fixed = &self.near_fixed[range.clone()];
        let in_contact = &self.in_contact[range];
        assert!(b.wall_hist.len() == n && b.half_next.len() == n && b.pos3_next.len() == n);
        assert!(
            [&bvx, &bvy, &bvz, &bwx, &bwy, &bwz]
                .iter()
                .all(|a| a.len() == n)
        );
        let first = b.first;
        let (half_next, pos3_next) = (b.half_next, b.pos3_next);
        // The kick, drift and checks of bead l, given its force and torque `f` and the
        // deepest wall overlap. Written twice by a macro (a closure was not inlined): for
        // a free bead `f` is the loop-invariant gravity alone, which the compiler folds.
        macro_rules! integrate {
            ($l:expr, $f:expr, $max_wall:expr, $spin_check:expr) => {{
                let (l, f, max_wall): (usize, [f64; 6], f64) = ($l, $f, $max_wall);
                let p = pos3[l];
                let h = &half[l];
                let v: [f64; 6] = if INITIAL {
                    [bvx[l], bvy[l], bvz[l], bwx[l], bwy[l], bwz[l]]
                } else {
                    kick(h, &f, hv, hw)
                };
                if STORE_VEL {
                    bvx[l] = v[0];
                    bvy[l] = v[1];
                    bvz[l] = v[2];
                    bwx[l] = v[3];
                    bwy[l] = v[4];
                    bwz[l] = v[5];
                }
                let hn = kick(&v, &f, hv, hw);
                half_next[l] = hn;
                let q = [
                    p[0] + k.dt * hn[0],
                    p[1] + k.dt * hn[1],
                    p[2] + k.dt * hn[2],
                ];
                pos3_next[l] = q;
                let r0 = &x_ref[l];
                let (dx, dy, dz) = (q[0] - r0[0], q[1] - r0[1], q[2] - r0[2]);
                let d2 = dx * dx + dy * dy + dz * dz;
                // A non-finite x(t), v(t) or force makes x(t + δt) (through v(t + δt/2)) or
                // ω(t + δt/2) non-finite. `s` is d2 when the spin is finite and NaN when
                // not (∞·0 and NaN·0 are NaN; d2 ≥ 0, so d2 + (±0) = d2), and one test of
                // it passes most beads: those that move less than the block's second
                // largest and are finite (a NaN fails `<=`). Without `$spin_check` the
                // spin is known finite and `s` is d2 (8 instructions less per bead).
                let s = if $spin_check {
                    d2 + (hn[3] + hn[4] + hn[5]) * 0.0
                } else {
                    d2
                };
                if !(s <= max_disp2[1]) || max_wall > k.max_overlap {
                    if d2 > max_disp2[1] || d2.is_nan() {
                        // A NaN counts as +∞ in `top_two`.
                        max_disp2 = top_two(max_disp2, d2);
                    }
                    if (max_wall > k.max_overlap || !s.is_finite()) && error.is_none() {
                        // `diagnose` names what is wrong.
                        error = self.diagnose(first + l, f, v);
                    }
                }
            }};
        }
        let g6 = [g[0], g[1], g[2], 0.0, 0.0, 0.0];
        // The box inside which no bead touches a wall: its centre and half-widths, shrunk
        // by a margin far above the rounding of the wall distances below (so that the
        // test is conservative).
        let margin = k.r * (1.0 + 1e-9);
        let centre: [f64; 3] = std::array::from_fn(|a| 0.5 * (w.pos[2 * a] + w.pos[2 * a + 1]));
        let reach: [f64; 3] =
            std::array::from_fn(|a| 0.5 * (w.pos[2 * a + 1] - w.pos[2 * a]) - margin);
        // Pass A: the forces of the beads in contact or near a wall (out of line, a call
        // per bead), in bead order. Pass B then integrates every bead. Loops with calls
        // keep few values in registers, so the calls have a loop of their own: the test
        // of every bead (bit 0 of `busy`: contact, bit 1: near a wall) and pass B have
        // none (callgrind: 4.1 % fewer instructions in the gas and 3.5 % in the clustered
        // state than with the calls inside the test loop).
        let mut busy: Vec<(u32, u8)> = Vec::new();
        for l in 0..n {
            let p = pos3[l];
            // Most beads are far from every wall: one branch (non-short-circuit `|`)
            // before the six.
            // The fixed walls only for the beads flagged at the list build.
            let near_piston = (p[0] - centre[0]).abs() > reach[0];
            let near_wall = near_piston
                || (near_fixed[l] != 0
                    && (((p[1] - centre[1]).abs() > reach[1])
                        | ((p[2] - centre[2]).abs() > reach[2])));
            let contact = in_contact[l].load(Ordering::Relaxed);
            if contact || near_wall || b.wall_touch[l] != 0 {
                busy.push((l as u32, u8::from(contact) | (u8::from(near_wall) << 1)));
            }
        }
        let forced: Vec<(u32, [f64; 6], f64)> = busy
            .into_iter()
            .map(|(l, bits)| {
                let (l, contact, near_wall) = (l as usize, bits & 1 != 0, bits & 2 != 0);
                if contact {
                    in_contact[l].store(false, Ordering::Relaxed);
                }
                let (f, max_wall) = self.bead_forces(
                    b.first + l,
                    contact,
                    near_wall,
                    g6,
                    &mut b.wall_hist[l],
                    &mut b.wall_touch[l],
                );
                (l as u32, f, max_wall)
            })
            .collect();
        // Pass B. `next` is the next bead of `forced` (n past its end).
        let at = |k: usize| forced.get(k).map_or(n, |e| e.0 as usize);
        let (mut k, mut next) = (0, at(0));
        for l in 0..n {
            if l == next {
                let (_, f, max_wall) = forced[k];
                k += 1;
                next = at(k);
                integrate!(l, f, max_wall, true);
            } else {
                // A free bead: no pair, no wall now or at the last step. Its torque is
                // zero, so ω(t + δt/2) = ω(t − δt/2) + hw·0 is finite when that was,
                // and that was checked: at the step that last gave this bead a torque,
                // or at the first evaluation (`INITIAL`, from the given state) where the
                // spin is checked for every bead.
                integrate!(l, g6, f64::NEG_INFINITY, INITIAL);
            }
        }
        BlockOut { max_disp2, error }
    }
}
