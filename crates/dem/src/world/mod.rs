//! [`World`]: owns the whole state (structure of arrays) and advances it with velocity
//! Verlet, translation and rotation. A step (`step.rs`, [`World::advance`]) is:
//!
//! 1. the list build (`build.rs`) when some bead has moved more than its own skin since
//!    the last one (each bead's skin is set at the build from its speed);
//! 2. the pair pass (`pair_pass.rs`): every touching pair's force and torque at x(t) from
//!    v(t − δt/2), ω(t − δt/2) and its tangential history;
//! 3. the bead pass (`bead_pass.rs`): each bead sums its pairs and the six walls (the
//!    pistons in closed form), then the kick to v(t), the kick to v(t + δt/2) (in place of
//!    v(t − δt/2)) and the drift to x(t + δt).
//!
//! The bead state, its construction and its public views are in `state.rs`; what the
//! step does not need (energies, overlaps, the pair forces for Newton's third law, the
//! diagnosis of an unstable bead, the dump) in `diagnostics.rs`.
//!
//! **Determinism**: each bead sums its own forces, over its own neighbour row sorted by
//! id, then the six walls, in a fixed order; a pair force is always evaluated with the
//! lower id as body a, so F_ij = −F_ji bit for bit. Results are therefore bit-identical
//! for any thread count, any Verlet skin, any storage order (the engine renumbers its
//! arrays in cell order at each list build, see `World::pos3`) and any machine with
//! IEEE-754 f64 (no fused multiply-add is requested).

/// The read-only context of the force pass, [`ForceCtx`], from world `$w`'s fields: a
/// macro, so that it borrows only the fields it names and leaves the pair arrays free
/// for the pair pass's `&mut` blocks.
macro_rules! force_ctx {
    ($w:expr, $walls:expr, $initial:expr, $pair_out:expr, $touching:expr) => {
        force_ctx!($w, $walls, $initial, $pair_out, $touching, &$w.half)
    };
    ($w:expr, $walls:expr, $initial:expr, $pair_out:expr, $touching:expr, $half:expr) => {
        ForceCtx {
            k: $w.k,
            step: $w.step,
            walls: $walls,
            initial: $initial,
            store_vel: false,
            id: &$w.id,
            pos3: &$w.pos3,
            half: $half,
            x_ref: &$w.x_ref,
            near_walls: &$w.near_walls,
            start: &$w.list.start,
            upper: &$w.list.upper,
            pair: &$w.list.pair,
            pairs: &$w.list.pairs,
            pair_out: $pair_out,
            touching: $touching,
            in_contact: &$w.in_contact,
            opened: &$w.opened,
        }
    };
}

mod balance;
mod bead_pass;
mod build;
mod diagnostics;
mod pair_pass;
mod state;
mod step;

pub use diagnostics::Overlap;

use std::sync::atomic::{AtomicBool, AtomicU32};

use crate::config::SimSetup;
use crate::contact::{ContactLaw, PairConstants};
use crate::neighbours::{CellGrid, VerletList};

/// Moment of inertia of a solid sphere, I = (2/5) m R².
pub const SPHERE_INERTIA_FACTOR: f64 = 0.4;

/// Names of the six walls, in the order of [`World::walls`].
pub const WALL_NAMES: [&str; 6] = [
    "left piston",
    "right piston",
    "wall y-",
    "wall y+",
    "wall z-",
    "wall z+",
];

/// When each share of the two passes ended, [`World::share_seconds`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShareSeconds {
    /// Each thread's share of the pair pass: seconds from the pass's start to the
    /// share's end, summed over the steps.
    pub pairs: Vec<f64>,
    /// The same for each block of the bead pass.
    pub beads: Vec<f64>,
}

/// The simulated cell: beads, walls, neighbour list and contact history.
pub struct World {
    setup: SimSetup,
    pool: std::sync::Arc<rayon::ThreadPool>,
    step: u64,
    /// Positions x(t) (m) as three arrays in id order, for readers ([`World::x`]):
    /// copied from `pos3` at the end of every [`World::advance`]. The force pass neither
    /// reads nor writes it: the step is bound by memory traffic, so x and v are written once
    /// per `advance`, not at every step.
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
    /// v(t − δt/2), ω(t − δt/2): the velocities the contacts at t see, which the bead
    /// pass overwrites in place with v(t + δt/2), ω(t + δt/2) once the pair pass is over
    /// (one array instead of two: 48 of the 176 bytes a bead the step read or wrote).
    half: Vec<[f64; 6]>,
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
    /// Bead–bead contacts opened by each bead since the world was made, by id (not by
    /// storage index, so the renumbering leaves it alone): a pair that touches at a step
    /// and did not at the one before adds one to both beads (the collision rate of the
    /// dynamic observables, [`World::contacts_opened`]). Counting writes nothing the
    /// physics reads.
    opened: Vec<AtomicU32>,
    list: VerletList,
    grid: CellGrid,
    /// Each bead's position at the last list build and 1/s², s its skin then: the bead
    /// pass measures the displacement and its share of the skin from one 32-byte entry.
    x_ref: Vec<[f64; 4]>,
    /// Each bead's skin s (m) at the last list build, storage order: its speed times
    /// [`build::SKIN_STEPS`] steps, between the base skin (half the configured skin) and
    /// [`build::SKIN_WIDE`] times it.
    skin: Vec<f64>,
    /// Which walls bead i may touch before the next list build (a bead moves less than
    /// its own skin s between builds): bit 0, a fixed wall (y or z): it was within R + s
    /// of one at the last build; bit 1, a piston: it was within R + s of the band that
    /// the piston sweeps over a period. A bead with neither bit, no touching pair and no
    /// wall contact at the last step is free: the bead pass tests no distance for it.
    near_walls: Vec<u8>,
    /// The bead pass's blocks (bounds in storage order), cut at the balance's fractions.
    blocks: Vec<usize>,
    /// The shares of the two passes, moved by their measured times.
    balance: balance::Balance,
    /// Each block's scratch of the bead pass (`ForceBlock::maybe`).
    maybe: Vec<Vec<u32>>,
    /// The pairs that the pair pass tests, [`VerletList::checked_bounds`] of `checked`:
    /// block b's are `up_blocks[2b]..up_blocks[2b + 1]`.
    up_blocks: Vec<usize>,
    /// The leading gap bins of each block that the pair pass tests
    /// ([`VerletList::bins_within`] of `moved`).
    checked: usize,
    /// The largest displacement over the bead's own skin since the last list build, over
    /// all beads and steps: the two beads of any pair have moved at most `moved` times
    /// their two skins in all.
    moved: f64,
    rebuilds: u64,
    /// The largest squared displacement of x(t + δt) from the last list build over the
    /// bead's own squared skin (ρ²).
    next_ratio2: f64,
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
    /// The configured skin (m): twice the base skin of a bead, the grid's cells 2R + skin.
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

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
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
    x_ref: &'a [[f64; 4]],
    near_walls: &'a [u8],
    start: &'a [u32],
    upper: &'a [u32],
    pair: &'a [u32],
    pairs: &'a [[u32; 2]],
    pair_out: &'a [[f64; 6]],
    touching: &'a [bool],
    in_contact: &'a [AtomicBool],
    /// [`World::opened`], by id.
    opened: &'a [AtomicU32],
}

/// The larger of `m` and `r`; a NaN counts as +∞ (it forces a rebuild and is reported at
/// the next step).
#[inline(always)]
pub(super) fn max_nan(m: f64, r: f64) -> f64 {
    let r = if r.is_nan() { f64::INFINITY } else { r };
    if r > m { r } else { m }
}
