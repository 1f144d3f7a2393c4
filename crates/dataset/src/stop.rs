//! The rule of `stop = "decided"` (docs/explore.md, "Stopping when decided"): a run whose
//! answer is known before the reference protocol's end stops there.
//!
//! - **The transient** ends at the first multiple of [`STOP_EVERY`] periods, from
//!   [`MIN_TRANSIENT`] on, where the packing profile is stationary: each period's own δmin
//!   (the KS margin of that period's phase-resolved profile, minimised over the phases) is
//!   compared between the last two blocks of [`STOP_EVERY`] periods by Welch's t, and the
//!   transient ends when |t| < [`TRANSIENT_Z`]. The grid's `transient` is the maximum.
//!   Successive periods are positively correlated, so the within-block variances understate
//!   the blocks' error and the test errs towards going on.
//! - **The analysis** then starts and ends at the first multiple of [`STOP_EVERY`] analysed
//!   periods where δmin and φcaged both lie beyond their thresholds by [`STOP_Z`] standard
//!   errors; the grid's `periods − transient` is the maximum. Each error is the larger of the
//!   replicas' seed-to-seed SD at 60 periods scaled by √(60/k) ([`STOP_NOISE`]) and the run's
//!   own batch-means error (δmin: the per-period δmin in blocks of [`BATCH_PERIODS`], at least
//!   two blocks; φcaged: the caging periods' largest caged fractions, at least
//!   [`MIN_CAGING_BATCHES`]). The floor holds where a few batches would understate the error;
//!   the batches hold where a run is noisier than the replicas. The checks run up to a
//!   window as long as the protocol's analysis (60 periods).
//! - **The fallback**: a run whose transient ended early and whose window is still undecided
//!   at its last check goes on to the protocol's end and reports the grid's window (from the
//!   grid's transient, accumulated beside its own from there on, one Voronoi pass for both):
//!   the full protocol's criteria bit for bit. The transient test looks at the profile only,
//!   and near the boundary the caged fraction keeps growing after the profile is stationary
//!   (at (2976, 5 mm, 0.375π and 0.75π) φcaged read 0.045 and 0.050 after 20 + 60 and 30 + 60
//!   periods against 0.069 and 0.089 after 60 + 60, same trajectories; docs/explore.md): a
//!   run the rule cannot decide is given the reference protocol.
//!
//! A decided run follows the trajectory of the full run of the same seed (the analysis
//! never feeds back into the engine), so the rule can be checked against full runs.

use granclust_analysis::{CriteriaConfig, Frame, PeriodCriteria, add_packing_profile, min_margin};

/// Periods between two checks (of the transient and of the analysis).
pub const STOP_EVERY: u32 = granclust_criteria::stop::CHECK_EVERY;
/// Standard errors beyond its threshold that decide a criterion.
pub const STOP_Z: f64 = granclust_criteria::stop::Z;
/// Seed-to-seed SD of δmin and φcaged at 60 analysed periods, on the shipped dataset's 27
/// replica points × 3 seeds: the explore specs' noise priors
/// ([`crate::explore::SHIPPED_NOISE_DELTA_MIN`], [`crate::explore::SHIPPED_NOISE_PHI_CAGED`]).
pub const STOP_NOISE: (f64, f64) = (
    crate::explore::SHIPPED_NOISE_DELTA_MIN,
    crate::explore::SHIPPED_NOISE_PHI_CAGED,
);
/// The shortest transient the rule allows (periods).
pub const MIN_TRANSIENT: u32 = 20;
/// |Welch t| between the last two blocks of per-period δmin below which the transient ends.
pub const TRANSIENT_Z: f64 = 2.0;
/// Periods per batch of the batch-means error of δmin.
pub const BATCH_PERIODS: usize = 5;
/// Fewest caging periods from which φcaged's batch-means error is taken.
pub const MIN_CAGING_BATCHES: usize = 3;

/// The stopping rule's decision after `periods` analysed periods, with its figures: what a
/// record keeps of why its run stopped (or went on).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StopDecision {
    /// Analysed periods at the check.
    pub periods: u32,
    /// δmin of those periods.
    pub delta_min: f64,
    /// Its standard error: the larger of the seed-to-seed SD at 60 periods × √(60/periods)
    /// and [`Self::delta_min_error_batch`].
    pub delta_min_error: f64,
    /// The run's own batch-means error of δmin (absent with fewer than two batches).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_min_error_batch: Option<f64>,
    /// φcaged of those periods.
    pub phi_caged: f64,
    /// Its standard error, likewise.
    pub phi_caged_error: f64,
    /// The run's own batch-means error of φcaged (absent with fewer than
    /// [`MIN_CAGING_BATCHES`] caging periods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_caged_error_batch: Option<f64>,
    /// Standard errors each must lie beyond its threshold ([`STOP_Z`]).
    pub z: f64,
    /// Both criteria beyond their thresholds by z standard errors.
    pub decided: bool,
    /// Periods of transient the run discarded before its analysis (the grid's `transient`
    /// when no test found the profile stationary). Absent in records before the transient
    /// test existed, whose transient was the grid's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transient: Option<TransientEnd>,
    /// True when the run's own window (after a transient that ended early) stayed undecided
    /// at every check up to the protocol's length, so the run went on to the protocol's end
    /// and reports the grid's window: the full protocol's criteria, bit for bit.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub full_window: bool,
}

/// How the transient of a `stop = "decided"` run ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TransientEnd {
    /// Periods discarded.
    pub periods: u32,
    /// True when the stationarity test ended it; false when it ran to the grid's maximum.
    pub stationary: bool,
    /// Each test: periods done and Welch's t between the last two blocks.
    pub tests: Vec<(u32, f64)>,
    /// Each transient period's own δmin, in order.
    pub delta_min: Vec<f64>,
}

/// The decision after `done` analysed periods from the criteria of those periods and their
/// per-period series.
pub fn stop_decision(
    delta_min: f64,
    phi_caged: f64,
    series: &[PeriodCriteria],
    done: u32,
) -> StopDecision {
    let scale = (60.0 / done as f64).sqrt();
    let phi_threshold = CriteriaConfig::default().phi_caged_threshold;
    let per_period: Vec<f64> = series.iter().filter_map(|p| p.delta_min).collect();
    let batch_means: Vec<f64> = per_period
        .chunks_exact(BATCH_PERIODS)
        .map(|b| b.iter().sum::<f64>() / b.len() as f64)
        .collect();
    let delta_min_error_batch = (batch_means.len() >= 2).then(|| standard_error(&batch_means));
    let caged: Vec<f64> = series.iter().filter_map(|p| p.caged_max).collect();
    let phi_caged_error_batch = (caged.len() >= MIN_CAGING_BATCHES).then(|| standard_error(&caged));
    let delta_min_error = (STOP_NOISE.0 * scale).max(delta_min_error_batch.unwrap_or(0.0));
    let phi_caged_error = (STOP_NOISE.1 * scale).max(phi_caged_error_batch.unwrap_or(0.0));
    StopDecision {
        periods: done,
        delta_min,
        delta_min_error,
        delta_min_error_batch,
        phi_caged,
        phi_caged_error,
        phi_caged_error_batch,
        z: STOP_Z,
        decided: delta_min.abs() > STOP_Z * delta_min_error
            && (phi_caged - phi_threshold).abs() > STOP_Z * phi_caged_error,
        transient: None,
        full_window: false,
    }
}

/// The standard error of the mean of `values` (sample SD / √n; n ≥ 2).
fn standard_error(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

/// Welch's t of the mean of `b` against that of `a` (∞ when both blocks are constant and
/// differ, 0 when they are constant and equal).
pub fn welch_t(a: &[f64], b: &[f64]) -> f64 {
    let stats = |v: &[f64]| {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var / n)
    };
    let ((ma, va), (mb, vb)) = (stats(a), stats(b));
    let diff = mb - ma;
    let se = (va + vb).sqrt();
    if se > 0.0 {
        diff / se
    } else if diff == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// Watches the transient of a `stop = "decided"` run: each period's phase-resolved packing
/// profile, its δmin at the period's end, and the stationarity test.
pub struct TransientWatch {
    slices: usize,
    alpha: f64,
    max: u32,
    /// The current period's profile per phase (`phases × slices`) and the phases seen.
    profile: Vec<f64>,
    seen: Vec<bool>,
    delta_min: Vec<f64>,
    tests: Vec<(u32, f64)>,
}

impl TransientWatch {
    /// A watch for `phases` frames a period and a transient of at most `max` periods.
    pub fn new(phases: usize, max: u32) -> Self {
        let cfg = CriteriaConfig::default();
        Self {
            slices: cfg.slices,
            alpha: cfg.alpha,
            max,
            profile: vec![0.0; phases * cfg.slices],
            seen: vec![false; phases],
            delta_min: Vec::new(),
            tests: Vec::new(),
        }
    }

    /// Adds the frame at `phase` of the current period.
    pub fn add_frame(&mut self, phase: usize, frame: &Frame) {
        let w = frame.walls;
        let row = &mut self.profile[phase * self.slices..(phase + 1) * self.slices];
        add_packing_profile(frame, w.x_lo, w.x_hi, row, 1.0);
        self.seen[phase] = true;
    }

    /// Closes the current period; returns the transient's end when it ends here.
    pub fn close_period(&mut self) -> Option<TransientEnd> {
        // The period's own δmin, as the accumulator's per-period series has it (NaN: no phase
        // with material, which the test then never calls stationary).
        let d = min_margin(&self.profile, &self.seen, self.slices, self.alpha)
            .map_or(f64::NAN, |(_, d)| d);
        self.delta_min.push(d);
        self.profile.fill(0.0);
        self.seen.fill(false);
        let done = self.delta_min.len() as u32;
        let block = STOP_EVERY as usize;
        let mut stationary = false;
        if done >= MIN_TRANSIENT && done.is_multiple_of(STOP_EVERY) && done < self.max {
            let last = &self.delta_min[self.delta_min.len() - 2 * block..];
            let t = welch_t(&last[..block], &last[block..]);
            self.tests.push((done, t));
            stationary = t.abs() < TRANSIENT_Z;
        }
        (stationary || done >= self.max).then(|| TransientEnd {
            periods: done,
            stationary,
            tests: self.tests.clone(),
            delta_min: self.delta_min.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Welch's t against a hand computation: means 1 and 2, variances 1 and 1, n = 3 each:
    /// t = 1 / √(1/3 + 1/3) = 1.2247.
    #[test]
    fn welch_t_matches_the_hand_computation() {
        let t = welch_t(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0]);
        assert!((t - 1.0 / (2.0f64 / 3.0).sqrt()).abs() < 1e-12, "{t}");
        assert_eq!(welch_t(&[1.0, 1.0], &[1.0, 1.0]), 0.0);
        assert_eq!(welch_t(&[1.0, 1.0], &[2.0, 2.0]), f64::INFINITY);
    }

    fn period(delta_min: f64, caged_max: Option<f64>) -> PeriodCriteria {
        PeriodCriteria {
            period: 0,
            delta_min: Some(delta_min),
            delta_min_phase: Some(0.0),
            caged_mean: caged_max,
            caged_max,
            caged_max_phase: caged_max.map(|_| 0.0),
        }
    }

    /// The error is the replicas' floor while the run's own batches are quieter, and the
    /// batches' when the run is noisier; with too few caging periods φcaged has no batch error.
    #[test]
    fn the_error_is_the_larger_of_the_floor_and_the_batch_means() {
        // 10 quiet periods: batch means 0.01 and 0.01 → batch error 0, the floor decides.
        let quiet: Vec<_> = (0..10).map(|_| period(0.01, None)).collect();
        let d = stop_decision(0.01, 0.2, &quiet, 10);
        assert_eq!(d.delta_min_error_batch, Some(0.0));
        assert!((d.delta_min_error - STOP_NOISE.0 * 6f64.sqrt()).abs() < 1e-15);
        assert_eq!(d.phi_caged_error_batch, None);
        assert!((d.phi_caged_error - STOP_NOISE.1 * 6f64.sqrt()).abs() < 1e-15);
        // 20 noisy periods: batch means 0.05, −0.05, 0.05, −0.05 → SD 0.0577, SE 0.0289.
        let noisy: Vec<_> = (0..20)
            .map(|i| period(if (i / 5) % 2 == 0 { 0.05 } else { -0.05 }, None))
            .collect();
        let d = stop_decision(0.05, 0.2, &noisy, 20);
        let se = (4.0 * 0.05f64.powi(2) / 3.0 / 4.0).sqrt();
        assert!((d.delta_min_error - se).abs() < 1e-12, "{d:?}");
        assert!(!d.decided, "0.05 is within 3 × 0.0289 of 0");
        // Three caging periods give φcaged a batch error.
        let caged: Vec<_> = [0.1, 0.3, 0.5].map(|c| period(0.05, Some(c))).to_vec();
        let d = stop_decision(0.05, 0.3, &caged, 30);
        assert!((d.phi_caged_error_batch.unwrap() - 0.2 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(d.phi_caged_error, d.phi_caged_error_batch.unwrap());
    }
}
