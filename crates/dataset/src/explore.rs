//! Explore folders: an adaptive sweep whose rounds the explorer
//! (`granclust-explore`) proposes from the runs so far, run by the sweep machinery.
//!
//! ```text
//! DIR/explore.toml        the spec (the folder is bound to it)
//! DIR/plan.json           a sweep plan of every run proposed so far (extended per round)
//! DIR/rounds/NNN.json     round k: its runs (plan indices), the fit it came from, the
//!                         uncertain share before it; the last one may say `stopped`
//! DIR/points/             the sweep's point files (see `store`)
//! ```
//!
//! [`step`] is the whole state machine: it looks at the folder and either names the points
//! of the current round still to run, or fits and writes the next round (the round file
//! first, then the plan, both atomically), or says the exploration is finished. A
//! proposal depends only on the spec and the finished runs, so a folder killed at any
//! moment and resumed proposes the rounds an uninterrupted one does. Since the folder is a
//! sweep folder, `sweep run | status | collect | slurm` work on it unchanged.
//!
//! ```toml
//! name = "slice-30hz"
//! criteria = ["ks", "caging"]
//! [axes]
//! n_particles = { min = 1834, max = 3738 }   # a range to search (integers)
//! amplitude_mm = { min = 2.0, max = 5.0 }
//! phase_shift_pi = 1.0                       # a number: the axis is fixed
//! [protocol]                                 # as in a grid
//! periods = 120
//! transient = 60
//! frames_per_period = 60
//! caging_every = 10
//! [physics]                                  # as in a grid
//! frequency_hz = 30.0
//! [seeds]
//! base = 20261222
//! [explore]
//! budget = 36                 # runs in all, round 0 included
//! initial = 12                # round 0: a maximin Latin hypercube
//! batch = 6                   # runs per later round
//! stop_uncertain_share = 0.02 # stop when under 2 % of the box is uncertain
//! ```

use std::fmt;
use std::path::{Path, PathBuf};

use granclust_explore::acquire::{Criterion, UNCERTAIN_P, Uncertainty};
use granclust_explore::design;
use granclust_explore::domain::{Axis, Domain};
use granclust_explore::propose::{self, Observation, Proposal, ProposeOptions};
use granclust_explore::splitmix64;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::grid::{
    Axes, AxisSpec, Grid, GridPoint, GridSpec, Physics, Protocol, Seeds, point_seed,
};
use crate::plan::{PLAN_FORMAT, Plan};
use crate::record::RunConfig;
use crate::store::{self, SweepError};

/// The spec's file name inside the folder.
pub const SPEC_FILE: &str = "explore.toml";
/// Sub-folder of the round files.
pub const ROUNDS_DIR: &str = "rounds";
/// Seed-to-seed SD of δmin in the shipped dataset (`data/vipgran-693.csv`: pooled over
/// its 27 points with three seeds; recomputed by `granclust explore --oracle`), the
/// default centre of the KS noise prior.
pub const SHIPPED_NOISE_DELTA_MIN: f64 = 0.002_394;
/// Seed-to-seed SD of φcaged in the shipped dataset (same points), the caging prior's.
pub const SHIPPED_NOISE_PHI_CAGED: f64 = 0.013_816;
/// Seed-to-seed SD of the frame-wise δmin in the shipped dataset (same points), the
/// frame-wise KS prior's.
pub const SHIPPED_NOISE_DELTA_MIN_FRAME: f64 = 0.004_590;
/// Seed-to-seed SD of the frame-wise φcaged in the shipped dataset (same points).
pub const SHIPPED_NOISE_PHI_CAGED_FRAME: f64 = 0.020_085;
/// Default candidates scored per round.
pub const DEFAULT_CANDIDATES: usize = 20_000;
/// Fewest and most candidates a spec may ask for.
const CANDIDATE_LIMITS: (usize, usize) = (100, 1_000_000);

/// One axis of the box: a number (fixed) or `{ min, max }` (searched).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Bound {
    /// A fixed value.
    Fixed(f64),
    /// A range to search.
    Range {
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
}

impl<'de> Deserialize<'de> for Bound {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct BoundVisitor;
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Range {
            min: f64,
            max: f64,
        }
        impl<'de> Visitor<'de> for BoundVisitor {
            type Value = Bound;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number (fixed axis) or a range { min = …, max = … }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Bound, E> {
                Ok(Bound::Fixed(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Bound, E> {
                Ok(Bound::Fixed(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Bound, A::Error> {
                let r = Range::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(Bound::Range {
                    min: r.min,
                    max: r.max,
                })
            }
        }
        deserializer.deserialize_any(BoundVisitor)
    }
}

impl Bound {
    fn ends(&self) -> (f64, f64) {
        match *self {
            Self::Fixed(v) => (v, v),
            Self::Range { min, max } => (min, max),
        }
    }
}

/// The axes of an explore spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExploreAxes {
    /// N (integers).
    pub n_particles: Bound,
    /// A (mm).
    pub amplitude_mm: Bound,
    /// θ/π.
    pub phase_shift_pi: Bound,
    /// The rods' aspect ratio ℓ (with `physics.shape` a spherocylinder, whose ℓ it replaces):
    /// a fourth axis, fixed or searched. Absent: the shape's own ℓ (or beads).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aspect_ratio: Option<Bound>,
}

/// The name of the explore axis of the rods' aspect ratio (after [`granclust_cell::AXIS_NAMES`]).
pub const ASPECT_RATIO_AXIS: &str = "aspect_ratio";

/// The `[explore]` table: budget, rounds and the stopping rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Runs in all, round 0 included.
    pub budget: usize,
    /// Runs of round 0 (the maximin Latin hypercube), ≥ 2.
    pub initial: usize,
    /// Runs per later round, ≥ 1.
    pub batch: usize,
    /// Candidates scored per round. Default: 20 000.
    #[serde(default = "default_candidates")]
    pub candidates: usize,
    /// Stop when the share of the candidates whose state is uncertain falls below this.
    /// Default: 0.02.
    #[serde(default = "default_stop")]
    pub stop_uncertain_share: f64,
    /// P(wrong) above which a point is uncertain. Default: 0.05.
    #[serde(default = "default_uncertain_p")]
    pub uncertain_p: f64,
    /// Which uncertainty decides P(wrong): "latent" (default) or "run".
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// Seed-to-seed SD of δmin (prior of the KS noise term). Default: the shipped dataset's.
    #[serde(default = "default_noise_ks")]
    pub noise_sd_ks: f64,
    /// Seed-to-seed SD of φcaged (prior of the caging noise term). Default: the shipped dataset's.
    #[serde(default = "default_noise_caging")]
    pub noise_sd_caging: f64,
    /// Seed-to-seed SD of the frame-wise δmin. Default: the shipped dataset's.
    #[serde(default = "default_noise_ks_frame")]
    pub noise_sd_ks_frame: f64,
    /// Seed-to-seed SD of the frame-wise φcaged. Default: the shipped dataset's.
    #[serde(default = "default_noise_caging_frame")]
    pub noise_sd_caging_frame: f64,
    /// Random restarts of each hyper-parameter fit. Default: 2.
    #[serde(default = "default_restarts")]
    pub restarts: usize,
    /// Seed of the design, the candidates and the fits. Default: 0.
    #[serde(default)]
    pub seed: u64,
}

fn default_candidates() -> usize {
    DEFAULT_CANDIDATES
}
fn default_stop() -> f64 {
    0.02
}
fn default_uncertain_p() -> f64 {
    UNCERTAIN_P
}
fn default_noise_ks() -> f64 {
    SHIPPED_NOISE_DELTA_MIN
}
fn default_noise_caging() -> f64 {
    SHIPPED_NOISE_PHI_CAGED
}
fn default_noise_ks_frame() -> f64 {
    SHIPPED_NOISE_DELTA_MIN_FRAME
}
fn default_noise_caging_frame() -> f64 {
    SHIPPED_NOISE_PHI_CAGED_FRAME
}
fn default_restarts() -> usize {
    2
}

/// An explore spec as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExploreSpec {
    /// Name (job names, the dataset card).
    pub name: String,
    /// Criteria to map: "ks", "caging" or both.
    pub criteria: Vec<String>,
    /// The box.
    pub axes: ExploreAxes,
    /// The protocol of every run (as in a grid).
    pub protocol: Protocol,
    /// The physics of every run (as in a grid).
    #[serde(default)]
    pub physics: Physics,
    /// Base seed of the runs (`per_point` is ignored: every run is its own point).
    #[serde(default)]
    pub seeds: Seeds,
    /// Budget, rounds and stopping rule.
    pub explore: Settings,
}

/// A validated spec.
#[derive(Clone, Debug)]
pub struct Explore {
    /// As written.
    pub spec: ExploreSpec,
    /// The spec's text.
    pub text: String,
    /// Where it was read from (for messages and the plan's provenance).
    pub path: String,
    /// The criteria.
    pub criteria: Vec<Criterion>,
    /// The box.
    pub domain: Domain,
}

fn invalid(path: &str, message: String) -> SweepError {
    SweepError::BadOption(format!("explore spec {path}: {message}"))
}

impl Explore {
    /// Reads and validates a spec file.
    pub fn from_file(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            SweepError::BadOption(format!("cannot read explore spec {}: {e}", path.display()))
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates spec TOML; `path` names it in errors.
    pub fn from_toml(text: &str, path: &str) -> Result<Self, SweepError> {
        let spec: ExploreSpec = toml::from_str(text).map_err(|e| invalid(path, e.to_string()))?;
        let s = &spec.explore;
        let bad = |m: String| invalid(path, m);
        if spec.criteria.is_empty() {
            return Err(bad(
                "criteria = []: name at least one, e.g. criteria = [\"ks\", \"caging\"]".into(),
            ));
        }
        let mut criteria = Vec::new();
        for c in &spec.criteria {
            let crit = Criterion::parse(c).ok_or_else(|| {
                bad(format!(
                    "criteria: {c:?} is not a criterion; use one or more of {}",
                    granclust_criteria::ids()
                ))
            })?;
            if criteria.contains(&crit) {
                return Err(bad(format!("criteria: {c:?} appears twice; name it once")));
            }
            criteria.push(crit);
        }
        if s.batch == 0 {
            return Err(bad(
                "explore.batch = 0: give at least 1 run per round, e.g. batch = 6".into(),
            ));
        }
        if s.initial < 2 {
            return Err(bad(format!(
                "explore.initial = {}: round 0 needs at least 2 runs, e.g. initial = 12",
                s.initial
            )));
        }
        if s.budget < s.initial {
            return Err(bad(format!(
                "explore.budget = {} is below explore.initial = {} (the runs of round 0): raise \
                 budget to at least {} or lower initial",
                s.budget, s.initial, s.initial
            )));
        }
        if !(CANDIDATE_LIMITS.0..=CANDIDATE_LIMITS.1).contains(&s.candidates) {
            return Err(bad(format!(
                "explore.candidates = {}: give {} to {}, e.g. the default {DEFAULT_CANDIDATES}",
                s.candidates, CANDIDATE_LIMITS.0, CANDIDATE_LIMITS.1
            )));
        }
        if !(s.stop_uncertain_share.is_finite() && (0.0..1.0).contains(&s.stop_uncertain_share)) {
            return Err(bad(format!(
                "explore.stop_uncertain_share = {}: give a share in [0, 1), e.g. 0.02 (0 = run \
                 the whole budget)",
                s.stop_uncertain_share
            )));
        }
        if !(s.uncertain_p > 0.0 && s.uncertain_p < 0.5) {
            return Err(bad(format!(
                "explore.uncertain_p = {}: give a probability in (0, 0.5), e.g. 0.05",
                s.uncertain_p
            )));
        }
        for (key, v) in [
            ("explore.noise_sd_ks", s.noise_sd_ks),
            ("explore.noise_sd_caging", s.noise_sd_caging),
            ("explore.noise_sd_ks_frame", s.noise_sd_ks_frame),
            ("explore.noise_sd_caging_frame", s.noise_sd_caging_frame),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(format!(
                    "{key} = {v}: give the criterion's seed-to-seed SD (> 0), e.g. the default"
                )));
            }
        }
        let mut names = granclust_cell::AXIS_NAMES.to_vec();
        let mut bounds = vec![
            &spec.axes.n_particles,
            &spec.axes.amplitude_mm,
            &spec.axes.phase_shift_pi,
        ];
        if let Some(b) = &spec.axes.aspect_ratio {
            if spec.physics.shape.aspect_ratio().is_none() {
                return Err(bad(
                    "axes.aspect_ratio is for rods: add physics.shape = { kind = \"spherocylinder\", \
                     aspect_ratio = 5.0 } (the axis replaces its ℓ), or remove the axis"
                        .into(),
                ));
            }
            let (lo, hi) = b.ends();
            for l in [lo, hi] {
                granclust_rods::config::check_aspect_ratio(l)
                    .map_err(|e| bad(format!("axes.aspect_ratio: {e}")))?;
            }
            names.push(ASPECT_RATIO_AXIS);
            bounds.push(b);
        }
        let mut axes = Vec::new();
        for (k, b) in bounds.iter().enumerate() {
            let (lo, hi) = b.ends();
            let key = format!("axes.{}", names[k]);
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(bad(format!("{key}: the bounds must be finite numbers")));
            }
            if matches!(b, Bound::Range { .. }) && lo >= hi {
                return Err(bad(format!(
                    "{key}: the range {{ min = {lo}, max = {hi} }} is empty: give min < max, or \
                     a single number to hold the axis fixed"
                )));
            }
            if k == 0 && (lo.fract() != 0.0 || hi.fract() != 0.0) {
                return Err(bad(format!(
                    "{key}: N bounds {lo} and {hi} must be integers (numbers of beads)"
                )));
            }
            axes.push(Axis {
                name: names[k].to_string(),
                lo,
                hi,
                integer: k == 0,
            });
        }
        let domain = Domain { axes };
        if domain.dim() == 0 {
            return Err(bad(
                "every axis is fixed: give at least one axis a range { min, max }".into(),
            ));
        }
        // The grid's own checks (fill fraction, amplitude against the cell, θ range,
        // protocol and physics) on the box's ends (and θ = π, where the pistons swing
        // the most, when the range holds it).
        let ends = |k: usize| {
            let a = &domain.axes[k];
            let mut v = vec![a.lo];
            if a.hi > a.lo {
                v.push(a.hi);
            }
            if k == 2 && a.lo < 1.0 && a.hi > 1.0 {
                v.push(1.0);
            }
            v
        };
        // With an ℓ axis, the rods of both its ends (the longest rod swings against the cell,
        // the shortest fills the most rods).
        let shapes: Vec<granclust_rods::config::Shape> = if domain.axes.len() > 3 {
            ends(3)
                .into_iter()
                .map(|aspect_ratio| granclust_rods::config::Shape::Spherocylinder { aspect_ratio })
                .collect()
        } else {
            vec![spec.physics.shape]
        };
        for shape in shapes {
            let probe = GridSpec {
                name: spec.name.clone(),
                axes: Axes {
                    n_particles: AxisSpec::List(ends(0)),
                    amplitude_mm: AxisSpec::List(ends(1)),
                    phase_shift_pi: AxisSpec::List(ends(2)),
                },
                protocol: spec.protocol.clone(),
                physics: crate::grid::Physics {
                    shape,
                    ..spec.physics.clone()
                },
                seeds: Seeds {
                    per_point: 1,
                    ..spec.seeds.clone()
                },
                replicas: Vec::new(),
            };
            Grid::from_spec(probe, path).map_err(|e| SweepError::BadOption(e.to_string()))?;
        }
        Ok(Self {
            text: text.to_string(),
            path: path.to_string(),
            spec,
            criteria,
            domain,
        })
    }

    /// The run config at a point (N, A, θ/π, and ℓ with an aspect-ratio axis) with plan index
    /// `index`.
    pub fn config(&self, point: &[f64], index: usize) -> RunConfig {
        let s = &self.spec;
        let mut physics = s.physics.clone();
        if let Some(&aspect_ratio) = point.get(3) {
            physics.shape = granclust_rods::config::Shape::Spherocylinder { aspect_ratio };
        }
        physics.apply_to(RunConfig {
            n_particles: point[0].round() as usize,
            amplitude_mm: point[1],
            phase_shift_pi: point[2],
            periods: s.protocol.periods,
            transient: s.protocol.transient,
            frames_per_period: s.protocol.frames_per_period,
            dt_s: match s.protocol.dt_s {
                crate::grid::DtSpec::Auto => None,
                crate::grid::DtSpec::Fixed(dt) => Some(dt),
            },
            seed: point_seed(s.seeds.base, index, 0),
            caging_every: s.protocol.caging_every,
            stop: s.protocol.stop,
            ..RunConfig::default()
        })
    }

    /// The noise prior of each criterion, in the order of `criteria`.
    pub fn noise_sd(&self) -> Vec<Option<f64>> {
        self.criteria
            .iter()
            .map(|&c| match c {
                Criterion::Ks => Some(self.spec.explore.noise_sd_ks),
                Criterion::Caging => Some(self.spec.explore.noise_sd_caging),
                Criterion::KsFrame => Some(self.spec.explore.noise_sd_ks_frame),
                Criterion::CagingFrame => Some(self.spec.explore.noise_sd_caging_frame),
                // A criterion without a measured seed-to-seed SD in the spec: the fit's own
                // noise term alone.
                _ => None,
            })
            .collect()
    }

    /// The options of round `round`'s proposal (`batch` runs).
    pub fn propose_options(&self, round: usize, batch: usize) -> ProposeOptions {
        let s = &self.spec.explore;
        ProposeOptions {
            criteria: self.criteria.clone(),
            batch,
            candidates: s.candidates,
            seed: splitmix64(s.seed ^ (round as u64).wrapping_mul(0x9E37_79B9)),
            noise_sd: self.noise_sd(),
            restarts: s.restarts,
            uncertain_p: s.uncertain_p,
            uncertainty: s.uncertainty,
        }
    }
}

/// One round as stored in `DIR/rounds/NNN.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round {
    /// Round number (0 = the space-filling design).
    pub round: usize,
    /// Plan indices of its runs (empty in a final round).
    pub indices: Vec<usize>,
    /// Its points (N, A, θ/π).
    pub points: Vec<Vec<f64>>,
    /// Runs finished (done or failed) before it.
    pub runs_before: usize,
    /// The proposal it came from (None for round 0).
    pub proposal: Option<Proposal>,
    /// Why the exploration stopped here, in a final round (no runs).
    pub stopped: Option<String>,
}

/// `DIR/rounds/NNN.json`.
pub fn round_path(dir: &Path, round: usize) -> PathBuf {
    dir.join(ROUNDS_DIR).join(format!("{round:03}.json"))
}

/// Every round file of the folder, in order (stops at the first gap).
pub fn read_rounds(dir: &Path) -> Result<Vec<Round>, SweepError> {
    let mut rounds = Vec::new();
    loop {
        let path = round_path(dir, rounds.len());
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => break,
            Err(e) => return Err(SweepError::io(&path, e)),
        };
        let r: Round = serde_json::from_str(&text).map_err(|e| SweepError::CorruptPlan {
            path: path.clone(),
            message: e.to_string(),
        })?;
        rounds.push(r);
    }
    Ok(rounds)
}

/// What the folder needs next.
#[derive(Clone, Debug, PartialEq)]
pub enum Next {
    /// These plan indices of the current round are neither done nor failed: run them.
    Run(Vec<usize>),
    /// A new round was written (its number and run count).
    Proposed(Round),
    /// The exploration is over (the final round says why).
    Finished(Round),
}

/// Binds `dir` to the spec (writes `DIR/explore.toml`), or checks that it already is.
/// Only `explore.budget` and `explore.stop_uncertain_share` may differ from the folder's
/// spec (to go on with more runs or a tighter rule).
pub fn bind(dir: &Path, explore: &Explore) -> Result<(), SweepError> {
    let path = dir.join(SPEC_FILE);
    std::fs::create_dir_all(dir.join(ROUNDS_DIR))
        .map_err(|e| SweepError::io(&dir.join(ROUNDS_DIR), e))?;
    if path.exists() {
        let old = Explore::from_file(&path)?;
        let strip = |s: &ExploreSpec| {
            let mut s = s.clone();
            s.explore.budget = 0;
            s.explore.stop_uncertain_share = 0.0;
            s
        };
        if strip(&old.spec) != strip(&explore.spec) {
            return Err(SweepError::PlanMismatch {
                dir: dir.to_path_buf(),
                message: format!(
                    "the folder was explored with another spec ({}); only explore.budget and \
                     explore.stop_uncertain_share may change",
                    path.display()
                ),
            });
        }
        if old.text == explore.text {
            return Ok(());
        }
    }
    Ok(granclust_cell::atomic::write(
        &path,
        explore.text.as_bytes(),
        true,
    )?)
}

/// The observations of the finished runs (plan order) and how many runs failed.
/// With `aspect_ratio_axis`, each point ends with the run's ℓ (an explore spec's fourth axis).
pub fn observations(
    dir: &Path,
    plan: &Plan,
    aspect_ratio_axis: bool,
) -> Result<(Vec<Observation>, Vec<usize>), SweepError> {
    let mut obs = Vec::new();
    let mut failed = Vec::new();
    for p in &plan.points {
        match store::read_point(dir, p)? {
            Some(file) => {
                let get = |k: &str| file.record.get(k).and_then(serde_json::Value::as_f64);
                match (get("delta_min"), get("phi_caged")) {
                    (Some(d), Some(c)) => obs.push(Observation {
                        point: [
                            p.config.n_particles as f64,
                            p.config.amplitude_mm,
                            p.config.phase_shift_pi,
                        ]
                        .into_iter()
                        .chain(
                            aspect_ratio_axis.then(|| p.config.shape.aspect_ratio().unwrap_or(1.0)),
                        )
                        .collect(),
                        delta_min: d,
                        phi_caged: c,
                        delta_min_frame: get("delta_min_frame"),
                        phi_caged_frame: get("phi_caged_frame"),
                        other: granclust_criteria::ALL
                            .iter()
                            .filter(|d| d.dynamic)
                            .filter_map(|d| Some((d.column.to_string(), get(d.column)?)))
                            .collect(),
                        // A decided run's own errors (absent from full-protocol runs, whose
                        // noise is the fitted term alone).
                        delta_min_error: stop_error(&file.record, "delta_min_error"),
                        phi_caged_error: stop_error(&file.record, "phi_caged_error"),
                    }),
                    _ => failed.push(p.index),
                }
            }
            None if store::error_path(dir, p.index).exists() => failed.push(p.index),
            None => {}
        }
    }
    Ok((obs, failed))
}

/// A standard error of the record's `stop_decision` (`delta_min_error`, `phi_caged_error`;
/// [`crate::stop::StopDecision`]), where the run has one — not for a run that fell back to the
/// grid's window (`full_window`), whose criteria are the full protocol's.
fn stop_error(record: &serde_json::Value, key: &str) -> Option<f64> {
    let decision = record.get("stop_decision")?;
    if decision.get("full_window").and_then(|v| v.as_bool()) == Some(true) {
        return None;
    }
    decision
        .get(key)?
        .as_f64()
        .filter(|v| v.is_finite() && *v > 0.0)
}

fn write_round(dir: &Path, round: &Round) -> Result<(), SweepError> {
    let path = round_path(dir, round.round);
    let json = serde_json::to_vec_pretty(round).map_err(|e| SweepError::io(&path, e.into()))?;
    Ok(granclust_cell::atomic::write(&path, &json, true)?)
}

/// Extends the plan with the runs of `round` (no-op when it already holds them).
fn extend_plan(dir: &Path, explore: &Explore, round: &Round) -> Result<(), SweepError> {
    let mut plan = match Plan::read(dir) {
        Ok(p) => p,
        Err(SweepError::NoPlan(_)) => Plan {
            format: PLAN_FORMAT,
            grid_name: explore.spec.name.clone(),
            grid_path: explore.path.clone(),
            grid_toml: explore.text.clone(),
            points: Vec::new(),
        },
        Err(e) => return Err(e),
    };
    for (&index, point) in round.indices.iter().zip(&round.points) {
        if index < plan.points.len() {
            continue;
        }
        if index != plan.points.len() {
            return Err(SweepError::CorruptPlan {
                path: Plan::path(dir),
                message: format!(
                    "round {} starts at index {index} but the plan has {} points",
                    round.round,
                    plan.points.len()
                ),
            });
        }
        plan.points.push(GridPoint {
            index,
            grid_index: index,
            replica: 0,
            config: explore.config(point, index),
        });
    }
    plan.write(dir).map(|_| ())
}

/// One step of the state machine (module doc).
pub fn step(dir: &Path, explore: &Explore) -> Result<Next, SweepError> {
    bind(dir, explore)?;
    let mut rounds = read_rounds(dir)?;
    let settings = &explore.spec.explore;
    // A final round that stopped on the budget is proposed again when the budget grew.
    if let Some(last) = rounds.last()
        && last.indices.is_empty()
        && last
            .stopped
            .as_deref()
            .is_some_and(|s| s.starts_with("budget"))
        && last.runs_before < settings.budget
    {
        rounds.pop();
    }
    let Some(last) = rounds.last() else {
        let design = design::maximin_lhs(settings.initial, explore.domain.dim(), settings.seed);
        let points: Vec<Vec<f64>> = design.iter().map(|u| explore.domain.from_unit(u)).collect();
        let round = Round {
            round: 0,
            indices: (0..points.len()).collect(),
            points,
            runs_before: 0,
            proposal: None,
            stopped: None,
        };
        write_round(dir, &round)?;
        extend_plan(dir, explore, &round)?;
        return Ok(Next::Proposed(round));
    };
    // A round file is written before the plan: finish a kill between the two.
    extend_plan(dir, explore, last)?;
    if last.stopped.is_some() {
        return Ok(Next::Finished(last.clone()));
    }
    let plan = Plan::read(dir)?;
    let (obs, failed) = observations(dir, &plan, explore.domain.axes.len() > 3)?;
    let finished = |i: &usize| failed.contains(i) || store::point_path(dir, *i).exists();
    let pending: Vec<usize> = plan
        .points
        .iter()
        .map(|p| p.index)
        .filter(|i| !finished(i))
        .collect();
    if !pending.is_empty() {
        return Ok(Next::Run(pending));
    }
    let planned = plan.points.len();
    let k = last.round + 1;
    let batch = settings.batch.min(settings.budget.saturating_sub(planned));
    let warm: Vec<_> = last
        .proposal
        .as_ref()
        .map(|p| p.fits.iter().map(|f| Some(f.hyper.clone())).collect())
        .unwrap_or_default();
    if obs.len() < 2 {
        return Err(SweepError::BadOption(format!(
            "{}: only {} of {planned} runs succeeded ({} failed: see `granclust sweep status \
             --dir {}`); the surrogate needs at least 2",
            dir.display(),
            obs.len(),
            failed.len(),
            dir.display()
        )));
    }
    let options = explore.propose_options(k, batch);
    let proposal = propose::propose(&explore.domain, &obs, &options, &warm)
        .map_err(|e| SweepError::BadOption(format!("round {k}: {e}")))?;
    let stopped = if batch == 0 {
        Some(format!("budget: {planned} runs of {}", settings.budget))
    } else if proposal.uncertain_share < settings.stop_uncertain_share {
        Some(format!(
            "uncertain share {:.4} < stop_uncertain_share {}",
            proposal.uncertain_share, settings.stop_uncertain_share
        ))
    } else {
        None
    };
    let points = if stopped.is_some() {
        Vec::new()
    } else {
        proposal.points.clone()
    };
    let round = Round {
        round: k,
        indices: (planned..planned + points.len()).collect(),
        points,
        runs_before: planned,
        proposal: Some(proposal),
        stopped: stopped.clone(),
    };
    write_round(dir, &round)?;
    extend_plan(dir, explore, &round)?;
    Ok(if stopped.is_some() {
        Next::Finished(round)
    } else {
        Next::Proposed(round)
    })
}

/// Sub-folder of the check runs: a sweep folder of points drawn after the exploration.
pub const CHECK_DIR: &str = "check";
/// File of the explored map's predictions at the check points, written before they run.
pub const CHECK_PREDICTIONS: &str = "predictions.json";
/// Mixed into the seeds of the check points and of their runs, so that neither repeats
/// the exploration's.
const CHECK_TAG: u64 = 0xC4EC_C4EC_C4EC_C4EC;

/// The explored map: one surrogate per criterion with the last proposal's
/// hyper-parameters, conditioned on every finished run.
pub fn final_surrogates(
    dir: &Path,
    explore: &Explore,
) -> Result<(Vec<granclust_explore::Surrogate>, Vec<Observation>), SweepError> {
    let rounds = read_rounds(dir)?;
    let plan = Plan::read(dir)?;
    let (obs, _) = observations(dir, &plan, explore.domain.axes.len() > 3)?;
    let Some(fits) = rounds.iter().rev().find_map(|r| r.proposal.as_ref()) else {
        return Err(SweepError::BadOption(format!(
            "{}: no round has been fitted yet; run the exploration past round 0 first",
            dir.display()
        )));
    };
    let x: Vec<Vec<f64>> = obs
        .iter()
        .map(|o| explore.domain.to_unit(&o.point))
        .collect();
    let noise = explore.noise_sd();
    let surrogates = fits
        .fits
        .iter()
        .map(|f| {
            let c = f.criterion;
            let raw: Vec<f64> = obs.iter().map(|o| o.value(c)).collect();
            let known: Vec<Option<f64>> = obs.iter().map(|o| o.error(c)).collect();
            // The noise model of the proposals: each run's own error over a full run's.
            let full_run_sd = explore
                .criteria
                .iter()
                .position(|&k| k == c)
                .and_then(|k| noise[k]);
            granclust_explore::Surrogate::condition(
                c,
                &x,
                &raw,
                &known,
                full_run_sd,
                f.hyper.clone(),
                explore.spec.explore.uncertainty,
            )
            .map_err(|e| SweepError::BadOption(format!("the final map: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((surrogates, obs))
}

/// The map's prediction at one point, per criterion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// The criterion.
    pub criterion: Criterion,
    /// Predictive mean of its value.
    pub mean: f64,
    /// Predictive SD of the latent value.
    pub sd: f64,
    /// Predicted state: "cluster" or "gas".
    pub state: String,
    /// P(wrong) of that state.
    pub p_wrong: f64,
}

/// The predictions at `points` (box units).
pub fn predict_at(
    explore: &Explore,
    surrogates: &[granclust_explore::Surrogate],
    points: &[Vec<f64>],
) -> Vec<Vec<Prediction>> {
    let unit: Vec<Vec<f64>> = points.iter().map(|p| explore.domain.to_unit(p)).collect();
    let per: Vec<Vec<Prediction>> = surrogates
        .iter()
        .map(|s| {
            let posts = s.predict(&unit);
            posts
                .iter()
                .map(|&p| {
                    let d = s.decision_posterior(p);
                    let cluster = s.criterion.is_cluster(p.mean);
                    Prediction {
                        criterion: s.criterion,
                        mean: p.mean,
                        sd: p.sd,
                        state: if cluster { "cluster" } else { "gas" }.into(),
                        p_wrong: granclust_explore::acquire::p_wrong(d, s.criterion.threshold()),
                    }
                })
                .collect()
        })
        .collect();
    (0..points.len())
        .map(|i| per.iter().map(|c| c[i].clone()).collect())
        .collect()
}

/// The check points and the explored map's predictions there, fixed before they run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckPredictions {
    /// Runs of the exploration the map was conditioned on.
    pub runs: usize,
    /// Seed the points were drawn with.
    pub seed: u64,
    /// The points (N, A, θ/π).
    pub points: Vec<Vec<f64>>,
    /// Per point, per criterion.
    pub predictions: Vec<Vec<Prediction>>,
}

/// Draws `count` check points uniformly in the box (seeded apart from the exploration),
/// writes the map's predictions there and a sweep plan of their runs into `DIR/check`.
/// A folder that already holds them is kept as it is (same count required).
pub fn plan_check(
    dir: &Path,
    explore: &Explore,
    count: usize,
) -> Result<CheckPredictions, SweepError> {
    let check = dir.join(CHECK_DIR);
    let pred_path = check.join(CHECK_PREDICTIONS);
    if pred_path.exists() {
        let text =
            std::fs::read_to_string(&pred_path).map_err(|e| SweepError::io(&pred_path, e))?;
        let old: CheckPredictions =
            serde_json::from_str(&text).map_err(|e| SweepError::CorruptPlan {
                path: pred_path.clone(),
                message: e.to_string(),
            })?;
        if old.points.len() != count {
            return Err(SweepError::BadOption(format!(
                "--check {count}: {} already holds {} check points drawn earlier; give --check {} \
                 or move the folder away",
                check.display(),
                old.points.len(),
                old.points.len()
            )));
        }
        return Ok(old);
    }
    if count == 0 {
        return Err(SweepError::BadOption(
            "--check 0: give the number of check points, e.g. --check 6".into(),
        ));
    }
    let (surrogates, obs) = final_surrogates(dir, explore)?;
    let seed = splitmix64(explore.spec.explore.seed ^ CHECK_TAG);
    let mut state = seed;
    let dim = explore.domain.dim();
    let points: Vec<Vec<f64>> = (0..count)
        .map(|_| {
            let u: Vec<f64> = (0..dim)
                .map(|_| {
                    state = splitmix64(state);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
                .collect();
            explore.domain.from_unit(&u)
        })
        .collect();
    let predictions = predict_at(explore, &surrogates, &points);
    let out = CheckPredictions {
        runs: obs.len(),
        seed,
        points: points.clone(),
        predictions,
    };
    std::fs::create_dir_all(store::points_dir(&check)).map_err(|e| SweepError::io(&check, e))?;
    let json = serde_json::to_vec_pretty(&out).map_err(|e| SweepError::io(&pred_path, e.into()))?;
    granclust_cell::atomic::write(&pred_path, &json, false)?;
    let base = splitmix64(explore.spec.seeds.base ^ CHECK_TAG);
    let plan = Plan {
        format: PLAN_FORMAT,
        grid_name: format!("{}-check", explore.spec.name),
        grid_path: explore.path.clone(),
        grid_toml: explore.text.clone(),
        points: points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let mut config = explore.config(p, i);
                config.seed = point_seed(base, i, 0);
                GridPoint {
                    index: i,
                    grid_index: i,
                    replica: 0,
                    config,
                }
            })
            .collect(),
    };
    plan.write(&check)?;
    Ok(out)
}

/// One check point: predicted against simulated, per criterion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckPoint {
    /// (N, A, θ/π).
    pub point: Vec<f64>,
    /// Per criterion: (criterion, predicted state, P(wrong), simulated value, simulated state).
    pub criteria: Vec<CheckCriterion>,
}

/// One criterion at a check point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckCriterion {
    /// The criterion.
    pub criterion: Criterion,
    /// The map's predicted state.
    pub predicted: String,
    /// Its P(wrong).
    pub p_wrong: f64,
    /// Predicted mean value.
    pub predicted_value: f64,
    /// The run's value.
    pub simulated_value: f64,
    /// The run's state.
    pub simulated: String,
}

/// The check's outcome so far: every finished check run against its prediction.
pub fn check_result(dir: &Path) -> Result<(Vec<CheckPoint>, usize), SweepError> {
    let check = dir.join(CHECK_DIR);
    let pred_path = check.join(CHECK_PREDICTIONS);
    let text = std::fs::read_to_string(&pred_path).map_err(|e| SweepError::io(&pred_path, e))?;
    let preds: CheckPredictions =
        serde_json::from_str(&text).map_err(|e| SweepError::CorruptPlan {
            path: pred_path.clone(),
            message: e.to_string(),
        })?;
    let plan = Plan::read(&check)?;
    let with_l = preds.points.first().is_some_and(|p| p.len() > 3);
    let (obs, _) = observations(&check, &plan, with_l)?;
    let mut out = Vec::new();
    for o in &obs {
        let Some(i) = preds.points.iter().position(|p| {
            p.len() == o.point.len()
                && (p[0] - o.point[0]).abs() < 0.5
                && p[1..]
                    .iter()
                    .zip(&o.point[1..])
                    .all(|(a, b)| (a - b).abs() < 1e-9)
        }) else {
            continue;
        };
        let criteria = preds.predictions[i]
            .iter()
            .map(|p| {
                let v = o.value(p.criterion);
                let cluster = p.criterion.is_cluster(p.criterion.transform(v));
                CheckCriterion {
                    criterion: p.criterion,
                    predicted: p.state.clone(),
                    p_wrong: p.p_wrong,
                    predicted_value: p.mean,
                    simulated_value: v,
                    simulated: if cluster { "cluster" } else { "gas" }.into(),
                }
            })
            .collect();
        out.push(CheckPoint {
            point: o.point.clone(),
            criteria,
        });
    }
    Ok((out, preds.points.len()))
}
