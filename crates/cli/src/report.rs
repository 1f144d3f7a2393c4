//! `granclust report`: draws the figures and the report of a study (`--results DIR`), of one
//! run (`--run run.json`) or a snapshot of one frame of a dump (`--dump FILE --frame K`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use granclust_ml::bundle::Bundle;
use granclust_report::{
    DEFAULT_PHASE_PI, FrameInput, GridPredictor, PistonSource, ReportError, StudyReportInput,
    write_frame_snapshot, write_run_report, write_study_report_with,
};

use crate::checks;
use crate::error::bad_input;

/// Default bead radius (m) for dumps without a radius column: d = 1 mm (SPEC §1).
const DEFAULT_RADIUS_M: f64 = 0.5e-3;

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).multiple(true).args(["results", "run", "dump", "explore", "curve"])))]
pub struct Args {
    /// Folder of a study (holds results.json from `granclust study`): tables, parity plots,
    /// ROC curves, confusion tables and phase maps.
    #[arg(long, value_name = "DIR")]
    results: Option<PathBuf>,
    /// The dataset CSV of the study (default: the path recorded in results.json); with
    /// --explore, a reference dataset whose runs in the explored slice are set against the
    /// explored map (e.g. the shipped 15 Hz dataset against a 30 Hz slice).
    #[arg(long, value_name = "FILE")]
    dataset: Option<PathBuf>,
    /// Phase shift θ of the phase maps, in units of π (0 … 1). Default: 1 (θ = π).
    #[arg(long, value_name = "P", default_value_t = DEFAULT_PHASE_PI)]
    phase_pi: f64,
    /// A run record (run.json of `granclust simulate --out`): its packing-fraction profile.
    #[arg(long, value_name = "FILE")]
    run: Option<PathBuf>,
    /// A LAMMPS/LIGGGHTS text dump: a snapshot of frame --frame.
    #[arg(long, value_name = "FILE", requires = "frame")]
    dump: Option<PathBuf>,
    /// 0-based frame of --dump.
    #[arg(long, value_name = "K")]
    frame: Option<usize>,
    /// Per-particle CSV of `granclust analyze --per-particle` (id, local packing fraction) to
    /// colour the beads; without it they are grey.
    #[arg(long, value_name = "CSV", requires = "dump")]
    per_particle: Option<PathBuf>,
    /// Piston positions x₂,x₁ (m) of the frame. Default: from the piston law when
    /// --amplitude-mm is given, else the x bounds of the dump's box.
    #[arg(
        long,
        value_name = "X2,X1",
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "dump",
        conflicts_with = "amplitude_mm"
    )]
    pistons: Option<Vec<f64>>,
    /// Piston amplitude A (mm) of the dumped run: places the pistons by the law of SPEC §1 at the
    /// frame's time, with θ = --phase-pi · π and F = --frequency-hz.
    #[arg(long, value_name = "A", requires = "dump")]
    amplitude_mm: Option<f64>,
    /// Excitation frequency F (Hz) for the piston law. Default: 15.
    #[arg(long, value_name = "F", default_value_t = 15.0)]
    frequency_hz: f64,
    /// Integration time step (s): a frame's time is TIMESTEP × this. Default: the dump's ITEM: TIME.
    #[arg(long, value_name = "DT", requires = "amplitude_mm")]
    timestep: Option<f64>,
    /// Bead radius (m) when the dump has no radius column. Default: 0.0005.
    #[arg(long, value_name = "M", default_value_t = DEFAULT_RADIUS_M)]
    radius: f64,
    /// An explore folder (`granclust explore --dir`): the explored state map with its
    /// boundary, its uncertain band and the runs by round (θ = --phase-pi when θ is searched).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["results", "run", "dump"])]
    explore: Option<PathBuf>,
    /// A learning curve (`granclust explore --oracle … --out FILE`): accuracy against runs for
    /// adaptive, random and sub-grid sampling. Repeat for several (e.g. one per criterion).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["results", "run", "dump"])]
    curve: Vec<PathBuf>,
    /// Output folder: index.html, index.md and figures/.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// The study's model bundle (`DIR/models/`) as a full-grid predictor for the phase maps: its
/// regressors were fitted on one split (`trained_on`), so only that split's maps use them.
struct BundlePredictor(Bundle);

impl GridPredictor for BundlePredictor {
    fn predict(
        &self,
        criterion: &str,
        split: &str,
        points: &[[f64; 3]],
    ) -> Option<Vec<(String, Vec<f64>)>> {
        let entry = self.0.manifest.criteria.iter().find(|c| {
            let serde_name = serde_json::to_value(c.criterion).ok();
            (c.criterion.id() == criterion
                || serde_name.as_ref().and_then(|v| v.as_str()) == Some(criterion))
                && c.trained_on.id() == split
        })?;
        let mut out = Vec::new();
        for m in &entry.regressors {
            match self
                .0
                .regressor(entry, &m.id)
                .and_then(|r| r.predict(points))
            {
                Ok(values) => out.push((m.name.clone(), values)),
                Err(e) => {
                    eprintln!("warning: phase map without model {}: {e}", m.id);
                    return None;
                }
            }
        }
        Some(out)
    }
}

/// Draws the figures and the report of the study in `dir` (its `results.json`, and its model
/// bundle `models/` when present, for full-grid phase maps) into `out`. `granclust study` can
/// call this at its end: `report::report_study(&args.out, Some(args.dataset.clone()), 1.0,
/// &args.out.join("report"), vec![])`.
pub fn report_study(
    dir: &Path,
    dataset: Option<PathBuf>,
    phase_pi: f64,
    out: &Path,
    commands: Vec<String>,
) -> anyhow::Result<()> {
    let results = if dir.is_dir() {
        dir.join("results.json")
    } else {
        dir.to_path_buf()
    };
    if !results.is_file() {
        return Err(bad_input(format!(
            "{}: no results.json there; give the folder written by `granclust study --out DIR` (or its results.json)",
            dir.display()
        )));
    }
    // Full-grid phase maps where the study's model bundle is beside results.json, and the
    // interactive explorer with the answer in words.
    let bundle = results
        .parent()
        .and_then(|d| Bundle::open(d).ok())
        .map(BundlePredictor);
    let dataset_path = dataset.clone().or_else(|| recorded_dataset(&results));
    // A dataset of other particles than the bundle's (rods against beads, or another ℓ).
    if let (Some(b), Some(d)) = (&bundle, &dataset) {
        let of_file = crate::predict::grid_aspect_ratio(d, None)?;
        crate::predict::check_particles(
            b.0.manifest.dataset.aspect_ratio,
            of_file,
            &format!("the runs of --dataset {}", d.display()),
        )?;
    }
    let (answer, explorer) = match &bundle {
        Some(b) => {
            let data = crate::explorer::explorer_data(&b.0, dataset_path.as_deref())?;
            let page = granclust_report::write_explorer(&data, out).map_err(classify)?;
            println!("wrote {}", page.display());
            (
                crate::explorer::answer(&data),
                Some(granclust_report::EXPLORER_FILE.to_string()),
            )
        }
        None => (Vec::new(), None),
    };
    let input = StudyReportInput {
        results,
        dataset,
        phase_pi,
        commands,
        answer,
        explorer,
    };
    let (doc, files) = write_study_report_with(
        &input,
        out,
        bundle.as_ref().map(|b| b as &dyn GridPredictor),
    )
    .map_err(classify)
    .context("granclust report --results")?;
    println!(
        "wrote {} and {} ({} figures)",
        files.html.display(),
        files.markdown.display(),
        doc.figures().count()
    );
    Ok(())
}

/// The dataset a results.json names (as recorded, else beside it), if it exists.
fn recorded_dataset(results: &Path) -> Option<PathBuf> {
    let text = std::fs::read_to_string(results).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let recorded = PathBuf::from(v["dataset"]["path"].as_str()?);
    if recorded.is_file() {
        return Some(recorded);
    }
    let beside = results.parent()?.join(recorded.file_name()?);
    beside.is_file().then_some(beside)
}

/// Maps a report error to a bad-input error (exit 2) when the user's input is at fault.
fn classify(err: ReportError) -> anyhow::Error {
    let input_missing = matches!(&err, ReportError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound);
    if err.is_bad_input() || input_missing {
        bad_input(err)
    } else {
        anyhow::Error::new(err)
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(0.0..=1.0).contains(&args.phase_pi) {
        return Err(bad_input(format!(
            "--phase-pi {} is outside 0 … 1 (θ/π: 0 = in phase, 1 = anti-phase); pass e.g. --phase-pi 1",
            args.phase_pi
        )));
    }
    if !(args.radius > 0.0 && args.radius.is_finite()) {
        return Err(bad_input(format!(
            "--radius {} must be a positive length in metres, e.g. 0.0005",
            args.radius
        )));
    }
    for (flag, file) in [
        ("--run", &args.run),
        ("--dataset", &args.dataset),
        ("--per-particle", &args.per_particle),
    ] {
        if let Some(f) = file {
            checks::input_file(flag, f)?;
        }
    }
    if let Some(d) = &args.results {
        checks::input_dir("--results", d)?;
    }
    checks::output_dir("--out", &args.out)?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    if args.explore.is_some() || !args.curve.is_empty() {
        let input = crate::explore_report::input(
            args.explore.as_deref(),
            &args.curve,
            args.dataset.as_deref(),
            args.phase_pi,
            vec![command],
        )?;
        if let Some(dir) = &args.explore {
            let data = crate::explorer::explore_data(dir)?;
            let page = granclust_report::write_explorer(&data, &args.out).map_err(classify)?;
            println!("wrote {}", page.display());
        }
        let (doc, files) = granclust_report::write_explore_report(input, &args.out)
            .map_err(classify)
            .context("granclust report --explore/--curve")?;
        println!(
            "wrote {} and {} ({} figures)",
            files.html.display(),
            files.markdown.display(),
            doc.figures().count()
        );
    } else if let Some(dir) = &args.results {
        report_study(
            dir,
            args.dataset.clone(),
            args.phase_pi,
            &args.out,
            vec![command],
        )?;
    } else if let Some(run_json) = &args.run {
        let (doc, files) = write_run_report(run_json, &args.out, vec![command])
            .map_err(classify)
            .context("granclust report --run")?;
        println!(
            "wrote {} and {} ({} figures)",
            files.html.display(),
            files.markdown.display(),
            doc.figures().count()
        );
    } else if let Some(dump) = &args.dump {
        let pistons = match args.pistons.as_deref() {
            Some([a, b]) if a < b => PistonSource::Given(*a, *b),
            Some(p) => {
                return Err(bad_input(format!(
                    "--pistons {p:?}: give x₂,x₁ in metres with x₂ < x₁, e.g. --pistons -0.024,0.024"
                )));
            }
            None => match args.amplitude_mm {
                Some(a) if a.is_nan() || a <= 0.0 => {
                    return Err(bad_input(format!(
                        "--amplitude-mm {a}: give an amplitude > 0 mm; the reference runs use 2 … 5"
                    )));
                }
                // The engine's rule: the pistons stay 10 bead diameters apart.
                Some(a)
                    if !granclust_cell::amplitude_allowed(
                        granclust_cell::CELL_M[0],
                        2.0 * args.radius,
                        granclust_cell::mm_to_m(a),
                        granclust_cell::pi_to_rad(args.phase_pi),
                    ) =>
                {
                    return Err(bad_input(granclust_cell::amplitude_refusal(
                        "--amplitude-mm",
                        a,
                        args.phase_pi,
                        granclust_cell::CELL_M[0],
                        2.0 * args.radius,
                    )));
                }
                Some(a) => PistonSource::Law {
                    amplitude_m: granclust_cell::mm_to_m(a),
                    phase_pi: args.phase_pi,
                    frequency_hz: args.frequency_hz,
                    dt: args.timestep,
                },
                None => PistonSource::BoxBounds,
            },
        };
        let input = FrameInput {
            dump,
            frame: args.frame.unwrap_or(0),
            per_particle: args.per_particle.as_deref(),
            radius: args.radius,
            pistons,
        };
        let files = write_frame_snapshot(&input, &args.out)
            .map_err(classify)
            .context("granclust report --dump")?;
        println!("wrote {} and {}", files.png.display(), files.svg.display());
    }
    Ok(ExitCode::SUCCESS)
}
