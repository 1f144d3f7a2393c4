//! The adapter of `granclust report --explore DIR --curve FILE`: the explore folder's final
//! map on a grid of its free axes, its rounds and check points, and the learning curves,
//! as the plain data of `granclust_report::ExploreReportInput`.

use std::path::{Path, PathBuf};

use granclust_dataset::explore::{self, Explore};
use granclust_dataset::plan::Plan;
use granclust_dataset::store;
use granclust_explore::acquire::Criterion;
use granclust_explore::oracle::Curve;
use granclust_report::{
    CurveSeries, ExploreMap, ExplorePanel, ExploreReportInput, LearningCurve, MapCheck, MapRun,
    Table,
};

use crate::error::bad_input;
use crate::sweep::sweep_error;

/// Grid nodes of the map along each axis.
const MAP_NODES: usize = 61;

fn axis_label(name: &str) -> String {
    match name {
        "n_particles" => "number of beads N".into(),
        "amplitude_mm" => "amplitude A (mm)".into(),
        "phase_shift_pi" => "phase shift θ/π".into(),
        "aspect_ratio" => "rod aspect ratio ℓ".into(),
        other => other.into(),
    }
}

fn criterion_title(c: Criterion) -> String {
    c.definition().title()
}

/// Builds the report's input from an explore folder and learning-curve files.
pub fn input(
    dir: Option<&Path>,
    curves: &[PathBuf],
    reference: Option<&Path>,
    phase_pi: f64,
    commands: Vec<String>,
) -> anyhow::Result<ExploreReportInput> {
    let mut input = ExploreReportInput {
        commands,
        ..ExploreReportInput::default()
    };
    if let Some(dir) = dir {
        map_input(dir, phase_pi, &mut input)?;
        if let Some(reference) = reference {
            reference_input(dir, reference, &mut input)?;
        }
    }
    if !curves.is_empty() {
        curve_input(curves, &mut input)?;
    }
    Ok(input)
}

fn map_input(dir: &Path, phase_pi: f64, input: &mut ExploreReportInput) -> anyhow::Result<()> {
    let spec_path = dir.join(explore::SPEC_FILE);
    if !spec_path.is_file() {
        return Err(bad_input(format!(
            "{}: no {} there; give a folder written by `granclust explore --spec … --dir DIR`",
            dir.display(),
            explore::SPEC_FILE
        )));
    }
    let ex = Explore::from_file(&spec_path).map_err(sweep_error)?;
    let free = ex.domain.free();
    if free.len() < 2 {
        return Err(bad_input(format!(
            "{}: a map needs two searched axes; this exploration searches {}",
            dir.display(),
            free.len()
        )));
    }
    let (kx, ky) = (free[0], free[1]);
    let (surrogates, obs) = explore::final_surrogates(dir, &ex).map_err(sweep_error)?;
    let axis = |k: usize| {
        let a = &ex.domain.axes[k];
        (0..MAP_NODES)
            .map(|i| a.lo + (a.hi - a.lo) * i as f64 / (MAP_NODES - 1) as f64)
            .collect::<Vec<f64>>()
    };
    let (xs, ys) = (axis(kx), axis(ky));
    // An axis off the map: θ at --phase-pi, ℓ at the middle of its range.
    let fixed = |k: usize| {
        let a = &ex.domain.axes[k];
        if !a.is_free() {
            a.lo
        } else if k == 2 {
            phase_pi.clamp(a.lo, a.hi)
        } else {
            0.5 * (a.lo + a.hi)
        }
    };
    let dims = ex.domain.axes.len();
    let mut points = Vec::new();
    for &y in &ys {
        for &x in &xs {
            let mut p: Vec<f64> = (0..dims).map(fixed).collect();
            p[kx] = x;
            p[ky] = y;
            points.push(p);
        }
    }
    let preds = explore::predict_at(&ex, &surrogates, &points);
    let panels = surrogates
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let grid = |f: &dyn Fn(&explore::Prediction) -> f64| {
                (0..ys.len())
                    .map(|iy| {
                        (0..xs.len())
                            .map(|ix| f(&preds[iy * xs.len() + ix][k]))
                            .collect()
                    })
                    .collect()
            };
            ExplorePanel {
                title: criterion_title(s.criterion),
                mean: grid(&|p| p.mean),
                p_wrong: grid(&|p| p.p_wrong),
                threshold: s.criterion.threshold(),
                cluster_above: s.criterion.cluster_above(),
                beside: None,
            }
        })
        .collect();
    let rounds = explore::read_rounds(dir).map_err(sweep_error)?;
    let plan = Plan::read(dir).map_err(sweep_error)?;
    let round_of = |index: usize| {
        rounds
            .iter()
            .find(|r| r.indices.contains(&index))
            .map_or(0, |r| r.round)
    };
    let mut core_seconds = 0.0;
    let mut map_runs = Vec::new();
    for p in &plan.points {
        if let Some(file) = store::read_point(dir, p).map_err(sweep_error)? {
            core_seconds += file.record["wall_seconds"].as_f64().unwrap_or(0.0)
                * file.record["threads"].as_f64().unwrap_or(1.0);
            let v = [
                p.config.n_particles as f64,
                p.config.amplitude_mm,
                p.config.phase_shift_pi,
                p.config.shape.aspect_ratio().unwrap_or(1.0),
            ];
            map_runs.push(MapRun {
                at: (v[kx], v[ky]),
                round: round_of(p.index),
            });
        }
    }
    let mut checks = Vec::new();
    let mut check_rows = Vec::new();
    if dir
        .join(explore::CHECK_DIR)
        .join(explore::CHECK_PREDICTIONS)
        .is_file()
    {
        let (done, planned) = explore::check_result(dir).map_err(sweep_error)?;
        for c in &done {
            checks.push(MapCheck {
                at: (c.point[kx], c.point[ky]),
                agrees: c
                    .criteria
                    .iter()
                    .map(|k| Some(k.predicted == k.simulated))
                    .collect(),
            });
            let mut row = vec![
                format!("{}", c.point[0]),
                format!("{:.3}", c.point[1]),
                format!("{}", c.point[2]),
            ];
            row.extend(c.point.get(3).map(|l| format!("{l:.3}")));
            for k in &c.criteria {
                row.push(format!(
                    "{} / {} ({:.4} vs {:.4}, P(wrong) {:.3})",
                    k.predicted, k.simulated, k.predicted_value, k.simulated_value, k.p_wrong
                ));
            }
            check_rows.push(row);
        }
        let mut header: Vec<String> = granclust_cell::AXIS_LABELS.map(String::from).to_vec();
        if dims > 3 {
            header.push("ℓ".into());
        }
        header.extend(
            ex.criteria
                .iter()
                .map(|c| format!("{}: map / simulated (values)", c.name())),
        );
        input.checks = Some(Table {
            caption: format!(
                "Check points: {} of {planned} run, drawn uniformly in the box after the exploration and never shown to it",
                done.len()
            ),
            header,
            rows: check_rows,
            best: String::new(),
        });
    }
    let mut round_rows = Vec::new();
    for r in &rounds {
        let mut row = vec![
            r.round.to_string(),
            r.indices.len().to_string(),
            r.runs_before.to_string(),
            r.proposal
                .as_ref()
                .map_or("—".into(), |p| format!("{:.4}", p.uncertain_share)),
        ];
        row.push(r.proposal.as_ref().map_or("—".into(), |p| {
            p.fits
                .iter()
                .map(|f| {
                    format!(
                        "{}: ℓ = [{}], σn = {:.4}",
                        f.criterion.name(),
                        f.length_scales
                            .iter()
                            .map(|l| format!("{l:.3}"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        f.noise_sd
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        }));
        row.push(r.stopped.clone().unwrap_or_default());
        round_rows.push(row);
    }
    input.rounds = Some(Table {
        caption: "Rounds: runs proposed, runs finished before, the share of the box uncertain before the round, the fit it came from (length-scales in axis units)".into(),
        header: ["round", "runs", "runs before", "uncertain share", "fit", "stopped"]
            .map(String::from)
            .to_vec(),
        rows: round_rows,
        best: String::new(),
    });
    let fixed_note = (0..dims)
        .filter(|k| !free.contains(k) || (*k != kx && *k != ky))
        .map(|k| format!("{} = {}", ex.domain.axes[k].name, fixed(k)))
        .collect::<Vec<_>>()
        .join(", ");
    input.map_notes = vec![format!(
        "Exploration {:?} ({}): {} finished runs in {} rounds, {:.0} core-seconds of simulation ({:.1} core-minutes); \
         the map is the last fit's GP conditioned on every run, at {fixed_note}; frequency {} Hz, gravity {:?} m/s².",
        ex.spec.name,
        dir.display(),
        obs.len(),
        rounds.iter().filter(|r| !r.indices.is_empty()).count(),
        core_seconds,
        core_seconds / 60.0,
        ex.spec.physics.frequency_hz,
        ex.spec.physics.gravity
    )];
    let rods = match ex.domain.axes.get(3) {
        Some(a) if a.is_free() => Some(format!(
            "ℓ = {} … {} (searched; the map at ℓ = {})",
            a.lo,
            a.hi,
            0.5 * (a.lo + a.hi)
        )),
        Some(a) => Some(format!("ℓ = {}", a.lo)),
        None => ex
            .spec
            .physics
            .shape
            .aspect_ratio()
            .map(|l| format!("ℓ = {l}")),
    };
    if let Some(l) = rods {
        input.map_notes.push(format!(
            "Particles: rods (spherocylinders) of aspect ratio {l}; N counts the beads whose fill fraction \
             the rods take, and the criteria are the rods' own (KS of their packing profile, caging on \
             set-Voronoi cells: docs/physics.md §6)."
        ));
    }
    input.map = Some(ExploreMap {
        title: format!(
            "explored map · {} · {} runs · {fixed_note}",
            ex.spec.name,
            obs.len()
        ),
        x_label: axis_label(&ex.domain.axes[kx].name),
        y_label: axis_label(&ex.domain.axes[ky].name),
        // Counts (N) as integers, as the study's maps print them.
        integer_axes: (ex.domain.axes[kx].integer, ex.domain.axes[ky].integer),
        xs,
        ys,
        panels,
        runs: map_runs,
        checks,
        uncertain_p: ex.spec.explore.uncertain_p,
    });
    Ok(())
}

/// The reference dataset's runs inside the explored box (its fixed axes within 1e-9),
/// each set against the explored map's predicted state there.
fn reference_input(
    dir: &Path,
    reference: &Path,
    input: &mut ExploreReportInput,
) -> anyhow::Result<()> {
    let ex = Explore::from_file(&dir.join(explore::SPEC_FILE)).map_err(sweep_error)?;
    if ex.domain.axes.len() > 3 {
        return Err(bad_input(format!(
            "--dataset {} beside an exploration with an ℓ axis: not supported (a reference dataset has N, A, θ); \
             leave --dataset out",
            reference.display()
        )));
    }
    let rows = granclust_dataset::protocol::read_dataset(reference).map_err(|e| {
        bad_input(format!(
            "{e}; give a CSV written by `granclust sweep collect`"
        ))
    })?;
    let inside = |p: &[f64; 3]| {
        ex.domain
            .axes
            .iter()
            .zip(p)
            .all(|(a, &v)| v >= a.lo - 1e-9 && v <= a.hi + 1e-9)
    };
    let pts: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| [r.n_particles as f64, r.amplitude_mm, r.phase_shift_pi])
        .filter(|p| inside(p))
        .collect();
    let kept: Vec<&granclust_dataset::collect::DatasetRow> = rows
        .iter()
        .filter(|r| inside(&[r.n_particles as f64, r.amplitude_mm, r.phase_shift_pi]))
        .collect();
    if kept.is_empty() {
        return Err(bad_input(format!(
            "{}: none of its runs lies in the explored box; give a dataset that overlaps it",
            reference.display()
        )));
    }
    let (surrogates, _) = explore::final_surrogates(dir, &ex).map_err(sweep_error)?;
    let points: Vec<Vec<f64>> = pts.iter().map(|p| p.to_vec()).collect();
    let preds = explore::predict_at(&ex, &surrogates, &points);
    let mut same = vec![0usize; ex.criteria.len()];
    let mut table_rows = Vec::new();
    for (r, pred) in kept.iter().zip(&preds) {
        let mut row = vec![
            r.n_particles.to_string(),
            format!("{}", r.amplitude_mm),
            format!("{}", r.phase_shift_pi),
        ];
        for (k, p) in pred.iter().enumerate() {
            let value = r.value(p.criterion.column());
            let state = value.map_or("not measured", |v| p.criterion.definition().state(v));
            if state == p.state {
                same[k] += 1;
            }
            row.push(format!(
                "{} ({:.4}) / {} ({:.4}, P(wrong) {:.3})",
                state,
                value.unwrap_or(f64::NAN),
                p.state,
                p.mean,
                p.p_wrong
            ));
        }
        table_rows.push(row);
    }
    let mut header: Vec<String> = granclust_cell::AXIS_LABELS.map(String::from).to_vec();
    header.extend(
        ex.criteria
            .iter()
            .map(|c| format!("{}: reference run / explored map", c.name())),
    );
    let summary = ex
        .criteria
        .iter()
        .zip(&same)
        .map(|(c, s)| format!("{}: {s} of {}", c.name(), kept.len()))
        .collect::<Vec<_>>()
        .join(", ");
    input.map_notes.push(format!(
        "Reference {}: {} of its runs lie in the explored box; the explored map gives their state the same as the reference run at {summary}.",
        reference.display(),
        kept.len()
    ));
    // The reference's own boundary beside the map's, where its runs in the box fill a grid of the
    // map's two axes (replicas averaged).
    let free = ex.domain.free();
    let (kx, ky) = (free[0], free[1]);
    let coord = |r: &granclust_dataset::collect::DatasetRow, k: usize| {
        [r.n_particles as f64, r.amplitude_mm, r.phase_shift_pi][k]
    };
    let nodes = |k: usize| {
        let mut v: Vec<f64> = kept.iter().map(|r| coord(r, k)).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (rx, ry) = (nodes(kx), nodes(ky));
    let mut beside_notes = Vec::new();
    if let Some(map) = input.map.as_mut()
        && rx.len() >= 2
        && ry.len() >= 2
    {
        for (panel, s) in map.panels.iter_mut().zip(&surrogates) {
            let column = s.criterion.column();
            let mut sum = vec![vec![(0.0, 0usize); rx.len()]; ry.len()];
            for r in &kept {
                if let Some(v) = r.value(column) {
                    let ix = rx.iter().position(|&x| x == coord(r, kx)).unwrap_or(0);
                    let iy = ry.iter().position(|&y| y == coord(r, ky)).unwrap_or(0);
                    sum[iy][ix].0 += v;
                    sum[iy][ix].1 += 1;
                }
            }
            if sum.iter().flatten().any(|&(_, n)| n == 0) {
                beside_notes.push(format!(
                    "{}: its runs do not fill a grid, no boundary drawn",
                    s.criterion.name()
                ));
                continue;
            }
            panel.beside = Some(granclust_report::Beside {
                label: format!("the reference {}", reference.display()),
                xs: rx.clone(),
                ys: ry.clone(),
                values: sum
                    .iter()
                    .map(|row| row.iter().map(|&(v, n)| v / n as f64).collect())
                    .collect(),
            });
        }
        input.map_notes.push(format!(
            "The solid green line is the reference's own boundary: its measured values on its {} × {} grid of \
             the map's axes (replicas averaged), linear between nodes{}.",
            rx.len(),
            ry.len(),
            if beside_notes.is_empty() {
                String::new()
            } else {
                format!(" ({})", beside_notes.join("; "))
            }
        ));
    }
    input.reference = Some(Table {
        caption: format!(
            "The reference dataset's runs in the explored box ({}) against the explored map: {summary} agree",
            reference.display()
        ),
        header,
        rows: table_rows,
        best: String::new(),
    });
    Ok(())
}

fn curve_input(paths: &[PathBuf], input: &mut ExploreReportInput) -> anyhow::Result<()> {
    let mut panels = Vec::new();
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad_input(format!("cannot read curve {}: {e}", path.display())))?;
        let curve: Curve = serde_json::from_str(&text).map_err(|e| {
            bad_input(format!(
                "{}: not a learning curve ({e}); write one with `granclust explore --oracle … --out FILE`",
                path.display()
            ))
        })?;
        let value: serde_json::Value = serde_json::from_str(&text)?;
        notes.push(format!(
            "{}: oracle {}, {} points, round 0 = {} runs then {} per round, {} seeds, wall time {:.1} s.",
            path.display(),
            value["oracle"].as_str().unwrap_or("?"),
            curve.points,
            curve.initial,
            curve.batch,
            curve.seeds.len(),
            value["wall_seconds"].as_f64().unwrap_or(f64::NAN)
        ));
        for c in &curve.criteria {
            let n = c.name();
            let series = |name: &str,
                          pick: &dyn Fn(
                &granclust_explore::oracle::CurveRow,
            ) -> (f64, f64, f64)| CurveSeries {
                name: name.into(),
                points: curve.rows.iter().map(pick).collect(),
            };
            panels.push((
                format!(
                    "{} · {}",
                    criterion_title(*c),
                    if curve.criteria.len() == 1 {
                        "mapped alone"
                    } else {
                        "both criteria mapped from shared runs"
                    }
                ),
                vec![
                    series("adaptive (straddle)", &|r| {
                        (r.runs as f64, r.explore[n].mean, r.explore[n].sd)
                    }),
                    series("random", &|r| {
                        (r.runs as f64, r.random[n].mean, r.random[n].sd)
                    }),
                    series("regular sub-grid", &|r| {
                        (r.subgrid_runs as f64, r.subgrid[n].mean, 0.0)
                    }),
                ],
            ));
            for r in &curve.rows {
                rows.push(vec![
                    n.to_string(),
                    curve.criteria.len().to_string(),
                    r.runs.to_string(),
                    format!("{:.4} ± {:.4}", r.explore[n].mean, r.explore[n].sd),
                    format!("{:.4} ± {:.4}", r.random[n].mean, r.random[n].sd),
                    format!("{:.4} ({} runs)", r.subgrid[n].mean, r.subgrid_runs),
                ]);
            }
        }
    }
    input.curve = Some(LearningCurve {
        title: "accuracy of the predicted state on the oracle points not yet run (mean ± SD over the seeds)".into(),
        panels,
    });
    input.curve_table = Some(Table {
        caption: "Learning curves".into(),
        header: [
            "criterion",
            "criteria explored",
            "runs",
            "adaptive",
            "random",
            "sub-grid",
        ]
        .map(String::from)
        .to_vec(),
        rows,
        best: String::new(),
    });
    input.curve_notes = notes;
    Ok(())
}
