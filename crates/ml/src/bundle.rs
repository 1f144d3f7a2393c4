//! The model bundle: a versioned directory that `granclust predict` loads.
//!
//! ```text
//! DIR/models/manifest.json            format name + version, granclust version, training dataset
//!                                     (path, FNV-1a 64 hash, rows), seed, training split, input
//!                                     domain, per criterion: models, files, scaling, selection
//! DIR/models/<criterion>-reg-<id>.json one fitted regressor (serde JSON)
//! DIR/models/<criterion>-cls-<id>.json one fitted classifier
//! ```
//!
//! Every file is written to a temporary name in the same folder and renamed; the folder is built
//! beside the old one and swapped in, so a reader never sees a half-written bundle.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::models::{ClassOutput, Classifier, ClassifierKind, Regressor, RegressorKind};
use crate::study::{DatasetInfo, FittedSplit, StudyResults};
use crate::table::FEATURES;
use crate::{Criterion, MlError, SplitKind};

/// Name of the format, in every manifest.
pub const BUNDLE_FORMAT: &str = "granclust-model-bundle";
/// How the shipped bundle compiled into the library is named (`build.rs`: the repository's
/// `data/models` when it was built).
pub const SHIPPED_LABEL: &str = "(built in: data/models)";

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/shipped_models.rs"));
}

/// The shipped bundle compiled in (`build.rs`), the default of `predict` and of Python's
/// `load_models()`; `None` for a build without the repository's `data/models`.
pub fn shipped() -> Option<Result<Bundle, MlError>> {
    (!embedded::SHIPPED_FILES.is_empty())
        .then(|| Bundle::from_files(SHIPPED_LABEL, embedded::SHIPPED_FILES))
}

/// Version of the format this code writes and reads.
pub const BUNDLE_FORMAT_VERSION: u32 = 1;
/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";
/// Sane range of N for `predict`: 1 … the number of 1 mm beads that fill the 40 × 30 × 30 mm
/// cell at random close packing (0.64 × 36000 mm³ / (π/6 mm³) ≈ 44000).
pub const SANE_N: [f64; 2] = [1.0, 44_000.0];
/// Sane range of A (mm) for `predict`: above 0 and below half the piston distance Lx at rest.
pub const SANE_A_MM: [f64; 2] = [0.0, 0.5 * granclust_cell::CELL_MM[0]];
/// Sane range of θ/π for `predict`.
pub const SANE_PHASE_PI: [f64; 2] = [0.0, 2.0];

/// One stored model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelEntry {
    /// Model id.
    pub id: String,
    /// Model name.
    pub name: String,
    /// Hyper-parameters in words.
    pub settings: String,
    /// File name inside the bundle folder.
    pub file: String,
    /// Input scaling the model applies itself (its parameters are inside its file).
    pub scaling: String,
    /// Validation RMSE (regressors) or accuracy (classifiers) at study time.
    pub validation_score: Option<f64>,
}

/// One criterion in a bundle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionEntry {
    /// The criterion.
    pub criterion: Criterion,
    /// Its regression target.
    pub target: String,
    /// The label rule.
    pub rule: String,
    /// The split whose training rows fitted these models.
    pub trained_on: SplitKind,
    /// Training / validation rows.
    pub rows: [usize; 2],
    /// (min, max) of each input over the training rows: outside it a prediction extrapolates.
    pub domain: [[f64; 2]; 3],
    /// The regressors.
    pub regressors: Vec<ModelEntry>,
    /// The classifiers.
    pub classifiers: Vec<ModelEntry>,
    /// Best regressor id (validation RMSE).
    pub best_regressor: String,
    /// Best classifier id (validation accuracy).
    pub best_classifier: String,
}

/// The manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`BUNDLE_FORMAT`].
    pub format: String,
    /// [`BUNDLE_FORMAT_VERSION`].
    pub format_version: u32,
    /// granclust-ml version that wrote it.
    pub granclust_version: String,
    /// Training dataset.
    pub dataset: DatasetInfo,
    /// Seed of the study.
    pub seed: u64,
    /// Input names and units, in model order.
    pub features: Vec<String>,
    /// Per criterion.
    pub criteria: Vec<CriterionEntry>,
}

fn scaling_of_reg(k: RegressorKind) -> &'static str {
    match k {
        RegressorKind::Poly2 => "standardised internally (least squares on scaled monomials)",
        RegressorKind::RandomForest | RegressorKind::Gbdt => "none (trees)",
        RegressorKind::SvrDefaultEps | RegressorKind::SvrScaledEps => {
            "standardised (mean, std in file)"
        }
        RegressorKind::Mlp => "inputs and target standardised (mean, std in file)",
    }
}

fn scaling_of_cls(k: ClassifierKind) -> &'static str {
    match k {
        ClassifierKind::DecisionTree | ClassifierKind::RandomForest | ClassifierKind::Gbdt => {
            "none (trees)"
        }
        ClassifierKind::Svc | ClassifierKind::Mlp => "standardised (mean, std in file)",
    }
}

/// Permissions of the bundle folder (the staging folder starts as 0700).
#[cfg(unix)]
const DIR_MODE: u32 = 0o755;

/// Writes `bytes` to `path` through the one atomic writer ([`granclust_cell::atomic::write`]:
/// a synced temp file in the same folder, then a rename), creating the folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MlError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| MlError::io(dir, e))?;
    granclust_cell::atomic::write(path, bytes, true).map_err(|e| MlError::io(e.path, e.source))
}

/// Picks, per criterion, the fitted split to store: the interpolation split when it was run
/// (its training rows cover the whole domain), else the first split run.
fn pick_splits(fitted: &[FittedSplit]) -> Vec<&FittedSplit> {
    let mut out: Vec<&FittedSplit> = Vec::new();
    for f in fitted {
        match out.iter().position(|o| o.criterion == f.criterion) {
            None => out.push(f),
            Some(i)
                if f.split.kind == SplitKind::Interpolation
                    && out[i].split.kind != SplitKind::Interpolation =>
            {
                out[i] = f
            }
            Some(_) => {}
        }
    }
    out
}

/// Writes the bundle of a study to `dir` (e.g. `OUT/models`), replacing an old one.
pub fn save(
    dir: &Path,
    results: &StudyResults,
    fitted: &[FittedSplit],
    table: &crate::Table,
) -> Result<Manifest, MlError> {
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| MlError::io(parent, e))?;
    let staging = tempfile::Builder::new()
        .prefix(".models-new-")
        .tempdir_in(parent)
        .map_err(|e| MlError::io(parent, e))?;
    let mut criteria = Vec::new();
    for f in pick_splits(fitted) {
        let sr = results
            .criteria
            .iter()
            .find(|c| c.criterion == f.criterion)
            .and_then(|c| c.splits.iter().find(|s| s.split == f.split.kind));
        let c = f.criterion.id();
        let mut regressors = Vec::new();
        for (kind, model) in &f.regressors {
            let file = format!("{c}-reg-{}.json", kind.id());
            let json = serde_json::to_vec(model).map_err(|e| MlError::model(kind.id(), e))?;
            write_atomic(&staging.path().join(&file), &json)?;
            regressors.push(ModelEntry {
                id: kind.id().into(),
                name: kind.name().into(),
                settings: kind.settings(),
                file,
                scaling: scaling_of_reg(*kind).into(),
                validation_score: sr
                    .and_then(|s| s.regression.iter().find(|r| r.model == kind.id()))
                    .and_then(|r| r.val.map(|v| v.rmse)),
            });
        }
        let mut classifiers = Vec::new();
        for (kind, model) in &f.classifiers {
            let file = format!("{c}-cls-{}.json", kind.id());
            let json = serde_json::to_vec(model).map_err(|e| MlError::model(kind.id(), e))?;
            write_atomic(&staging.path().join(&file), &json)?;
            classifiers.push(ModelEntry {
                id: kind.id().into(),
                name: kind.name().into(),
                settings: kind.settings(),
                file,
                scaling: scaling_of_cls(*kind).into(),
                validation_score: sr
                    .and_then(|s| s.classification.iter().find(|r| r.model == kind.id()))
                    .and_then(|r| r.val.as_ref().map(|v| v.accuracy)),
            });
        }
        let first_reg = regressors.first().map(|m| m.id.clone()).unwrap_or_default();
        let first_cls = classifiers
            .first()
            .map(|m| m.id.clone())
            .unwrap_or_default();
        criteria.push(CriterionEntry {
            criterion: f.criterion,
            target: f.criterion.target().into(),
            rule: f.criterion.rule(),
            trained_on: f.split.kind,
            rows: [f.split.train.len(), f.split.val.len()],
            domain: table.domain(&f.split.train),
            regressors,
            classifiers,
            best_regressor: f.best.0.as_ref().map_or(first_reg, |s| s.model.clone()),
            best_classifier: f.best.1.as_ref().map_or(first_cls, |s| s.model.clone()),
        });
    }
    let manifest = Manifest {
        format: BUNDLE_FORMAT.into(),
        format_version: BUNDLE_FORMAT_VERSION,
        granclust_version: results.granclust_version.clone(),
        dataset: results.dataset.clone(),
        seed: results.config.seed,
        features: vec![
            format!("{} (count)", FEATURES[0]),
            format!("{} (mm)", FEATURES[1]),
            format!("{} (θ/π)", FEATURES[2]),
        ],
        criteria,
    };
    let json = serde_json::to_vec_pretty(&manifest).map_err(|e| MlError::model("manifest", e))?;
    write_atomic(&staging.path().join(MANIFEST), &json)?;
    // Swap the staged folder in.
    let staged = staging.keep();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&staged, std::fs::Permissions::from_mode(DIR_MODE))
            .map_err(|e| MlError::io(&staged, e))?;
    }
    if dir.exists() {
        let old = parent.join(format!(".models-old-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&old);
        std::fs::rename(dir, &old).map_err(|e| MlError::io(dir, e))?;
        std::fs::rename(&staged, dir).map_err(|e| MlError::io(dir, e))?;
        let _ = std::fs::remove_dir_all(&old);
    } else {
        std::fs::rename(&staged, dir).map_err(|e| MlError::io(dir, e))?;
    }
    Ok(manifest)
}

/// An opened bundle (manifest read; models loaded on demand).
#[derive(Debug, Clone)]
pub struct Bundle {
    /// The folder holding `manifest.json` (for a bundle held in memory, the label it was
    /// given, which errors and reports name).
    pub dir: PathBuf,
    /// The manifest.
    pub manifest: Manifest,
    /// The bundle's files when it is held in memory ([`Bundle::from_files`]).
    files: Option<BundleFiles>,
}

/// A bundle's files held in memory, (file name, content), such as the shipped bundle
/// compiled into the `granclust` binary.
pub type BundleFiles = &'static [(&'static str, &'static [u8])];

/// One point's answer for one criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionAnswer {
    /// The criterion.
    pub criterion: Criterion,
    /// The target's name.
    pub target: String,
    /// Regressor used.
    pub regressor: String,
    /// Predicted target.
    pub predicted: f64,
    /// State from the predicted target (`cluster` / `gas`).
    pub state_from_regressor: String,
    /// Classifier used.
    pub classifier: String,
    /// P(cluster) from the classifier.
    pub p_cluster: f64,
    /// State from the classifier.
    pub state_from_classifier: String,
}

/// One point's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Answer {
    /// N.
    pub n_particles: f64,
    /// A (mm).
    pub amplitude_mm: f64,
    /// θ/π.
    pub phase_shift_pi: f64,
    /// Per criterion.
    pub criteria: Vec<CriterionAnswer>,
    /// Warnings (outside the training domain).
    pub warnings: Vec<String>,
}

/// The models of one criterion chosen for prediction, loaded.
#[derive(Debug)]
pub struct PredictorPart {
    /// The criterion's manifest entry.
    pub entry: CriterionEntry,
    /// Regressor id.
    pub regressor_id: String,
    /// The regressor.
    pub regressor: Regressor,
    /// Classifier id.
    pub classifier_id: String,
    /// The classifier.
    pub classifier: Classifier,
}

/// The models chosen for prediction, loaded.
#[derive(Debug)]
pub struct Predictor {
    /// Per criterion.
    pub parts: Vec<PredictorPart>,
}

/// The warning for a point where a criterion's regressor and classifier give different
/// states: the point is near that criterion's boundary, within the models' errors (the
/// regressor's validation RMSE, when the bundle has it).
fn disagreement(entry: &CriterionEntry, a: &CriterionAnswer) -> String {
    let rmse = find_model(&entry.regressors, &a.regressor, String::new)
        .ok()
        .and_then(|m| m.validation_score)
        .map(|r| format!("; validation RMSE {r:.5}"))
        .unwrap_or_default();
    format!(
        "{c}: the regressor gives {} ({} = {:+.5}{rmse}) and the classifier {} (P(cluster) = {:.3}): \
         the point is near the {c} boundary ({}), where neither answer is sure; simulate it to know",
        a.state_from_regressor,
        a.target,
        a.predicted,
        a.state_from_classifier,
        a.p_cluster,
        entry.rule,
        c = entry.criterion.id(),
    )
}

fn state(cluster: bool) -> String {
    if cluster { "cluster" } else { "gas" }.to_string()
}

/// Checks one input point against the sane ranges; the error names the value and the range.
pub fn check_sane(x: &[f64; 3]) -> Result<(), MlError> {
    let checks = [
        (
            "n_particles",
            x[0],
            SANE_N,
            "[1, 44000] (beads that fit the cell)",
            true,
        ),
        (
            "amplitude_mm",
            x[1],
            SANE_A_MM,
            "(0, 20) mm (below half the piston distance)",
            false,
        ),
        ("phase_shift_pi", x[2], SANE_PHASE_PI, "[0, 2] (θ/π)", true),
    ];
    for (name, v, [lo, hi], range, closed_lo) in checks {
        let ok_lo = if closed_lo { v >= lo } else { v > lo };
        if !v.is_finite() || !ok_lo || v > hi || (name == "amplitude_mm" && v >= hi) {
            return Err(MlError::InputRange {
                name: name.into(),
                value: v,
                range: range.into(),
            });
        }
    }
    Ok(())
}

impl Bundle {
    /// Opens `dir`, which holds `manifest.json` or has a `models/manifest.json` (a study's `--out`).
    pub fn open(dir: impl AsRef<Path>) -> Result<Bundle, MlError> {
        let d = dir.as_ref();
        let dir = if d.join(MANIFEST).is_file() {
            d.to_path_buf()
        } else if d.join("models").join(MANIFEST).is_file() {
            d.join("models")
        } else {
            return Err(MlError::Bundle {
                path: d.to_path_buf(),
                message: format!(
                    "no {MANIFEST} here or in {}/models; make a bundle with `granclust study --dataset FILE.csv --out DIR`",
                    d.display()
                ),
            });
        };
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| MlError::io(&path, e))?;
        let manifest = Self::manifest(&path, &text)?;
        Ok(Bundle {
            dir,
            manifest,
            files: None,
        })
    }

    /// A bundle from files held in memory (`manifest.json` and the model files it names),
    /// labelled `label` in errors and reports; checked as [`Bundle::open`] checks a folder.
    pub fn from_files(label: impl Into<PathBuf>, files: BundleFiles) -> Result<Bundle, MlError> {
        let dir = label.into();
        let path = dir.join(MANIFEST);
        let text = files
            .iter()
            .find(|(name, _)| *name == MANIFEST)
            .map(|(_, bytes)| String::from_utf8_lossy(bytes))
            .ok_or_else(|| MlError::Bundle {
                path: path.clone(),
                message: format!("no {MANIFEST} among the bundle's files"),
            })?;
        let manifest = Self::manifest(&path, &text)?;
        Ok(Bundle {
            dir,
            manifest,
            files: Some(files),
        })
    }

    /// The manifest in `text` (read from `path`), its format and version checked.
    fn manifest(path: &Path, text: &str) -> Result<Manifest, MlError> {
        let path = path.to_path_buf();
        let head: serde_json::Value = serde_json::from_str(text).map_err(|e| MlError::Bundle {
            path: path.clone(),
            message: format!("not JSON: {e}"),
        })?;
        if head["format"] != BUNDLE_FORMAT || head["format_version"] != BUNDLE_FORMAT_VERSION {
            return Err(MlError::Bundle {
                path,
                message: format!(
                    "format {} version {} is not {BUNDLE_FORMAT} version {BUNDLE_FORMAT_VERSION}; re-run `granclust study` with this granclust",
                    head["format"], head["format_version"]
                ),
            });
        }
        serde_json::from_value(head).map_err(|e| MlError::Bundle {
            path,
            message: format!("bad manifest: {e}"),
        })
    }

    fn read<T: serde::de::DeserializeOwned>(&self, file: &str) -> Result<T, MlError> {
        let path = self.dir.join(file);
        // A file held in memory is parsed where it lies (no copy).
        let text: std::borrow::Cow<[u8]> = match self.files {
            None => std::fs::read(&path)
                .map_err(|e| MlError::io(&path, e))?
                .into(),
            Some(files) => files
                .iter()
                .find(|(name, _)| *name == file)
                .map(|(_, bytes)| (*bytes).into())
                .ok_or_else(|| MlError::Bundle {
                    path: path.clone(),
                    message: "not among the bundle's files".to_string(),
                })?,
        };
        serde_json::from_slice(&text).map_err(|e| MlError::Bundle {
            path,
            message: format!("bad model file: {e}"),
        })
    }

    /// All model ids of the bundle (regressors and classifiers, deduplicated).
    pub fn model_ids(&self) -> Vec<String> {
        let mut ids: Vec<String> = self
            .manifest
            .criteria
            .iter()
            .flat_map(|c| {
                c.regressors
                    .iter()
                    .chain(&c.classifiers)
                    .map(|m| m.id.clone())
            })
            .collect();
        ids.sort();
        ids.dedup();
        ids
    }

    /// Loads the regressor `id` of a criterion (checked: [`crate::models::check`]).
    pub fn regressor(&self, c: &CriterionEntry, id: &str) -> Result<Regressor, MlError> {
        let e = find_model(&c.regressors, id, || {
            format!("{} regressor", c.criterion.id())
        })?;
        let model: Regressor = self.read(&e.file)?;
        model.check().map_err(|m| self.corrupt(&e.file, m))?;
        Ok(model)
    }

    /// Loads the classifier `id` of a criterion (checked: [`crate::models::check`]).
    pub fn classifier(&self, c: &CriterionEntry, id: &str) -> Result<Classifier, MlError> {
        let e = find_model(&c.classifiers, id, || {
            format!("{} classifier", c.criterion.id())
        })?;
        let model: Classifier = self.read(&e.file)?;
        model.check().map_err(|m| self.corrupt(&e.file, m))?;
        Ok(model)
    }

    fn corrupt(&self, file: &str, message: String) -> MlError {
        MlError::Bundle {
            path: self.dir.join(file),
            message: format!(
                "corrupt model file: {message}; re-run `granclust study` to write the bundle anew"
            ),
        }
    }

    /// Loads the models to predict with: the best of each criterion, or `model` where it names a
    /// regressor and/or a classifier (an id that is neither is an error).
    pub fn predictor(&self, model: Option<&str>) -> Result<Predictor, MlError> {
        if let Some(m) = model
            && !self.model_ids().iter().any(|id| id == m)
        {
            return Err(MlError::Unknown {
                what: "model".into(),
                name: m.into(),
                known: self.model_ids().join(", "),
            });
        }
        let mut parts = Vec::new();
        for c in &self.manifest.criteria {
            let reg_id = model
                .filter(|m| c.regressors.iter().any(|e| e.id == *m))
                .unwrap_or(&c.best_regressor)
                .to_string();
            let cls_id = model
                .filter(|m| c.classifiers.iter().any(|e| e.id == *m))
                .unwrap_or(&c.best_classifier)
                .to_string();
            let reg = self.regressor(c, &reg_id)?;
            let cls = self.classifier(c, &cls_id)?;
            parts.push(PredictorPart {
                entry: c.clone(),
                regressor_id: reg_id,
                regressor: reg,
                classifier_id: cls_id,
                classifier: cls,
            });
        }
        Ok(Predictor { parts })
    }
}

impl Predictor {
    /// Answers many points (each checked against the sane ranges first).
    pub fn answer(&self, points: &[[f64; 3]]) -> Result<Vec<Answer>, MlError> {
        for p in points {
            check_sane(p)?;
        }
        let mut answers: Vec<Answer> = points
            .iter()
            .map(|p| Answer {
                n_particles: p[0],
                amplitude_mm: p[1],
                phase_shift_pi: p[2],
                criteria: Vec::new(),
                warnings: Vec::new(),
            })
            .collect();
        for part in &self.parts {
            let entry = &part.entry;
            let y = part.regressor.predict(points)?;
            let o: Vec<ClassOutput> = part.classifier.predict(points)?;
            for (i, a) in answers.iter_mut().enumerate() {
                for k in 0..3 {
                    let [lo, hi] = entry.domain[k];
                    let v = points[i][k];
                    if v < lo || v > hi {
                        let w = format!(
                            "{} = {v} is outside the training domain [{lo}, {hi}] of the {} models: this is an extrapolation",
                            FEATURES[k],
                            entry.criterion.id()
                        );
                        if !a.warnings.contains(&w) {
                            a.warnings.push(w);
                        }
                    }
                }
                let answer = CriterionAnswer {
                    criterion: entry.criterion,
                    target: entry.target.clone(),
                    regressor: part.regressor_id.clone(),
                    predicted: y[i],
                    state_from_regressor: state(entry.criterion.is_cluster(y[i])),
                    classifier: part.classifier_id.clone(),
                    p_cluster: o[i].p_cluster,
                    state_from_classifier: state(o[i].cluster),
                };
                if answer.state_from_regressor != answer.state_from_classifier {
                    a.warnings.push(disagreement(entry, &answer));
                }
                a.criteria.push(answer);
            }
        }
        Ok(answers)
    }
}

/// The bundle entry of model `id`, or an error naming the models the bundle has.
fn find_model<'a>(
    entries: &'a [ModelEntry],
    id: &str,
    what: impl FnOnce() -> String,
) -> Result<&'a ModelEntry, MlError> {
    entries
        .iter()
        .find(|m| m.id == id)
        .ok_or_else(|| MlError::Unknown {
            what: what(),
            name: id.into(),
            known: entries
                .iter()
                .map(|m| m.id.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}
