//! The data of `explorer.html` and the report's answer, from a model bundle: every value is
//! what `granclust predict` prints at that point (the bundle's best regressor and classifier of
//! each criterion, through the same `Predictor::answer`).

use std::path::Path;

use granclust_ml::bundle::{Answer, Bundle};
use granclust_report::{
    ExplorerCriterion, ExplorerData, ExplorerModel, ExplorerRun, criterion_scale,
};

/// θ/π nodes of the page: 0, 1/32, …, 1 (33 values).
const THETA_NODES: usize = 33;
/// A nodes (mm): 2.0 to 5.0 in steps of 0.125 (the dataset's 7 values among them).
const A_NODES: usize = 25;

/// N nodes: the dataset grid's 11 values `floor(1834 + i·380.9)` and the rounded midpoints.
fn n_nodes() -> Vec<f64> {
    (0..21)
        .map(|k| (1834.0 + k as f64 * 380.9 / 2.0 + 1e-9).floor())
        .collect()
}

/// The page's data: the bundle's predictions on the nodes, and the dataset's runs.
pub fn explorer_data(bundle: &Bundle, dataset: Option<&Path>) -> anyhow::Result<ExplorerData> {
    let n = n_nodes();
    let a: Vec<f64> = (0..A_NODES).map(|j| 2.0 + 0.125 * j as f64).collect();
    let theta: Vec<f64> = (0..THETA_NODES)
        .map(|k| k as f64 / (THETA_NODES - 1) as f64)
        .collect();
    let mut points = Vec::with_capacity(n.len() * a.len() * theta.len());
    for &t in &theta {
        for &aj in &a {
            for &ni in &n {
                points.push([ni, aj, t]);
            }
        }
    }
    let predictor = bundle
        .predictor(None)
        .map_err(|e| anyhow::anyhow!("explorer: {e}"))?;
    let answers: Vec<Answer> = predictor
        .answer(&points)
        .map_err(|e| anyhow::anyhow!("explorer: {e}"))?;
    let mut criteria = Vec::new();
    for (k, entry) in bundle.manifest.criteria.iter().enumerate() {
        let id = entry.criterion.id();
        let scale = criterion_scale(id);
        let name = |list: &[granclust_ml::bundle::ModelEntry], m: &str| {
            list.iter()
                .find(|e| e.id == m)
                .map_or(m.to_string(), |e| e.name.clone())
        };
        let pick = |f: &dyn Fn(&granclust_ml::bundle::CriterionAnswer) -> f64| -> Vec<f64> {
            answers.iter().map(|ans| f(&ans.criteria[k])).collect()
        };
        criteria.push(ExplorerCriterion {
            id: id.into(),
            symbol: scale.symbol.clone(),
            threshold: scale.threshold,
            cluster_above: scale.cluster_above,
            domain: entry.domain,
            models: vec![
                ExplorerModel {
                    id: entry.best_regressor.clone(),
                    name: name(&entry.regressors, &entry.best_regressor),
                    kind: "regressor".into(),
                    values: pick(&|c| c.predicted),
                },
                ExplorerModel {
                    id: entry.best_classifier.clone(),
                    name: name(&entry.classifiers, &entry.best_classifier),
                    kind: "classifier".into(),
                    values: pick(&|c| c.p_cluster),
                },
            ],
        });
    }
    let runs = match dataset.map(granclust_dataset::protocol::read_dataset) {
        Some(Ok(rows)) => rows
            .iter()
            .map(|r| ExplorerRun {
                x: [r.n_particles as f64, r.amplitude_mm, r.phase_shift_pi],
                values: criteria
                    .iter()
                    .map(|c| {
                        granclust_criteria::find(&c.id)
                            .and_then(|d| r.value(d.column))
                            .unwrap_or(f64::NAN)
                    })
                    .collect(),
            })
            .collect(),
        _ => Vec::new(),
    };
    let d = &bundle.manifest.dataset;
    Ok(ExplorerData {
        title: format!(
            "granclust phase-diagram explorer{}",
            rods_title(d.aspect_ratio)
        ),
        source: format!(
            "Predictions of the model bundle {} (trained on {}, {} rows), granclust {}; the \
             values under the pointer are those `granclust predict` prints at the node.{}",
            bundle.dir.display(),
            d.path,
            d.rows,
            granclust_dataset::run::VERSION,
            rods_source(d.aspect_ratio)
        ),
        n,
        a,
        theta,
        fill: granclust_cell::VIPGRAN_FILL_INPUTS,
        criteria,
        runs,
    })
}

/// Where each criterion's boundary lies at the last θ node (θ = π), in words: the N at which
/// the best regressor crosses the threshold at A = 2, 3, 4 and 5 mm (linear between nodes).
pub fn answer(data: &ExplorerData) -> Vec<String> {
    let (nn, na) = (data.n.len(), data.a.len());
    let it = data.theta.len() - 1;
    let mut out = Vec::new();
    for c in &data.criteria {
        let Some(reg) = c.models.iter().find(|m| m.kind == "regressor") else {
            continue;
        };
        let cluster = |v: f64| {
            if c.cluster_above {
                v > c.threshold
            } else {
                v < c.threshold
            }
        };
        let mut parts = Vec::new();
        for target in [2.0, 3.0, 4.0, 5.0] {
            let Some(j) = data.a.iter().position(|&a| (a - target).abs() < 1e-9) else {
                continue;
            };
            let v = |i: usize| reg.values[(it * na + j) * nn + i];
            let crossing = (0..nn - 1).find(|&i| cluster(v(i)) != cluster(v(i + 1)));
            parts.push(match crossing {
                Some(i) => {
                    let f = (c.threshold - v(i)) / (v(i + 1) - v(i));
                    let n = data.n[i] + f * (data.n[i + 1] - data.n[i]);
                    let side = if cluster(v(i + 1)) {
                        "cluster above"
                    } else {
                        "gas above"
                    };
                    format!("N ≈ {n:.0} at A = {target} mm ({side})")
                }
                None if cluster(v(0)) => format!("cluster at every N at A = {target} mm"),
                None => format!("gas at every N at A = {target} mm"),
            });
        }
        out.push(format!(
            "{} ({}, {} = {} is the boundary): at θ = {}π the boundary lies at {}.",
            c.id,
            reg.name,
            c.symbol,
            c.threshold,
            data.theta[it],
            parts.join("; ")
        ));
    }
    out
}

/// The page's data for an explore folder: the surrogate of each explored criterion on nodes
/// over the explored box (21 N × 25 A, and up to 33 θ when θ is searched), its mean as the
/// "regressor" and its P(cluster) as the "classifier", and the folder's runs.
pub fn explore_data(dir: &Path) -> anyhow::Result<ExplorerData> {
    use granclust_dataset::explore::{self, Explore};
    let ex = Explore::from_file(&dir.join(explore::SPEC_FILE))
        .map_err(|e| anyhow::anyhow!("explorer: {e}"))?;
    let (surrogates, obs) =
        explore::final_surrogates(dir, &ex).map_err(|e| anyhow::anyhow!("explorer: {e}"))?;
    let nodes = |k: usize, count: usize, integer: bool| -> Vec<f64> {
        let a = &ex.domain.axes[k];
        if !a.is_free() {
            return vec![a.lo];
        }
        let mut v: Vec<f64> = (0..count)
            .map(|i| a.lo + (a.hi - a.lo) * i as f64 / (count - 1) as f64)
            .map(|x| if integer { x.round() } else { x })
            .collect();
        v.dedup();
        v
    };
    let (n, a, theta) = (
        nodes(0, 21, true),
        nodes(1, A_NODES, false),
        nodes(2, THETA_NODES, false),
    );
    // The page has axes N, A, θ: with an ℓ axis it shows the middle of its range.
    let aspect_ratio_node = ex.domain.axes.get(3).map(|a| 0.5 * (a.lo + a.hi));
    let mut points = Vec::with_capacity(n.len() * a.len() * theta.len());
    for &t in &theta {
        for &aj in &a {
            for &ni in &n {
                points.push([ni, aj, t].into_iter().chain(aspect_ratio_node).collect());
            }
        }
    }
    let preds = explore::predict_at(&ex, &surrogates, &points);
    let bounds = |k: usize| [ex.domain.axes[k].lo, ex.domain.axes[k].hi];
    let criteria = surrogates
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let id = s.criterion.name();
            let scale = criterion_scale(id);
            let mean = preds.iter().map(|p| p[k].mean).collect();
            let p_cluster = preds
                .iter()
                .map(|p| {
                    let p = &p[k];
                    if p.state == "cluster" {
                        1.0 - p.p_wrong
                    } else {
                        p.p_wrong
                    }
                })
                .collect();
            ExplorerCriterion {
                id: id.into(),
                symbol: scale.symbol.clone(),
                threshold: scale.threshold,
                cluster_above: scale.cluster_above,
                domain: [bounds(0), bounds(1), bounds(2)],
                models: vec![
                    ExplorerModel {
                        id: "gp_mean".into(),
                        name: "Gaussian process, posterior mean".into(),
                        kind: "regressor".into(),
                        values: mean,
                    },
                    ExplorerModel {
                        id: "gp_p_cluster".into(),
                        name: "Gaussian process, P(cluster)".into(),
                        kind: "classifier".into(),
                        values: p_cluster,
                    },
                ],
            }
        })
        .collect::<Vec<_>>();
    let runs = obs
        .iter()
        .map(|o| ExplorerRun {
            x: [o.point[0], o.point[1], o.point[2]],
            values: surrogates.iter().map(|s| o.value(s.criterion)).collect(),
        })
        .collect();
    Ok(ExplorerData {
        title: format!(
            "granclust explored phase diagram{}",
            rods_title(aspect_ratio_node.or(ex.spec.physics.shape.aspect_ratio()))
        ),
        source: format!(
            "The surrogates of the explore folder {} after {} runs, granclust {}: the posterior \
             mean of each criterion and P(cluster) under it.{}",
            dir.display(),
            obs.len(),
            granclust_dataset::run::VERSION,
            rods_source(aspect_ratio_node.or(ex.spec.physics.shape.aspect_ratio()))
        ),
        n,
        a,
        theta,
        fill: granclust_cell::VIPGRAN_FILL_INPUTS,
        criteria,
        runs,
    })
}

/// The title's suffix for rods (empty for beads).
fn rods_title(aspect_ratio: Option<f64>) -> String {
    aspect_ratio.map_or(String::new(), |l| format!(": rods of ℓ = {l}"))
}

/// What N means for rods, in the page's source line (empty for beads).
fn rods_source(aspect_ratio: Option<f64>) -> String {
    aspect_ratio.map_or(String::new(), |l| {
        format!(
            " The particles are spherocylinders of aspect ratio ℓ = {l}; N counts the beads whose fill \
             fraction the rods take (N = 3738 is 534 rods of ℓ = 5), and the criteria are the rods' \
             (docs/physics.md §6)."
        )
    })
}
