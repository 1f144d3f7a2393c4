//! A run record (`run.json` of `granclust simulate --out`, one file per sweep point), read with
//! a tolerant mirror of granclust-dataset's `RunRecord`.

use std::path::Path;

use serde::Deserialize;

use super::{f64_or_nan, read_text};
use crate::ReportError;

/// The run's configuration, as far as the report needs it.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RunConfigView {
    /// Number of beads N.
    pub n_particles: usize,
    /// Piston amplitude A (mm).
    #[serde(deserialize_with = "f64_or_nan")]
    pub amplitude_mm: f64,
    /// Phase shift θ / π.
    #[serde(deserialize_with = "f64_or_nan")]
    pub phase_shift_pi: f64,
    /// Total periods.
    pub periods: u32,
    /// Transient periods.
    pub transient: u32,
    /// Frames per period.
    pub frames_per_period: u32,
    /// Seed.
    pub seed: u64,
}

/// The run record.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RunView {
    /// Configuration.
    pub config: RunConfigView,
    /// Code version.
    pub version: String,
    /// Time step (s).
    #[serde(deserialize_with = "f64_or_nan")]
    pub dt: f64,
    /// Wall-clock cost (s).
    #[serde(deserialize_with = "f64_or_nan")]
    pub wall_seconds: f64,
    /// Fill fraction Φ.
    #[serde(deserialize_with = "f64_or_nan")]
    pub fill_fraction: f64,
    /// δmin.
    #[serde(deserialize_with = "f64_or_nan")]
    pub delta_min: f64,
    /// Phase ψ (rad) of δmin.
    #[serde(deserialize_with = "f64_or_nan")]
    pub delta_min_phase: f64,
    /// φcaged.
    #[serde(deserialize_with = "f64_or_nan")]
    pub phi_caged: f64,
    /// Phase ψ (rad) of φcaged.
    #[serde(deserialize_with = "f64_or_nan")]
    pub phi_caged_phase: f64,
    /// "gas" / "cluster" (KS).
    pub state_ks: String,
    /// "gas" / "cluster" (caging).
    pub state_caging: String,
    /// δ(ψ) per phase.
    pub delta: Vec<Option<f64>>,
    /// Caged fraction per phase.
    pub caged_fraction: Vec<Option<f64>>,
    /// Phase-averaged packing-fraction profile, phases × slices.
    pub profile: Vec<Vec<Option<f64>>>,
    /// Frame-wise δmin (absent in records of versions before it existed: see
    /// [`RunView::frame_wise`]).
    pub delta_min_frame: Option<f64>,
    /// Phase ψ (rad) of the frame-wise δmin.
    pub delta_min_frame_phase: Option<f64>,
    /// Frame-wise φcaged.
    pub phi_caged_frame: Option<f64>,
    /// Phase ψ (rad) of the frame-wise φcaged.
    pub phi_caged_frame_phase: Option<f64>,
    /// Each analysed period's extremes over its own frames (empty in early records).
    pub series: Vec<PeriodView>,
    /// The phase-averaged criteria of the first 10, 20, … analysed periods (empty in records
    /// before they were stored).
    pub prefixes: Vec<PrefixView>,
    /// Dynamic caging: immobile beads in close-packed layers (absent before the dynamic
    /// observables existed).
    pub immobile_layers: Option<f64>,
    /// Energy-transport ratio R (absent as `immobile_layers`).
    pub transport_ratio: Option<f64>,
    /// The dynamic observables, as far as the report shows them.
    pub dynamics: Option<DynamicsView>,
    /// With `stop = "decided"`: the analysed periods after which the run stopped (absent when
    /// it went the protocol's full length).
    pub stopped_after: Option<u32>,
    /// With `stop = "decided"`: the rule's last decision, as far as the report shows it.
    pub stop_decision: Option<StopView>,
}

/// The stopping rule's decision in a record (`granclust_dataset::stop::StopDecision`), as far
/// as the report shows it.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct StopView {
    /// How the transient ended (absent in records before the transient test).
    pub transient: Option<TransientView>,
}

/// How a decided run's transient ended.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct TransientView {
    /// Periods discarded.
    pub periods: u32,
    /// Each transient period's own δmin.
    pub delta_min: Vec<Option<f64>>,
}

/// The dynamic observables of a run record, as far as the report needs them.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct DynamicsView {
    /// T of the centre over T of the piston regions.
    pub temperature_ratio: Option<f64>,
    /// Collisions per bead per second over the gap.
    pub collision_rate_mean: Option<f64>,
    /// Kurtosis of vx over the gap.
    pub kurtosis_x_gap: Option<f64>,
    /// Mean displacement over one period (d).
    pub displacement_mean: Option<f64>,
}

/// One analysed period of a run record's series, as far as the report needs it.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct PeriodView {
    /// The analysed period (0-based).
    pub period: Option<usize>,
    /// min over the period's frames of δ.
    pub delta_min: Option<f64>,
    /// max over the period's Voronoi frames of the caged fraction.
    pub caged_max: Option<f64>,
}

/// One prefix of a run record's analysed periods, as far as the report needs it.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct PrefixView {
    /// Analysed periods in the prefix.
    pub periods: usize,
    /// Its phase-averaged δmin.
    pub delta_min: Option<f64>,
    /// Its phase-averaged φcaged.
    pub phi_caged: Option<f64>,
}

impl RunView {
    /// Reads a run record: `simulate --out`'s file, or a sweep point file, which wraps the record
    /// (`{"index", "grid_index", "replica", "record"}`).
    pub fn read(path: &Path) -> Result<RunView, ReportError> {
        let text = read_text(path)?;
        let mut value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            ReportError::parse(
                path,
                format!(
                    "not a granclust run record ({e}); write one with `granclust simulate --out`"
                ),
            )
        })?;
        if let Some(record) = value
            .as_object_mut()
            .filter(|o| o.contains_key("index") && o.contains_key("record"))
            .and_then(|o| o.remove("record"))
        {
            value = record;
        }
        let run: RunView = serde_json::from_value(value).map_err(|e| {
            ReportError::parse(
                path,
                format!(
                    "not a granclust run record ({e}); write one with `granclust simulate --out`"
                ),
            )
        })?;
        if run.profile.is_empty() {
            return Err(ReportError::parse(
                path,
                "the run record has no packing-fraction profile (field `profile`, phases × slices)",
            ));
        }
        Ok(run)
    }

    /// The frame-wise (δmin, φcaged): as recorded, or, for records written before they were,
    /// the extremes of the per-period series (as `granclust_analysis::frame_wise` derives them;
    /// this crate reads records without the analysis crate).
    pub fn frame_wise(&self) -> (Option<f64>, Option<f64>) {
        let min = self
            .series
            .iter()
            .filter_map(|s| s.delta_min)
            .reduce(f64::min);
        let max = self
            .series
            .iter()
            .filter_map(|s| s.caged_max)
            .reduce(f64::max);
        (self.delta_min_frame.or(min), self.phi_caged_frame.or(max))
    }

    /// The profile with missing values as NaN.
    pub fn profile_values(&self) -> Vec<Vec<f64>> {
        self.profile
            .iter()
            .map(|r| r.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
            .collect()
    }

    /// "N = …, A = … mm, θ = …π (seed …)".
    pub fn describe(&self) -> String {
        format!(
            "N = {}, A = {:.2} mm, θ = {:.3}π (seed {})",
            self.config.n_particles,
            self.config.amplitude_mm,
            self.config.phase_shift_pi,
            self.config.seed
        )
    }
}
