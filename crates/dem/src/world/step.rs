//! The step: [`World::advance`] runs steps on the pool; each one swaps in the look-ahead
//! state, rebuilds the list when needed (`build.rs`), then runs the pair pass
//! (`pair_pass.rs`) and the bead pass (`bead_pass.rs`) over their blocks in parallel.

use rayon::prelude::*;

use super::bead_pass::{BlockOut, ForceBlock};
use super::pair_pass::PairBlock;
use super::{ForceCtx, World, top_two};
use crate::error::StepError;
use crate::neighbours::split_by;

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

impl World {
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
    pub(super) fn force_pass(&mut self, initial: bool, store_vel: bool) -> Result<(), StepError> {
        let walls = self.wall_state(self.time());
        // Only the pairs that may touch: the leading gap bins of each block.
        let checked = self.list.bins_within(self.moved);
        if checked != self.checked {
            self.up_blocks = self.list.checked_bounds(checked);
            self.checked = checked;
        }
        let bounds = &self.blocks;
        let pair_bounds = &self.up_blocks;
        let ctx = force_ctx!(self, walls, initial, &[], &[]);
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
        let wall_hist_blocks = split_by(&mut self.wall_hist, bounds);
        let wall_touch_blocks = split_by(&mut self.wall_touch, bounds);
        let half_next_blocks = split_by(&mut self.half_next, bounds);
        let vel_blocks = split_each(&mut self.vel_store, bounds);
        let pos3_next_blocks = split_by(&mut self.pos3_next, bounds);
        let blocks: Vec<ForceBlock> = wall_hist_blocks
            .into_iter()
            .zip(wall_touch_blocks)
            .zip(half_next_blocks)
            .zip(vel_blocks)
            .zip(pos3_next_blocks)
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
}
