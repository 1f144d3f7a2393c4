//! The dataset CSV of a sweep: one row per finished run, in plan order, with the
//! columns of SPEC §3, written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::plan::Plan;
use crate::record::RunConfig;
use crate::store::{self, SweepError};

/// The dataset's columns, in order (SPEC §3).
pub const COLUMNS: [&str; 24] = [
    "n_particles",
    "amplitude_mm",
    "phase_shift_pi",
    "fill_fraction",
    "delta_min",
    "delta_min_phase",
    "delta_min_fixed",
    "phi_caged",
    "phi_caged_phase",
    "state_ks",
    "state_caging",
    "label_ks",
    "label_caging",
    "seed",
    "dt",
    "periods",
    "transient",
    "frames_per_period",
    "version",
    "wall_seconds",
    "delta_min_frame",
    "phi_caged_frame",
    "label_ks_frame",
    "label_caging_frame",
];

/// One dataset row. Field order = [`COLUMNS`]. Criteria a run did not produce are empty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetRow {
    /// N.
    pub n_particles: usize,
    /// A (mm).
    pub amplitude_mm: f64,
    /// θ/π.
    pub phase_shift_pi: f64,
    /// Φ.
    pub fill_fraction: f64,
    /// δmin (instantaneous piston gap).
    pub delta_min: Option<f64>,
    /// Phase ψ (rad) of δmin.
    pub delta_min_phase: Option<f64>,
    /// δmin, fixed window.
    pub delta_min_fixed: Option<f64>,
    /// φcaged.
    pub phi_caged: Option<f64>,
    /// Phase ψ (rad) of φcaged.
    pub phi_caged_phase: Option<f64>,
    /// "gas" / "cluster" (KS).
    pub state_ks: String,
    /// "gas" / "cluster" (caging).
    pub state_caging: String,
    /// 1 = cluster, 0 = gas (KS).
    pub label_ks: u8,
    /// 1 = cluster, 0 = gas (caging).
    pub label_caging: u8,
    /// Seed of the run.
    pub seed: u64,
    /// δt (s).
    pub dt: f64,
    /// Periods, transient included.
    pub periods: u32,
    /// Transient periods.
    pub transient: u32,
    /// Frames per period.
    pub frames_per_period: u32,
    /// Code version.
    pub version: String,
    /// Wall-clock cost of the run (s).
    pub wall_seconds: f64,
    /// Frame-wise δmin (the minimum of δ over every analysed frame; docs/physics.md).
    pub delta_min_frame: Option<f64>,
    /// Frame-wise φcaged (the maximum caged fraction over every Voronoi frame).
    pub phi_caged_frame: Option<f64>,
    /// 1 = cluster, 0 = gas (KS, frame-wise); empty without a frame-wise δmin.
    pub label_ks_frame: Option<u8>,
    /// 1 = cluster, 0 = gas (caging, frame-wise); empty without a frame-wise φcaged.
    pub label_caging_frame: Option<u8>,
    /// The dynamic criteria's values and labels (docs/physics.md, "Dynamic observables and
    /// criteria"): written as the columns [`DYNAMIC_COLUMNS`] only when some row has them, so
    /// that a dataset of records from before them keeps its columns byte for byte.
    #[serde(skip)]
    pub dynamic: DynamicColumns,
    /// [`RunConfig::physics_key`]: empty for SPEC §1's physics. Written as a last `physics`
    /// column only when some row has other physics, so that the SPEC §3 columns of a dataset
    /// of the reference physics stay as they are.
    #[serde(skip)]
    pub physics: String,
    /// The rods' aspect ratio ℓ (`physics.shape`); `None` for beads. Written as the column
    /// [`ASPECT_RATIO_COLUMN`] (after the dynamic ones, before `physics`) only when some row is a
    /// rod run, so that a bead dataset keeps its columns byte for byte.
    #[serde(skip)]
    pub aspect_ratio: Option<f64>,
}

/// The column of the rods' aspect ratio ℓ, in a dataset holding rod runs.
pub const ASPECT_RATIO_COLUMN: &str = "aspect_ratio";

/// The columns of the dynamic criteria, after [`COLUMNS`] (before `physics`).
pub const DYNAMIC_COLUMNS: [&str; 4] = [
    "immobile_layers",
    "transport_ratio",
    "label_immobile",
    "label_transport",
];

/// A row's dynamic criteria ([`DYNAMIC_COLUMNS`]); empty for records without them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DynamicColumns {
    /// The immobile beads in close-packed layers across the cell (dynamic caging).
    pub immobile_layers: Option<f64>,
    /// The energy-transport ratio R.
    pub transport_ratio: Option<f64>,
    /// 1 = cluster, 0 = gas (dynamic caging).
    pub label_immobile: Option<u8>,
    /// 1 = cluster, 0 = gas (energy transport).
    pub label_transport: Option<u8>,
}

impl DatasetRow {
    /// The value of the criterion whose column is `column` (`delta_min`, `phi_caged`,
    /// `delta_min_frame`, `phi_caged_frame`, `immobile_layers`, `transport_ratio`), if the
    /// row has it.
    pub fn value(&self, column: &str) -> Option<f64> {
        match column {
            "delta_min" => self.delta_min,
            "phi_caged" => self.phi_caged,
            "delta_min_frame" => self.delta_min_frame,
            "phi_caged_frame" => self.phi_caged_frame,
            "immobile_layers" => self.dynamic.immobile_layers,
            "transport_ratio" => self.dynamic.transport_ratio,
            _ => None,
        }
    }
}

impl DynamicColumns {
    fn is_empty(&self) -> bool {
        self.immobile_layers.is_none() && self.transport_ratio.is_none()
    }
}

/// The fields of a run record the dataset reads (others are ignored).
#[derive(Deserialize)]
struct RecordColumns {
    config: RunConfig,
    fill_fraction: f64,
    delta_min: Option<f64>,
    delta_min_phase: Option<f64>,
    delta_min_fixed: Option<f64>,
    phi_caged: Option<f64>,
    phi_caged_phase: Option<f64>,
    state_ks: String,
    state_caging: String,
    dt: f64,
    version: String,
    wall_seconds: f64,
    #[serde(default)]
    delta_min_frame: Option<f64>,
    #[serde(default)]
    phi_caged_frame: Option<f64>,
    #[serde(default)]
    series: Vec<granclust_analysis::PeriodCriteria>,
    #[serde(default)]
    immobile_layers: Option<f64>,
    #[serde(default)]
    transport_ratio: Option<f64>,
}

/// 1 for "cluster", 0 for "gas".
fn label(state: &str, column: &str) -> Result<u8, String> {
    match state {
        "cluster" => Ok(1),
        "gas" => Ok(0),
        other => Err(format!(
            "{column} = {other:?}: expected \"gas\" or \"cluster\""
        )),
    }
}

/// The dataset row of a run record.
pub fn row_of_record(record: &serde_json::Value) -> Result<DatasetRow, String> {
    let r = RecordColumns::deserialize(record).map_err(|e| format!("not a run record ({e})"))?;
    // Records written before the frame-wise estimators were stored carry them in their
    // per-period series (each period's extreme over its own frames).
    let derived = granclust_analysis::frame_wise(&r.series);
    let delta_min_frame = r.delta_min_frame.or(derived.delta_min);
    let phi_caged_frame = r.phi_caged_frame.or(derived.phi_caged);
    let frame_label =
        |v: Option<f64>, c: &granclust_criteria::Definition| v.map(|v| u8::from(c.is_cluster(v)));
    Ok(DatasetRow {
        n_particles: r.config.n_particles,
        amplitude_mm: r.config.amplitude_mm,
        phase_shift_pi: r.config.phase_shift_pi,
        fill_fraction: r.fill_fraction,
        delta_min: r.delta_min,
        delta_min_phase: r.delta_min_phase,
        delta_min_fixed: r.delta_min_fixed,
        phi_caged: r.phi_caged,
        phi_caged_phase: r.phi_caged_phase,
        label_ks: label(&r.state_ks, "state_ks")?,
        label_caging: label(&r.state_caging, "state_caging")?,
        state_ks: r.state_ks,
        state_caging: r.state_caging,
        seed: r.config.seed,
        dt: r.dt,
        periods: r.config.periods,
        transient: r.config.transient,
        frames_per_period: r.config.frames_per_period,
        version: r.version,
        wall_seconds: r.wall_seconds,
        label_ks_frame: frame_label(delta_min_frame, &granclust_criteria::KS_FRAME),
        label_caging_frame: frame_label(phi_caged_frame, &granclust_criteria::CAGING_FRAME),
        delta_min_frame,
        phi_caged_frame,
        dynamic: DynamicColumns {
            immobile_layers: r.immobile_layers,
            transport_ratio: r.transport_ratio,
            label_immobile: frame_label(r.immobile_layers, &granclust_criteria::IMMOBILE),
            label_transport: frame_label(r.transport_ratio, &granclust_criteria::TRANSPORT),
        },
        aspect_ratio: r.config.shape.aspect_ratio(),
        physics: r.config.physics_key(),
    })
}

/// The CSV of `rows`: the SPEC §3 columns, and a last `physics` column when some row's physics
/// differs from SPEC §1.
pub fn csv_bytes(rows: &[DatasetRow]) -> std::io::Result<Vec<u8>> {
    let other_physics = rows.iter().any(|r| !r.physics.is_empty());
    let dynamic = rows.iter().any(|r| !r.dynamic.is_empty());
    let rods = rows.iter().any(|r| r.aspect_ratio.is_some());
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let mut header: Vec<&str> = COLUMNS.to_vec();
    if dynamic {
        header.extend(DYNAMIC_COLUMNS);
    }
    if rods {
        header.push(ASPECT_RATIO_COLUMN);
    }
    if other_physics {
        header.push(PHYSICS_COLUMN);
    }
    writer.write_record(&header)?;
    for row in rows {
        // Each part through the same serializer, so that a value prints the same whichever
        // extra columns the dataset has.
        let mut record = fields(row)?;
        if dynamic {
            record.extend(&fields(&row.dynamic)?);
        }
        if rods {
            record.extend(&fields([row.aspect_ratio])?);
        }
        if other_physics {
            record.extend(&fields([&row.physics])?);
        }
        writer.write_record(&record)?;
    }
    writer
        .into_inner()
        .map_err(|e| std::io::Error::other(e.to_string()))
}

/// The CSV fields of one serialisable part of a row.
fn fields<T: Serialize>(part: T) -> std::io::Result<csv::StringRecord> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.serialize(part)?;
    let bytes = w
        .into_inner()
        .map_err(|e| std::io::Error::other(e.to_string()))?;
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes.as_slice())
        .records()
        .next()
        .unwrap_or_else(|| Ok(csv::StringRecord::new()))
        .map_err(|e| std::io::Error::other(e.to_string()))
}

/// The last column of a dataset of other physics than SPEC §1 ([`RunConfig::physics_key`]).
pub const PHYSICS_COLUMN: &str = "physics";

/// What [`collect`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CollectSummary {
    /// Rows written.
    pub rows: usize,
    /// Plan indices without a finished point (not in the CSV).
    pub missing: Vec<usize>,
}

/// Writes the dataset CSV of the sweep in `dir` to `out` (temp file + rename).
/// A corrupt point file is an error and nothing is written.
pub fn collect(dir: &Path, out: &Path) -> Result<CollectSummary, SweepError> {
    let plan = Plan::read(dir)?;
    let mut rows = Vec::with_capacity(plan.points.len());
    let mut missing = Vec::new();
    for p in &plan.points {
        match store::read_point(dir, p)? {
            None => missing.push(p.index),
            Some(file) => {
                let row =
                    row_of_record(&file.record).map_err(|message| SweepError::CorruptPoint {
                        path: store::point_path(dir, p.index),
                        message,
                    })?;
                rows.push(row);
            }
        }
    }
    let bytes = csv_bytes(&rows).map_err(|e| SweepError::io(out, e))?;
    granclust_cell::atomic::write(out, &bytes, true)?;
    Ok(CollectSummary {
        rows: rows.len(),
        missing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_physics_column_is_written_only_for_other_physics_than_the_spec() {
        let mut cfg = RunConfig::default();
        assert_eq!(cfg.physics_key(), "");
        cfg.frequency_hz = 30.0;
        cfg.gravity = [0.0, 0.0, -0.0981];
        assert_eq!(cfg.physics_key(), "frequency_hz=30;gravity=0/0/-0.0981");
        let record = |cfg: &RunConfig| {
            serde_json::json!({"config": cfg, "fill_fraction": 0.03, "delta_min": 0.01,
                "delta_min_phase": 0.0, "delta_min_fixed": 0.02, "phi_caged": 0.0,
                "phi_caged_phase": 0.0, "state_ks": "gas", "state_caging": "gas",
                "dt": 5e-6, "version": "v", "wall_seconds": 1.0})
        };
        let spec = row_of_record(&record(&RunConfig::default())).unwrap();
        let other = row_of_record(&record(&cfg)).unwrap();
        let plain = String::from_utf8(csv_bytes(std::slice::from_ref(&spec)).unwrap()).unwrap();
        assert_eq!(plain.lines().next().unwrap(), COLUMNS.join(","));
        let both = String::from_utf8(csv_bytes(&[spec, other]).unwrap()).unwrap();
        let lines: Vec<&str> = both.lines().collect();
        assert!(lines[0].ends_with(",physics"), "{}", lines[0]);
        assert!(lines[1].ends_with(','), "{}", lines[1]);
        assert!(
            lines[2].ends_with(",frequency_hz=30;gravity=0/0/-0.0981"),
            "{}",
            lines[2]
        );
    }

    #[test]
    fn row_struct_has_the_spec_columns_in_order() {
        let mut w = csv::Writer::from_writer(Vec::new());
        let row = DatasetRow {
            n_particles: 1,
            amplitude_mm: 2.0,
            phase_shift_pi: 0.0,
            fill_fraction: 0.1,
            delta_min: None,
            delta_min_phase: None,
            delta_min_fixed: None,
            phi_caged: None,
            phi_caged_phase: None,
            state_ks: "gas".into(),
            state_caging: "gas".into(),
            label_ks: 0,
            label_caging: 0,
            seed: 1,
            dt: 1e-6,
            periods: 1,
            transient: 0,
            frames_per_period: 1,
            version: "v".into(),
            wall_seconds: 1.0,
            delta_min_frame: None,
            phi_caged_frame: None,
            label_ks_frame: None,
            label_caging_frame: None,
            dynamic: Default::default(),
            physics: String::new(),
            aspect_ratio: None,
        };
        w.serialize(&row).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(text.lines().next().unwrap(), COLUMNS.join(","));
    }

    #[test]
    fn the_frame_wise_estimators_of_an_older_record_come_from_its_series() {
        // A record without stored frame-wise values: δ per period −0.01 / +0.02 / −0.03
        // (period 2 the frame-wise minimum), caged max 0.04 / 0.07 (period 0 caged only on
        // even periods).
        let record = serde_json::json!({"config": RunConfig::default(), "fill_fraction": 0.03,
            "delta_min": 0.01, "delta_min_phase": 0.0, "delta_min_fixed": 0.02,
            "phi_caged": 0.03, "phi_caged_phase": 0.0, "state_ks": "gas", "state_caging": "gas",
            "dt": 5e-6, "version": "v", "wall_seconds": 1.0, "series": [
                {"period": 0, "delta_min": -0.01, "caged_mean": 0.02, "caged_max": 0.04},
                {"period": 1, "delta_min": 0.02, "caged_mean": null, "caged_max": null},
                {"period": 2, "delta_min": -0.03, "caged_mean": 0.05, "caged_max": 0.07}]});
        let row = row_of_record(&record).unwrap();
        assert_eq!(row.delta_min_frame, Some(-0.03));
        assert_eq!(row.phi_caged_frame, Some(0.07));
        assert_eq!(
            (row.label_ks_frame, row.label_caging_frame),
            (Some(1), Some(1))
        );
        // The phase-averaged columns are the record's own.
        assert_eq!((row.delta_min, row.label_ks), (Some(0.01), 0));
        // A stored value wins over the series.
        let mut stored = record.clone();
        stored["delta_min_frame"] = serde_json::json!(-0.5);
        assert_eq!(row_of_record(&stored).unwrap().delta_min_frame, Some(-0.5));
        // No series, nothing stored: the cells stay empty.
        let mut bare = record;
        bare.as_object_mut().unwrap().remove("series");
        let row = row_of_record(&bare).unwrap();
        assert_eq!((row.delta_min_frame, row.label_ks_frame), (None, None));
    }
}
