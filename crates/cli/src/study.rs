//! `granclust study`: the ML study of SPEC §4 on a dataset CSV — tables per criterion × split,
//! `results.md`, `results.json` and the model bundle `models/` that `granclust predict` loads.

use std::path::PathBuf;
use std::process::ExitCode;

use granclust_ml::study::{Progress, StudyConfig, run_study};
use granclust_ml::{Criterion, MlError, SplitKind, Table, bundle, tables};

use crate::error::bad_input;

/// Train and compare the models on a dataset CSV.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset CSV: a granclust dataset (SPEC §3 columns) or a synthetic set (`N, A, theta, y`,
    /// θ in radians).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Output folder for results.md, results.json and models/ (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Criteria, comma separated: ks, ks_frame, caging, caging_frame, and the dynamic immobile,
    /// transport (a dataset; `_frame` = the frame-wise estimator; the table and thresholds are
    /// `granclust_criteria`, docs/criteria.md), y (a synthetic set).
    /// Default: every criterion the file carries. `--criterion` is the same flag.
    #[arg(long, value_delimiter = ',', alias = "criterion")]
    pub criteria: Vec<String>,
    /// Splits, comma separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "interpolation,extrapolation-n,extrapolation-a"
    )]
    pub splits: Vec<String>,
    /// Seed of the splits and of every model.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// KS on every row instead of the θ/π ∈ {0, .25, .5, .75, 1} subset of a 9-θ grid.
    #[arg(long)]
    pub all_rows: bool,
    /// Train and test on the replica seeds too. By default a study counts one run per
    /// (N, A, θ) point, as the reference study does (385 KS and 693 caging rows of the
    /// shipped dataset); the replicas give the noise floor either way.
    #[arg(long)]
    pub with_replicas: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Skip the figures and the HTML report (`OUT/report/`).
    #[arg(long)]
    pub no_report: bool,
}

/// Maps a library error: user input → exit code 2, a failed fit → 1.
pub fn ml_error(e: MlError) -> anyhow::Error {
    if e.is_bad_input() {
        bad_input(e)
    } else {
        anyhow::Error::new(e)
    }
}

struct Bar(indicatif::ProgressBar);

impl Progress for Bar {
    fn start(&self, total: usize) {
        self.0.set_length(total as u64);
    }
    fn done(&self, what: &str) {
        self.0.set_message(what.to_string());
        self.0.inc(1);
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    crate::checks::input_file("--dataset", &args.dataset)?;
    crate::checks::output_dir("--out", &args.out)?;
    let table = Table::read_csv(&args.dataset).map_err(ml_error)?;
    let criteria = if args.criteria.is_empty() {
        // By default, a criterion under which every row has one state is left out with a note
        // (no classifier learns one class: e.g. the frame-wise KS of rods, negative in every run);
        // named with --criteria it is an error as before.
        let mut kept = Vec::new();
        for c in table.criteria() {
            let values = table.target(c).map_err(ml_error)?;
            let measured: Vec<bool> = values
                .iter()
                .filter(|v| v.is_finite())
                .map(|&v| c.is_cluster(v))
                .collect();
            if measured.iter().all(|&s| s) || measured.iter().all(|&s| !s) {
                let state = if measured.first() == Some(&true) {
                    "cluster"
                } else {
                    "gas"
                };
                eprintln!(
                    "note: criterion {} left out: every one of its {} rows is {state}, so no classifier can learn it \
                     (name it with --criteria to make that an error)",
                    c.id(),
                    measured.len()
                );
            } else {
                kept.push(c);
            }
        }
        kept
    } else {
        args.criteria
            .iter()
            .map(|c| Criterion::parse(c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(ml_error)?
    };
    let splits = args
        .splits
        .iter()
        .map(|s| SplitKind::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(ml_error)?;
    let config = StudyConfig {
        criteria,
        splits,
        seed: args.seed,
        all_rows: args.all_rows,
        with_replicas: args.with_replicas,
    };
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} fits  {elapsed}  {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let mut outcome = run_study(&table, &config, &Bar(bar.clone())).map_err(ml_error)?;
    // The results and the bundle carry the commit, like every run record.
    outcome.results.granclust_version = granclust_dataset::version();
    bar.finish_and_clear();
    eprintln!(
        "dataset {}: {}",
        args.dataset.display(),
        outcome.results.dataset.coverage
    );
    let md = tables::markdown(&outcome.results);
    println!("{md}");
    std::fs::create_dir_all(&args.out)
        .map_err(|e| bad_input(format!("cannot create --out {}: {e}", args.out.display())))?;
    let json = serde_json::to_vec_pretty(&outcome.results)?;
    bundle::write_atomic(&args.out.join("results.json"), &json).map_err(ml_error)?;
    bundle::write_atomic(&args.out.join("results.md"), md.as_bytes()).map_err(ml_error)?;
    let models = args.out.join("models");
    bundle::save(&models, &outcome.results, &outcome.fitted, &table).map_err(ml_error)?;
    eprintln!(
        "study: {:.2} s for {} fits; wrote {}, {} and {}/",
        outcome.results.wall_seconds,
        outcome.fitted.len() * 11,
        args.out.join("results.md").display(),
        args.out.join("results.json").display(),
        models.display()
    );
    if !args.no_report {
        let report_dir = args.out.join("report");
        crate::report::report_study(
            &args.out,
            Some(args.dataset.clone()),
            1.0,
            &report_dir,
            vec![],
        )?;
        eprintln!("report: {}", report_dir.join("index.html").display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::{Args as _, Command};

    /// The help of `--criteria` is written by hand: it must name every criterion of the one
    /// table, so that a criterion added there and not here fails.
    #[test]
    fn criteria_help_names_every_criterion_of_the_table() {
        let cmd = super::Args::augment_args(Command::new("study"));
        let arg = cmd
            .get_arguments()
            .find(|a| a.get_id() == "criteria")
            .expect("the --criteria flag");
        let help = arg.get_help().expect("a help text").to_string();
        for d in granclust_criteria::ALL {
            assert!(
                help.contains(d.id),
                "--criteria help misses {}: {help}",
                d.id
            );
        }
    }
}
