//! The list build of a step: binning, the renumbering of the storage in cell order, the
//! Verlet list, the blocks of the two passes and the gap sort of the pairs.

use super::World;
use super::max_nan;

/// A bead's skin at a list build is its speed times this many steps (docs/benchmarks.md,
/// "Figures behind the engine's constants"): a bead in free flight then reaches its skin
/// after about as many steps, whatever its speed, so that the few fast beads near the
/// pistons no longer set the interval between builds for all the others.
pub(super) const SKIN_STEPS: f64 = 200.0;

/// The largest skin, in base skins (half the configured skin): a wider bead searches more
/// grid cells at the build, and the fastest beads (a bead struck by a piston) would widen
/// it without bound.
pub(super) const SKIN_WIDE: f64 = 3.0;

/// Blocks of beads per worker thread in the parallel loops. One block per thread keeps
/// each thread on the same part of the arrays at every step (its own cache): the fastest
/// count measured (docs/benchmarks.md, "Figures behind the engine's constants").
pub(super) const BLOCKS_PER_THREAD: usize = 1;

/// The storage is renumbered in cell order at every `RENUMBER_EVERY`-th list build: the
/// renumbering copies about 2 MB at N = 5643, and one build in 16 was the fastest measured
/// (docs/benchmarks.md, "Figures behind the engine's constants").
const RENUMBER_EVERY: u64 = 16;

impl World {
    /// The bead pass's blocks: bounds in storage order that cut the beads plus their list
    /// entries (a first measure of a bead's work) at the balance's fractions
    /// (`balance.rs`), which the measured times then move.
    pub(super) fn bead_blocks(&self) -> Vec<usize> {
        let n = self.len();
        let cut = &self.balance.beads.cut;
        let total = n + self.list.j.len();
        let mut blocks = vec![0usize];
        let mut i = 0usize;
        for &c in &cut[1..cut.len() - 1] {
            let target = ((c * total as f64).round() as usize).min(total);
            while i < n && i + self.list.start[i] as usize <= target {
                i += 1;
            }
            blocks.push(i.max(*blocks.last().unwrap_or(&0)));
        }
        blocks.push(n);
        blocks
    }

    /// Bins the beads, renumbers the storage in cell order (at one build in
    /// [`RENUMBER_EVERY`]), and builds the list.
    pub(super) fn rebuild(&mut self) {
        for (i, p) in self.pos3.iter().enumerate() {
            for c in 0..3 {
                self.list_pos[c][i] = p[c];
            }
        }
        let [x, y, z] = &self.list_pos;
        self.grid.bin(x, y, z);
        // Stored bead k becomes the k-th of the cell order. Inside a step the look-ahead
        // buffer is stale, but between steps (`rebuild_neighbours`) it holds x(t + δt), and
        // `half` v(t + δt/2): they move too. The `in_contact` flags are all clear here.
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
        // Each bead's skin: its speed v(t − δt/2) times SKIN_STEPS steps, between the base
        // skin and SKIN_WIDE base skins (a non-finite speed gets the base skin; the
        // step reports it).
        let base = 0.5 * self.k.skin;
        let per_speed = SKIN_STEPS * self.k.dt;
        for (s, h) in self.skin.iter_mut().zip(&self.half) {
            let v = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt() * per_speed;
            *s = if v > base {
                v.min(SKIN_WIDE * base)
            } else {
                base
            };
        }
        let [x, y, z] = &self.list_pos;
        self.list.rebuild(
            &self.grid,
            x,
            y,
            z,
            &self.id,
            2.0 * self.k.r,
            &self.skin,
            base,
        );
        for ((r, p), s) in self.x_ref.iter_mut().zip(&self.pos3).zip(&self.skin) {
            *r = [p[0], p[1], p[2], 1.0 / (s * s)];
        }
        // The displacements of the look-ahead x(t + δt) from the new reference: between
        // steps (`rebuild_neighbours`) the next step's rebuild test and pair count need
        // them; inside a step the force pass that follows overwrites them.
        self.next_ratio2 = self
            .pos3_next
            .iter()
            .zip(&self.x_ref)
            .fold(0.0, |m, (q, r)| {
                let d2 = (q[0] - r[0]).powi(2) + (q[1] - r[1]).powi(2) + (q[2] - r[2]).powi(2);
                max_nan(m, d2 * r[3])
            });
        let walls = self.wall_state(self.time()).pos;
        // The pistons' innermost positions over a period, and a reach that adds to it a
        // thousandth of R: more than the margin of the bead pass's exact test (R·10⁻⁹) and
        // the rounding of its centre and half-width, so that a bead without bit 1 fails
        // that test whatever the phase.
        let (lo_max, hi_min) = self.piston_band();
        for ((flag, p), s) in self.near_walls.iter_mut().zip(&self.pos3).zip(&self.skin) {
            // A bead moves less than its skin before the next build. A margin far above
            // the rounding of the distances and of the displacement test.
            let reach = self.k.r + s * (1.0 + 1e-9) + 1e-12;
            let reach_piston = reach + 1e-3 * self.k.r;
            let far_fixed = p[1] - walls[2] > reach
                && walls[3] - p[1] > reach
                && p[2] - walls[4] > reach
                && walls[5] - p[2] > reach;
            let far_pistons = p[0] - lo_max > reach_piston && hi_min - p[0] > reach_piston;
            *flag = u8::from(!far_fixed) | (u8::from(!far_pistons) << 1);
        }
        self.blocks = self.bead_blocks();
        let nb = self.blocks.len() - 1;
        // The pair pass has blocks of its own, of equal numbers of pairs (a pair's work
        // does not depend on which block holds it), each sorted by gap.
        let pairs = self.list.pairs.len();
        let [x, y, z] = &self.list_pos;
        self.list.sort_by_gap(
            x,
            y,
            z,
            2.0 * self.k.r,
            &self.skin,
            (0..=nb).map(|b| pairs * b / nb).collect(),
        );
        self.moved = 0.0;
        self.checked = usize::MAX;
        self.rebuilds += 1;
    }
}
