//! Load balance of the two passes from their measured times (as LAMMPS's `balance`
//! with `weight time`): each thread's share of the pair pass (in tested pairs) and of the
//! bead pass (in beads plus list entries) is moved every [`WINDOW`] steps so that the
//! shares end at the same time. A share is timed from the start of its pass to its end
//! (`step.rs`): a share that a worker thread takes from the pool starts later, by that
//! thread's wake-up, and what costs wall time is the last share to end.
//!
//! The static cut (equal tested pairs; equal beads plus list entries) is right only on
//! average: a cluster, or the beads against a piston, make one share's work dearer, and
//! a host that slows one core makes that core's share dearer. On 2 threads at N = 5643
//! the static cut left the bead blocks of the gas ending 14 % apart and the pair shares
//! 8 % apart; moved by the times, both end within 2 % (docs/benchmarks.md, 2026-12-25,
//! "Load balance from measured times").
//!
//! Only the schedule depends on the clock: a pair's work is its own and each bead sums
//! its own forces in row order, so where the shares are cut changes no result (the
//! determinism of `mod.rs`; `tests/state_views.rs` runs 3 threads against 1 bit for bit).

/// Steps over which the shares' times are summed before the cuts move: long enough to
/// average out the clock and the host's jitter of single steps, short against the
/// interval between list builds (about 110 steps in the cluster).
pub(super) const WINDOW: u32 = 16;

/// Of the cut that equalises the window's times, the part taken at each move (the rest
/// stays where it was): a damping, so that one noisy window moves a cut only halfway.
const STEP: f64 = 0.5;

/// The shares of the two passes.
#[derive(Debug, Clone)]
pub(super) struct Balance {
    /// The pair pass's, one per thread, in tested pairs.
    pub(super) pairs: Shares,
    /// The bead pass's, one per block, in beads plus list entries.
    pub(super) beads: Shares,
    /// Steps summed in the current window.
    pub(super) steps: u32,
}

impl Balance {
    /// Equal shares: `threads` of the pairs and `blocks` of the beads.
    pub(super) fn new(threads: usize, blocks: usize) -> Self {
        Balance {
            pairs: Shares::equal(threads),
            beads: Shares::equal(blocks),
            steps: 0,
        }
    }
}

/// The shares of one pass: cumulative fractions `cut[0] = 0 < … < cut[T] = 1` of the
/// pass's work units, and the time each share took in the current window.
#[derive(Debug, Clone)]
pub(super) struct Shares {
    pub(super) cut: Vec<f64>,
    time: Vec<f64>,
    /// Each share's time since the world was made (s): the balance reached.
    total: Vec<f64>,
}

impl Shares {
    /// `threads` equal shares.
    pub(super) fn equal(threads: usize) -> Self {
        let t = threads.max(1);
        Shares {
            cut: (0..=t).map(|k| k as f64 / t as f64).collect(),
            time: vec![0.0; t],
            total: vec![0.0; t],
        }
    }

    /// Adds one step's time of each share.
    pub(super) fn add(&mut self, times: &[f64]) {
        for ((a, s), &t) in self.time.iter_mut().zip(&mut self.total).zip(times) {
            *a += t;
            *s += t;
        }
    }

    /// Moves the cuts towards equal times (a part [`STEP`] of the way) and clears the
    /// window's times.
    pub(super) fn rebalance(&mut self) {
        let target = equalize(&self.cut, &self.time);
        for (c, t) in self.cut.iter_mut().zip(target) {
            *c += STEP * (t - *c);
        }
        self.time.iter_mut().for_each(|t| *t = 0.0);
    }

    /// Each share's time since the world was made (s).
    pub(super) fn totals(&self) -> &[f64] {
        &self.total
    }
}

/// The cuts that give every share the same time when the cost per unit is uniform
/// within each share of `cut` (share k cost `time[k]`): the inverse of the piecewise
/// linear cumulative cost. Returns `cut` unchanged when a time is not finite and positive
/// (no measurement) or a share is empty.
pub(super) fn equalize(cut: &[f64], time: &[f64]) -> Vec<f64> {
    let t = time.len();
    let usable = t + 1 == cut.len()
        && time.iter().all(|x| x.is_finite() && *x > 0.0)
        && cut.windows(2).all(|w| w[1] > w[0]);
    if !usable {
        return cut.to_vec();
    }
    let total: f64 = time.iter().sum();
    let mut out = vec![cut[0]];
    // Walk the cumulative cost: share k spans cost [acc, acc + time[k]).
    let (mut k, mut acc) = (0usize, 0.0f64);
    for m in 1..t {
        let goal = total * m as f64 / t as f64;
        while k + 1 < t && acc + time[k] < goal {
            acc += time[k];
            k += 1;
        }
        let within = ((goal - acc) / time[k]).clamp(0.0, 1.0);
        out.push(cut[k] + within * (cut[k + 1] - cut[k]));
    }
    out.push(cut[t]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two shares cut at 0.5 whose times are 1 and 3: cost densities 2 and 6 per unit, so
    /// the half of the cost (2) ends 1/6 into the slow share, at 0.5 + 1/6.
    #[test]
    fn equalize_moves_the_cut_into_the_slow_share() {
        let c = equalize(&[0.0, 0.5, 1.0], &[1.0, 3.0]);
        assert_eq!(c.len(), 3);
        assert!((c[1] - (0.5 + 1.0 / 6.0)).abs() < 1e-15, "{c:?}");
        assert_eq!((c[0], c[2]), (0.0, 1.0));
    }

    /// Equal times leave the cuts where they are; four shares with one slow share give
    /// three equal-cost pieces of the piecewise-uniform cost.
    #[test]
    fn equalize_gives_equal_cost_under_piecewise_uniform_density() {
        let cut = [0.0, 0.25, 0.5, 0.75, 1.0];
        let same = equalize(&cut, &[2.0; 4]);
        for (a, b) in same.iter().zip(cut) {
            assert!((a - b).abs() < 1e-15);
        }
        let time = [1.0, 1.0, 4.0, 2.0];
        let c = equalize(&cut, &time);
        // The cost of each new share under the density of the old shares.
        let density: Vec<f64> = time.iter().map(|t| t / 0.25).collect();
        let cost_to = |x: f64| -> f64 {
            (0..4)
                .map(|k| density[k] * (x.min(cut[k + 1]) - cut[k]).max(0.0))
                .sum()
        };
        for w in c.windows(2) {
            let cost = cost_to(w[1]) - cost_to(w[0]);
            assert!((cost - 2.0).abs() < 1e-12, "{c:?}: share cost {cost}");
        }
    }

    #[test]
    fn equalize_keeps_the_cuts_without_a_measurement() {
        let cut = [0.0, 0.5, 1.0];
        assert_eq!(equalize(&cut, &[0.0, 1.0]), cut.to_vec());
        assert_eq!(equalize(&cut, &[f64::NAN, 1.0]), cut.to_vec());
        assert_eq!(equalize(&[0.0, 1.0], &[3.0]), vec![0.0, 1.0]);
    }

    /// With a fixed cost density (the slow half 3× the fast one), repeated windows bring
    /// the shares' times within 1 % of each other.
    #[test]
    fn rebalance_converges_to_equal_times() {
        let density = |x: f64| if x < 0.5 { 1.0 } else { 3.0 };
        let cost = |a: f64, b: f64| {
            // ∫ density over [a, b].
            let lo = (b.min(0.5) - a.min(0.5)).max(0.0);
            let hi = (b.max(0.5) - a.max(0.5)).max(0.0);
            lo * density(0.0) + hi * density(1.0)
        };
        let mut s = Shares::equal(2);
        for _ in 0..20 {
            let times: Vec<f64> = s.cut.windows(2).map(|w| cost(w[0], w[1])).collect();
            s.add(&times);
            s.rebalance();
        }
        let times: Vec<f64> = s.cut.windows(2).map(|w| cost(w[0], w[1])).collect();
        assert!((times[0] / times[1] - 1.0).abs() < 0.01, "{times:?}");
        assert!((s.cut[1] - 2.0 / 3.0).abs() < 0.01, "{:?}", s.cut);
    }
}
