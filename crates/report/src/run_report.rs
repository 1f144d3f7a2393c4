//! `granclust report --run run.json`: the phase-resolved packing-fraction profile of one run.

use std::path::Path;

use crate::inputs::run::RunView;
use crate::study_report::FIGURES_DIR;
use crate::*;

/// Draws the run's profile figure into `out/figures/` and writes the report of the run.
pub fn write_run_report(
    run_json: &Path,
    out: &Path,
    commands: Vec<String>,
) -> Result<(Document, DocumentFiles), ReportError> {
    let run = RunView::read(run_json)?;
    let profile = ProfileData::new(
        format!("packing-fraction profile · {}", run.describe()),
        vec![],
        run.profile_values(),
    )?;
    let files = save_figure(&profile, &out.join(FIGURES_DIR), "profile")?;
    let values = |v: &[Option<f64>]| {
        v.iter()
            .map(|x| x.unwrap_or(f64::NAN))
            .collect::<Vec<f64>>()
    };
    let mut curves = Vec::new();
    if !run.delta.is_empty() {
        curves.push(PhaseCurve {
            y_label: "δ(ψ) = T − Dmax(ψ) (dimensionless)".into(),
            values: values(&run.delta),
            threshold: (0.0, "threshold: cluster below 0".into()),
        });
    }
    if !run.caged_fraction.is_empty() {
        curves.push(PhaseCurve {
            y_label: "caged fraction Ncaged(ψ)/N (dimensionless)".into(),
            values: values(&run.caged_fraction),
            threshold: (0.05, "threshold: cluster above 0.05".into()),
        });
    }
    let criteria_files = if curves.is_empty() {
        None
    } else {
        let fig = PhaseCurves {
            title: format!("criteria against phase · {}", run.describe()),
            curves,
        };
        Some(save_figure(
            &fig,
            &out.join(FIGURES_DIR),
            "criteria-vs-phase",
        )?)
    };
    let fmt = |v: f64, d: usize| {
        if v.is_finite() {
            format!("{v:.d$}")
        } else {
            "—".into()
        }
    };
    let frame_wise = run.frame_wise();
    let frame_row =
        |name: &str, value: Option<f64>, phase: Option<f64>, c: &granclust_criteria::Definition| {
            vec![
                name.to_string(),
                value.map_or("—".into(), |v| fmt(v, 5)),
                phase.map_or("—".into(), |p| fmt(p / std::f64::consts::PI, 3)),
                value.map_or("not recorded", |v| c.state(v)).into(),
            ]
        };
    let section = Section {
        heading: format!("Run {}", run.describe()),
        paragraphs: vec![format!(
            "Code version {}, δt = {} s, {} periods ({} transient), {} frames per period, wall time {} s, fill fraction Φ = {}.",
            run.version,
            fmt(run.dt, 10),
            run.config.periods,
            run.config.transient,
            run.config.frames_per_period,
            fmt(run.wall_seconds, 1),
            fmt(run.fill_fraction, 4)
        )],
        links: Vec::new(),
        commands,
        tables: vec![Table {
            caption: "Clustering criteria (SPEC §2)".into(),
            header: ["Criterion", "Value", "at phase ψ / π", "State"].map(String::from).to_vec(),
            rows: vec![
                vec!["δmin (KS)".into(), fmt(run.delta_min, 5), fmt(run.delta_min_phase / std::f64::consts::PI, 3), run.state_ks.clone()],
                vec!["φcaged (caging)".into(), fmt(run.phi_caged, 5), fmt(run.phi_caged_phase / std::f64::consts::PI, 3), run.state_caging.clone()],
                frame_row("δmin, frame-wise (ks_frame)", frame_wise.0, run.delta_min_frame_phase, &granclust_criteria::KS_FRAME),
                frame_row("φcaged, frame-wise (caging_frame)", frame_wise.1, run.phi_caged_frame_phase, &granclust_criteria::CAGING_FRAME),
                frame_row("immobile layers, dynamic caging (immobile)", run.immobile_layers, None, &granclust_criteria::IMMOBILE),
                frame_row("R, energy transport (transport)", run.transport_ratio, None, &granclust_criteria::TRANSPORT),
            ],
            best: String::new(),
        }],
        figures: vec![FigureEntry {
            caption: "Phase-averaged packing fraction across the gap at chosen phases (left) and against phase (right).".into(),
            files,
        }],
    };
    let mut section = section;
    if let Some(d) = &run.dynamics {
        section.tables.push(Table {
            caption: "Dynamic observables (docs/physics.md, \"Dynamic observables and criteria\")"
                .into(),
            header: ["Observable", "Value"].map(String::from).to_vec(),
            rows: vec![
                vec![
                    "T centre / T pistons".into(),
                    d.temperature_ratio.map_or("—".into(), |v| fmt(v, 3)),
                ],
                vec![
                    "collisions per bead per second".into(),
                    d.collision_rate_mean.map_or("—".into(), |v| fmt(v, 1)),
                ],
                vec![
                    "kurtosis of vx over the gap (Maxwellian: 3)".into(),
                    d.kurtosis_x_gap.map_or("—".into(), |v| fmt(v, 2)),
                ],
                vec![
                    "mean displacement over one period (d)".into(),
                    d.displacement_mean.map_or("—".into(), |v| fmt(v, 2)),
                ],
            ],
            best: String::new(),
        });
    }
    if let Some(files) = criteria_files {
        section.figures.push(FigureEntry {
            caption: "The criteria against phase: δ(ψ) (KS) and the caged fraction, with their thresholds dashed.".into(),
            files,
        });
    }
    if let Some(fig) = period_series(&run) {
        let files = save_figure(&fig, &out.join(FIGURES_DIR), "criteria-per-period")?;
        section.figures.push(FigureEntry {
            caption: "The criteria period by period: each analysed period's own extreme (δmin of its frames; the largest caged fraction of its Voronoi frames) as dots, and the phase-averaged δmin and φcaged of the first 10, 20, … analysed periods as the black line: whether the state is stationary over the window, and when the estimate settles. A run with stop = \"decided\" also shows its transient periods' own δmin (grey) and where its transient test ended the transient (grey line).".into(),
            files,
        });
    }
    let doc = Document {
        title: "granclust run report".into(),
        sections: vec![section],
    };
    let files = doc.write(out)?;
    Ok((doc, files))
}

/// The run's criteria per analysed period ([`crate::period_series::PeriodSeries`]); `None` for a
/// record without a per-period series.
fn period_series(run: &RunView) -> Option<crate::period_series::PeriodSeries> {
    use crate::period_series::{PeriodPanel, PeriodSeries};
    if run.series.is_empty() {
        return None;
    }
    // A decided run's analysis starts where its transient test ended the transient.
    let transient = run
        .stop_decision
        .as_ref()
        .and_then(|d| d.transient.as_ref());
    let start = transient.map_or(run.config.transient, |t| t.periods) as f64;
    let per = |f: &dyn Fn(&crate::inputs::run::PeriodView) -> Option<f64>| -> Vec<(f64, f64)> {
        run.series
            .iter()
            .enumerate()
            .filter_map(|(k, s)| Some((start + s.period.unwrap_or(k) as f64, f(s)?)))
            .collect()
    };
    // The prefixes, then the whole window (the record's own estimate) as the line's last point.
    let analysed =
        run.stopped_after
            .unwrap_or(run.config.periods.saturating_sub(run.config.transient)) as f64;
    let cumulative = |f: &dyn Fn(&crate::inputs::run::PrefixView) -> Option<f64>,
                      whole: f64|
     -> Vec<(f64, f64)> {
        let mut line: Vec<(f64, f64)> = run
            .prefixes
            .iter()
            .filter_map(|p| Some((start + p.periods as f64, f(p)?)))
            .collect();
        if !line.is_empty()
            && whole.is_finite()
            && line.last().is_some_and(|l| l.0 < start + analysed)
        {
            line.push((start + analysed, whole));
        }
        line
    };
    let panels = vec![
        PeriodPanel {
            y_label: "δmin (dimensionless)".into(),
            per_period: per(&|s| s.delta_min),
            transient: transient.map_or_else(Vec::new, |t| {
                t.delta_min
                    .iter()
                    .enumerate()
                    .filter_map(|(k, d)| Some((k as f64, (*d)?)))
                    .collect()
            }),
            cumulative: cumulative(&|p| p.delta_min, run.delta_min),
            threshold: (0.0, "cluster below 0".into()),
        },
        PeriodPanel {
            y_label: "caged fraction (dimensionless)".into(),
            per_period: per(&|s| s.caged_max),
            transient: Vec::new(),
            cumulative: cumulative(&|p| p.phi_caged, run.phi_caged),
            threshold: (0.05, "cluster above 0.05".into()),
        },
    ];
    Some(PeriodSeries {
        title: format!("criteria per period · {}", run.describe()),
        panels,
        analysis_start: transient.map(|_| start),
    })
}
