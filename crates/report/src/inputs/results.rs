//! `results.json` of `granclust study` (granclust-ml `StudyResults`, format version 1), read
//! with tolerant mirror structs: only what the report draws.

use std::path::Path;

use serde::Deserialize;

use super::{f64_or_nan, read_text};
use crate::ReportError;

/// The study as the report sees it.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct StudyView {
    /// `results.json` format version (1 when written).
    pub format_version: u32,
    /// Version of the code that produced it.
    pub granclust_version: String,
    /// The dataset the study read.
    pub dataset: DatasetView,
    /// The study's configuration.
    pub config: StudyConfigView,
    /// One entry per criterion.
    pub criteria: Vec<CriterionView>,
    /// Wall-clock time of the study (s).
    #[serde(deserialize_with = "f64_or_nan")]
    pub wall_seconds: f64,
}

/// Provenance of the dataset.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct DatasetView {
    /// Path as given to `study`.
    pub path: String,
    /// FNV-1a 64 hash of the file.
    pub fnv1a64: String,
    /// Data rows.
    pub rows: usize,
    /// Coverage of the grid its axes span, in words (empty in older files).
    pub coverage: String,
    /// The rods' aspect ratio ℓ of a rod dataset (absent for beads).
    pub aspect_ratio: Option<f64>,
}

/// The study's configuration.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct StudyConfigView {
    /// Seed of the splits and models.
    pub seed: u64,
    /// Whether KS used every row.
    pub all_rows: bool,
    /// Criteria studied (`ks`, `caging`, `synthetic`).
    pub criteria: Vec<String>,
    /// Splits run (`interpolation`, `extrapolation-n`, `extrapolation-a`).
    pub splits: Vec<String>,
}

impl StudyView {
    /// The `granclust study` command line that reproduces this study into `out`.
    pub fn study_command(&self, out: &Path) -> String {
        // The CLI names the synthetic criterion `y`.
        let criteria: Vec<&str> = self
            .config
            .criteria
            .iter()
            .map(|c| if c == "synthetic" { "y" } else { c.as_str() })
            .collect();
        let mut cmd = format!(
            "granclust study --dataset {} --out {}",
            self.dataset.path,
            out.display()
        );
        if !criteria.is_empty() {
            cmd += &format!(" --criteria {}", criteria.join(","));
        }
        if !self.config.splits.is_empty() {
            cmd += &format!(" --splits {}", self.config.splits.join(","));
        }
        cmd += &format!(" --seed {}", self.config.seed);
        if self.config.all_rows {
            cmd += " --all-rows";
        }
        cmd
    }
}

/// Seed-to-seed scatter of a target.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(default)]
pub struct NoiseFloorView {
    /// Pooled standard deviation (target unit).
    #[serde(deserialize_with = "f64_or_nan")]
    pub sigma: f64,
    /// Replicated points it comes from.
    pub replicated_points: usize,
    /// Rows in those points.
    pub rows: usize,
}

/// One criterion's results.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct CriterionView {
    /// `ks`, `caging` or `synthetic`.
    pub criterion: String,
    /// Regression target column.
    pub target: String,
    /// Label rule in words.
    pub rule: String,
    /// Rows used.
    pub rows_used: usize,
    /// How the rows were chosen.
    pub rows_note: String,
    /// Noise floor, when replicated points exist.
    pub noise_floor: Option<NoiseFloorView>,
    /// Per split.
    pub splits: Vec<SplitView>,
}

/// All models on one split.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct SplitView {
    /// `interpolation`, `extrapolation-n` or `extrapolation-a`.
    pub split: String,
    /// Rows in train / validation / test.
    pub sizes: [usize; 3],
    /// Fraction of cluster rows in the test set.
    #[serde(deserialize_with = "f64_or_nan")]
    pub test_cluster_fraction: f64,
    /// Test accuracy of the constant classifier answering the training rows' majority
    /// class (NaN in results written before it existed).
    #[serde(deserialize_with = "f64_or_nan", default = "nan")]
    pub baseline_accuracy: f64,
    /// Regressors.
    pub regression: Vec<RegressorView>,
    /// Classifiers.
    pub classification: Vec<ClassifierView>,
    /// Best regressor (validation) with the reason.
    pub best_regressor: Option<SelectionView>,
    /// Best classifier (validation) with the reason.
    pub best_classifier: Option<SelectionView>,
}

/// A recommended model.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct SelectionView {
    /// Model id.
    pub model: String,
    /// Model name.
    pub name: String,
    /// Why, with numbers.
    pub reason: String,
}

/// Regression metrics.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RegressionMetricsView {
    /// Root mean squared error (target unit).
    #[serde(deserialize_with = "f64_or_nan")]
    pub rmse: f64,
    /// Mean absolute error (target unit).
    #[serde(deserialize_with = "f64_or_nan")]
    pub mae: f64,
    /// Coefficient of determination.
    #[serde(deserialize_with = "f64_or_nan")]
    pub r2: f64,
}

/// One regressor on one split.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RegressorView {
    /// Model id.
    pub model: String,
    /// Model name.
    pub name: String,
    /// Hyper-parameters in words.
    pub settings: String,
    /// Test-set metrics.
    pub test: RegressionMetricsView,
    /// Test rows.
    pub test_rows: Vec<RegressionRowView>,
}

/// A regressor's test row.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RegressionRowView {
    /// Inputs [N, A (mm), θ/π].
    pub x: [f64; 3],
    /// True target.
    #[serde(deserialize_with = "f64_or_nan")]
    pub truth: f64,
    /// Predicted target.
    #[serde(deserialize_with = "f64_or_nan")]
    pub predicted: f64,
}

/// Confusion counts.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(default)]
pub struct ConfusionView {
    /// Clusters predicted as clusters.
    pub tp: usize,
    /// Gases predicted as clusters.
    pub fp: usize,
    /// Gases predicted as gases.
    pub tn: usize,
    /// Clusters predicted as gases.
    pub fn_: usize,
}

/// A ROC point.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RocPointView {
    /// False-positive rate.
    #[serde(deserialize_with = "f64_or_nan")]
    pub fpr: f64,
    /// True-positive rate.
    #[serde(deserialize_with = "f64_or_nan")]
    pub tpr: f64,
}

/// Classification metrics.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct ClassificationMetricsView {
    /// (TP + TN) / n.
    #[serde(deserialize_with = "f64_or_nan")]
    pub accuracy: f64,
    /// TP / (TP + FP).
    #[serde(deserialize_with = "f64_or_nan")]
    pub precision: f64,
    /// TP / (TP + FN).
    #[serde(deserialize_with = "f64_or_nan")]
    pub recall: f64,
    /// F1 score.
    #[serde(deserialize_with = "f64_or_nan")]
    pub f1: f64,
    /// Area under the ROC curve.
    #[serde(deserialize_with = "f64_or_nan")]
    pub auc: f64,
    /// Confusion matrix.
    pub confusion: ConfusionView,
    /// ROC curve.
    pub roc: Vec<RocPointView>,
}

/// One classifier on one split.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct ClassifierView {
    /// Model id.
    pub model: String,
    /// Model name.
    pub name: String,
    /// Hyper-parameters in words.
    pub settings: String,
    /// Test-set metrics.
    pub test: ClassificationMetricsView,
}

impl StudyView {
    /// Reads `results.json`.
    pub fn read(path: &Path) -> Result<StudyView, ReportError> {
        let text = read_text(path)?;
        serde_json::from_str(&text).map_err(|e| {
            ReportError::parse(
                path,
                format!(
                    "not a granclust study results.json ({e}); write one with `granclust study`"
                ),
            )
        })
    }
}

/// The value of a number missing from an older results file.
fn nan() -> f64 {
    f64::NAN
}
