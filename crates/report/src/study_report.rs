//! `granclust report --results DIR`: every figure and table of a study (SPEC §4) and the report.

use std::path::{Path, PathBuf};

use crate::inputs::dataset::{DatasetRow, phase_grid, read_dataset};
use crate::inputs::results::{CriterionView, SplitView, StudyView};
use crate::*;

/// Folder of the figures inside the report folder.
pub const FIGURES_DIR: &str = "figures";
/// θ/π of the phase maps by default (SPEC §4: θ = π).
pub const DEFAULT_PHASE_PI: f64 = 1.0;

/// The transitions the reference study states at θ = π, `(N, A mm)`: "a transition from the
/// homogeneous to the cluster state for 3700 particles happens at A ≈ 2 mm. With A ≈ 5 mm, the
/// same transition occurs already at a fill fraction of 2.7 %" (N = 1834, the grid's smallest).
pub const PAPER_TRANSITIONS: [(f64, f64); 2] = [(3700.0, 2.0), (1834.0, 5.0)];

/// Step of the N line along which the report finds a model's first cluster (beads).
const TRANSITION_N_STEP: f64 = 10.0;

/// How a criterion is drawn: the physical criteria from the table of criteria.
pub fn criterion_scale(id: &str) -> MapCriterion {
    if let Some(d) = granclust_criteria::find(id) {
        let what = match d.family {
            "ks" => "KS margin",
            "caging" => "caged fraction",
            "immobile" => "immobile beads in close-packed layers across the cell",
            "transport" => "relaxation times for energy to cross the gap",
            _ => d.noun,
        };
        let estimator = if d.estimator == granclust_criteria::Estimator::FrameWise {
            ", frame-wise"
        } else {
            ""
        };
        let frame = if d.estimator == granclust_criteria::Estimator::FrameWise {
            " (frame-wise)"
        } else {
            ""
        };
        return MapCriterion {
            symbol: format!("{}{frame}", d.symbol),
            label: format!("{} ({what}{estimator}, dimensionless)", d.symbol),
            threshold: d.threshold,
            cluster_above: d.side == granclust_criteria::Side::Above,
        };
    }
    match id {
        "caging" => MapCriterion {
            symbol: "φcaged".into(),
            label: "φcaged (caged fraction, dimensionless)".into(),
            threshold: 0.05,
            cluster_above: true,
        },
        "ks" => MapCriterion {
            symbol: "δmin".into(),
            label: "δmin (KS margin, dimensionless)".into(),
            threshold: 0.0,
            cluster_above: false,
        },
        "synthetic" | "y" => MapCriterion {
            symbol: "y".into(),
            label: "synthetic target y (not physics, dimensionless)".into(),
            threshold: 0.0,
            cluster_above: false,
        },
        other => MapCriterion {
            symbol: other.into(),
            label: format!("{other} (dimensionless)"),
            threshold: 0.0,
            cluster_above: false,
        },
    }
}

fn split_title(id: &str) -> &str {
    match id {
        "interpolation" => "interpolation",
        "extrapolation-n" => "extrapolation in N",
        "extrapolation-a" => "extrapolation in A",
        other => other,
    }
}

fn value_of(criterion: &str) -> impl Fn(&DatasetRow) -> f64 + '_ {
    move |r| r.value(criterion)
}

fn fmt(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".into()
    }
}

/// File-name-safe form of a model id.
fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}

/// Inputs of a study report.
#[derive(Clone, Debug)]
pub struct StudyReportInput {
    /// `results.json`.
    pub results: PathBuf,
    /// The dataset CSV; `None`: the path recorded in results.json (as given, then relative to
    /// the results folder).
    pub dataset: Option<PathBuf>,
    /// θ/π of the phase maps. Default: 1.
    pub phase_pi: f64,
    /// The commands that reproduce the study, shown in the report.
    pub commands: Vec<String>,
    /// The answer a reader came for, in words (where the boundary lies), shown first beside
    /// the phase maps of the models' training split.
    pub answer: Vec<String>,
    /// A link to the interactive explorer (relative address), shown with the answer.
    pub explorer: Option<String>,
}

/// Predictions of fitted models on arbitrary points, for full-grid phase maps (the binary
/// implements it with the model bundle; this crate never links the ML crate).
pub trait GridPredictor {
    /// Every regressor fitted for `criterion` (`ks`, `caging`) on `split` (`interpolation`,
    /// `extrapolation-n`, `extrapolation-a`), evaluated at `points` ([N, A (mm), θ/π]):
    /// `(model name, one value per point)`. `None` when no such models are available.
    fn predict(
        &self,
        criterion: &str,
        split: &str,
        points: &[[f64; 3]],
    ) -> Option<Vec<(String, Vec<f64>)>>;
}

/// Draws every figure of the study into `out/figures/` and writes `out/index.html` and
/// `out/index.md`. Returns the document and its files. Phase maps show the test-row predictions.
pub fn write_study_report(
    input: &StudyReportInput,
    out: &Path,
) -> Result<(Document, DocumentFiles), ReportError> {
    write_study_report_with(input, out, None)
}

/// As [`write_study_report`]; where `predictor` has models for a criterion and split, that
/// split's phase map shows their predictions on the whole (N, A) grid.
pub fn write_study_report_with(
    input: &StudyReportInput,
    out: &Path,
    predictor: Option<&dyn GridPredictor>,
) -> Result<(Document, DocumentFiles), ReportError> {
    let study = StudyView::read(&input.results)?;
    let figures_dir = out.join(FIGURES_DIR);
    let dataset = find_dataset(input, &study).map(|p| (read_dataset(&p), p));
    let mut doc = Document {
        title: "granclust study report".into(),
        sections: vec![],
    };

    let mut overview = Section {
        heading: "Study".into(),
        ..Default::default()
    };
    overview.paragraphs.push(format!(
        "results.json format {}, code version {}, dataset {} ({} rows, FNV-1a {}), seed {}, study wall time {} s. \
         Phase maps at θ = {:.3}π.",
        study.format_version,
        study.granclust_version,
        study.dataset.path,
        study.dataset.rows,
        study.dataset.fnv1a64,
        study.config.seed,
        fmt(study.wall_seconds, 1),
        input.phase_pi
    ));
    if let Some(l) = study.dataset.aspect_ratio {
        overview.paragraphs.push(format!(
            "Particles: rods (spherocylinders) of aspect ratio ℓ = {l}. N counts the beads whose fill \
             fraction the rods take, and the criteria are the rods' own: KS of their packing profile, \
             caging on set-Voronoi cells (docs/physics.md §6)."
        ));
    }
    if !study.dataset.coverage.is_empty() {
        overview.paragraphs.push(format!(
            "Coverage: {}. Points without a row are grey in the maps.",
            study.dataset.coverage
        ));
    }
    let rows: Option<Vec<DatasetRow>> = match &dataset {
        Some((Ok(rows), path)) => {
            overview.paragraphs.push(dataset_card(rows, path));
            Some(rows.clone())
        }
        Some((Err(e), _)) => {
            overview.paragraphs.push(format!(
                "The dataset could not be read ({e}): the maps show no simulated values."
            ));
            None
        }
        None => {
            overview.paragraphs.push("The dataset CSV was not found: the maps show no simulated values (give --dataset).".into());
            None
        }
    };
    let study_dir = input.results.parent().unwrap_or(Path::new("."));
    overview.commands = std::iter::once(study.study_command(study_dir))
        .chain(input.commands.iter().cloned())
        .collect();
    overview
        .paragraphs
        .push("To reproduce: run the commands below (the study, then this report).".into());
    doc.sections.push(overview);

    let mut answer = Section {
        heading: format!("The answer: phase maps at θ = {:.3}π", input.phase_pi),
        paragraphs: input.answer.clone(),
        ..Default::default()
    };
    if let Some(href) = &input.explorer {
        answer.links.push((
            "Interactive phase diagram: slide θ, switch criterion and model, read a prediction \
             under the pointer"
                .into(),
            href.clone(),
        ));
    }
    for criterion in &study.criteria {
        for split in &criterion.splits {
            let section = split_section(
                criterion,
                split,
                rows.as_deref(),
                input.phase_pi,
                &figures_dir,
                predictor,
            )?;
            // The map of the split the shipped models were trained on leads the report.
            if split.split == "interpolation" {
                answer.figures.extend(
                    section
                        .figures
                        .iter()
                        .filter(|f| f.caption.starts_with("Phase diagram"))
                        .map(|f| FigureEntry {
                            caption: format!("{}: {}", criterion.criterion, f.caption),
                            files: f.files.clone(),
                        }),
                );
            }
            doc.sections.push(section);
        }
    }
    if let (Some(rows), Some(predictor)) = (rows.as_deref(), predictor)
        && let Some(section) = boundaries_section(&study, rows, predictor, &figures_dir)?
    {
        doc.sections.push(section);
    }
    if let Some(section) = rows.as_deref().and_then(crate::criteria_compare::section) {
        doc.sections.push(section);
    }
    let paper = paper_section(&study, rows.as_deref(), predictor);
    if !answer.figures.is_empty() || !answer.paragraphs.is_empty() {
        doc.sections.insert(0, answer);
    }
    if let Some(paper) = paper {
        // After the answer and the study overview, before the per-split sections.
        let at = doc.sections.len().min(2);
        doc.sections.insert(at, paper);
    }
    let files = doc.write(out)?;
    Ok((doc, files))
}

fn find_dataset(input: &StudyReportInput, study: &StudyView) -> Option<PathBuf> {
    if let Some(p) = &input.dataset {
        return Some(p.clone());
    }
    let recorded = PathBuf::from(&study.dataset.path);
    if study.dataset.path.is_empty() {
        return None;
    }
    if recorded.is_file() {
        return Some(recorded);
    }
    let beside = input
        .results
        .parent()
        .map(|d| d.join(&recorded))
        .filter(|p| p.is_file());
    beside.or_else(|| {
        recorded
            .file_name()
            .and_then(|f| input.results.parent().map(|d| d.join(f)))
            .filter(|p| p.is_file())
    })
}

/// The dataset card: protocol, code version and cost, from the rows themselves.
fn dataset_card(rows: &[DatasetRow], path: &Path) -> String {
    let distinct = |f: fn(&DatasetRow) -> f64, unit: &str| {
        let mut v: Vec<f64> = rows.iter().map(f).filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        if v.is_empty() {
            "not recorded".to_string()
        } else {
            format!(
                "{}{unit}",
                v.iter()
                    .map(|x| format!("{x}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    };
    let mut versions: Vec<&str> = rows
        .iter()
        .map(|r| r.version.as_str())
        .filter(|v| !v.is_empty())
        .collect();
    versions.sort_unstable();
    versions.dedup();
    let costs: Vec<f64> = rows
        .iter()
        .map(|r| r.wall_seconds)
        .filter(|x| x.is_finite())
        .collect();
    let cost = if costs.is_empty() {
        "not recorded".to_string()
    } else {
        format!(
            "{:.1} h over {} runs",
            costs.iter().sum::<f64>() / 3600.0,
            costs.len()
        )
    };
    format!(
        "Dataset card ({}): {} rows; protocol: δt = {}, periods = {}, transient = {}, frames per period = {}; \
         code version(s): {}; simulation cost: {}.",
        path.display(),
        rows.len(),
        distinct(|r| r.dt, " s"),
        distinct(|r| r.periods, ""),
        distinct(|r| r.transient, ""),
        distinct(|r| r.frames_per_period, ""),
        if versions.is_empty() {
            "not recorded".into()
        } else {
            versions.join(", ")
        },
        cost
    )
}

fn split_section(
    criterion: &CriterionView,
    split: &SplitView,
    rows: Option<&[DatasetRow]>,
    phase_pi: f64,
    figures_dir: &Path,
    predictor: Option<&dyn GridPredictor>,
) -> Result<Section, ReportError> {
    let scale = criterion_scale(&criterion.criterion);
    let split_name = split_title(&split.split);
    let stem = format!("{}-{}", slug(&criterion.criterion), slug(&split.split));
    let mut s = Section {
        heading: format!("{} · {}", criterion.criterion, split_name),
        ..Default::default()
    };
    s.paragraphs.push(format!(
        "Rule: {}. Rows used: {} ({}). Train / validation / test: {} / {} / {}; cluster fraction in the test set {}.",
        criterion.rule,
        criterion.rows_used,
        criterion.rows_note,
        split.sizes[0],
        split.sizes[1],
        split.sizes[2],
        fmt(split.test_cluster_fraction, 3)
    ));
    if split.baseline_accuracy.is_finite() {
        let one_class = split.test_cluster_fraction == 0.0 || split.test_cluster_fraction == 1.0;
        s.paragraphs.push(format!(
            "Baseline: always answering the training rows' majority class scores accuracy {} on the test rows.{}",
            fmt(split.baseline_accuracy, 3),
            if one_class {
                " The test rows hold one class only, so accuracy, precision, recall and F1 cannot tell the classifiers apart here (AUC is undefined)."
            } else {
                ""
            }
        ));
    }
    match &criterion.noise_floor {
        Some(nf) => s.paragraphs.push(format!(
            "Noise floor (seed-to-seed scatter of {}): σ = {} from {} replicated points ({} rows): no RMSE below it is meaningful.",
            criterion.target,
            fmt(nf.sigma, 5),
            nf.replicated_points,
            nf.rows
        )),
        None => s.paragraphs.push("Noise floor: no replicated point in the dataset, so the seed-to-seed scatter is unknown.".into()),
    }

    // Tables in the SPEC §4 form.
    let best = |sel: &Option<crate::inputs::results::SelectionView>| {
        sel.as_ref()
            .map(|b| format!("{} — {}", b.name, b.reason))
            .unwrap_or_default()
    };
    s.tables.push(Table {
        caption: format!(
            "{} · {} · regression on the test set",
            criterion.criterion, split_name
        ),
        header: ["Model", "RMSE", "MAE", "R²"].map(String::from).to_vec(),
        rows: split
            .regression
            .iter()
            .map(|r| {
                vec![
                    r.name.clone(),
                    fmt(r.test.rmse, 5),
                    fmt(r.test.mae, 5),
                    fmt(r.test.r2, 4),
                ]
            })
            .collect(),
        best: best(&split.best_regressor),
    });
    s.tables.push(Table {
        caption: format!(
            "{} · {} · classification on the test set",
            criterion.criterion, split_name
        ),
        header: ["Model", "Accuracy", "Precision", "Recall", "F1", "AUC"]
            .map(String::from)
            .to_vec(),
        rows: split
            .classification
            .iter()
            .map(|c| {
                let m = &c.test;
                vec![
                    c.name.clone(),
                    fmt(m.accuracy, 4),
                    fmt(m.precision, 4),
                    fmt(m.recall, 4),
                    fmt(m.f1, 4),
                    fmt(m.auc, 4),
                ]
            })
            .collect(),
        best: best(&split.best_classifier),
    });
    s.tables.push(Table {
        caption: format!(
            "{} · {} · confusion matrices (cluster = positive)",
            criterion.criterion, split_name
        ),
        header: ["Model", "TP", "FP", "TN", "FN"].map(String::from).to_vec(),
        rows: split
            .classification
            .iter()
            .map(|c| {
                let k = c.test.confusion;
                vec![
                    c.name.clone(),
                    k.tp.to_string(),
                    k.fp.to_string(),
                    k.tn.to_string(),
                    k.fn_.to_string(),
                ]
            })
            .collect(),
        best: String::new(),
    });

    // Figures.
    for r in &split.regression {
        let parity = ParityData {
            title: format!("{} · {} · {}", scale.symbol, split_name, r.name),
            x_label: format!("true {} (test set, dimensionless)", scale.symbol),
            y_label: format!("predicted {} (dimensionless)", scale.symbol),
            points: r.test_rows.iter().map(|t| (t.truth, t.predicted)).collect(),
            threshold: Some(scale.threshold),
            note: format!(
                "RMSE {} · MAE {} · R² {}",
                fmt(r.test.rmse, 4),
                fmt(r.test.mae, 4),
                fmt(r.test.r2, 3)
            ),
        };
        let files = save_figure(
            &parity,
            figures_dir,
            &format!("{stem}-parity-{}", slug(&r.model)),
        )?;
        s.figures.push(FigureEntry {
            caption: format!(
                "Parity plot, {}: true vs predicted on the test set, y = x dashed.",
                r.name
            ),
            files,
        });
    }
    if !split.classification.is_empty() {
        let roc = RocData {
            title: format!("{} · {}", criterion.criterion, split_name),
            curves: split
                .classification
                .iter()
                .map(|c| RocCurve {
                    model: c.name.clone(),
                    points: c.test.roc.iter().map(|p| (p.fpr, p.tpr)).collect(),
                    auc: c.test.auc,
                })
                .collect(),
        };
        let files = save_figure(&roc, figures_dir, &format!("{stem}-roc"))?;
        s.figures.push(FigureEntry {
            caption: "ROC curves of all classifiers on the test set; chance dashed.".into(),
            files,
        });
        let confusion = ConfusionData {
            title: format!(
                "{} · {} · confusion matrices (test set)",
                criterion.criterion, split_name
            ),
            tables: split
                .classification
                .iter()
                .map(|c| {
                    let k = c.test.confusion;
                    ConfusionTable {
                        model: c.name.clone(),
                        tp: k.tp,
                        fp: k.fp,
                        tn: k.tn,
                        fn_: k.fn_,
                    }
                })
                .collect(),
        };
        let files = save_figure(&confusion, figures_dir, &format!("{stem}-confusion"))?;
        s.figures.push(FigureEntry {
            caption: "Confusion matrices (rows: true state, columns: predicted).".into(),
            files,
        });
    }
    if let Some((map, full)) =
        rows.and_then(|rows| study_map(criterion, split, rows, phase_pi, &scale, predictor))
    {
        let files = save_figure(&map, figures_dir, &format!("{stem}-map"))?;
        let what = if full {
            "each regressor's prediction on the whole grid (the fitted models of the bundle)"
        } else {
            "each regressor's predictions at the test points of this split (grey: no test point; the bundle's \
             models give full-grid maps for the split they were trained on)"
        };
        s.figures.push(FigureEntry {
            caption: format!(
                "Phase diagram at θ = {phase_pi:.3}π: the simulated criterion and {what}."
            ),
            files,
        });
    } else if rows.is_some() {
        s.paragraphs.push(format!(
            "No phase map: the dataset has no (N, A) grid of at least 2 × 2 points at θ = {phase_pi:.3}π \
             (choose another --phase-pi)."
        ));
    }
    Ok(s)
}

/// Nodes per axis of the grid a map is drawn on when the dataset has no grid of its own (a
/// Latin hypercube: every run at its own N, A and θ).
const SCATTERED_GRID: (usize, usize) = (41, 31);

/// A regular grid over the (N, A) box of `rows`, `SCATTERED_GRID` nodes.
fn box_grid(rows: &[DatasetRow]) -> Option<(Vec<f64>, Vec<f64>)> {
    let range = |f: &dyn Fn(&DatasetRow) -> f64| {
        rows.iter()
            .map(f)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let (n0, n1) = range(&|r| r.n_particles);
    let (a0, a1) = range(&|r| r.amplitude_mm);
    if !(n1 > n0 && a1 > a0) {
        return None;
    }
    let axis = |lo: f64, hi: f64, k: usize| -> Vec<f64> {
        (0..k)
            .map(|i| lo + (hi - lo) * i as f64 / (k - 1) as f64)
            .collect()
    };
    Some((
        axis(n0, n1, SCATTERED_GRID.0),
        axis(a0, a1, SCATTERED_GRID.1),
    ))
}

/// Every criterion's boundary on one map per θ (0, ½ and 1 where the dataset spans them):
/// each criterion's best regressor of the interpolation split (lowest test RMSE) on a regular
/// grid, its iso-line at its own threshold. `None` with fewer than two criteria or no models.
fn boundaries_section(
    study: &StudyView,
    rows: &[DatasetRow],
    predictor: &dyn GridPredictor,
    figures_dir: &Path,
) -> Result<Option<Section>, ReportError> {
    let physical: Vec<&CriterionView> = study
        .criteria
        .iter()
        .filter(|c| granclust_criteria::find(&c.criterion).is_some())
        .collect();
    if physical.len() < 2 {
        return Ok(None);
    }
    let Some((n_values, a_values_mm)) = box_grid(rows) else {
        return Ok(None);
    };
    let (t0, t1) = rows
        .iter()
        .map(|r| r.phase_shift_pi)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let mut section = Section {
        heading: "Every criterion's boundary".into(),
        ..Default::default()
    };
    section.paragraphs.push(
        "Each criterion's boundary (its best regressor on the interpolation split, by test RMSE, \
         on a regular grid of the dataset's box; the line where it crosses that criterion's own \
         threshold) on one map per θ: where the lines part, the criteria disagree about the \
         state. Circles: the runs within ±0.125π of the map's θ."
            .into(),
    );
    for theta in [0.0, 0.5, 1.0] {
        if theta < t0 - 0.125 || theta > t1 + 0.125 {
            continue;
        }
        let points: Vec<[f64; 3]> = a_values_mm
            .iter()
            .flat_map(|&a| n_values.iter().map(move |&n| [n, a, theta]))
            .collect();
        let mut boundaries = Vec::new();
        for c in &physical {
            let Some(split) = c.splits.iter().find(|s| s.split == "interpolation") else {
                continue;
            };
            let best = split
                .regression
                .iter()
                .filter(|r| r.test.rmse.is_finite())
                .min_by(|a, b| a.test.rmse.total_cmp(&b.test.rmse));
            let (Some(best), Some(models)) = (
                best,
                predictor.predict(&c.criterion, "interpolation", &points),
            ) else {
                continue;
            };
            let Some((_, values)) = models
                .into_iter()
                .find(|(name, _)| *name == best.name || *name == best.model)
            else {
                continue;
            };
            let scale = criterion_scale(&c.criterion);
            let op = if scale.cluster_above { ">" } else { "<" };
            boundaries.push(Boundary {
                // The model's short id: the long names overflow the legend of six criteria.
                label: format!(
                    "{} ({} {op} {}) · {}",
                    c.criterion, scale.symbol, scale.threshold, best.model
                ),
                grid: values.chunks(n_values.len()).map(|r| r.to_vec()).collect(),
                threshold: scale.threshold,
            });
        }
        if boundaries.len() < 2 {
            continue;
        }
        let map = BoundaryMap {
            title: format!("every criterion's boundary at θ = {theta:.2}π"),
            n_values: n_values.clone(),
            a_values_mm: a_values_mm.clone(),
            boundaries,
            runs: rows
                .iter()
                .filter(|r| (r.phase_shift_pi - theta).abs() <= 0.125)
                .map(|r| (r.n_particles, r.amplitude_mm))
                .collect(),
        };
        let files = save_figure(&map, figures_dir, &format!("boundaries-theta-{theta:.2}"))?;
        section.figures.push(FigureEntry {
            caption: format!("Every criterion's boundary at θ = {theta:.2}π."),
            files,
        });
    }
    Ok((!section.figures.is_empty()).then_some(section))
}

/// The phase map of one split: the true grid from the dataset and, per regressor, the
/// predictor's full-grid values when it has them (flag `true`), else the test-row predictions
/// on the same grid (NaN where the node is not a test row at this θ).
fn study_map(
    criterion: &CriterionView,
    split: &SplitView,
    rows: &[DatasetRow],
    phase_pi: f64,
    scale: &MapCriterion,
    predictor: Option<&dyn GridPredictor>,
) -> Option<(MapData, bool)> {
    // A dataset without a grid at this θ (a Latin hypercube) is drawn on a regular grid of its
    // box, with no simulated value on it, when models can fill it.
    let truth = match phase_grid(rows, phase_pi, value_of(&criterion.criterion)) {
        Some(t) => t,
        None if predictor.is_some() => {
            let (n_values, a_values_mm) = box_grid(rows)?;
            crate::inputs::dataset::PhaseGrid {
                values: vec![vec![f64::NAN; n_values.len()]; a_values_mm.len()],
                n_values,
                a_values_mm,
            }
        }
        None => return None,
    };
    let tol = 1e-6;
    let points: Vec<[f64; 3]> = truth
        .a_values_mm
        .iter()
        .flat_map(|&a| truth.n_values.iter().map(move |&n| [n, a, phase_pi]))
        .collect();
    let full: Option<Vec<(String, Vec<Vec<f64>>)>> = predictor
        .and_then(|p| p.predict(&criterion.criterion, &split.split, &points))
        .filter(|models| !models.is_empty() && models.iter().all(|(_, v)| v.len() == points.len()))
        .map(|models| {
            models
                .into_iter()
                .map(|(name, v)| {
                    (
                        name,
                        v.chunks(truth.n_values.len()).map(|r| r.to_vec()).collect(),
                    )
                })
                .collect()
        });
    let is_full = full.is_some();
    let predicted_grids = full.unwrap_or_else(|| {
        split
            .regression
            .iter()
            .map(|r| {
                let mut sums =
                    vec![vec![(0.0, 0usize); truth.n_values.len()]; truth.a_values_mm.len()];
                for t in r
                    .test_rows
                    .iter()
                    .filter(|t| (t.x[2] - phase_pi).abs() < tol && t.predicted.is_finite())
                {
                    let i = truth
                        .n_values
                        .iter()
                        .position(|&n| (n - t.x[0]).abs() < tol);
                    let j = truth
                        .a_values_mm
                        .iter()
                        .position(|&a| (a - t.x[1]).abs() < tol);
                    if let (Some(i), Some(j)) = (i, j) {
                        sums[j][i].0 += t.predicted;
                        sums[j][i].1 += 1;
                    }
                }
                let grid = sums
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|&(s, c)| if c > 0 { s / c as f64 } else { f64::NAN })
                            .collect()
                    })
                    .collect();
                (r.name.clone(), grid)
            })
            .collect()
    });
    // Training edge: the largest trained value below the smallest tested value.
    let edge = |axis: usize, grid_values: &[f64]| -> Option<f64> {
        let tested = split
            .regression
            .first()?
            .test_rows
            .iter()
            .map(|t| t.x[axis])
            .fold(f64::INFINITY, f64::min);
        grid_values
            .iter()
            .copied()
            .filter(|&v| v < tested - tol)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
    };
    let training_edge = match split.split.as_str() {
        "extrapolation-n" => edge(0, &truth.n_values).map(TrainingEdge::MaxParticles),
        "extrapolation-a" => edge(1, &truth.a_values_mm).map(TrainingEdge::MaxAmplitudeMm),
        _ => None,
    };
    let map = MapData {
        title: format!(
            "{} at θ = {phase_pi:.2}π · {}",
            scale.symbol,
            split_title(&split.split)
        ),
        n_values: truth.n_values,
        a_values_mm: truth.a_values_mm,
        criterion: scale.clone(),
        true_grid: truth.values,
        predicted_grids,
        training_edge,
        references: if (phase_pi - 1.0).abs() < tol {
            PAPER_TRANSITIONS
                .iter()
                .map(|&(n, a)| (n, a, format!("paper: N ≈ {n}")))
                .collect()
        } else {
            Vec::new()
        },
    };
    Some((map, is_full))
}

/// The first N (increasing) whose value is a cluster under `scale`, among `(N, value)` pairs.
fn first_cluster(points: &[(f64, f64)], scale: &MapCriterion) -> Option<f64> {
    let mut sorted: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(_, v)| v.is_finite())
        .collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    sorted
        .into_iter()
        .find(|&(_, v)| {
            if scale.cluster_above {
                v > scale.threshold
            } else {
                v < scale.threshold
            }
        })
        .map(|(n, _)| n)
}

/// "Compared with the reference study": at θ = π and A = 2 and 5 mm, the first N with a
/// cluster under each criterion — from the simulated rows (one run per point, the grid's N) and
/// from every regressor of the interpolation split along N in steps of 10 beads — beside the
/// transitions the study states. `None` without a dataset or a criterion of KS or caging.
fn paper_section(
    study: &StudyView,
    rows: Option<&[DatasetRow]>,
    predictor: Option<&dyn GridPredictor>,
) -> Option<Section> {
    let rows = rows?;
    let physical: Vec<&CriterionView> = study
        .criteria
        .iter()
        .filter(|c| granclust_criteria::find(&c.criterion).is_some())
        .collect();
    if physical.is_empty() {
        return None;
    }
    let tol = 1e-6;
    let amplitudes = PAPER_TRANSITIONS.map(|(_, a)| a);
    let shown = |n: Option<f64>| n.map_or("none in the grid".to_string(), |n| format!("{n:.0}"));
    let mut table_rows = vec![vec![
        "the reference study".into(),
        "its stated transitions".into(),
        "≈ 3700".into(),
        "1834 (Φ = 2.7 %)".into(),
    ]];
    let mut agree = Vec::new();
    for c in &physical {
        let scale = criterion_scale(&c.criterion);
        let value = value_of(&c.criterion);
        // One run per point: the first row of each (N, A) at θ = π, in file order.
        let simulated = amplitudes.map(|a| {
            let mut seen: Vec<f64> = Vec::new();
            let mut points = Vec::new();
            for r in rows.iter().filter(|r| {
                (r.phase_shift_pi - 1.0).abs() < tol && (r.amplitude_mm - a).abs() < tol
            }) {
                if !seen.iter().any(|&n| (n - r.n_particles).abs() < tol) {
                    seen.push(r.n_particles);
                    points.push((r.n_particles, value(r)));
                }
            }
            first_cluster(&points, &scale)
        });
        if simulated
            .iter()
            .zip(PAPER_TRANSITIONS)
            .all(|(n, (paper, _))| n.is_some_and(|n| (n - paper).abs() <= 0.05 * paper))
        {
            agree.push(format!("{} ({})", c.criterion, scale.symbol));
        }
        table_rows.push(vec![
            format!("{} — {}", c.criterion, scale.symbol),
            "simulation (the grid's N, one run per point)".into(),
            shown(simulated[0]),
            shown(simulated[1]),
        ]);
        let Some(predictor) = predictor else { continue };
        let (lo, hi) = rows
            .iter()
            .map(|r| r.n_particles)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), n| {
                (a.min(n), b.max(n))
            });
        if !(lo.is_finite() && hi > lo) {
            continue;
        }
        let steps = ((hi - lo) / TRANSITION_N_STEP).floor() as usize;
        let line: Vec<f64> = (0..=steps)
            .map(|i| lo + i as f64 * TRANSITION_N_STEP)
            .collect();
        let points: Vec<[f64; 3]> = amplitudes
            .iter()
            .flat_map(|&a| line.iter().map(move |&n| [n, a, 1.0]))
            .collect();
        if let Some(models) = predictor.predict(&c.criterion, "interpolation", &points) {
            for (model, values) in models {
                let firsts: Vec<Option<f64>> = (0..amplitudes.len())
                    .map(|k| {
                        let pairs: Vec<(f64, f64)> = line
                            .iter()
                            .zip(&values[k * line.len()..(k + 1) * line.len()])
                            .map(|(&n, &v)| (n, v))
                            .collect();
                        first_cluster(&pairs, &scale)
                    })
                    .collect();
                table_rows.push(vec![
                    format!("{} — {}", c.criterion, scale.symbol),
                    format!("{model} (interpolation split, N in steps of {TRANSITION_N_STEP:.0})"),
                    shown(firsts[0]),
                    shown(firsts[1]),
                ]);
            }
        }
    }
    let mut section = Section {
        heading: "Compared with the reference study (θ = π)".into(),
        ..Default::default()
    };
    section.paragraphs.push(
        "The reference study states two transitions at θ = π: \"a transition from the homogeneous \
         to the cluster state for 3700 particles happens at A ≈ 2 mm. With A ≈ 5 mm, the same \
         transition occurs already at a fill fraction of 2.7 %\" (N = 1834). The table gives, for \
         each criterion, the first N with a cluster at A = 2 and 5 mm: in the simulated runs \
         (on the grid's N values) and in each model's prediction. The phase maps at θ = π mark \
         the two stated transitions with a cross."
            .into(),
    );
    let agrees = |id: &str| agree.iter().any(|a| a.split(' ').next() == Some(id));
    let mut verdict = if agree.is_empty() {
        "No criterion's simulated transitions fall within 5 % of both stated N.".to_string()
    } else {
        format!("Within 5 % of both stated N: {}.", agree.join(", "))
    };
    if agrees("ks_frame") && !agrees("ks") {
        verdict.push_str(
            " The stated transitions follow the frame-wise δmin (the minimum over every frame, \
             each frame's own profile), not the phase-averaged one (docs/physics.md, \"The two \
             KS estimators\").",
        );
    }
    section.paragraphs.push(verdict);
    section.tables.push(Table {
        caption: "First N with a cluster at θ = π".into(),
        header: ["criterion", "from", "A = 2 mm", "A = 5 mm"]
            .map(String::from)
            .to_vec(),
        rows: table_rows,
        best: String::new(),
    });
    Some(section)
}
