//! `granclust predict`: δmin, φcaged, the state under each criterion and P(cluster) for (N, A, θ)
//! from a saved model bundle, with a warning outside the training domain.

use std::path::PathBuf;
use std::process::ExitCode;

use granclust_ml::bundle::{Answer, Bundle};
use granclust_ml::table::read_points;

use crate::error::bad_input;
use crate::study::ml_error;

/// The environment variable naming a bundle folder.
pub const MODELS_ENV: &str = "GRANCLUST_MODELS";

/// Predict from a saved model bundle.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Number of particles N.
    #[arg(long, required_unless_present = "grid", requires_all = ["amplitude_mm", "phase_pi"])]
    pub particles: Option<f64>,
    /// Piston amplitude A (mm).
    #[arg(long)]
    pub amplitude_mm: Option<f64>,
    /// Phase shift θ/π (0 = in phase, 1 = anti-phase).
    #[arg(long)]
    pub phase_pi: Option<f64>,
    /// CSV of points (columns n_particles, amplitude_mm, phase_shift_pi) instead of one point.
    #[arg(long, conflicts_with_all = ["particles", "amplitude_mm", "phase_pi"])]
    pub grid: Option<PathBuf>,
    /// Rods: their aspect ratio ℓ, which must be the one the bundle was trained on (a bundle of a
    /// rod dataset answers for its ℓ only; a bead bundle for beads only). Leave it out for beads.
    #[arg(long)]
    pub aspect_ratio: Option<f64>,
    /// Bundle folder. Default: $GRANCLUST_MODELS, else the shipped bundle (the repository's
    /// data/models, compiled into the binary).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Use this model (a regressor and/or classifier id) instead of the best ones.
    #[arg(long)]
    pub model: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn locate(flag: Option<PathBuf>) -> anyhow::Result<Bundle> {
    if let Some(dir) = flag {
        return Bundle::open(&dir).map_err(ml_error);
    }
    if let Some(dir) = std::env::var_os(MODELS_ENV) {
        return Bundle::open(PathBuf::from(dir)).map_err(ml_error);
    }
    // The shipped bundle, compiled in: an installed binary answers wherever its clone is.
    if let Some(bundle) = granclust_ml::bundle::shipped() {
        return bundle.map_err(ml_error);
    }
    Err(bad_input(format!(
        "no model bundle: none given with --models, ${MODELS_ENV} is not set, and this binary was built without \
         the repository's data/models; make one with `granclust study --dataset FILE.csv --out DIR`, then pass `--models DIR`"
    )))
}

/// Refuses points of other particles than those a bundle was trained on (`trained`, `asked`: the
/// aspect ratios, None = beads), naming both and the fix; `what` names the points.
pub fn check_particles(trained: Option<f64>, asked: Option<f64>, what: &str) -> anyhow::Result<()> {
    use granclust_ml::study::particles;
    match (trained, asked) {
        (None, None) => Ok(()),
        (Some(t), Some(a)) if t == a => Ok(()),
        (Some(t), None) => Err(bad_input(format!(
            "{what} are beads, but the bundle was trained on {}: add --aspect-ratio {t}, or use a bead bundle \
             (the shipped one, or `--models DIR` of a study on beads)",
            particles(Some(t))
        ))),
        (None, Some(a)) => Err(bad_input(format!(
            "{what} are {}, but the bundle was trained on beads: train one on rods (`granclust study --dataset \
             RODS.csv --out DIR`, e.g. data/rods/explore-l5.csv) and pass `--models DIR`",
            particles(Some(a))
        ))),
        (Some(t), Some(a)) => Err(bad_input(format!(
            "{what} are {}, but the bundle was trained on {}: the models take N, A, θ for one shape; use \
             --aspect-ratio {t}, or a bundle trained on rods of ℓ = {a}",
            particles(Some(a)),
            particles(Some(t))
        ))),
    }
}

/// The particles of a `--grid` CSV: its `aspect_ratio` column when it has one (one value in
/// every row), which must agree with `flag`; else `flag`.
pub fn grid_aspect_ratio(path: &std::path::Path, flag: Option<f64>) -> anyhow::Result<Option<f64>> {
    let bytes = std::fs::read(path)?;
    let csv = granclust_cell::dataset_csv::DatasetCsv::from_bytes(path, &bytes)
        .map_err(|e| bad_input(e.to_string()))?;
    let Some(c) = csv.column(granclust_ml::table::ASPECT_RATIO_COLUMN) else {
        return Ok(flag);
    };
    let mut found: Option<Option<f64>> = None;
    for record in csv.rows() {
        let text = record.text(c);
        let here = if text.is_empty() {
            None
        } else {
            Some(text.parse::<f64>().map_err(|_| {
                bad_input(format!(
                    "{} row {}: aspect_ratio = {text:?} is not a number; give ℓ ≥ 1 for rods, or leave the cell empty for beads",
                    path.display(),
                    record.row
                ))
            })?)
        };
        match found {
            None => found = Some(here),
            Some(first) if first != here => {
                return Err(bad_input(format!(
                    "{}: rows of different particles ({} and {}, row {}); predict one shape at a time",
                    path.display(),
                    granclust_ml::study::particles(first),
                    granclust_ml::study::particles(here),
                    record.row
                )));
            }
            Some(_) => {}
        }
    }
    let of_file = found.flatten();
    if let (Some(f), Some(g)) = (flag, of_file)
        && f != g
    {
        return Err(bad_input(format!(
            "--aspect-ratio {f} but {} holds rods of ℓ = {g}: leave --aspect-ratio out, or give {g}",
            path.display()
        )));
    }
    Ok(of_file.or(flag))
}

fn print_text(bundle: &Bundle, answers: &[Answer]) {
    let d = &bundle.manifest.dataset;
    if d.aspect_ratio.is_some() {
        println!("particles: {}", d.particles());
    }
    println!(
        "models: {} (trained on {}, {} rows{})",
        bundle
            .dir
            .canonicalize()
            .unwrap_or_else(|_| bundle.dir.clone())
            .display(),
        d.path,
        d.rows,
        if d.coverage.is_empty() {
            String::new()
        } else {
            format!("; {}", d.coverage)
        }
    );
    for a in answers {
        println!(
            "N = {}, A = {} mm, θ/π = {}",
            a.n_particles, a.amplitude_mm, a.phase_shift_pi
        );
        for c in &a.criteria {
            println!(
                "  {:<12} {} = {:+.5} ({}) → {};  P(cluster) = {:.3} ({}) → {}",
                c.criterion.id(),
                c.target,
                c.predicted,
                c.regressor,
                c.state_from_regressor,
                c.p_cluster,
                c.classifier,
                c.state_from_classifier
            );
        }
        for w in &a.warnings {
            println!("  warning: {w}");
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(d) = &args.models {
        crate::checks::input_dir("--models", d)?;
    }
    if let Some(g) = &args.grid {
        crate::checks::input_file("--grid", g)?;
    }
    let points = match (&args.grid, args.particles, args.amplitude_mm, args.phase_pi) {
        (Some(grid), ..) => read_points(grid).map_err(ml_error)?,
        (None, Some(n), Some(a), Some(p)) => vec![[n, a, p]],
        _ => {
            return Err(bad_input(
                "give --particles N --amplitude-mm A --phase-pi P, or --grid FILE.csv",
            ));
        }
    };
    let asked = match &args.grid {
        // A grid CSV's own `aspect_ratio` column (a dataset of rod runs) says its particles.
        Some(grid) => grid_aspect_ratio(grid, args.aspect_ratio)?,
        None => args.aspect_ratio,
    };
    let bundle = locate(args.models)?;
    check_particles(bundle.manifest.dataset.aspect_ratio, asked, "the points")?;
    let predictor = bundle.predictor(args.model.as_deref()).map_err(ml_error)?;
    let answers = predictor.answer(&points).map_err(ml_error)?;
    if args.json {
        if args.grid.is_some() {
            println!("{}", serde_json::to_string_pretty(&answers)?);
        } else {
            println!("{}", serde_json::to_string_pretty(&answers[0])?);
        }
    } else {
        print_text(&bundle, &answers);
    }
    if args.json {
        // The text output carries its warnings; JSON carries them too, and stderr shows them.
        for a in &answers {
            for w in &a.warnings {
                eprintln!("warning: {w}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
