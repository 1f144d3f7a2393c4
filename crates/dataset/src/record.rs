//! One run's configuration and its full record: what `simulate --out` writes
//! and what a sweep stores per point (one JSON file per finished point).

use granclust_dem::config::{Cell, Material};
use granclust_dem::contact::ContactLaw;
use granclust_rods::config::Shape;
use serde::{Deserialize, Serialize};

/// Everything that defines one run. Units are in the field names
/// (`_mm`, `_hz`, `_pi` = in units of π, `_s` = seconds).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Number of beads N. Default: 5643.
    pub n_particles: usize,
    /// Piston amplitude A (mm). Default: 5.0.
    pub amplitude_mm: f64,
    /// Phase shift θ between the pistons, in units of π (θ = P·π). Default: 1.0.
    pub phase_shift_pi: f64,
    /// Excitation frequency F (Hz). Default: 15.
    pub frequency_hz: f64,
    /// Total excitation periods, transient included. Default: 120.
    pub periods: u32,
    /// Transient periods discarded before the analysis. Default: 60.
    pub transient: u32,
    /// Analysed frames per period (phases ψ = 2π j / frames). Default: 60.
    pub frames_per_period: u32,
    /// Time step (s); `None` = auto from the Hertz collision time.
    pub dt_s: Option<f64>,
    /// Seed of the insertion and the initial velocities.
    pub seed: u64,
    /// Voronoi caging on every m-th analysed period (all phases kept). Default: 10.
    ///
    /// Measured at N = 5643, A = 5 mm, θ = π (a cluster; `simulate --caging-every m`,
    /// 10 analysed periods): the criteria add 27 % to the wall time with m = 5 and
    /// 16 % with m = 10 (100 % with m = 1 on the slower engine of 0.1.0+f6899ef).
    /// With the 60 analysed periods of the reference protocol, m = 10 still averages
    /// every phase over 6 periods; on a LIGGGHTS steady state φcaged moved by at most
    /// 0.001 between m = 1, 2 and 5.
    pub caging_every: u32,
    /// Optional gravity vector (m/s²). Default: none (microgravity).
    #[serde(default)]
    pub gravity: [f64; 3],
    /// Largest overlap, as a fraction of d, before a run stops as unstable.
    /// Default: 0.25 (the engine's). With Y = 5 MPa a head-on impact reaches 0.1 d at about
    /// 1.4 m/s (bead–bead), which dilute gases at large A can reach physically.
    #[serde(default = "default_max_overlap_fraction")]
    pub max_overlap_fraction: f64,
    /// Bead and wall material: d (m), density (kg/m³), Young's and shear moduli (Pa), Poisson
    /// ratio, restitution, friction. Default: SPEC §1 (1 mm bronze beads, Y = 5 MPa, …).
    /// Left out of the JSON when it is the default, so that the records and plans of
    /// earlier versions read and compare unchanged; present, it tells datasets apart.
    #[serde(default, skip_serializing_if = "is_default_material")]
    pub material: Material,
    /// The cell at rest, Lx × Ly × Lz (m). Default: SPEC §1's 40 × 30 × 30 mm (left out of
    /// the JSON when it is the default, as `material`).
    #[serde(default, skip_serializing_if = "is_default_cell")]
    pub cell: Cell,
    /// The contact law. Default: SPEC §1's (Hertz, viscoelastic damping with Fn ≥ 0,
    /// Mindlin); left out of the JSON when it is the default, as `material`. The other
    /// laws exist for the LIGGGHTS comparison (docs/liggghts-compare.md).
    #[serde(default, skip_serializing_if = "is_default_contact")]
    pub contact: ContactLaw,
    /// When the analysis ends: `Full` (the protocol's periods, the default, left out of the
    /// JSON so that earlier records and plans read and compare unchanged) or `Decided` (the
    /// transient ends once the profile is stationary, the analysis at the first multiple of 10
    /// analysed periods where δmin and φcaged both lie beyond their thresholds by 3 standard
    /// errors: `crate::stop`).
    #[serde(default, skip_serializing_if = "Stop::is_full")]
    pub stop: Stop,
    /// The particle shape: beads (the default, left out of the JSON so that earlier records and
    /// plans read and compare unchanged) or rods (`physics.shape = { kind = "spherocylinder",
    /// aspect_ratio = 5 }`), which take the fill fraction of `n_particles` beads and run on the
    /// rod engine (`crate::rods::run_point`).
    #[serde(default, skip_serializing_if = "is_sphere")]
    pub shape: Shape,
}

fn is_sphere(s: &Shape) -> bool {
    *s == Shape::Sphere
}

/// When a run's analysis ends ([`RunConfig::stop`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stop {
    /// Every period of the protocol.
    #[default]
    Full,
    /// As soon as both static criteria are decided (checked every 10 analysed periods).
    Decided,
}

impl Stop {
    fn is_full(&self) -> bool {
        *self == Stop::Full
    }
}

impl RunConfig {
    /// The run's physics where it differs from SPEC §1, as `key=value` pairs joined by `;`
    /// (empty for the SPEC's physics): the `physics` column of a dataset CSV, which keeps
    /// datasets of different physics from being studied as one.
    pub fn physics_key(&self) -> String {
        let d = RunConfig::default();
        let mut parts = Vec::new();
        if self.frequency_hz != d.frequency_hz {
            parts.push(format!("frequency_hz={}", self.frequency_hz));
        }
        if self.gravity != d.gravity {
            let [x, y, z] = self.gravity;
            parts.push(format!("gravity={x}/{y}/{z}"));
        }
        for (group, value, default) in [
            (
                "material",
                serde_json::to_value(&self.material),
                serde_json::to_value(&d.material),
            ),
            (
                "cell",
                serde_json::to_value(&self.cell),
                serde_json::to_value(&d.cell),
            ),
            (
                "contact",
                serde_json::to_value(self.contact),
                serde_json::to_value(d.contact),
            ),
        ] {
            if let (Ok(serde_json::Value::Object(v)), Ok(serde_json::Value::Object(d))) =
                (value, default)
            {
                for (k, x) in &v {
                    if d.get(k) != Some(x) {
                        parts.push(format!("{group}.{k}={x}"));
                    }
                }
            }
        }
        parts.join(";")
    }
}

fn is_default_material(m: &Material) -> bool {
    *m == Material::default()
}

fn is_default_cell(c: &Cell) -> bool {
    *c == Cell::default()
}

fn is_default_contact(c: &ContactLaw) -> bool {
    *c == ContactLaw::default()
}

fn default_max_overlap_fraction() -> f64 {
    granclust_dem::config::DEFAULT_MAX_OVERLAP_FRACTION
}

/// The default seed of a run: fixed, printed by `simulate` (the engine's default).
pub const DEFAULT_SEED: u64 = granclust_dem::DEFAULT_SEED;

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            n_particles: 5643,
            amplitude_mm: 5.0,
            phase_shift_pi: 1.0,
            frequency_hz: 15.0,
            periods: 120,
            transient: 60,
            frames_per_period: 60,
            dt_s: None,
            seed: DEFAULT_SEED,
            caging_every: 10,
            gravity: [0.0; 3],
            max_overlap_fraction: default_max_overlap_fraction(),
            material: Material::default(),
            cell: Cell::default(),
            contact: ContactLaw::default(),
            stop: Stop::Full,
            shape: Shape::Sphere,
        }
    }
}

/// Per analysed frame: the engine's health figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameStats {
    /// Time since the start of the excitation (s).
    pub time: f64,
    /// Total kinetic energy, translation + rotation (J).
    pub kinetic_energy: f64,
    /// Largest overlap of any contact (m).
    pub max_overlap: f64,
}

/// Per analysed period: the engine's health figures over its frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PeriodStats {
    /// Time of the period's first frame, since the start of the excitation (s).
    pub time: f64,
    /// Mean over the period's frames of the total kinetic energy, translation + rotation (J).
    pub kinetic_energy: f64,
    /// Largest overlap of any contact at the period's frames (m).
    pub max_overlap: f64,
}

/// The full record of one run: config, provenance, cost and criteria.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub config: RunConfig,
    /// The seed actually used (same as `config.seed`; kept at top level for readers).
    pub seed: u64,
    /// granclust version that produced the run (`CARGO_PKG_VERSION+git hash`).
    pub version: String,
    /// Time step used (s).
    pub dt: f64,
    /// Hertz collision time the auto δt was derived from (s).
    pub collision_time: f64,
    /// Integration steps done.
    pub steps: u64,
    /// Wall-clock time of the whole run (s).
    pub wall_seconds: f64,
    /// Of which spent in the criteria (s).
    pub criteria_seconds: f64,
    /// N × steps / wall_seconds.
    pub particle_steps_per_second: f64,
    /// Worker threads used by the engine.
    pub threads: usize,
    /// The machine's CPU shares over the run (`crate::host`): a high steal or idle share
    /// explains a slow run. Absent in records of versions before it existed, and where
    /// the machine has no `/proc/stat`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host_cpu_percent: Option<crate::host::HostCpu>,
    /// Fill fraction Φ = Nπd³/(6 Lx Ly Lz).
    pub fill_fraction: f64,
    /// δmin over phases, instantaneous piston gap (SPEC §2).
    pub delta_min: f64,
    /// Phase ψ (rad) of δmin.
    pub delta_min_phase: f64,
    /// δmin with the fixed window [−Lx/2, Lx/2].
    pub delta_min_fixed: f64,
    /// φcaged = max over phases of the caged fraction.
    pub phi_caged: f64,
    /// Phase ψ (rad) of φcaged.
    pub phi_caged_phase: f64,
    /// Frame-wise δmin: the minimum of δ over every analysed frame, each frame's own profile
    /// (`granclust_analysis::frame_wise`; docs/physics.md, "The two KS estimators"). Absent in
    /// records of versions before it existed: [`RunRecord::frame_wise`] re-derives it from
    /// `series`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_min_frame: Option<f64>,
    /// Phase ψ (rad) of the frame-wise δmin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_min_frame_phase: Option<f64>,
    /// Frame-wise φcaged: the maximum caged fraction over every Voronoi-analysed frame.
    /// Absent in records of versions before it existed (re-derived from `series`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_caged_frame: Option<f64>,
    /// Phase ψ (rad) of the frame-wise φcaged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_caged_frame_phase: Option<f64>,
    /// "gas" or "cluster" under the KS criterion.
    pub state_ks: String,
    /// "gas" or "cluster" under the caging criterion.
    pub state_caging: String,
    /// δ(ψ) per phase.
    pub delta: Vec<f64>,
    /// δ(ψ) per phase, fixed window.
    pub delta_fixed: Vec<f64>,
    /// Caged fraction per phase.
    pub caged_fraction: Vec<f64>,
    /// Phase-averaged packing-fraction profile, phases × slices.
    pub profile: Vec<Vec<f64>>,
    /// Per analysed frame: kinetic energy and largest overlap. Records since the dynamic
    /// observables keep it per period instead ([`RunRecord::periods`]): one entry per frame
    /// was nine tenths of a record and no figure or test read it frame by frame.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<FrameStats>,
    /// Per analysed period: mean kinetic energy and largest overlap over its frames. Empty in
    /// records of versions before it existed (they hold `frames`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub periods: Vec<PeriodStats>,
    /// The dynamic criteria's values (docs/physics.md, "Dynamic observables and criteria"):
    /// the beads that moved less than one diameter over one period, in close-packed layers
    /// across the cell. Absent in records of versions before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub immobile_layers: Option<f64>,
    /// The energy-transport ratio R (relaxation times for kinetic energy to cross the gap).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transport_ratio: Option<f64>,
    /// The dynamic observables in full: temperature profile, displacements, collision
    /// rate, kurtosis, their per-period series. Absent in records of versions before it
    /// existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamics: Option<granclust_analysis::Dynamics>,
    /// Each analysed period on its own (δmin of its frames; mean and max caged fraction
    /// on the caging periods): shows whether the state is stationary over the window.
    /// Empty in records of versions before it existed.
    #[serde(default)]
    pub series: Vec<granclust_analysis::PeriodCriteria>,
    /// The phase-averaged criteria of the run's prefixes of 10, 20, … analysed periods
    /// (`granclust_analysis::PrefixCriteria`): a stopping rule or a shorter protocol replayed
    /// on the same trajectory. Absent in records of versions before it existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prefixes: Vec<granclust_analysis::PrefixCriteria>,
    /// With `stop = "decided"`: the analysed periods after which the run stopped, its criteria
    /// being those of that prefix of its window (absent when the run went the protocol's full
    /// length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_after: Option<u32>,
    /// With `stop = "decided"`: the decision at the last check (after `stopped_after`
    /// periods, or the last check of the run's window when it went the protocol's full
    /// length): each criterion's value, its standard errors and z, how the transient ended and
    /// whether the run fell back to the grid's window (`crate::stop::StopDecision`). Absent
    /// without `stop = "decided"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_decision: Option<crate::run::StopDecision>,
    /// A rod run's own figures (ℓ, the rod count, how caging was sampled, the nematic order);
    /// absent for beads. Its criteria above are the rods' (`crate::rods::run_point`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rods: Option<crate::rods::RodSummary>,
}
