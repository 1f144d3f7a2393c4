//! Parameter grids as TOML: the axes (N, A, θ/π as lists or ranges), the protocol,
//! the fixed physics, the seeds per point and the replicas (extra seeds at chosen
//! points). A grid expands into numbered points ([`GridPoint`]), each with its
//! deterministic seed and its full [`RunConfig`].
//!
//! ```toml
//! name = "quick"
//! [axes]
//! n_particles = [200, 400]                                # a list
//! amplitude_mm = { start = 2.0, stop = 5.0, step = 0.5 }  # a range, `stop` included
//! phase_shift_pi = { start = 0.0, step = 0.5, count = 3 } # a range of `count` values
//! [protocol]
//! dt_s = "auto"              # or a number of seconds
//! periods = 3
//! transient = 1
//! frames_per_period = 12
//! [seeds]
//! base = 20261214
//! per_point = 1
//! [[replicas]]               # two more seeds at each point of this sub-grid
//! extra_seeds = 2
//! n_particles = [200]
//! amplitude_mm = [2.0]
//! phase_shift_pi = [0.0, 1.0]
//! ```
//!
//! # Point order and indices
//!
//! The grid points are the Cartesian product of the axes, N outermost, then A,
//! then θ/π innermost: grid index `g = (iN · nA + iA) · nθ + iθ`. Plan indices
//! first list every grid point with its `per_point` seeds (index `g · per_point + r`
//! for replica `r` in `0..per_point`), then the replicas, in the order of the
//! `[[replicas]]` tables and of their own sub-grids. Adding replicas therefore
//! appends points and never renumbers existing ones.
//!
//! # Seeds
//!
//! The seed of replica `r` at grid index `g` is
//! `splitmix64(base ^ (g << 16 | r))` ([`point_seed`]): it depends only on the base
//! seed, the point's place in the grid and the replica number, never on the order of
//! the plan, and distinct `(g, r)` give distinct seeds (splitmix64 is a bijection).

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use granclust_dem::config::{Cell, Material};
use granclust_dem::contact::ContactLaw;

use crate::record::{DEFAULT_SEED, RunConfig};

/// Largest fill fraction Φ a grid may ask for. Random sequential insertion of
/// spheres jams at Φ ≈ 0.384 (Zhang & Torquato, Phys. Rev. E 88, 053312, 2013) and
/// becomes impractically slow well before; the reference grid stops at 8.2 %.
pub const MAX_FILL_FRACTION: f64 = 0.30;
/// Largest phase shift θ/π accepted (θ ∈ [0, 2π]).
pub const MAX_PHASE_SHIFT_PI: f64 = 2.0;
/// Fewest analysed frames per period a run accepts (two phases at least).
pub const MIN_FRAMES_PER_PERIOD: u32 = 2;
/// Bits reserved for the replica number in the seed derivation (see [`point_seed`]).
pub const REPLICA_BITS: u32 = 16;
/// Relative tolerance when a range's `stop` or a replica value is matched to a grid value.
const VALUE_TOLERANCE: f64 = 1e-9;
/// Range values are rounded to this many decimals so that 2.0 + 3·0.5 prints as 3.5.
const RANGE_DECIMALS: i32 = 9;
/// Largest number of values one axis may hold (a guard against `step = 1e-9`).
const MAX_AXIS_LEN: usize = 10_000;
/// Most runs one plan may hold (grid points × seeds + replicas): a million runs of the
/// shortest protocol is years of CPU, so a larger count is a typo, refused before anything is
/// allocated for it.
pub const MAX_PLAN_POINTS: usize = 1_000_000;

/// Fill fraction Φ = N π d³ / (6 Lx Ly Lz) of N beads in the VIP-Gran cell at rest (SPEC §1;
/// [`granclust_cell::fill_fraction`]).
pub fn fill_fraction(n_particles: usize) -> f64 {
    granclust_cell::vipgran_fill_fraction(n_particles as f64)
}

/// splitmix64 (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of replica `replica` at grid index `grid_index`:
/// `splitmix64(base ^ (grid_index << 16 | replica))`.
pub fn point_seed(base: u64, grid_index: usize, replica: u32) -> u64 {
    splitmix64(base ^ (((grid_index as u64) << REPLICA_BITS) | u64::from(replica)))
}

/// Why a grid was rejected. Every message names the key, the value and the fix.
#[derive(Debug, Error)]
pub enum GridError {
    /// The TOML does not parse or has an unknown key / wrong type.
    #[error("grid {path}: {message}")]
    Parse { path: String, message: String },
    /// A value is out of range.
    #[error("grid {path}: {message}")]
    Invalid { path: String, message: String },
    /// The grid file cannot be read.
    #[error("cannot read grid {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// One axis as written: a list of values, or a range.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AxisSpec {
    /// Explicit values, e.g. `[2.0, 3.5, 5.0]`.
    List(Vec<f64>),
    /// `{ start, step, count }` or `{ start, stop, step }`.
    Range(RangeSpec),
}

/// A range: `start + i·step` for `i = 0..count`, or up to and including `stop`.
/// On an integer axis (N) each value is floored: `floor(start + i·step)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub start: f64,
    /// Increment (> 0).
    pub step: f64,
    /// Number of values (give this or `stop`).
    pub count: Option<usize>,
    /// Last value, included when it lies on the range (give this or `count`).
    pub stop: Option<f64>,
}

impl<'de> Deserialize<'de> for AxisSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct AxisVisitor;
        impl<'de> Visitor<'de> for AxisVisitor {
            type Value = AxisSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of numbers or a range { start, step, count | stop }")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<AxisSpec, A::Error> {
                Vec::<f64>::deserialize(de::value::SeqAccessDeserializer::new(seq))
                    .map(AxisSpec::List)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<AxisSpec, A::Error> {
                RangeSpec::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(AxisSpec::Range)
            }
        }
        deserializer.deserialize_any(AxisVisitor)
    }
}

/// The time step of every run: `"auto"` (from the Hertz collision time) or seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub enum DtSpec {
    /// Chosen by the engine from the collision time. Default.
    #[default]
    Auto,
    /// Fixed δt (s).
    Fixed(f64),
}

impl<'de> Deserialize<'de> for DtSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct DtVisitor;
        impl Visitor<'_> for DtVisitor {
            type Value = DtSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"auto\" or a time step in seconds")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<DtSpec, E> {
                if v == "auto" {
                    Ok(DtSpec::Auto)
                } else {
                    Err(E::custom(format!(
                        "dt_s = \"{v}\": expected \"auto\" or a number of seconds such as 1e-6"
                    )))
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<DtSpec, E> {
                Ok(DtSpec::Fixed(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<DtSpec, E> {
                Ok(DtSpec::Fixed(v as f64))
            }
        }
        deserializer.deserialize_any(DtVisitor)
    }
}

/// The three axes of a grid (or of a replica sub-grid).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    /// Number of beads N (integers; ranges are floored).
    pub n_particles: AxisSpec,
    /// Piston amplitude A (mm).
    pub amplitude_mm: AxisSpec,
    /// Phase shift θ in units of π.
    pub phase_shift_pi: AxisSpec,
}

/// The protocol of every run of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Protocol {
    /// Time step: `"auto"` or seconds. Default: auto.
    #[serde(default)]
    pub dt_s: DtSpec,
    /// Total excitation periods, transient included. Default: 120.
    pub periods: u32,
    /// Transient periods discarded. Default: 60.
    pub transient: u32,
    /// Analysed frames per period. Default: 60.
    pub frames_per_period: u32,
    /// Voronoi caging on every m-th analysed period. Default: 1.
    #[serde(default = "default_caging_every")]
    pub caging_every: u32,
    /// `"full"` (default) or `"decided"`: end each run's transient once its profile is
    /// stationary and its analysis once δmin and φcaged are decided (`granclust_dataset::stop`).
    #[serde(default)]
    pub stop: crate::record::Stop,
}

fn default_caging_every() -> u32 {
    1
}

/// The fixed physics of the grid (what `RunConfig` lets vary besides the axes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Excitation frequency F (Hz). Default: 15.
    #[serde(default = "default_frequency")]
    pub frequency_hz: f64,
    /// Gravity vector (m/s²). Default: none (microgravity).
    #[serde(default)]
    pub gravity: [f64; 3],
    /// Largest overlap, as a fraction of d, before a run stops as unstable.
    /// Default: 0.25, the engine's and the shipped dataset's (see `data/README.md`: with the
    /// soft Y = 5 MPa of SPEC §1, 0.1 d is reached by a physical 1.4 m/s head-on impact).
    #[serde(default = "default_max_overlap")]
    pub max_overlap_fraction: f64,
    /// Bead and wall material, SI units, e.g. `material = { diameter = 0.002, density =
    /// 2500, restitution = 0.9 }` (the keys of `granclust_dem::config::Material`: diameter,
    /// density, youngs_modulus, shear_modulus, poisson_ratio, restitution, friction).
    /// Default: SPEC §1 (1 mm bronze, Y = 5 MPa, G = 1 MPa, ν = 0.3, e = 0.85, μ = 0.4).
    #[serde(default)]
    pub material: Material,
    /// The cell at rest (m), e.g. `cell = { lx = 0.06 }` (keys lx, ly, lz). Default: SPEC §1's
    /// cell (`granclust_cell::CELL_M`).
    #[serde(default)]
    pub cell: Cell,
    /// The contact law, e.g. `contact = { damping = "viscoelastic_tensile", tangential =
    /// "mindlin_liggghts" }` (the LIGGGHTS 3.8 variants of docs/liggghts-compare.md).
    /// Default: SPEC §1's.
    #[serde(default)]
    pub contact: ContactLaw,
    /// The particle shape, e.g. `shape = { kind = "spherocylinder", aspect_ratio = 5 }`: rods
    /// at the fill fraction of `n_particles` beads, on the rod engine. Default: beads.
    #[serde(default)]
    pub shape: granclust_rods::config::Shape,
}

impl Physics {
    /// The run `cfg` with this physics (frequency, gravity, overlap limit, material, cell,
    /// contact law): how a grid, an explore spec, `simulate --physics` and Python's
    /// `simulate(physics=...)` give a run its physics.
    pub fn apply_to(&self, cfg: RunConfig) -> RunConfig {
        RunConfig {
            frequency_hz: self.frequency_hz,
            gravity: self.gravity,
            max_overlap_fraction: self.max_overlap_fraction,
            material: self.material.clone(),
            cell: self.cell.clone(),
            contact: self.contact,
            shape: self.shape,
            ..cfg
        }
    }

    /// The `[physics]` table of a TOML text (a grid, an explore spec, or a file holding only
    /// the table, with or without the `[physics]` header), then each `KEY=VALUE` of `sets`
    /// (a key of the table, dotted: `material.shear_modulus=1.923e6`, `frequency_hz=30`,
    /// `contact.damping="viscoelastic_tensile"`; the value in TOML) on top, then the `defaults`
    /// (e.g. the command line's `frequency_hz`) for the keys neither names. `source` names the
    /// file in errors.
    pub fn from_table(
        text: Option<&str>,
        source: &str,
        sets: &[String],
        defaults: &[(&str, f64)],
    ) -> Result<Self, GridError> {
        let parse = |message: String| GridError::Parse {
            path: source.to_string(),
            message,
        };
        let mut table = match text {
            None => toml::Table::new(),
            Some(t) => {
                let mut whole: toml::Table = t
                    .parse()
                    .map_err(|e: toml::de::Error| parse(e.to_string()))?;
                match whole.remove("physics") {
                    Some(toml::Value::Table(p)) => p,
                    Some(_) => return Err(parse("`physics` is not a table".into())),
                    // A file of the table's keys alone, without the header.
                    None => whole,
                }
            }
        };
        for set in sets {
            let (key, value) = set.split_once('=').ok_or_else(|| {
                parse(format!(
                    "--set {set}: give KEY=VALUE, e.g. material.shear_modulus=1.923e6"
                ))
            })?;
            let value: toml::Value =
                toml::from_str::<toml::Table>(&format!("v = {}", value.trim()))
                    .ok()
                    .and_then(|mut t| t.remove("v"))
                    // A bare word is a string: contact.damping=viscoelastic_tensile.
                    .unwrap_or_else(|| toml::Value::String(value.trim().to_string()));
            let parts: Vec<&str> = key.trim().split('.').collect();
            let mut at = &mut table;
            for part in &parts[..parts.len() - 1] {
                let next = at
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                at = next
                    .as_table_mut()
                    .ok_or_else(|| parse(format!("--set {set}: physics.{part} is not a table")))?;
            }
            at.insert(parts[parts.len() - 1].to_string(), value);
        }
        for (key, value) in defaults {
            table
                .entry(key.to_string())
                .or_insert(toml::Value::Float(*value));
        }
        Physics::deserialize(toml::Value::Table(table)).map_err(|e| {
            parse(format!(
                "[physics]: {e}; the keys are frequency_hz, gravity, max_overlap_fraction, \
                 material.*, cell.* and contact.* (SI units)"
            ))
        })
    }

    /// Whether the material and the cell are SPEC §1's (the grid's own N and A checks assume
    /// them; otherwise the engine's checks decide).
    pub fn is_reference_cell(&self) -> bool {
        self.material == Material::default() && self.cell == Cell::default()
    }
}

fn default_max_overlap() -> f64 {
    granclust_dem::config::DEFAULT_MAX_OVERLAP_FRACTION
}

fn default_frequency() -> f64 {
    RunConfig::default().frequency_hz
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            frequency_hz: default_frequency(),
            gravity: [0.0; 3],
            max_overlap_fraction: default_max_overlap(),
            material: Material::default(),
            cell: Cell::default(),
            contact: ContactLaw::default(),
            shape: Default::default(),
        }
    }
}

/// Seeds: a base seed and the number of seeds at every grid point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seeds {
    /// Base seed of the derivation (see the module doc). Default: 20261214.
    #[serde(default = "default_base_seed")]
    pub base: u64,
    /// Seeds (replicas) at every grid point (≥ 1). Default: 1.
    #[serde(default = "default_per_point")]
    pub per_point: u32,
}

fn default_base_seed() -> u64 {
    DEFAULT_SEED
}

fn default_per_point() -> u32 {
    1
}

impl Default for Seeds {
    fn default() -> Self {
        Self {
            base: default_base_seed(),
            per_point: default_per_point(),
        }
    }
}

/// Extra seeds at every point of a sub-grid (each value must lie on the main axes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Replicas {
    /// Extra seeds per point of the sub-grid (≥ 1).
    pub extra_seeds: u32,
    /// N values of the sub-grid.
    pub n_particles: AxisSpec,
    /// A values (mm) of the sub-grid.
    pub amplitude_mm: AxisSpec,
    /// θ/π values of the sub-grid.
    pub phase_shift_pi: AxisSpec,
}

/// A grid file as written (raw; see [`Grid`] for the validated form).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Name of the grid (for job names and the dataset card).
    pub name: String,
    /// The axes.
    pub axes: Axes,
    /// The protocol.
    pub protocol: Protocol,
    /// The fixed physics. Default: F = 15 Hz, no gravity.
    #[serde(default)]
    pub physics: Physics,
    /// The seeds. Default: base 20261214, one per point.
    #[serde(default)]
    pub seeds: Seeds,
    /// Extra seeds at chosen points. Default: none.
    #[serde(default)]
    pub replicas: Vec<Replicas>,
}

/// One point of an expanded grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridPoint {
    /// Plan index (0-based, dense).
    pub index: usize,
    /// Index of the (N, A, θ) point in the Cartesian product of the axes.
    pub grid_index: usize,
    /// Replica (seed) number at this grid point, 0-based.
    pub replica: u32,
    /// The full configuration of the run, seed included.
    pub config: RunConfig,
}

/// A validated grid: the expanded axis values and every point.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The grid as written.
    pub spec: GridSpec,
    /// N values.
    pub n_particles: Vec<usize>,
    /// A values (mm).
    pub amplitude_mm: Vec<f64>,
    /// θ/π values.
    pub phase_shift_pi: Vec<f64>,
    /// Every point, in plan order (`points[i].index == i`).
    pub points: Vec<GridPoint>,
}

impl Grid {
    /// Reads and validates a grid file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, GridError> {
        let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates grid TOML; `path` only names the source in errors.
    pub fn from_toml(text: &str, path: &str) -> Result<Self, GridError> {
        let spec: GridSpec = toml::from_str(text).map_err(|e| GridError::Parse {
            path: path.to_string(),
            message: format!(
                "{}fix: correct the key or value at that line (every key, with its type and \
                 an example, is in the commented grids of configs/, e.g. configs/quick.toml)",
                e.to_string().trim_end().to_string() + "\n"
            ),
        })?;
        Self::from_spec(spec, path)
    }

    /// Validates a parsed grid and expands its points.
    pub fn from_spec(spec: GridSpec, path: &str) -> Result<Self, GridError> {
        let invalid = |message: String| GridError::Invalid {
            path: path.to_string(),
            message,
        };
        let n_particles = expand_n(&spec.axes.n_particles, "axes.n_particles").map_err(invalid)?;
        let amplitude_mm =
            expand_f64(&spec.axes.amplitude_mm, "axes.amplitude_mm").map_err(invalid)?;
        let phase_shift_pi =
            expand_f64(&spec.axes.phase_shift_pi, "axes.phase_shift_pi").map_err(invalid)?;
        validate_values(&n_particles, &amplitude_mm, &phase_shift_pi, &spec).map_err(invalid)?;

        let (n_a, n_t) = (amplitude_mm.len(), phase_shift_pi.len());
        let grid_count = n_particles.len() * n_a * n_t;
        let base = spec.seeds.base;
        let make = |index: usize, grid_index: usize, replica: u32| {
            let (i_n, rest) = (grid_index / (n_a * n_t), grid_index % (n_a * n_t));
            let (i_a, i_t) = (rest / n_t, rest % n_t);
            GridPoint {
                index,
                grid_index,
                replica,
                config: spec.physics.apply_to(RunConfig {
                    n_particles: n_particles[i_n],
                    amplitude_mm: amplitude_mm[i_a],
                    phase_shift_pi: phase_shift_pi[i_t],
                    periods: spec.protocol.periods,
                    transient: spec.protocol.transient,
                    frames_per_period: spec.protocol.frames_per_period,
                    dt_s: match spec.protocol.dt_s {
                        DtSpec::Auto => None,
                        DtSpec::Fixed(dt) => Some(dt),
                    },
                    seed: point_seed(base, grid_index, replica),
                    caging_every: spec.protocol.caging_every,
                    stop: spec.protocol.stop,
                    ..RunConfig::default()
                }),
            }
        };

        let per_point = spec.seeds.per_point;
        let runs = grid_count.saturating_mul(per_point as usize);
        if runs > MAX_PLAN_POINTS {
            return Err(invalid(format!(
                "axes and seeds.per_point ask for {} × {} × {} points × {per_point} seeds = {runs} \
                 runs; at most {MAX_PLAN_POINTS}: use fewer axis values or seeds",
                n_particles.len(),
                n_a,
                n_t
            )));
        }
        let mut points = Vec::with_capacity(runs);
        for g in 0..grid_count {
            for r in 0..per_point {
                points.push(make(points.len(), g, r));
            }
        }
        let mut next_replica = vec![per_point; grid_count];
        for (k, rep) in spec.replicas.iter().enumerate() {
            let key = format!("replicas[{k}]");
            if rep.extra_seeds == 0 {
                return Err(invalid(format!(
                    "{key}.extra_seeds = 0: give at least 1 extra seed, or remove the table"
                )));
            }
            let ns = expand_n(&rep.n_particles, &format!("{key}.n_particles")).map_err(invalid)?;
            let amps =
                expand_f64(&rep.amplitude_mm, &format!("{key}.amplitude_mm")).map_err(invalid)?;
            let phases = expand_f64(&rep.phase_shift_pi, &format!("{key}.phase_shift_pi"))
                .map_err(invalid)?;
            let i_ns = ns
                .iter()
                .map(|&n| {
                    n_particles.iter().position(|&m| m == n).ok_or_else(|| {
                        format!("{key}.n_particles: {n} is not on axes.n_particles {n_particles:?}")
                    })
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(invalid)?;
            let i_as =
                locate(&amps, &amplitude_mm, &format!("{key}.amplitude_mm")).map_err(invalid)?;
            let i_ts = locate(&phases, &phase_shift_pi, &format!("{key}.phase_shift_pi"))
                .map_err(invalid)?;
            let extra =
                (i_ns.len() * i_as.len() * i_ts.len()).saturating_mul(rep.extra_seeds as usize);
            if points.len().saturating_add(extra) > MAX_PLAN_POINTS {
                return Err(invalid(format!(
                    "{key} adds {extra} runs to {}; a plan holds at most {MAX_PLAN_POINTS}: \
                     use fewer extra_seeds or a smaller sub-grid",
                    points.len()
                )));
            }
            for &i_n in &i_ns {
                for &i_a in &i_as {
                    for &i_t in &i_ts {
                        let g = (i_n * n_a + i_a) * n_t + i_t;
                        for _ in 0..rep.extra_seeds {
                            let r = next_replica[g];
                            if u64::from(r) >= 1 << REPLICA_BITS {
                                return Err(invalid(format!(
                                    "{key}: more than {} seeds at one point",
                                    1u64 << REPLICA_BITS
                                )));
                            }
                            points.push(make(points.len(), g, r));
                            next_replica[g] = r + 1;
                        }
                    }
                }
            }
        }
        // Another material or cell: the engine's own checks (material ranges, insertion
        // fill, piston swing against Lx, δt) on every grid point, errors keyed by section.
        if let Some(l) = spec.physics.shape.aspect_ratio() {
            for p in points.iter().filter(|p| p.replica == 0) {
                crate::rods::setup(&p.config, 1, l, None).map_err(|e| {
                    invalid(format!(
                        "physics.shape (rods of ℓ = {l} at N = {}, A = {} mm, θ/π = {}): {e}",
                        p.config.n_particles, p.config.amplitude_mm, p.config.phase_shift_pi
                    ))
                })?;
            }
        } else if !spec.physics.is_reference_cell() {
            for p in points.iter().filter(|p| p.replica == 0) {
                crate::run::sim_config(&p.config, 1)
                    .validate()
                    .map_err(|e| {
                        invalid(format!(
                            "physics (at N = {}, A = {} mm, θ/π = {}): {e}; the keys are \
                             physics.material.* and physics.cell.* (SI units)",
                            p.config.n_particles, p.config.amplitude_mm, p.config.phase_shift_pi
                        ))
                    })?;
            }
        }
        Ok(Self {
            spec,
            n_particles,
            amplitude_mm,
            phase_shift_pi,
            points,
        })
    }

    /// Number of (N, A, θ) points, replicas not counted.
    pub fn grid_len(&self) -> usize {
        self.n_particles.len() * self.amplitude_mm.len() * self.phase_shift_pi.len()
    }
}

/// Indices of `values` on `axis` (each must match within the tolerance).
fn locate(values: &[f64], axis: &[f64], key: &str) -> Result<Vec<usize>, String> {
    values
        .iter()
        .map(|&v| {
            axis.iter()
                .position(|&a| close(a, v))
                .ok_or_else(|| format!("{key}: {v} is not on the main axis {axis:?}"))
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= VALUE_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// The raw values of an axis (ranges not rounded or floored yet).
fn raw_values(spec: &AxisSpec, key: &str) -> Result<Vec<f64>, String> {
    let values = match spec {
        AxisSpec::List(v) => v.clone(),
        AxisSpec::Range(r) => {
            if !(r.step.is_finite() && r.step > 0.0 && r.start.is_finite()) {
                return Err(format!(
                    "{key}: range start = {}, step = {}: start must be finite and step > 0",
                    r.start, r.step
                ));
            }
            let count = match (r.count, r.stop) {
                (Some(c), None) => c,
                (None, Some(stop)) => {
                    if !stop.is_finite() || stop < r.start {
                        return Err(format!(
                            "{key}: range stop = {stop} < start = {}: give stop ≥ start",
                            r.start
                        ));
                    }
                    ((stop - r.start) / r.step + VALUE_TOLERANCE).floor() as usize + 1
                }
                _ => {
                    return Err(format!(
                        "{key}: a range needs exactly one of `count` or `stop` \
                         (e.g. {{ start = 2.0, stop = 5.0, step = 0.5 }})"
                    ));
                }
            };
            if count > MAX_AXIS_LEN {
                return Err(format!(
                    "{key}: {count} values; at most {MAX_AXIS_LEN}: use a larger step"
                ));
            }
            (0..count)
                .map(|i| r.start + i as f64 * r.step)
                .collect::<Vec<_>>()
        }
    };
    if values.is_empty() {
        return Err(format!(
            "{key} is empty: give at least one value, e.g. [2.0] or {{ start = 2.0, step = 0.5, count = 7 }}"
        ));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(format!("{key}: {v} is not a finite number"));
    }
    Ok(values)
}

/// Expands an integer axis (N): list values must be integers, range values are floored.
fn expand_n(spec: &AxisSpec, key: &str) -> Result<Vec<usize>, String> {
    let is_range = matches!(spec, AxisSpec::Range(_));
    let values = raw_values(spec, key)?
        .into_iter()
        .map(|v| {
            // Floor with a tolerance: 1834 + 10·380.9 must give 5643, not 5642.
            let n = if is_range {
                (v + VALUE_TOLERANCE * v.abs().max(1.0)).floor()
            } else {
                v
            };
            if n.fract() != 0.0 || n < 1.0 {
                Err(format!(
                    "{key}: {v} is not a number of beads: give integers ≥ 1"
                ))
            } else {
                Ok(n as usize)
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    unique(&values.iter().map(|&n| n as f64).collect::<Vec<_>>(), key)?;
    Ok(values)
}

/// Expands a real axis; range values are rounded to [`RANGE_DECIMALS`] decimals.
fn expand_f64(spec: &AxisSpec, key: &str) -> Result<Vec<f64>, String> {
    let scale = 10f64.powi(RANGE_DECIMALS);
    let values: Vec<f64> = raw_values(spec, key)?
        .into_iter()
        .map(|v| match spec {
            AxisSpec::Range(_) => (v * scale).round() / scale,
            AxisSpec::List(_) => v,
        })
        .collect();
    unique(&values, key)?;
    Ok(values)
}

fn unique(values: &[f64], key: &str) -> Result<(), String> {
    for (i, a) in values.iter().enumerate() {
        if values[..i].iter().any(|b| close(*a, *b)) {
            return Err(format!(
                "{key}: {a} appears twice; use [[replicas]] or seeds.per_point for repeated runs"
            ));
        }
    }
    Ok(())
}

fn validate_values(
    n_particles: &[usize],
    amplitude_mm: &[f64],
    phase_shift_pi: &[f64],
    spec: &GridSpec,
) -> Result<(), String> {
    let reference = spec.physics.is_reference_cell();
    let max_n = (MAX_FILL_FRACTION / fill_fraction(1)).floor() as usize;
    if let Some(&n) = n_particles.iter().find(|&&n| reference && n > max_n) {
        return Err(format!(
            "axes.n_particles: N = {n} beads (fill fraction {:.1} %) cannot be inserted in the \
             {}×{}×{} mm cell; the limit is N ≤ {max_n} (Φ ≤ {:.0} %)",
            100.0 * fill_fraction(n),
            granclust_cell::CELL_MM[0],
            granclust_cell::CELL_MM[1],
            granclust_cell::CELL_MM[2],
            100.0 * MAX_FILL_FRACTION
        ));
    }
    if let Some(a) = amplitude_mm.iter().find(|&&a| a.is_nan() || a <= 0.0) {
        return Err(format!(
            "axes.amplitude_mm: A = {a} mm; give amplitudes > 0 mm (the study: 2 ... 5)"
        ));
    }
    // The engine's rule (granclust_cell::amplitude_allowed: the pistons stay 10 d apart), asked
    // here so that a grid it would refuse point by point is refused before anything runs.
    let (lx, d) = (spec.physics.cell.lx, spec.physics.material.diameter);
    for &p in phase_shift_pi {
        let theta = granclust_cell::pi_to_rad(p);
        if let Some(&a) = amplitude_mm.iter().find(|&&a| {
            !granclust_cell::amplitude_allowed(lx, d, granclust_cell::mm_to_m(a), theta)
        }) {
            return Err(granclust_cell::amplitude_refusal(
                "axes.amplitude_mm",
                a,
                p,
                lx,
                d,
            ));
        }
    }
    if let Some(p) = phase_shift_pi
        .iter()
        .find(|&&p| !(0.0..=MAX_PHASE_SHIFT_PI).contains(&p))
    {
        return Err(format!(
            "axes.phase_shift_pi: θ/π = {p}; allowed 0 ≤ θ/π ≤ {MAX_PHASE_SHIFT_PI}"
        ));
    }
    let p = &spec.protocol;
    if p.periods == 0 || p.transient >= p.periods {
        return Err(format!(
            "protocol: periods = {}, transient = {}: need periods > transient ≥ 0 so that \
             some periods are analysed",
            p.periods, p.transient
        ));
    }
    if p.frames_per_period < MIN_FRAMES_PER_PERIOD {
        return Err(format!(
            "protocol.frames_per_period = {}: give at least {MIN_FRAMES_PER_PERIOD} phases \
             per period (reference: 60)",
            p.frames_per_period
        ));
    }
    if p.frames_per_period as usize > granclust_analysis::MAX_PHASES {
        return Err(format!(
            "protocol.frames_per_period = {}: at most {} phases per period (reference: 60)",
            p.frames_per_period,
            granclust_analysis::MAX_PHASES
        ));
    }
    if p.caging_every == 0 {
        return Err("protocol.caging_every = 0: give at least 1 (1 = every period)".into());
    }
    if let DtSpec::Fixed(dt) = p.dt_s
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(format!(
            "protocol.dt_s = {dt}: give \"auto\" or a time step > 0 s"
        ));
    }
    let f = spec.physics.frequency_hz;
    if !(f.is_finite() && f > 0.0) {
        return Err(format!(
            "physics.frequency_hz = {f}: give a frequency > 0 Hz (reference: 15)"
        ));
    }
    if spec.physics.gravity.iter().any(|g| !g.is_finite()) {
        return Err(format!(
            "physics.gravity = {:?}: give three finite numbers (m/s²)",
            spec.physics.gravity
        ));
    }
    let m = spec.physics.max_overlap_fraction;
    if !(m > 0.0 && m <= granclust_dem::config::MAX_OVERLAP_FRACTION_LIMIT) {
        return Err(format!(
            "physics.max_overlap_fraction = {m}: give a fraction of d in (0, {}] (default 0.1)",
            granclust_dem::config::MAX_OVERLAP_FRACTION_LIMIT
        ));
    }
    if let Some(l) = spec.physics.shape.aspect_ratio() {
        granclust_rods::config::check_aspect_ratio(l).map_err(|e| format!("physics.{e}"))?;
    }
    if spec.seeds.per_point == 0 {
        return Err("seeds.per_point = 0: give at least 1".into());
    }
    if u64::from(spec.seeds.per_point) > 1 << REPLICA_BITS {
        return Err(format!(
            "seeds.per_point = {}: at most {}",
            spec.seeds.per_point,
            1u64 << REPLICA_BITS
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = r#"
        name = "t"
        [axes]
        n_particles = [200, 400]
        amplitude_mm = { start = 2.0, stop = 5.0, step = 0.5 }
        phase_shift_pi = { start = 0.0, step = 0.5, count = 3 }
        [protocol]
        periods = 3
        transient = 1
        frames_per_period = 12
    "#;

    #[test]
    fn a_rod_shape_in_a_grid_reaches_its_runs_and_a_bad_aspect_ratio_is_refused() {
        let rods = format!(
            "{SMALL}\n[physics]\nshape = {{ kind = \"spherocylinder\", aspect_ratio = 5.0 }}\n"
        );
        let g = Grid::from_toml(&rods, "g.toml").unwrap();
        assert_eq!(
            g.spec.physics.shape,
            granclust_rods::config::Shape::Spherocylinder { aspect_ratio: 5.0 }
        );
        let bad = format!(
            "{SMALL}\n[physics]\nshape = {{ kind = \"spherocylinder\", aspect_ratio = 0.5 }}\n"
        );
        let e = Grid::from_toml(&bad, "g.toml").unwrap_err().to_string();
        assert!(e.contains("0.5") && e.contains("[1, 50]"), "{e}");
        assert_eq!(
            Grid::from_toml(SMALL, "g.toml").unwrap().spec.physics.shape,
            granclust_rods::config::Shape::Sphere
        );
    }

    fn parse(text: &str) -> Result<Grid, GridError> {
        Grid::from_toml(text, "test.toml")
    }

    #[test]
    fn physics_material_and_cell_reach_every_run_and_default_ones_stay_out_of_the_json() {
        let g = parse(SMALL).unwrap();
        let json = serde_json::to_value(&g.points[0].config).unwrap();
        assert!(
            json.get("material").is_none() && json.get("cell").is_none(),
            "{json}"
        );
        let text = format!(
            "{SMALL}\n[physics]\nfrequency_hz = 30.0\ncell = {{ lx = 0.05 }}\n\
             [physics.material]\ndiameter = 0.002\nrestitution = 0.9\nfriction = 0.2\n"
        );
        let g = parse(&text).unwrap();
        for p in &g.points {
            assert_eq!(p.config.material.diameter, 0.002);
            assert_eq!(p.config.material.restitution, 0.9);
            assert_eq!(p.config.material.friction, 0.2);
            assert_eq!(p.config.material.density, Material::default().density);
            assert_eq!(p.config.cell.lx, 0.05);
            assert_eq!(p.config.frequency_hz, 30.0);
            let sim = crate::run::sim_config(&p.config, 1);
            assert_eq!(sim.material, p.config.material);
            assert_eq!(sim.cell, p.config.cell);
        }
        let json = serde_json::to_value(&g.points[0].config).unwrap();
        assert_eq!(json["material"]["diameter"], 0.002);
    }

    #[test]
    fn a_material_out_of_range_is_refused_naming_the_key_and_the_fix() {
        let text = format!("{SMALL}\n[physics.material]\npoisson_ratio = 0.7\n");
        let err = parse(&text).unwrap_err().to_string();
        assert!(
            err.contains("material.poisson_ratio") && err.contains("[0, 0.5)"),
            "{err}"
        );
        assert!(err.contains("use e.g. 0.3"), "{err}");
        let text = format!("{SMALL}\n[physics.material]\nyoung = 5e6\n");
        let err = parse(&text).unwrap_err().to_string();
        assert!(err.contains("unknown field `young`"), "{err}");
    }

    #[test]
    fn integer_range_floors_like_the_reference_n_axis() {
        let text = SMALL.replace(
            "n_particles = [200, 400]",
            "n_particles = { start = 1834, step = 380.9, count = 11 }",
        );
        let g = parse(&text).unwrap();
        assert_eq!(
            g.n_particles,
            [
                1834, 2214, 2595, 2976, 3357, 3738, 4119, 4500, 4881, 5262, 5643
            ]
        );
    }

    #[test]
    fn ranges_include_stop_and_round_cleanly() {
        let g = parse(SMALL).unwrap();
        assert_eq!(g.amplitude_mm, [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]);
        assert_eq!(g.phase_shift_pi, [0.0, 0.5, 1.0]);
        assert_eq!(g.points.len(), 2 * 7 * 3);
    }

    #[test]
    fn points_are_indexed_n_outer_theta_inner() {
        let g = parse(SMALL).unwrap();
        for (i, p) in g.points.iter().enumerate() {
            assert_eq!(p.index, i);
            assert_eq!(p.grid_index, i);
        }
        let p = &g.points[(7 + 1) * 3];
        assert_eq!(p.config.n_particles, 400);
        assert_eq!(p.config.amplitude_mm, 2.5);
        assert_eq!(p.config.phase_shift_pi, 0.0);
    }

    #[test]
    fn seeds_are_distinct_and_follow_the_documented_derivation() {
        let text = SMALL.to_string()
            + "[seeds]\nbase = 7\nper_point = 2\n[[replicas]]\nextra_seeds = 2\n\
               n_particles = [400]\namplitude_mm = [5.0]\nphase_shift_pi = [0.5, 1.0]\n";
        let g = parse(&text).unwrap();
        assert_eq!(g.points.len(), 42 * 2 + 4);
        let mut seeds: Vec<u64> = g.points.iter().map(|p| p.config.seed).collect();
        for p in &g.points {
            assert_eq!(p.config.seed, point_seed(7, p.grid_index, p.replica));
        }
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), g.points.len());
        let last = g.points.last().unwrap();
        assert_eq!((last.grid_index, last.replica), (41, 3));
    }

    #[test]
    fn appending_replicas_keeps_existing_points() {
        let a = parse(SMALL).unwrap();
        let text = SMALL.to_string()
            + "[[replicas]]\nextra_seeds = 1\nn_particles = [200]\n\
               amplitude_mm = [2.0]\nphase_shift_pi = [0.0]\n";
        let b = parse(&text).unwrap();
        assert_eq!(&b.points[..a.points.len()], &a.points[..]);
    }

    #[test]
    fn unknown_key_is_rejected_by_name() {
        let err = parse(&SMALL.replace("periods = 3", "periods = 3\nperiodz = 4"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("periodz"), "{err}");
        let err = parse(&SMALL.replace("count = 3", "count = 3, stepp = 1"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("stepp"), "{err}");
    }

    #[test]
    fn empty_axis_is_rejected() {
        let err = parse(&SMALL.replace("[200, 400]", "[]"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("axes.n_particles is empty"), "{err}");
    }

    #[test]
    fn uninsertable_n_is_rejected() {
        let err = parse(&SMALL.replace("[200, 400]", "[200, 100000]"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("N = 100000") && err.contains("cannot be inserted"),
            "{err}"
        );
    }

    #[test]
    fn replica_off_the_grid_is_rejected() {
        let text = SMALL.to_string()
            + "[[replicas]]\nextra_seeds = 1\nn_particles = [300]\n\
               amplitude_mm = [2.0]\nphase_shift_pi = [0.0]\n";
        let err = parse(&text).unwrap_err().to_string();
        assert!(err.contains("300 is not on axes.n_particles"), "{err}");
    }

    #[test]
    fn dt_accepts_auto_or_seconds() {
        let g = parse(&SMALL.replace("periods = 3", "dt_s = 1e-6\nperiods = 3")).unwrap();
        assert_eq!(g.points[0].config.dt_s, Some(1e-6));
        let g = parse(&SMALL.replace("periods = 3", "dt_s = \"auto\"\nperiods = 3")).unwrap();
        assert_eq!(g.points[0].config.dt_s, None);
        assert!(parse(&SMALL.replace("periods = 3", "dt_s = \"fast\"\nperiods = 3")).is_err());
    }

    #[test]
    fn max_overlap_fraction_defaults_to_the_engine_and_is_range_checked() {
        let g = parse(SMALL).unwrap();
        assert_eq!(
            g.points[0].config.max_overlap_fraction,
            granclust_dem::config::DEFAULT_MAX_OVERLAP_FRACTION
        );
        let g = parse(&(SMALL.to_string() + "[physics]\nmax_overlap_fraction = 0.25\n")).unwrap();
        assert!(
            g.points
                .iter()
                .all(|p| p.config.max_overlap_fraction == 0.25)
        );
        let err = parse(&(SMALL.to_string() + "[physics]\nmax_overlap_fraction = 0.7\n"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("max_overlap_fraction = 0.7") && err.contains("(0, 0.5]"),
            "{err}"
        );
    }
}
