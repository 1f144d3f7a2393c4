//! The dataset table: the inputs (N, A, θ/π) and the regression targets, read from CSV with validation.
//!
//! Two schemas are recognised by their header:
//! - a granclust dataset (SPEC §3): `n_particles, amplitude_mm, phase_shift_pi, delta_min, phi_caged`
//!   (+ optional `label_ks`, `label_caging`, checked against the targets; + the frame-wise
//!   `delta_min_frame`, `phi_caged_frame` with their labels where present, an empty cell
//!   meaning "not measured"; other columns are ignored);
//! - a synthetic reference set (`reference/ml/`): `N, A, theta, y` with θ in **radians**,
//!   converted here to θ/π so that every model sees the same inputs whatever the schema.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use granclust_cell::dataset_csv::{CsvError, DatasetCsv};
use serde::{Deserialize, Serialize};

use crate::{Criterion, MlError};

/// A dataset CSV that the one reader ([`granclust_cell::dataset_csv`]) could not read.
fn csv_error(e: CsvError) -> MlError {
    MlError::Csv {
        path: e.path,
        message: e.message,
    }
}

/// Names of the three inputs, in the order of [`Table::x`].
pub const FEATURES: [&str; 3] = granclust_cell::AXIS_NAMES;
/// Columns a granclust dataset must have.
pub const DATASET_REQUIRED: [&str; 5] = [
    "n_particles",
    "amplitude_mm",
    "phase_shift_pi",
    "delta_min",
    "phi_caged",
];
/// Columns a synthetic reference set must have.
pub const SYNTHETIC_REQUIRED: [&str; 4] = ["N", "A", "theta", "y"];
/// The θ/π values of the KS subset of the reference study (SPEC §3).
pub const KS_SUBSET_PHASES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
/// The θ/π values of the full 9-θ grid (SPEC §3).
pub const FULL_GRID_PHASES: [f64; 9] = [0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0];
/// Tolerance when comparing θ/π to grid values.
const PHASE_MATCH_TOL: f64 = 1e-6;
/// Resolution of the key that groups replicated rows of the same point (in the inputs' units).
const POINT_KEY_RESOLUTION: f64 = 1e-6;

/// An input value as the integer key that groups equal points ([`Table::points`],
/// [`Table::coverage`]).
fn point_key(v: f64) -> i64 {
    (v / POINT_KEY_RESOLUTION).round() as i64
}

/// Which header the table was read with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Schema {
    /// A granclust dataset (SPEC §3 columns).
    Dataset,
    /// A synthetic reference set (`N, A, theta, y`).
    Synthetic,
}

/// A validated dataset: inputs and the targets of every criterion it carries.
#[derive(Debug, Clone)]
pub struct Table {
    /// The file it was read from.
    pub path: PathBuf,
    /// FNV-1a 64-bit hash of the file's bytes (provenance, not security), as 16 hex digits.
    pub hash: String,
    /// The schema recognised from the header.
    pub schema: Schema,
    /// Inputs per row: [N, A (mm), θ/π].
    pub x: Vec<[f64; 3]>,
    /// Regression targets per criterion present in the file.
    pub targets: Vec<(Criterion, Vec<f64>)>,
    /// The rods' aspect ratio ℓ (the `aspect_ratio` column of a dataset of rod runs, one value
    /// in every row); `None` for beads.
    pub aspect_ratio: Option<f64>,
}

/// The column of the rods' aspect ratio ℓ (`granclust sweep collect` of rod runs).
pub const ASPECT_RATIO_COLUMN: &str = "aspect_ratio";

/// FNV-1a 64-bit hash (Fowler–Noll–Vo), used to identify the training file in a bundle.
pub fn fnv1a64(bytes: &[u8]) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(PRIME);
    }
    format!("{h:016x}")
}

impl Table {
    /// Reads and validates a dataset CSV (either schema).
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Table, MlError> {
        let path = path.as_ref().to_path_buf();
        let bytes = std::fs::read(&path).map_err(|e| MlError::io(&path, e))?;
        Self::from_csv_bytes(&path, &bytes)
    }

    /// Parses CSV bytes; `path` is used in messages only.
    pub fn from_csv_bytes(path: &Path, bytes: &[u8]) -> Result<Table, MlError> {
        let csv = DatasetCsv::from_bytes(path, bytes).map_err(csv_error)?;
        let header = csv.columns();
        let col = |name: &str| csv.column(name);
        let schema = if col("n_particles").is_some() || col("N").is_none() {
            Schema::Dataset
        } else {
            Schema::Synthetic
        };
        let required: &[&str] = match schema {
            Schema::Dataset => &DATASET_REQUIRED,
            Schema::Synthetic => &SYNTHETIC_REQUIRED,
        };
        let missing: Vec<String> = required
            .iter()
            .filter(|c| col(c).is_none())
            .map(|c| c.to_string())
            .collect();
        if !missing.is_empty() {
            return Err(MlError::MissingColumn {
                path: path.to_path_buf(),
                missing,
            });
        }
        let idx: Vec<usize> = required.iter().map(|c| col(c).unwrap_or(0)).collect();
        // (criterion, its target column, its label column, whether an empty cell is allowed).
        let labels: Vec<(Criterion, usize, Option<usize>, bool)> = match schema {
            Schema::Dataset => Criterion::dataset()
                .filter_map(|c| {
                    let target = col(c.target())?;
                    let optional = !DATASET_REQUIRED.contains(&c.target());
                    Some((c, target, c.label_column().and_then(col), optional))
                })
                .collect(),
            Schema::Synthetic => vec![(Criterion::Synthetic, idx[3], None, false)],
        };
        let mut x = Vec::new();
        let mut targets: Vec<Vec<f64>> = vec![Vec::new(); labels.len()];
        // A `physics` column (`granclust sweep collect` of runs of other physics than SPEC §1)
        // must hold one value: runs of two physics are two datasets, never one study.
        let physics_col = col("physics");
        let mut physics: Option<(String, usize)> = None;
        // Likewise one particle shape: the models take (N, A, θ), so rods of two aspect ratios, or
        // rods and beads, are refused rather than learnt as one.
        let aspect_col = col(ASPECT_RATIO_COLUMN);
        let mut aspect: Option<(String, usize)> = None;
        for record in csv.rows() {
            let r = record.row - 1;
            if let Some(c) = aspect_col {
                let here = record.text(c).to_string();
                match &aspect {
                    None => {
                        if !here.is_empty() {
                            let l: f64 = here.parse().unwrap_or(f64::NAN);
                            if !(l.is_finite() && l >= 1.0) {
                                return Err(MlError::BadCell {
                                    path: path.to_path_buf(),
                                    row: record.row,
                                    line: record.line,
                                    column: ASPECT_RATIO_COLUMN.to_string(),
                                    value: here.clone(),
                                    why: "must be an aspect ratio ≥ 1 (rods), or empty (beads)"
                                        .into(),
                                });
                            }
                        }
                        aspect = Some((here, r + 1));
                    }
                    Some((first, first_row)) if *first != here => {
                        return Err(MlError::Csv {
                            path: path.to_path_buf(),
                            message: format!(
                                "rows of different particles: row {first_row} has {}, row {} has {}; a study \
                                 takes one shape (the models' inputs are N, A, θ): split the CSV by its \
                                 `{ASPECT_RATIO_COLUMN}` column",
                                crate::study::particles(first.parse().ok()),
                                r + 1,
                                crate::study::particles(here.parse().ok())
                            ),
                        });
                    }
                    Some(_) => {}
                }
            }
            if let Some(c) = physics_col {
                let here = record.text(c).to_string();
                match &physics {
                    None => physics = Some((here, r + 1)),
                    Some((first, first_row)) if *first != here => {
                        let name = |p: &str| {
                            if p.is_empty() {
                                "the SPEC's physics".to_string()
                            } else {
                                format!("\"{p}\"")
                            }
                        };
                        return Err(MlError::Csv {
                            path: path.to_path_buf(),
                            message: format!(
                                "rows of different physics: row {first_row} has {}, row {} has {}; \
                                 a study takes one physics: split the CSV by its `physics` column",
                                name(first),
                                r + 1,
                                name(&here)
                            ),
                        });
                    }
                    Some(_) => {}
                }
            }
            let (row, line) = (record.row, record.line);
            let cell = |c: usize| -> Result<f64, MlError> {
                let raw = record.text(c);
                let bad = |why: &str| MlError::BadCell {
                    path: path.to_path_buf(),
                    row,
                    line,
                    column: header[c].clone(),
                    value: raw.to_string(),
                    why: why.to_string(),
                };
                let v: f64 = raw.parse().map_err(|_| bad("is not a number"))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(bad("is not finite (NaN or infinite cells are not allowed)"))
                }
            };
            let n = cell(idx[0])?;
            let a = cell(idx[1])?;
            let third = cell(idx[2])?;
            let phase_pi = match schema {
                Schema::Dataset => third,
                Schema::Synthetic => third / std::f64::consts::PI,
            };
            let range_err = |c: usize, why: &str| MlError::BadCell {
                path: path.to_path_buf(),
                row,
                line,
                column: header[c].clone(),
                value: record.text(c).to_string(),
                why: why.to_string(),
            };
            if n < 1.0 {
                return Err(range_err(idx[0], "must be a particle count ≥ 1"));
            }
            if a <= 0.0 {
                return Err(range_err(idx[1], "must be an amplitude > 0 (mm)"));
            }
            if !(0.0..=2.0).contains(&phase_pi) {
                return Err(range_err(
                    idx[2],
                    "must be a phase shift in [0, 2π] (θ/π in [0, 2])",
                ));
            }
            x.push([n, a, phase_pi]);
            for (k, (crit, target_col, label_col, optional)) in labels.iter().enumerate() {
                if *optional && record.text(*target_col).is_empty() {
                    // Not measured in this run (e.g. a record without its per-period series).
                    targets[k].push(f64::NAN);
                    continue;
                }
                let t = cell(*target_col)?;
                if let Some(lc) = label_col {
                    let raw = record.text(*lc).to_ascii_lowercase();
                    let label = match raw.as_str() {
                        "1" | "1.0" | "cluster" | "true" => Some(true),
                        "0" | "0.0" | "gas" | "false" => Some(false),
                        "" => None,
                        _ => return Err(range_err(*lc, "must be 1 (cluster) or 0 (gas)")),
                    };
                    if let Some(label) = label
                        && label != crit.is_cluster(t)
                    {
                        return Err(range_err(
                            *lc,
                            &format!(
                                "contradicts {} = {t} (the label must follow {})",
                                crit.target(),
                                crit.rule()
                            ),
                        ));
                    }
                }
                targets[k].push(t);
            }
        }
        if x.is_empty() {
            return Err(MlError::Dataset(format!(
                "{}: no data rows after the header",
                path.display()
            )));
        }
        Ok(Table {
            path: path.to_path_buf(),
            hash: fnv1a64(bytes),
            schema,
            x,
            // An optional criterion no row measured is not in the table.
            targets: labels
                .into_iter()
                .map(|(c, ..)| c)
                .zip(targets)
                .filter(|(_, t)| t.iter().any(|v| v.is_finite()))
                .collect(),
            aspect_ratio: aspect.and_then(|(l, _)| l.parse().ok()),
        })
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the table has no rows (never, for a table from [`Table::read_csv`]).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The criteria this table carries, in file order.
    pub fn criteria(&self) -> Vec<Criterion> {
        self.targets.iter().map(|(c, _)| *c).collect()
    }

    /// The target column of a criterion.
    pub fn target(&self, criterion: Criterion) -> Result<&[f64], MlError> {
        self.targets
            .iter()
            .find(|(c, _)| *c == criterion)
            .map(|(_, v)| v.as_slice())
            .ok_or_else(|| MlError::Unknown {
                what: format!("criterion for this {:?} table", self.schema),
                name: criterion.id().into(),
                known: self
                    .criteria()
                    .iter()
                    .map(|c| c.id())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// True when every θ/π of the full 9-value grid occurs in the table.
    pub fn has_full_phase_grid(&self) -> bool {
        FULL_GRID_PHASES
            .iter()
            .all(|p| self.x.iter().any(|x| (x[2] - p).abs() < PHASE_MATCH_TOL))
    }

    /// The rows a criterion's study uses: for KS (either estimator), the θ/π ∈ {0, .25, .5,
    /// .75, 1} subset when the full 9-θ grid is present (as in the reference study) unless
    /// `all_rows`; every row otherwise; of those, only rows where the criterion was measured,
    /// and one run per (N, A, θ) point (the first in file order, which for a sweep is the grid
    /// point's own run, the replicas following) unless `with_replicas`: the reference study
    /// counts one run per grid point (385 KS and 693 caging rows).
    pub fn rows_for(
        &self,
        criterion: Criterion,
        all_rows: bool,
        with_replicas: bool,
    ) -> Vec<usize> {
        let ks = criterion.definition().is_some_and(|d| d.family == "ks");
        let subset = ks && !all_rows && self.has_full_phase_grid();
        let target = self.target(criterion).ok();
        let rows: Vec<usize> = (0..self.len())
            .filter(|&i| target.is_none_or(|t| t[i].is_finite()))
            .filter(|&i| {
                !subset
                    || KS_SUBSET_PHASES
                        .iter()
                        .any(|p| (self.x[i][2] - p).abs() < PHASE_MATCH_TOL)
            })
            .collect();
        if with_replicas {
            rows
        } else {
            let mut first: Vec<usize> = self.points(&rows).iter().map(|g| g[0]).collect();
            first.sort_unstable();
            first
        }
    }

    /// Groups rows by parameter point (N, A, θ/π): replicated seeds of one point form one group.
    /// Groups are in order of first appearance; rows inside a group in file order.
    pub fn points(&self, rows: &[usize]) -> Vec<Vec<usize>> {
        let mut index: HashMap<[i64; 3], usize> = HashMap::new();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for &r in rows {
            let key = self.x[r].map(point_key);
            let g = *index.entry(key).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push(r);
        }
        groups
    }

    /// The (min, max) of each input over `rows`: the training domain.
    pub fn domain(&self, rows: &[usize]) -> [[f64; 2]; 3] {
        let mut d = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
        for &r in rows {
            for k in 0..3 {
                d[k][0] = d[k][0].min(self.x[r][k]);
                d[k][1] = d[k][1].max(self.x[r][k]);
            }
        }
        d
    }

    /// How much of the grid its own axes span the table covers: the distinct values of each
    /// input, the distinct points, and the size of the product grid of those values. A partial
    /// sweep covers fewer points than its axes span; the study says so rather than pass it off
    /// as the whole grid.
    pub fn coverage(&self) -> Coverage {
        let all: Vec<usize> = (0..self.len()).collect();
        let mut axes = [0usize; 3];
        for (k, axis) in axes.iter_mut().enumerate() {
            let mut v: Vec<i64> = self.x.iter().map(|x| point_key(x[k])).collect();
            v.sort_unstable();
            v.dedup();
            *axis = v.len();
        }
        Coverage {
            rows: self.len(),
            points: self.points(&all).len(),
            axes,
        }
    }
}

/// The table's coverage of the product grid its axes span ([`Table::coverage`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coverage {
    /// Rows of the table (replicas included).
    pub rows: usize,
    /// Distinct (N, A, θ/π) points.
    pub points: usize,
    /// Distinct values of N, A and θ/π.
    pub axes: [usize; 3],
}

impl Coverage {
    /// Points of the product grid of the axes' values.
    pub fn grid_points(&self) -> usize {
        self.axes.iter().product()
    }

    /// True when every point of the product grid has a row.
    pub fn is_complete(&self) -> bool {
        self.points == self.grid_points()
    }
}

impl std::fmt::Display for Coverage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [n, a, t] = self.axes;
        write!(
            f,
            "{} rows at {} distinct points of the {n} N × {a} A × {t} θ = {} grid its values span",
            self.rows,
            self.points,
            self.grid_points()
        )?;
        if !self.is_complete() {
            write!(
                f,
                " ({} points missing: a partial grid)",
                self.grid_points() - self.points
            )?;
        }
        Ok(())
    }
}

/// The seed-to-seed scatter of a target over replicated points: the pooled within-point standard
/// deviation `sqrt(Σ_p Σ_i (y_pi − ȳ_p)² / Σ_p (n_p − 1))`, over points with ≥ 2 rows.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct NoiseFloor {
    /// Pooled standard deviation, in the target's unit.
    pub sigma: f64,
    /// Number of replicated points it is estimated from.
    pub replicated_points: usize,
    /// Total rows in those points.
    pub rows: usize,
}

impl NoiseFloor {
    /// Estimates the noise floor of `target` over `rows`; `None` when no point is replicated.
    pub fn estimate(table: &Table, target: &[f64], rows: &[usize]) -> Option<NoiseFloor> {
        let mut ss = 0.0;
        let mut dof = 0usize;
        let mut points = 0usize;
        let mut n_rows = 0usize;
        for g in table.points(rows).iter().filter(|g| g.len() >= 2) {
            let mean = g.iter().map(|&r| target[r]).sum::<f64>() / g.len() as f64;
            ss += g.iter().map(|&r| (target[r] - mean).powi(2)).sum::<f64>();
            dof += g.len() - 1;
            points += 1;
            n_rows += g.len();
        }
        (points > 0).then(|| NoiseFloor {
            sigma: (ss / dof as f64).sqrt(),
            replicated_points: points,
            rows: n_rows,
        })
    }
}

/// Reads a grid of points to predict: a CSV with columns `n_particles, amplitude_mm,
/// phase_shift_pi` (other columns ignored). Returns [N, A (mm), θ/π] per row.
pub fn read_points(path: impl AsRef<Path>) -> Result<Vec<[f64; 3]>, MlError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| MlError::io(path, e))?;
    let csv = DatasetCsv::from_bytes(path, &bytes).map_err(csv_error)?;
    let header = csv.columns();
    let idx: Vec<Option<usize>> = FEATURES
        .iter()
        .map(|f| header.iter().position(|h| h == f))
        .collect();
    let missing: Vec<String> = FEATURES
        .iter()
        .zip(&idx)
        .filter(|(_, i)| i.is_none())
        .map(|(f, _)| f.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(MlError::MissingColumn {
            path: path.to_path_buf(),
            missing,
        });
    }
    let mut points = Vec::new();
    for record in csv.rows() {
        let (row, line) = (record.row, record.line);
        let mut p = [0.0; 3];
        for (k, i) in idx.iter().enumerate() {
            let c = i.unwrap_or(0);
            let raw = record.text(c);
            let v: f64 = raw.parse().map_err(|_| MlError::BadCell {
                path: path.to_path_buf(),
                row,
                line,
                column: header[c].clone(),
                value: raw.into(),
                why: "is not a number".into(),
            })?;
            if !v.is_finite() {
                return Err(MlError::BadCell {
                    path: path.to_path_buf(),
                    row,
                    line,
                    column: header[c].clone(),
                    value: raw.into(),
                    why: "is not finite".into(),
                });
            }
            p[k] = v;
        }
        points.push(p);
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(x: Vec<[f64; 3]>) -> Table {
        let n = x.len();
        Table {
            path: PathBuf::from("t.csv"),
            hash: String::new(),
            schema: Schema::Dataset,
            x,
            targets: vec![(Criterion::Ks, vec![0.0; n])],
            aspect_ratio: None,
        }
    }

    #[test]
    fn rows_of_two_physics_are_refused_as_one_dataset() {
        let head = "n_particles,amplitude_mm,phase_shift_pi,delta_min,phi_caged,label_ks,label_caging,physics\n";
        let one = "2000,3.0,1.0,0.01,0.0,0,0,frequency_hz=30\n2100,3.0,1.0,0.01,0.0,0,0,frequency_hz=30\n";
        assert!(
            Table::from_csv_bytes(Path::new("a.csv"), format!("{head}{one}").as_bytes()).is_ok()
        );
        let mixed = "2000,3.0,1.0,0.01,0.0,0,0,\n2100,3.0,1.0,0.01,0.0,0,0,frequency_hz=30\n";
        let err = Table::from_csv_bytes(Path::new("m.csv"), format!("{head}{mixed}").as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("rows of different physics") && err.contains("frequency_hz=30"),
            "{err}"
        );
    }

    #[test]
    fn coverage_counts_distinct_points_and_the_missing_ones_of_the_product_grid() {
        // 2 N × 2 A × 1 θ = 4 grid points; 3 present, one of them replicated.
        let t = table(vec![
            [1834.0, 2.0, 1.0],
            [1834.0, 5.0, 1.0],
            [5643.0, 2.0, 1.0],
            [1834.0, 2.0, 1.0],
        ]);
        let c = t.coverage();
        assert_eq!(c.rows, 4);
        assert_eq!(c.points, 3);
        assert_eq!(c.axes, [2, 2, 1]);
        assert_eq!(c.grid_points(), 4);
        assert!(!c.is_complete());
        assert!(c.to_string().contains("1 points missing"), "{c}");
    }

    #[test]
    fn coverage_of_a_full_grid_is_complete() {
        let mut x = Vec::new();
        for n in [1834.0, 2214.0, 5643.0] {
            for a in [2.0, 5.0] {
                x.push([n, a, 0.5]);
            }
        }
        let c = table(x).coverage();
        assert!(c.is_complete());
        assert_eq!(c.grid_points(), 6);
        assert!(!c.to_string().contains("missing"), "{c}");
    }
}
