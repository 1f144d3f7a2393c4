//! The step: [`World::advance`] runs steps on the pool; each one swaps in the look-ahead
//! positions, rebuilds the list when needed (`build.rs`), then runs the pair pass
//! (`pair_pass.rs`) over the threads' shares of the pairs it tests and the bead pass
//! (`bead_pass.rs`) over its blocks, in parallel; the shares of both passes follow their
//! measured times (`balance.rs`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::balance::WINDOW;
use super::bead_pass::{BlockOut, ForceBlock};
use super::pair_pass::PairBlock;
use super::{ForceCtx, World, max_nan};
use crate::error::StepError;
use crate::neighbours::split_by;

/// The list is rebuilt when some bead's squared displacement over its squared skin
/// exceeds this: one, less a margin far above the rounding of the test.
const REBUILD_RATIO2: f64 = 1.0 - 1e-9;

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
            keep_warm(|| {
                for s in 0..steps {
                    self.step_inner(s + 1 == steps)?;
                }
                Ok(())
            })
        });
        self.publish();
        out
    }

    /// One step; `store_vel`: also write v(t) (the last step of an `advance`).
    fn step_inner(&mut self, store_vel: bool) -> Result<(), StepError> {
        std::mem::swap(&mut self.pos3, &mut self.pos3_next);
        self.step += 1;
        // A pair outside the list (farther than 2R + s_a + s_b at the build) can touch
        // only once its two beads have moved more than s_a + s_b in all: rebuild when some
        // bead has moved more than its own skin (a NaN is stored as ∞, so it rebuilds too).
        if self.next_ratio2 > REBUILD_RATIO2 {
            self.rebuild();
        } else {
            self.moved = self.moved.max(self.next_ratio2.sqrt());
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
        // may touch. The tested pairs (those of the leading bins of every block) are
        // shared out in pair order, in the counts the balance sets: thread t takes the
        // pieces `cuts[..]` between its share's bounds (a pair's work is its own, so how
        // the pairs are shared changes no result).
        let threads = self.setup.threads().max(1);
        let cuts = share_tested(pair_bounds, &self.balance.pairs.cut);
        // The shares' times steer the balance (`balance.rs`); one thread has nothing to
        // balance and reads no clock.
        let timed = threads > 1;
        let mut pieces: Vec<Vec<PairBlock>> = (0..threads).map(|_| Vec::new()).collect();
        for (bi, ((hist, pair_out), touching)) in split_by(&mut self.list.hist, &cuts.bounds)
            .into_iter()
            .zip(split_by(&mut self.list.pair_out, &cuts.bounds))
            .zip(split_by(&mut self.list.touching, &cuts.bounds))
            .enumerate()
        {
            if let Some(t) = cuts.thread[bi] {
                pieces[t].push(PairBlock {
                    first: cuts.bounds[bi],
                    hist,
                    pair_out,
                    touching,
                });
            }
        }
        let fork = timed.then(Instant::now);
        let (pair_errors, pair_times): (Vec<Option<StepError>>, Vec<f64>) = pieces
            .into_par_iter()
            .map(|blocks| {
                let e = blocks.into_iter().filter_map(|b| ctx.run_pairs(b)).next();
                (e, since(fork))
            })
            .unzip();
        // Pass 2: each bead sums its pairs (in row order) and walls, then kicks and drifts.
        // v(t) is stored at the last step, and at any step whose pair pass found an error.
        let store_vel = store_vel || initial || pair_errors.iter().any(Option::is_some);
        // A context of its own, without `half` (each block has its beads' v(t − δt/2) in
        // `ForceBlock::half`, which it overwrites).
        let ctx = ForceCtx {
            store_vel,
            ..force_ctx!(
                self,
                walls,
                initial,
                &self.list.pair_out,
                &self.list.touching,
                &[]
            )
        };
        let wall_hist_blocks = split_by(&mut self.wall_hist, bounds);
        let wall_touch_blocks = split_by(&mut self.wall_touch, bounds);
        let half_blocks = split_by(&mut self.half, bounds);
        let vel_blocks = split_each(&mut self.vel_store, bounds);
        let pos3_next_blocks = split_by(&mut self.pos3_next, bounds);
        self.maybe.resize_with(bounds.len() - 1, Vec::new);
        let blocks: Vec<ForceBlock> = wall_hist_blocks
            .into_iter()
            .zip(wall_touch_blocks)
            .zip(half_blocks)
            .zip(vel_blocks)
            .zip(pos3_next_blocks)
            .zip(self.maybe.iter_mut())
            .enumerate()
            .map(
                |(bi, (((((wall_hist, wall_touch), half), vel), pos3_next), maybe))| ForceBlock {
                    first: bounds[bi],
                    wall_hist,
                    wall_touch,
                    vel,
                    half,
                    pos3_next,
                    maybe,
                },
            )
            .collect();
        let fork = timed.then(Instant::now);
        let (outs, bead_times): (Vec<BlockOut>, Vec<f64>) = blocks
            .into_par_iter()
            .map(|b| {
                let out = match (ctx.initial, ctx.store_vel) {
                    (false, false) => ctx.run_block::<false, false>(b),
                    (false, true) => ctx.run_block::<false, true>(b),
                    (true, _) => ctx.run_block::<true, true>(b),
                };
                (out, since(fork))
            })
            .unzip();
        if timed {
            self.balance.pairs.add(&pair_times);
            self.balance.beads.add(&bead_times);
            self.balance.steps += 1;
            if self.balance.steps >= WINDOW {
                self.balance.steps = 0;
                self.balance.pairs.rebalance();
                self.balance.beads.rebalance();
                self.blocks = self.bead_blocks();
            }
        }
        self.next_ratio2 = outs.iter().fold(0.0, |m, o| max_nan(m, o.max_ratio2));
        let first_pair_error = pair_errors.into_iter().flatten().next();
        match first_pair_error.or_else(|| outs.into_iter().find_map(|o| o.error)) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// The looks for work (about 0.1 µs each) that a thread kept warm makes without a system
/// call before it yields the core at each further look: about 25 µs, longer than the gaps
/// between a step's passes, shorter than a list build's serial stretches.
const SPINS_BEFORE_YIELD: u32 = 256;

/// Runs `work` on this thread while every other thread of the pool stays awake, taking the
/// pool's jobs as soon as they appear: each of them runs a job that loops on
/// [`rayon::yield_now`] (which runs any pending job, such as a pass's share, or returns at
/// once) until `work` is done. Left to itself, an idle rayon thread asks the kernel to yield
/// (a system call) between looks for work and falls asleep after about 32 of them, so that a
/// pass's share waited for its thread's next look, and every list build, whose serial
/// stretches (the counting sort, the prefix sums, the scatter) outlast those looks, put the
/// other threads to sleep, to be woken by a system call at its next parallel part: 550 to
/// 2366 context switches in one clustered period on 2 threads (`perf stat -e
/// context-switches`), 189 kept warm. A thread kept warm looks without a system call for
/// [`SPINS_BEFORE_YIELD`] looks, then yields the core at each look (as rayon's idle loop
/// does) but never sleeps. Which thread runs which share changes no result. Only with no more
/// threads than the machine's cores: a thread that spins on a shared core would take it
/// from one that works.
fn keep_warm<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    // The machine's cores, read once: `available_parallelism` reads the affinity mask and
    // the cgroup's quota files, 33 µs a call here, which a loop of `step` would pay per step.
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    let others = rayon::current_num_threads().saturating_sub(1);
    if others == 0
        || others
            >= *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, usize::from))
    {
        return work();
    }
    let done = AtomicBool::new(false);
    let owner = rayon::current_thread_index();
    rayon::scope(|s| {
        for _ in 0..others {
            s.spawn(|_| {
                // The owner takes back a spinner that no other thread took while it waits
                // at a join inside `work`: it must not spin for itself.
                if rayon::current_thread_index() == owner {
                    return;
                }
                let mut idle = 0u32;
                while !done.load(Ordering::Acquire) {
                    if rayon::yield_now() == Some(rayon::Yield::Executed) {
                        idle = 0;
                    } else if idle < SPINS_BEFORE_YIELD {
                        idle += 1;
                        std::hint::spin_loop();
                    } else {
                        // A long serial stretch: let the kernel run another thread, if
                        // any wants the core, but do not sleep.
                        std::thread::yield_now();
                    }
                }
            });
        }
        let out = work();
        done.store(true, Ordering::Release);
        out
    })
}

/// Seconds from `fork` (the start of a parallel pass) to now; 0 without a clock. A share
/// is timed from the fork, not from its own start: what the balance should even out is
/// when the shares end, and the share that a worker thread takes from the pool starts
/// that thread's wake-up later.
fn since(fork: Option<Instant>) -> f64 {
    fork.map_or(0.0, |f| f.elapsed().as_secs_f64())
}

/// The tested pairs of the pair pass cut among the threads: `bounds` cut the pair arrays
/// into pieces (ascending, first 0, last the pair count); `thread[k]` is the thread that
/// tests piece k, `None` for an untested piece.
struct Pieces {
    bounds: Vec<usize>,
    thread: Vec<Option<usize>>,
}

/// Cuts the tested ranges `[s0, e0, s1, e1, …]` (the untested pairs between them; the last
/// one, up to the pair count, is `pair_count − e_last`) into one share per thread, in pair
/// order: thread t tests the tested pairs from fraction `cut[t]` to `cut[t + 1]` of their
/// count (`cut`: the pair pass's [`Shares`](super::balance::Shares) cuts, 0 … 1).
fn share_tested(checked: &[usize], cut: &[f64]) -> Pieces {
    let threads = cut.len().saturating_sub(1).max(1);
    let ranges: Vec<[usize; 2]> = checked.chunks(2).map(|c| [c[0], c[1]]).collect();
    let total: usize = ranges.iter().map(|r| r[1] - r[0]).sum();
    // ends[t]: the tested pairs before share t + 1 starts (the last share ends at total).
    let ends: Vec<usize> = (1..=threads)
        .map(|t| match cut.get(t) {
            Some(&c) if t < threads => ((c * total as f64).round() as usize).min(total),
            _ => total,
        })
        .collect();
    let mut bounds = vec![0usize];
    let mut thread = Vec::new();
    let push = |end: usize, owner: Option<usize>, bounds: &mut Vec<usize>, thread: &mut Vec<_>| {
        if end > *bounds.last().unwrap_or(&0) {
            bounds.push(end);
            thread.push(owner);
        }
    };
    let (mut seen, mut t) = (0usize, 0usize);
    for r in &ranges {
        push(r[0], None, &mut bounds, &mut thread);
        let mut at = r[0];
        while at < r[1] {
            // The first share that has not had all its pairs (the last one always has
            // room while pairs remain: its end is total).
            while t + 1 < threads && seen >= ends[t] {
                t += 1;
            }
            let end = (at + ends[t].saturating_sub(seen)).min(r[1]).max(at + 1);
            seen += end - at;
            push(end, Some(t), &mut bounds, &mut thread);
            at = end;
        }
    }
    Pieces { bounds, thread }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `keep_warm` returns what its work returns and ends its spinners, also when the work
    /// forks inside (the owner may take back a spinner while it waits at a join), on pools of
    /// one, two and more threads than cores.
    #[test]
    fn keep_warm_runs_nested_work_and_ends() {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        for threads in [1, 2, cores + 1] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for round in 0..200u64 {
                let sum = pool.install(|| {
                    keep_warm(|| {
                        let (a, b) = rayon::join(
                            || (0..1000u64).into_par_iter().sum::<u64>(),
                            || (0..round).sum::<u64>(),
                        );
                        a + b
                    })
                });
                assert_eq!(sum, 499_500 + round * round.saturating_sub(1) / 2);
            }
        }
    }

    /// Every tested pair goes to exactly one thread, in order, with the counts the cuts
    /// give; the untested pairs to none.
    #[test]
    fn share_tested_follows_the_cuts() {
        // Tested: 0..10, 20..30, 40..45 (25 pairs); untested 10..20, 30..40.
        let checked = [0, 10, 20, 30, 40, 45];
        let p = share_tested(&checked, &[0.0, 0.6, 1.0]);
        let mut counts = [0usize; 2];
        let mut last = 0;
        for (w, owner) in p.bounds.windows(2).zip(&p.thread) {
            match owner {
                Some(t) => {
                    assert!(*t >= last, "shares in pair order");
                    last = *t;
                    counts[*t] += w[1] - w[0];
                    assert!(checked.chunks(2).any(|c| c[0] <= w[0] && w[1] <= c[1]));
                }
                None => assert!(checked.chunks(2).all(|c| w[1] <= c[0] || c[1] <= w[0])),
            }
        }
        assert_eq!(counts, [15, 10]);
        assert_eq!(*p.bounds.last().unwrap(), 45);
        // Equal cuts among three threads of 25 pairs: 8, 9, 8 (rounding of 8.33, 16.67).
        let p = share_tested(&checked, &[0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
        let mut counts = [0usize; 3];
        for (w, owner) in p.bounds.windows(2).zip(&p.thread) {
            if let Some(t) = owner {
                counts[*t] += w[1] - w[0];
            }
        }
        assert_eq!(counts, [8, 9, 8]);
    }
}
