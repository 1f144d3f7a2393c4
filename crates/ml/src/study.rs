//! The study: every model × split × criterion, fitted in parallel (rayon; each fit is seeded and
//! independent, so the results do not depend on the thread count), evaluated on validation and
//! test, with the best model of each table chosen on the **validation** set.

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::metrics::{ClassificationMetrics, RegressionMetrics};
use crate::models::{ClassOutput, Classifier, ClassifierKind, FitInfo, Regressor, RegressorKind};
use crate::{Criterion, MlError, NoiseFloor, Split, SplitKind, Table};

/// Format version of `results.json`.
pub const RESULTS_FORMAT_VERSION: u32 = 1;

/// What to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyConfig {
    /// Criteria to study (each must be in the table).
    pub criteria: Vec<Criterion>,
    /// Splits to run.
    pub splits: Vec<SplitKind>,
    /// Seed of the splits and of every model. Default: 0.
    pub seed: u64,
    /// Use every row for KS instead of the θ/π ∈ {0, .25, .5, .75, 1} subset of a 9-θ grid.
    pub all_rows: bool,
    /// Train and test on every run, replica seeds included, instead of one run per
    /// (N, A, θ) point (the reference study's count). The noise floor uses the replicas
    /// either way. Absent (false) in results written before it existed.
    #[serde(default)]
    pub with_replicas: bool,
}

/// Progress reporting (e.g. a progress bar); every method has a no-op default.
pub trait Progress: Sync {
    /// Called once with the number of model fits.
    fn start(&self, _total: usize) {}
    /// Called after each model fit with a label.
    fn done(&self, _what: &str) {}
}

/// No progress reporting.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;
impl Progress for NoProgress {}

/// One test row of a regressor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegressionRow {
    /// 0-based data row of the CSV.
    pub row: usize,
    /// Inputs [N, A (mm), θ/π].
    pub x: [f64; 3],
    /// True target.
    pub truth: f64,
    /// Predicted target.
    pub predicted: f64,
}

/// One test row of a classifier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassificationRow {
    /// 0-based data row of the CSV.
    pub row: usize,
    /// Inputs [N, A (mm), θ/π].
    pub x: [f64; 3],
    /// True label (cluster?).
    pub truth: bool,
    /// Predicted label.
    pub predicted: bool,
    /// Predicted P(cluster).
    pub p_cluster: f64,
}

/// A regressor's results on one split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegressionResult {
    /// Model id.
    pub model: String,
    /// Model name.
    pub name: String,
    /// Hyper-parameters in words.
    pub settings: String,
    /// Fit time (s).
    pub fit_seconds: f64,
    /// Time to predict the whole test set (s).
    pub predict_seconds: f64,
    /// On the training rows.
    pub train: RegressionMetrics,
    /// On the validation rows (absent without a validation set).
    pub val: Option<RegressionMetrics>,
    /// On the test rows.
    pub test: RegressionMetrics,
    /// Extra fit facts (MLP epoch, SVR ε).
    pub info: FitInfo,
    /// Test rows with truth and prediction.
    pub test_rows: Vec<RegressionRow>,
}

/// A classifier's results on one split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassificationResult {
    /// Model id.
    pub model: String,
    /// Model name.
    pub name: String,
    /// Hyper-parameters in words.
    pub settings: String,
    /// Fit time (s).
    pub fit_seconds: f64,
    /// Time to classify the whole test set (s).
    pub predict_seconds: f64,
    /// Accuracy on the training rows.
    pub train_accuracy: f64,
    /// On the validation rows (absent without a validation set).
    pub val: Option<ClassificationMetrics>,
    /// On the test rows (with the ROC curve).
    pub test: ClassificationMetrics,
    /// Extra fit facts (MLP epoch).
    pub info: FitInfo,
    /// Test rows with truth, prediction and P(cluster).
    pub test_rows: Vec<ClassificationRow>,
}

/// The model a table recommends, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// Model id.
    pub model: String,
    /// Model name.
    pub name: String,
    /// The reason, with the numbers.
    pub reason: String,
}

/// All models on one split of one criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SplitResult {
    /// Which split.
    pub split: SplitKind,
    /// Rows in train / validation / test.
    pub sizes: [usize; 3],
    /// Fraction of cluster rows in the test set.
    pub test_cluster_fraction: f64,
    /// The test accuracy of the constant classifier that answers the majority class of
    /// the training rows (cluster on a tie): the score a classifier must beat to have
    /// learnt anything. 1.0 when the test rows hold one class only and the training
    /// rows' majority is that class (then accuracy cannot tell models apart).
    pub baseline_accuracy: f64,
    /// The regressors.
    pub regression: Vec<RegressionResult>,
    /// The classifiers.
    pub classification: Vec<ClassificationResult>,
    /// Best regressor on the validation set (none without one).
    pub best_regressor: Option<Selection>,
    /// Best classifier on the validation set (none without one).
    pub best_classifier: Option<Selection>,
}

/// One criterion's study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionResult {
    /// The criterion.
    pub criterion: Criterion,
    /// Its regression target.
    pub target: String,
    /// The label rule.
    pub rule: String,
    /// Rows used (after the KS subset, if any).
    pub rows_used: usize,
    /// How the rows were chosen.
    pub rows_note: String,
    /// Seed-to-seed scatter of the target (none when no point is replicated).
    pub noise_floor: Option<NoiseFloor>,
    /// Per split.
    pub splits: Vec<SplitResult>,
}

/// Provenance of the dataset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetInfo {
    /// Path as given.
    pub path: String,
    /// FNV-1a 64 of the file bytes.
    pub fnv1a64: String,
    /// Data rows.
    pub rows: usize,
    /// Schema.
    pub schema: crate::table::Schema,
    /// How much of its own axes' product grid the dataset covers ([`crate::table::Coverage`]),
    /// in words; empty in files written before it was recorded.
    #[serde(default)]
    pub coverage: String,
    /// The rods' aspect ratio ℓ of every row (the dataset's `aspect_ratio` column); absent for
    /// beads. A bundle answers for the particles it was trained on: `predict` refuses another
    /// shape with exit 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aspect_ratio: Option<f64>,
}

impl DatasetInfo {
    /// "beads" or "rods of ℓ = 5": the particles the dataset holds.
    pub fn particles(&self) -> String {
        particles(self.aspect_ratio)
    }
}

/// "beads" or "rods of ℓ = L" for an aspect ratio (None = beads).
pub fn particles(aspect_ratio: Option<f64>) -> String {
    match aspect_ratio {
        None => "beads".to_string(),
        Some(l) => format!("rods of ℓ = {l}"),
    }
}

impl DatasetInfo {
    /// From a table.
    pub fn of(table: &Table) -> DatasetInfo {
        DatasetInfo {
            path: table.path.display().to_string(),
            fnv1a64: table.hash.clone(),
            rows: table.len(),
            schema: table.schema,
            coverage: table.coverage().to_string(),
            aspect_ratio: table.aspect_ratio,
        }
    }
}

/// Everything `results.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResults {
    /// [`RESULTS_FORMAT_VERSION`].
    pub format_version: u32,
    /// Version of the granclust-ml crate that produced it.
    pub granclust_version: String,
    /// The dataset.
    pub dataset: DatasetInfo,
    /// The configuration (criteria, splits, seed, all_rows).
    pub config: StudyConfig,
    /// Per criterion.
    pub criteria: Vec<CriterionResult>,
    /// Wall-clock time of the whole study (s).
    pub wall_seconds: f64,
}

/// The fitted models of one criterion on one split (what a bundle stores).
#[derive(Debug)]
pub struct FittedSplit {
    /// The criterion.
    pub criterion: Criterion,
    /// The split the models were trained on.
    pub split: Split,
    /// The regressors.
    pub regressors: Vec<(RegressorKind, Regressor)>,
    /// The classifiers.
    pub classifiers: Vec<(ClassifierKind, Classifier)>,
    /// Best regressor / classifier ids (validation).
    pub best: (Option<Selection>, Option<Selection>),
}

/// A finished study: the results and the fitted models of every split.
#[derive(Debug)]
pub struct StudyOutcome {
    /// The results.
    pub results: StudyResults,
    /// Fitted models, per criterion × split, in the order of the results.
    pub fitted: Vec<FittedSplit>,
}

/// The crate version, recorded in results and bundles.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

enum Job {
    Reg(RegressorKind),
    Cls(ClassifierKind),
}

enum JobOut {
    Reg(RegressionResult, Regressor),
    Cls(ClassificationResult, Classifier),
}

struct Prepared<'a> {
    criterion: Criterion,
    target: &'a [f64],
    split: Split,
}

fn take(x: &[[f64; 3]], rows: &[usize]) -> Vec<[f64; 3]> {
    rows.iter().map(|&r| x[r]).collect()
}

fn run_job(table: &Table, p: &Prepared, job: &Job, seed: u64) -> Result<JobOut, MlError> {
    let s = &p.split;
    let (xtr, xva, xte) = (
        take(&table.x, &s.train),
        take(&table.x, &s.val),
        take(&table.x, &s.test),
    );
    let pick = |rows: &[usize]| -> Vec<f64> { rows.iter().map(|&r| p.target[r]).collect() };
    let (ytr, yva, yte) = (pick(&s.train), pick(&s.val), pick(&s.test));
    match job {
        Job::Reg(kind) => {
            let t0 = Instant::now();
            let (model, info) = Regressor::fit(*kind, &xtr, &ytr, &xva, &yva, seed)?;
            let fit_seconds = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let pte = model.predict(&xte)?;
            let predict_seconds = t1.elapsed().as_secs_f64();
            let ptr = model.predict(&xtr)?;
            let val = if xva.is_empty() {
                None
            } else {
                Some(RegressionMetrics::compute(&yva, &model.predict(&xva)?))
            };
            let test_rows = s
                .test
                .iter()
                .zip(&pte)
                .map(|(&row, &predicted)| RegressionRow {
                    row,
                    x: table.x[row],
                    truth: p.target[row],
                    predicted,
                })
                .collect();
            Ok(JobOut::Reg(
                RegressionResult {
                    model: kind.id().into(),
                    name: kind.name().into(),
                    settings: kind.settings(),
                    fit_seconds,
                    predict_seconds,
                    train: RegressionMetrics::compute(&ytr, &ptr),
                    val,
                    test: RegressionMetrics::compute(&yte, &pte),
                    info,
                    test_rows,
                },
                model,
            ))
        }
        Job::Cls(kind) => {
            let lab =
                |v: &[f64]| -> Vec<bool> { v.iter().map(|&t| p.criterion.is_cluster(t)).collect() };
            let (ltr, lva, lte) = (lab(&ytr), lab(&yva), lab(&yte));
            let t0 = Instant::now();
            let (model, info) = Classifier::fit(*kind, &xtr, &ltr, &xva, &lva, seed)?;
            let fit_seconds = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let ote = model.predict(&xte)?;
            let predict_seconds = t1.elapsed().as_secs_f64();
            let metrics = |truth: &[bool], out: &[ClassOutput]| {
                let pred: Vec<bool> = out.iter().map(|o| o.cluster).collect();
                let score: Vec<f64> = out.iter().map(|o| o.p_cluster).collect();
                ClassificationMetrics::compute(truth, &pred, &score)
            };
            let otr = model.predict(&xtr)?;
            let val = if xva.is_empty() {
                None
            } else {
                Some(metrics(&lva, &model.predict(&xva)?))
            };
            let test_rows = s
                .test
                .iter()
                .zip(&ote)
                .zip(&lte)
                .map(|((&row, o), &truth)| ClassificationRow {
                    row,
                    x: table.x[row],
                    truth,
                    predicted: o.cluster,
                    p_cluster: o.p_cluster,
                })
                .collect();
            Ok(JobOut::Cls(
                ClassificationResult {
                    model: kind.id().into(),
                    name: kind.name().into(),
                    settings: kind.settings(),
                    fit_seconds,
                    predict_seconds,
                    train_accuracy: metrics(&ltr, &otr).accuracy,
                    val,
                    test: metrics(&lte, &ote),
                    info,
                    test_rows,
                },
                model,
            ))
        }
    }
}

fn check_split(p: &Prepared, table: &Table, require_val: bool) -> Result<(), MlError> {
    let s = &p.split;
    let err = |set: &str, why: String| MlError::EmptySplit {
        split: s.kind.id().into(),
        criterion: p.criterion.id().into(),
        set: set.into(),
        why,
    };
    let _ = table;
    if s.train.is_empty() {
        return Err(err("train", "is empty".into()));
    }
    if s.test.is_empty() {
        return Err(err("test", "is empty".into()));
    }
    if require_val && s.val.is_empty() {
        return Err(err("validation", "is empty".into()));
    }
    let clusters = s
        .train
        .iter()
        .filter(|&&r| p.criterion.is_cluster(p.target[r]))
        .count();
    if clusters == 0 || clusters == s.train.len() {
        let class = if clusters == 0 { "cluster" } else { "gas" };
        return Err(err(
            "train",
            format!(
                "has no {class} row ({} rows, rule {}), so no classifier can be trained",
                s.train.len(),
                p.criterion.rule()
            ),
        ));
    }
    Ok(())
}

fn select_regressor(rs: &[RegressionResult]) -> Option<Selection> {
    let best = rs
        .iter()
        .filter_map(|r| r.val.map(|v| (r, v)))
        .min_by(|a, b| a.1.rmse.total_cmp(&b.1.rmse))?;
    let (r, v) = best;
    Some(Selection {
        model: r.model.clone(),
        name: r.name.clone(),
        reason: format!(
            "lowest validation RMSE ({:.5}; its test RMSE {:.5}, R² {:.4})",
            v.rmse, r.test.rmse, r.test.r2
        ),
    })
}

fn select_classifier(cs: &[ClassificationResult]) -> Option<Selection> {
    let mut best: Option<(&ClassificationResult, &ClassificationMetrics)> = None;
    for c in cs {
        let Some(v) = c.val.as_ref() else { continue };
        let better = match best {
            None => true,
            Some((_, b)) => {
                v.accuracy > b.accuracy
                    || (v.accuracy == b.accuracy && v.auc.total_cmp(&b.auc).is_gt())
            }
        };
        if better {
            best = Some((c, v));
        }
    }
    let (c, v) = best?;
    let errors = v.confusion.fp + v.confusion.fn_;
    Some(Selection {
        model: c.model.clone(),
        name: c.name.clone(),
        reason: format!(
            "highest validation accuracy ({:.4}, {errors} misclassified; ties broken by validation AUC {:.4}); its test accuracy {:.4}, F1 {:.4}",
            v.accuracy, v.auc, c.test.accuracy, c.test.f1
        ),
    })
}

/// Runs prepared splits (e.g. the reference's exact split rows). Splits without validation rows
/// are allowed here: the MLPs then keep their last epoch and no best model is named.
pub fn run_splits(
    table: &Table,
    splits: Vec<(Criterion, Split)>,
    config: StudyConfig,
    progress: &dyn Progress,
) -> Result<StudyOutcome, MlError> {
    run_inner(table, splits, config, progress, false)
}

fn run_inner(
    table: &Table,
    splits: Vec<(Criterion, Split)>,
    config: StudyConfig,
    progress: &dyn Progress,
    require_val: bool,
) -> Result<StudyOutcome, MlError> {
    let t0 = Instant::now();
    let mut prepared = Vec::new();
    for (criterion, split) in splits {
        let p = Prepared {
            criterion,
            target: table.target(criterion)?,
            split,
        };
        check_split(&p, table, require_val)?;
        prepared.push(p);
    }
    let mut jobs: Vec<(usize, Job)> = Vec::new();
    for i in 0..prepared.len() {
        jobs.extend(RegressorKind::ALL.into_iter().map(|k| (i, Job::Reg(k))));
        jobs.extend(ClassifierKind::ALL.into_iter().map(|k| (i, Job::Cls(k))));
    }
    progress.start(jobs.len());
    let seed = config.seed;
    let outs: Vec<Result<(usize, JobOut), MlError>> = jobs
        .par_iter()
        .map(|(i, job)| {
            let out = run_job(table, &prepared[*i], job, seed)?;
            let p = &prepared[*i];
            let what = match job {
                Job::Reg(k) => format!("{} {} {}", p.criterion.id(), p.split.kind.id(), k.id()),
                Job::Cls(k) => format!("{} {} {}", p.criterion.id(), p.split.kind.id(), k.id()),
            };
            progress.done(&what);
            Ok((*i, out))
        })
        .collect();
    let mut per: Vec<(
        Vec<RegressionResult>,
        Vec<ClassificationResult>,
        FittedSplit,
    )> = prepared
        .iter()
        .map(|p| {
            (
                Vec::new(),
                Vec::new(),
                FittedSplit {
                    criterion: p.criterion,
                    split: p.split.clone(),
                    regressors: Vec::new(),
                    classifiers: Vec::new(),
                    best: (None, None),
                },
            )
        })
        .collect();
    for o in outs {
        let (i, out) = o?;
        match out {
            JobOut::Reg(r, m) => {
                let kind = RegressorKind::parse(&r.model)
                    .ok_or_else(|| MlError::model(&r.model, "unknown id"))?;
                per[i].0.push(r);
                per[i].2.regressors.push((kind, m));
            }
            JobOut::Cls(c, m) => {
                let kind = ClassifierKind::parse(&c.model)
                    .ok_or_else(|| MlError::model(&c.model, "unknown id"))?;
                per[i].1.push(c);
                per[i].2.classifiers.push((kind, m));
            }
        }
    }
    let mut criteria: Vec<CriterionResult> = Vec::new();
    let mut fitted = Vec::new();
    for (p, (regression, classification, mut fit)) in prepared.iter().zip(per) {
        let best_regressor = select_regressor(&regression);
        let best_classifier = select_classifier(&classification);
        fit.best = (best_regressor.clone(), best_classifier.clone());
        let clusters = |rows: &[usize]| {
            rows.iter()
                .filter(|&&r| p.criterion.is_cluster(p.target[r]))
                .count()
        };
        let (test_clusters, train_clusters) = (clusters(&p.split.test), clusters(&p.split.train));
        let n_test = p.split.test.len();
        // The constant classifier's hits: the test rows of the training majority class.
        let baseline_hits = if 2 * train_clusters >= p.split.train.len() {
            test_clusters
        } else {
            n_test - test_clusters
        };
        let sr = SplitResult {
            split: p.split.kind,
            sizes: [p.split.train.len(), p.split.val.len(), n_test],
            test_cluster_fraction: test_clusters as f64 / n_test as f64,
            baseline_accuracy: baseline_hits as f64 / n_test as f64,
            regression,
            classification,
            best_regressor,
            best_classifier,
        };
        fitted.push(fit);
        if let Some(c) = criteria.iter_mut().find(|c| c.criterion == p.criterion) {
            c.splits.push(sr);
        } else {
            let rows = table.rows_for(p.criterion, config.all_rows, config.with_replicas);
            // The noise floor is the replicas' scatter, whatever rows are trained on.
            let noise_rows = table.rows_for(p.criterion, config.all_rows, true);
            criteria.push(CriterionResult {
                criterion: p.criterion,
                target: p.criterion.target().into(),
                rule: p.criterion.rule(),
                rows_used: rows.len(),
                rows_note: rows_note(table, &rows, &noise_rows, config.with_replicas),
                noise_floor: NoiseFloor::estimate(table, p.target, &noise_rows),
                splits: vec![sr],
            });
        }
    }
    Ok(StudyOutcome {
        results: StudyResults {
            format_version: RESULTS_FORMAT_VERSION,
            granclust_version: VERSION.into(),
            dataset: DatasetInfo::of(table),
            config,
            criteria,
            wall_seconds: t0.elapsed().as_secs_f64(),
        },
        fitted,
    })
}

/// Runs the study of SPEC §4 on a table: the seeded splits of every criterion, every model.
pub fn run_study(
    table: &Table,
    config: &StudyConfig,
    progress: &dyn Progress,
) -> Result<StudyOutcome, MlError> {
    if config.criteria.is_empty() || config.splits.is_empty() {
        return Err(MlError::Dataset(
            "nothing to do: no criterion or no split selected".into(),
        ));
    }
    let mut splits = Vec::new();
    for &c in &config.criteria {
        table.target(c)?;
        let rows = table.rows_for(c, config.all_rows, config.with_replicas);
        for &k in &config.splits {
            splits.push((c, Split::make(table, &rows, k, config.seed)?));
        }
    }
    run_inner(table, splits, config.clone(), progress, true)
}

/// How a criterion's rows were chosen, in words: the KS subset (if any) and the replicas.
fn rows_note(
    table: &Table,
    rows: &[usize],
    with_replicas_rows: &[usize],
    with_replicas: bool,
) -> String {
    let mut parts = Vec::new();
    if with_replicas_rows.len() < table.len() {
        parts.push(
            "θ/π ∈ {0, 0.25, 0.5, 0.75, 1} subset of the 9-θ grid (as in the reference study; --all-rows uses every row)"
                .to_string(),
        );
    }
    let extra = with_replicas_rows.len() - table.points(with_replicas_rows).len();
    if with_replicas {
        if extra > 0 {
            parts.push(format!("replica seeds included ({extra} extra runs)"));
        }
    } else if extra > 0 {
        parts.push(format!(
            "one run per (N, A, θ) point, as the reference study counts ({} rows; the {extra} replica runs enter the noise floor only; --with-replicas trains on them too)",
            rows.len()
        ));
    }
    if parts.is_empty() {
        "all rows".into()
    } else {
        parts.join("; ")
    }
}
