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

fn print_text(bundle: &Bundle, answers: &[Answer]) {
    let d = &bundle.manifest.dataset;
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
    let bundle = locate(args.models)?;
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
