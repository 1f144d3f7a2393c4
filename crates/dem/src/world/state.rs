//! The bead state: a world built from an insertion or a given state, its thread pool,
//! the walls at an instant, and the public views of x(t), v(t) in id order.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

use super::{Kernel, SPHERE_INERTIA_FACTOR, ShareSeconds, WallState, World};
use crate::config::{SimSetup, piston_positions, piston_velocities, wall_positions};
use crate::error::ConfigError;
use crate::insertion::insert;
use crate::neighbours::{CellGrid, VerletList};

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
            half,
            wall_hist: vec![[[0.0; 3]; 6]; n],
            wall_touch: vec![0; n],
            in_contact: (0..n).map(|_| AtomicBool::new(false)).collect(),
            opened: (0..n).map(|_| AtomicU32::new(0)).collect(),
            radius: vec![r; n],
            list: VerletList::default(),
            grid,
            x_ref: vec![[0.0; 4]; n],
            skin: vec![0.5 * skin; n],
            near_walls: vec![3; n],
            blocks: Vec::new(),
            balance: super::balance::Balance::new(
                threads,
                (threads * super::build::BLOCKS_PER_THREAD).clamp(1, n.max(1)),
            ),
            maybe: Vec::new(),
            up_blocks: Vec::new(),
            checked: usize::MAX,
            moved: 0.0,
            rebuilds: 0,
            next_ratio2: 0.0,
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

    pub(super) fn wall_state(&self, t: f64) -> WallState {
        let c = self.setup.config();
        let (vl, vr) = piston_velocities(c, t);
        WallState {
            pos: wall_positions(c, t),
            v_lo: vl,
            v_hi: vr,
        }
    }

    /// The innermost positions of the two pistons over a period (x_left's largest,
    /// x_right's smallest) (m): the walls of `wall_state` never come nearer the centre.
    pub(super) fn piston_band(&self) -> (f64, f64) {
        let c = self.setup.config();
        let reach = match c.piston_motion {
            crate::config::PistonMotion::Fixed => 0.0,
            crate::config::PistonMotion::Sinusoidal => c.amplitude.abs(),
        };
        (-0.5 * c.cell.lx + reach, 0.5 * c.cell.lx - reach)
    }

    /// Copies x(t) from `pos3` and v(t) from `vel_store` into the public arrays, in
    /// id order.
    pub(super) fn publish(&mut self) {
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

    /// Runs `f` on the engine's thread pool (the run's `threads`), so that the rayon work
    /// inside it, such as the live criteria's Voronoi cells, uses those threads and no
    /// others (rayon's global pool has one thread per core).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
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

    /// Bead–bead contacts each bead has opened since the world was made, by id: a pair
    /// that touches at a step and did not at the step before counts one collision for each
    /// of its beads (a contact still open at a list build keeps its count: the build
    /// carries its history). Differences between two frames give the collisions of the
    /// interval; the count wraps at 2³² (use `wrapping_sub`).
    pub fn contacts_opened(&self) -> Vec<u32> {
        self.opened
            .iter()
            .map(|c| c.load(Ordering::Relaxed))
            .collect()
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

    /// Cutoff 2R + skin of the last list build (m): that of a pair of two beads with the
    /// base skin; a pair is listed when closer than 2R + s_i + s_j
    /// ([`World::neighbour_skins`]).
    pub fn neighbour_cutoff(&self) -> f64 {
        self.list.cutoff
    }

    /// Each bead's own skin s_i at the last list build (m), in id order: its speed then
    /// times a fixed number of steps, between half the configured skin and three times
    /// that.
    pub fn neighbour_skins(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        for (k, &g) in self.id.iter().enumerate() {
            out[g as usize] = self.skin[k];
        }
        out
    }

    /// Number of Verlet-list builds so far (including the initial one).
    pub fn rebuild_count(&self) -> u64 {
        self.rebuilds
    }

    /// For each thread's share of the pair pass and each block of the bead pass, the
    /// seconds from the start of the pass to the end of the share, summed over the steps
    /// since the world was made (measured with more than one thread only; zeros
    /// otherwise): how even the balance (`balance.rs`) keeps them.
    pub fn share_seconds(&self) -> ShareSeconds {
        ShareSeconds {
            pairs: self.balance.pairs.totals().to_vec(),
            beads: self.balance.beads.totals().to_vec(),
        }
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
}
