//! The clustering criteria of a run, accumulated frame by frame (SPEC §2): phase-averaged
//! packing profiles → KS margin δ(ψ) → δmin, and Voronoi caged fraction per phase → φcaged.
//!
//! Memory is O(phases × slices), independent of the number of frames: a run never stores its
//! trajectory. Order of work per frame: validate (O(N)), two profiles (O(N)), and on caging
//! periods one bounded Voronoi tessellation (O(N log N), the expensive part).

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::ks::{kolmogorov_critical_value, ks_delta};
use crate::profile::add_packing_profile;
use crate::voronoi::caged_fraction_prefiltered_unchecked;
use crate::{AnalysisError, Frame};

/// Most slices of a profile ([`CriteriaConfig::slices`]).
pub const MAX_SLICES: usize = 10_000;
/// Most phases (frames per period, [`CriteriaConfig::phases`]).
pub const MAX_PHASES: usize = 10_000;

/// Options of the criteria. `Default` = the reference values of SPEC §2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CriteriaConfig {
    /// Number of equal slices `k` of the profile along x (≥ 2). Default: 40 (= Lx/d).
    pub slices: usize,
    /// Significance α of the KS threshold `T = Kα/√k`, in (0, 1). Default: 0.05.
    pub alpha: f64,
    /// Frames (phases ψ) per excitation period (≥ 1). Default: 60.
    pub phases: usize,
    /// Fixed geometric window `[lo, hi]` along x (m) for `delta_min_fixed`: the cell at rest,
    /// `[−Lx/2, +Lx/2]`. Default: (−0.02, 0.02).
    pub fixed_window: (f64, f64),
    /// `Tcaged`: a bead is caged when bead volume / Voronoi cell volume exceeds it, in (0, 1).
    /// Default: 0.285.
    pub caged_threshold: f64,
    /// State threshold on φcaged: cluster when `φcaged >` it, in [0, 1). Default: 0.05.
    pub phi_caged_threshold: f64,
    /// Voronoi (caging) on every m-th analysed period only (periods `p` with `p % m == 0`), all
    /// phases of those periods kept; the profiles use every frame. 1 = every period (≥ 1).
    /// Default: 1. Cost at N = 5643: ~105 ms CPU per Voronoi frame of a uniform gas and ~180 ms
    /// in a cluster (LIGGGHTS run, A = 5 mm, θ = π), against ~0.4 ms for the two profiles; so a
    /// run at 60 frames per period spends ≈ 6–11/m CPU-s per period on caging.
    pub caging_every: usize,
}

impl Default for CriteriaConfig {
    fn default() -> Self {
        Self {
            slices: 40,
            alpha: 0.05,
            phases: 60,
            fixed_window: (-0.02, 0.02),
            caged_threshold: 0.285,
            phi_caged_threshold: 0.05,
            caging_every: 1,
        }
    }
}

impl CriteriaConfig {
    /// Checks every option against its allowed range.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |name: &'static str, value: String, allowed: &'static str| {
            Err(AnalysisError::InvalidConfig {
                name,
                value,
                allowed,
            })
        };
        if self.slices < 2 {
            return bad(
                "slices",
                self.slices.to_string(),
                "need k >= 2 slices (reference: 40)",
            );
        }
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return bad(
                "alpha",
                self.alpha.to_string(),
                "need 0 < alpha < 1 (reference: 0.05)",
            );
        }
        if self.phases < 1 {
            return bad(
                "phases",
                self.phases.to_string(),
                "need at least 1 frame per period (reference: 60)",
            );
        }
        // The accumulator holds phases × slices sums: bound both before anything is allocated.
        if self.slices > MAX_SLICES {
            return bad(
                "slices",
                self.slices.to_string(),
                "at most 10000 slices (reference: 40 = Lx/d)",
            );
        }
        if self.phases > MAX_PHASES {
            return bad(
                "phases",
                self.phases.to_string(),
                "at most 10000 frames per period (reference: 60, the cameras' 900 frames/s at 15 Hz)",
            );
        }
        let (lo, hi) = self.fixed_window;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return bad(
                "fixed_window",
                format!("({lo}, {hi})"),
                "need finite lo < hi in m (reference: (-Lx/2, +Lx/2) = (-0.02, 0.02))",
            );
        }
        if !(self.caged_threshold > 0.0 && self.caged_threshold < 1.0) {
            return bad(
                "caged_threshold",
                self.caged_threshold.to_string(),
                "need 0 < Tcaged < 1 (reference: 0.285)",
            );
        }
        if !(self.phi_caged_threshold >= 0.0 && self.phi_caged_threshold < 1.0) {
            return bad(
                "phi_caged_threshold",
                self.phi_caged_threshold.to_string(),
                "need 0 <= threshold < 1 (reference: 0.05)",
            );
        }
        if self.caging_every < 1 {
            return bad(
                "caging_every",
                self.caging_every.to_string(),
                "need m >= 1 (1 = Voronoi on every period)",
            );
        }
        Ok(())
    }
}

/// State of the cell under one criterion. Serialised as `"gas"` / `"cluster"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Homogeneous granular gas (label 0).
    Gas,
    /// Dense cluster between the pistons (label 1).
    Cluster,
}

impl State {
    /// The ML label: 1 = cluster, 0 = gas.
    pub fn label(self) -> u8 {
        match self {
            State::Gas => 0,
            State::Cluster => 1,
        }
    }
}

impl std::fmt::Display for State {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            State::Gas => "gas",
            State::Cluster => "cluster",
        })
    }
}

/// Analysed periods between two prefix snapshots ([`PrefixCriteria`]).
pub const PREFIX_EVERY: usize = 10;

/// The phase-averaged criteria of the first `periods` analysed periods of a run (a prefix of the
/// same trajectory), every [`PREFIX_EVERY`] periods: what a shorter run of the same seed would
/// have found, so that a stopping rule or a shorter protocol can be replayed on a full run
/// without running it again.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrefixCriteria {
    /// Analysed periods in the prefix.
    pub periods: usize,
    /// δmin of the prefix (phase-averaged, piston gap).
    pub delta_min: f64,
    /// δmin of the prefix over the fixed window.
    pub delta_min_fixed: f64,
    /// φcaged of the prefix (phase-averaged over its caging periods).
    pub phi_caged: f64,
}

/// The criteria of one analysed period alone: its time series over a run shows whether the
/// state is stationary over the analysed window (the protocol study of `data/README.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PeriodCriteria {
    /// Analysed period (0-based, as passed to [`CriteriaAccumulator::add_frame`]).
    pub period: usize,
    /// min over the period's phases of δ(ψ), from that period's frames only (piston gap);
    /// `None` when no phase of the period held bead material.
    pub delta_min: Option<f64>,
    /// Phase ψ (rad) of `delta_min` (the first on ties). Absent in records of versions
    /// before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_min_phase: Option<f64>,
    /// Mean over the period's phases of the caged fraction (`None` off the caging periods).
    pub caged_mean: Option<f64>,
    /// Max over the period's phases of the caged fraction (`None` off the caging periods).
    pub caged_max: Option<f64>,
    /// Phase ψ (rad) of `caged_max` (the first on ties). Absent in records of versions before
    /// it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub caged_max_phase: Option<f64>,
}

/// The frame-wise estimators of a run: the extreme over every analysed frame, each frame on
/// its own (docs/physics.md, "The two KS estimators"), where [`Criteria::delta_min`] and
/// [`Criteria::phi_caged`] take the extreme over phases of per-phase averages. Both follow
/// from the per-period series alone ([`frame_wise`]), so that they can be re-derived from
/// the series of records written before they existed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameWise {
    /// min over every analysed frame of that frame's δ (piston gap); `None` without a frame
    /// that held bead material.
    pub delta_min: Option<f64>,
    /// Analysed period of `delta_min` (the first on ties).
    pub delta_min_period: Option<usize>,
    /// Phase ψ (rad) of `delta_min`; `None` from series that did not record it.
    pub delta_min_phase: Option<f64>,
    /// max over every Voronoi-analysed frame of that frame's caged fraction; `None` without
    /// a Voronoi frame.
    pub phi_caged: Option<f64>,
    /// Analysed period of `phi_caged` (the first on ties).
    pub phi_caged_period: Option<usize>,
    /// Phase ψ (rad) of `phi_caged`; `None` from series that did not record it.
    pub phi_caged_phase: Option<f64>,
}

/// The frame-wise estimators from a run's per-period series: each period already holds the
/// extreme over its own frames (one frame per phase), so the run's frame-wise extreme is the
/// extreme over its periods. Ties keep the first period.
pub fn frame_wise(series: &[PeriodCriteria]) -> FrameWise {
    let mut out = FrameWise {
        delta_min: None,
        delta_min_period: None,
        delta_min_phase: None,
        phi_caged: None,
        phi_caged_period: None,
        phi_caged_phase: None,
    };
    for s in series {
        if let Some(d) = s.delta_min
            && out.delta_min.is_none_or(|best| d < best)
        {
            out.delta_min = Some(d);
            out.delta_min_period = Some(s.period);
            out.delta_min_phase = s.delta_min_phase;
        }
        if let Some(c) = s.caged_max
            && out.phi_caged.is_none_or(|best| c > best)
        {
            out.phi_caged = Some(c);
            out.phi_caged_period = Some(s.period);
            out.phi_caged_phase = s.caged_max_phase;
        }
    }
    out
}

/// The criteria of a run (SPEC §2). Phases ψ are in radians, `ψ_p = 2π p / phases`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Criteria {
    /// `δmin = min_ψ δ(ψ)` over the instantaneous piston gap `[x2(t), x1(t)]` (the default).
    pub delta_min: f64,
    /// Phase ψ (rad, in [0, 2π)) where `delta_min` occurs (the first one on ties).
    pub delta_min_phase: f64,
    /// `δmin` over the fixed window [`CriteriaConfig::fixed_window`] (the cell at rest).
    pub delta_min_fixed: f64,
    /// Phase ψ (rad) where `delta_min_fixed` occurs.
    pub delta_min_fixed_phase: f64,
    /// `φcaged = max_ψ` caged fraction.
    pub phi_caged: f64,
    /// Phase ψ (rad) where `phi_caged` occurs (the first one on ties).
    pub phi_caged_phase: f64,
    /// KS state: cluster when `delta_min < 0`.
    pub state_ks: State,
    /// Caging state: cluster when `phi_caged > phi_caged_threshold`.
    pub state_caging: State,
    /// The frame-wise estimators: the minimum of δ and the maximum caged fraction over every
    /// analysed frame, each frame on its own ([`frame_wise`] of `series`).
    pub frame_wise: FrameWise,
    /// KS state of the frame-wise δmin: cluster when it is < 0.
    pub state_ks_frame: State,
    /// Caging state of the frame-wise φcaged: cluster when it is > `phi_caged_threshold`.
    pub state_caging_frame: State,
    /// δ(ψ) per phase over the instantaneous piston gap.
    pub delta: Vec<f64>,
    /// δ(ψ) per phase over the fixed window.
    pub delta_fixed: Vec<f64>,
    /// Caged fraction `Ncaged/N` per phase, averaged over the Voronoi-analysed periods.
    pub caged_fraction: Vec<f64>,
    /// Phase-averaged packing-fraction profile over the piston gap, `phases × slices`.
    pub profile: Vec<Vec<f64>>,
    /// Frames accumulated.
    pub frames: usize,
    /// Frames whose Voronoi tessellation was computed.
    pub voronoi_frames: usize,
    /// Each analysed period on its own, in order.
    #[serde(default)]
    pub series: Vec<PeriodCriteria>,
    /// The phase-averaged criteria of the run's prefixes of 10, 20, … analysed periods (those
    /// shorter than the run; a prefix whose phases lack a frame or a Voronoi frame is left out).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prefixes: Vec<PrefixCriteria>,
}

/// Accumulates the criteria frame by frame; [`finish`](Self::finish) gives the [`Criteria`].
#[derive(Clone, Debug)]
pub struct CriteriaAccumulator {
    cfg: CriteriaConfig,
    /// Σ over frames of the gap profile, `phases × slices`, row-major.
    profile_sum: Vec<f64>,
    /// Σ over frames of the fixed-window profile, `phases × slices`.
    fixed_sum: Vec<f64>,
    /// Frames per phase.
    profile_frames: Vec<usize>,
    /// Σ over Voronoi frames of the caged fraction, per phase.
    caged_sum: Vec<f64>,
    /// Voronoi frames per phase.
    caging_frames: Vec<usize>,
    beads: Option<usize>,
    last_time: Option<f64>,
    frames: usize,
    voronoi_frames: usize,
    /// The period being accumulated: its index, gap profile per phase (`phases × slices`,
    /// with the phases seen) and caged fraction per phase seen.
    current: Option<PeriodSums>,
    /// The closed periods.
    series: Vec<PeriodCriteria>,
    /// The prefix snapshots taken so far.
    prefixes: Vec<PrefixCriteria>,
}

/// One period's frames, for [`PeriodCriteria`].
#[derive(Clone, Debug)]
struct PeriodSums {
    period: usize,
    profile: Vec<f64>,
    seen: Vec<bool>,
    /// (phase, caged fraction) of each Voronoi frame of the period, in order.
    caged: Vec<(usize, f64)>,
}

impl PeriodSums {
    fn new(period: usize, phases: usize, slices: usize) -> Self {
        Self {
            period,
            profile: vec![0.0; phases * slices],
            seen: vec![false; phases],
            caged: Vec::new(),
        }
    }

    /// The period's criteria (δ over the phases it saw; NaN margins, from a phase without
    /// material, are skipped).
    fn close(&self, slices: usize, alpha: f64) -> PeriodCriteria {
        let phases = self.seen.len();
        let angle = |p: usize| TAU * p as f64 / phases as f64;
        let delta_min = min_margin(&self.profile, &self.seen, slices, alpha);
        let (caged_mean, caged_max) = if self.caged.is_empty() {
            (None, None)
        } else {
            let values = || self.caged.iter().map(|(_, c)| *c);
            let max = self
                .caged
                .iter()
                .copied()
                .reduce(|best, x| if x.1 > best.1 { x } else { best });
            (Some(values().sum::<f64>() / self.caged.len() as f64), max)
        };
        PeriodCriteria {
            period: self.period,
            delta_min: delta_min.map(|(_, d)| d),
            delta_min_phase: delta_min.map(|(p, _)| angle(p)),
            caged_mean,
            caged_max: caged_max.map(|(_, c)| c),
            caged_max_phase: caged_max.map(|(p, _)| angle(p)),
        }
    }
}

/// The first minimum over the phases seen of the KS margin δ of a phase-resolved profile
/// (`profile`: `seen.len() × slices`, row-major; NaN margins, from a phase without material,
/// skipped): `(phase, δ)`, or `None` when no phase seen has a finite margin. One period's δmin
/// (the accumulator's per-period series; the transient test of `stop = "decided"`).
pub fn min_margin(
    profile: &[f64],
    seen: &[bool],
    slices: usize,
    alpha: f64,
) -> Option<(usize, f64)> {
    seen.iter()
        .enumerate()
        .filter(|(_, seen)| **seen)
        .map(|(p, _)| {
            (
                p,
                ks_delta(&profile[p * slices..(p + 1) * slices], alpha).delta,
            )
        })
        .filter(|(_, d)| d.is_finite())
        .reduce(|best, x| if x.1 < best.1 { x } else { best })
}

impl CriteriaAccumulator {
    /// An empty accumulator; fails on an invalid configuration.
    pub fn new(cfg: CriteriaConfig) -> Result<Self, AnalysisError> {
        cfg.validate()?;
        let cells = cfg.phases * cfg.slices;
        Ok(Self {
            profile_sum: vec![0.0; cells],
            fixed_sum: vec![0.0; cells],
            profile_frames: vec![0; cfg.phases],
            caged_sum: vec![0.0; cfg.phases],
            caging_frames: vec![0; cfg.phases],
            cfg,
            beads: None,
            last_time: None,
            frames: 0,
            voronoi_frames: 0,
            current: None,
            series: Vec::new(),
            prefixes: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CriteriaConfig {
        &self.cfg
    }

    /// True when `add_frame` computes the Voronoi tessellation for frames of `period`.
    pub fn is_caging_period(&self, period: usize) -> bool {
        period.is_multiple_of(self.cfg.caging_every)
    }

    /// Adds one frame. `period` = index of the analysed period (0-based), `phase` = 0..phases.
    /// Frames must come in strictly increasing time with a constant bead count; every bead
    /// centre must lie within the walls. On error the accumulator is unchanged.
    pub fn add_frame(
        &mut self,
        period: usize,
        phase: usize,
        frame: &Frame,
    ) -> Result<(), AnalysisError> {
        self.check_frame(phase, frame)?;
        // The expensive, fallible part first, so that an error leaves no half-added frame.
        let caged = if self.is_caging_period(period) {
            Some(caged_fraction_prefiltered_unchecked(
                frame,
                self.cfg.caged_threshold,
            )?)
        } else {
            None
        };
        self.insert(period, phase, frame, caged);
        Ok(())
    }

    /// The caged fraction of a frame at this accumulator's threshold: what [`Self::add_frame`]
    /// computes on a caging period, for a caller that feeds the same frame to two
    /// accumulators ([`Self::add_frame_with_caged`]).
    pub fn caged_fraction(&self, frame: &Frame) -> Result<f64, AnalysisError> {
        frame.validate()?;
        caged_fraction_prefiltered_unchecked(frame, self.cfg.caged_threshold)
    }

    /// [`Self::add_frame`] with the frame's caged fraction computed by the caller
    /// ([`Self::caged_fraction`]), `Some` exactly on caging periods: the same sums, bit for bit.
    pub fn add_frame_with_caged(
        &mut self,
        period: usize,
        phase: usize,
        frame: &Frame,
        caged: Option<f64>,
    ) -> Result<(), AnalysisError> {
        self.check_frame(phase, frame)?;
        if caged.is_some() != self.is_caging_period(period) {
            return Err(AnalysisError::BadFrame {
                time: frame.time,
                reason: format!(
                    "period {period}: a caged fraction must be given exactly on caging periods (every {})",
                    self.cfg.caging_every
                ),
            });
        }
        self.insert(period, phase, frame, caged);
        Ok(())
    }

    /// The checks of [`Self::add_frame`] before anything is computed.
    fn check_frame(&self, phase: usize, frame: &Frame) -> Result<(), AnalysisError> {
        if phase >= self.cfg.phases {
            return Err(AnalysisError::PhaseOutOfRange {
                phase,
                phases: self.cfg.phases,
            });
        }
        frame.validate()?;
        if let Some(previous) = self.last_time
            && frame.time.partial_cmp(&previous) != Some(std::cmp::Ordering::Greater)
        {
            return Err(AnalysisError::NonMonotonicTime {
                time: frame.time,
                previous,
            });
        }
        if let Some(expected) = self.beads
            && expected != frame.len()
        {
            return Err(AnalysisError::BeadCountChanged {
                time: frame.time,
                expected,
                got: frame.len(),
            });
        }
        Ok(())
    }

    /// Adds a checked frame and its caged fraction (on caging periods).
    fn insert(&mut self, period: usize, phase: usize, frame: &Frame, caged: Option<f64>) {
        let k = self.cfg.slices;
        let row = phase * k..(phase + 1) * k;
        let w = frame.walls;
        if self.current.as_ref().is_none_or(|c| c.period != period) {
            if let Some(done) = self.current.take() {
                self.series.push(done.close(k, self.cfg.alpha));
                let n = self.series.len();
                if n.is_multiple_of(PREFIX_EVERY)
                    && let Ok(c) = self.finish()
                {
                    // The sums hold exactly the closed periods here: the frame being added
                    // is the first of a new period and is not in them yet.
                    self.prefixes.push(PrefixCriteria {
                        periods: n,
                        delta_min: c.delta_min,
                        delta_min_fixed: c.delta_min_fixed,
                        phi_caged: c.phi_caged,
                    });
                }
            }
            self.current = Some(PeriodSums::new(period, self.cfg.phases, k));
        }
        let current = self.current.as_mut().expect("set above");
        add_packing_profile(
            frame,
            w.x_lo,
            w.x_hi,
            &mut current.profile[row.clone()],
            1.0,
        );
        current.seen[phase] = true;
        if let Some(c) = caged {
            current.caged.push((phase, c));
        }
        // Added into the run's sum directly too (not as the period's row), so that the
        // run's criteria keep the rounding of versions without the series.
        add_packing_profile(
            frame,
            w.x_lo,
            w.x_hi,
            &mut self.profile_sum[row.clone()],
            1.0,
        );
        let (lo, hi) = self.cfg.fixed_window;
        add_packing_profile(frame, lo, hi, &mut self.fixed_sum[row], 1.0);
        self.profile_frames[phase] += 1;
        if let Some(c) = caged {
            self.caged_sum[phase] += c;
            self.caging_frames[phase] += 1;
            self.voronoi_frames += 1;
        }
        self.frames += 1;
        self.beads = Some(frame.len());
        self.last_time = Some(frame.time);
    }

    /// Frames accumulated so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The criteria of the frames so far. Every phase needs at least one frame, and at least
    /// one Voronoi frame (else [`AnalysisError::MissingPhases`]).
    pub fn finish(&self) -> Result<Criteria, AnalysisError> {
        let phases = self.cfg.phases;
        let k = self.cfg.slices;
        missing("profile", &self.profile_frames)?;
        missing("caging (Voronoi)", &self.caging_frames)?;
        let mean_rows = |sum: &[f64]| -> Vec<Vec<f64>> {
            (0..phases)
                .map(|p| {
                    let n = self.profile_frames[p] as f64;
                    sum[p * k..(p + 1) * k].iter().map(|s| s / n).collect()
                })
                .collect()
        };
        let profile = mean_rows(&self.profile_sum);
        let fixed = mean_rows(&self.fixed_sum);
        // Kα once (bisection), then T = Kα/√k as in `ks_delta`.
        debug_assert!(kolmogorov_critical_value(self.cfg.alpha).is_finite());
        let margins = |rows: &[Vec<f64>], what: &str| -> Result<Vec<f64>, AnalysisError> {
            rows.iter()
                .enumerate()
                .map(|(p, row)| {
                    let d = ks_delta(row, self.cfg.alpha).delta;
                    if d.is_finite() {
                        Ok(d)
                    } else {
                        Err(AnalysisError::BadFrame {
                            time: f64::NAN,
                            reason: format!(
                                "phase {p}: the {what} profile holds no bead material, so its KS margin is undefined"
                            ),
                        })
                    }
                })
                .collect()
        };
        let delta = margins(&profile, "piston-gap")?;
        let delta_fixed = margins(&fixed, "fixed-window")?;
        let caged_fraction: Vec<f64> = (0..phases)
            .map(|p| self.caged_sum[p] / self.caging_frames[p] as f64)
            .collect();
        let phase_angle = |p: usize| TAU * p as f64 / phases as f64;
        let (p_min, delta_min) = extreme(&delta, |a, b| a < b);
        let (p_fixed, delta_min_fixed) = extreme(&delta_fixed, |a, b| a < b);
        let (p_caged, phi_caged) = extreme(&caged_fraction, |a, b| a > b);
        let series: Vec<PeriodCriteria> = self
            .series
            .iter()
            .cloned()
            .chain(self.current.iter().map(|c| c.close(k, self.cfg.alpha)))
            .collect();
        let frame_wise = frame_wise(&series);
        let ks_state = |d: f64| {
            if d < 0.0 { State::Cluster } else { State::Gas }
        };
        let caging_state = |c: f64| {
            if c > self.cfg.phi_caged_threshold {
                State::Cluster
            } else {
                State::Gas
            }
        };
        Ok(Criteria {
            delta_min,
            delta_min_phase: phase_angle(p_min),
            delta_min_fixed,
            delta_min_fixed_phase: phase_angle(p_fixed),
            phi_caged,
            phi_caged_phase: phase_angle(p_caged),
            state_ks: ks_state(delta_min),
            state_caging: caging_state(phi_caged),
            // Every phase has a frame with material and a Voronoi frame (checked above), so
            // both frame-wise extremes exist.
            state_ks_frame: ks_state(frame_wise.delta_min.unwrap_or(f64::NAN)),
            state_caging_frame: caging_state(frame_wise.phi_caged.unwrap_or(f64::NAN)),
            frame_wise,
            delta,
            delta_fixed,
            caged_fraction,
            profile,
            frames: self.frames,
            voronoi_frames: self.voronoi_frames,
            series,
            prefixes: self.prefixes.clone(),
        })
    }
}

/// Index and value of the first extreme of `values` under `better(candidate, best)`.
fn extreme(values: &[f64], better: impl Fn(f64, f64) -> bool) -> (usize, f64) {
    let mut best = (0, values[0]);
    for (p, &v) in values.iter().enumerate().skip(1) {
        if better(v, best.1) {
            best = (p, v);
        }
    }
    best
}

/// Error when some phase has no frame.
fn missing(what: &'static str, counts: &[usize]) -> Result<(), AnalysisError> {
    /// How many missing phases the message lists.
    const LISTED: usize = 10;
    let missing: Vec<usize> = counts
        .iter()
        .enumerate()
        .filter(|(_, n)| **n == 0)
        .map(|(p, _)| p)
        .take(LISTED)
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(AnalysisError::MissingPhases {
            what,
            missing,
            phases: counts.len(),
        })
    }
}
