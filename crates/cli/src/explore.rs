//! `granclust explore`: adaptive sampling of the gas–cluster boundary (docs/explore.md).
//!
//! Live: `--spec S.toml --dir D` runs round after round (`--jobs K` points at once)
//! until the stopping rule or the budget; `--slurm` instead prints the job array of the
//! current round (rerun it after the array finished for the next). Retrospective:
//! `--oracle DATASET.csv` answers the runs from a dataset and prints the learning curve.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use granclust_dataset::explore::{self, Explore, Next};
use granclust_dataset::slurm;
use granclust_dataset::sweep::RunOptions;
use granclust_explore::acquire::{Acquisition, Criterion, Uncertainty};
use granclust_explore::oracle::{self, CurveOptions, Oracle};

use crate::error::bad_input;
use crate::sweep::{Points, SlurmArgs, run_with_progress, sweep_error};

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("mode").required(true).args(["spec", "oracle"])))]
pub struct Args {
    /// Explore spec TOML (axes as ranges, criteria, protocol, physics, budget, batch, stop rule).
    #[arg(long, value_name = "FILE", requires = "dir")]
    spec: Option<PathBuf>,
    /// Explore folder (created; a rerun resumes it).
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
    /// Points run at once. Default: 1.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Threads in all, shared by the jobs. Default: all cores.
    #[arg(long)]
    threads: Option<usize>,
    /// Stop after proposing this many more rounds (the folder resumes later).
    #[arg(long)]
    max_rounds: Option<usize>,
    /// No progress bar: one line per finished point.
    #[arg(long)]
    no_progress: bool,
    /// After the exploration finished: draw this many fresh points uniformly in the box
    /// (never shown to it), write the map's predictions there, run them into DIR/check and
    /// compare (a rerun resumes the check).
    #[arg(long, value_name = "K", conflicts_with = "slurm")]
    check: Option<usize>,
    /// Print the sbatch job array of the current round instead of running it locally.
    #[arg(long, requires = "spec")]
    slurm: bool,
    /// With --slurm: the job array's resources.
    #[command(flatten)]
    job: SlurmArgs,
    /// Retrospective mode: this dataset CSV answers every run (its points are the candidates).
    #[arg(long, value_name = "CSV", conflicts_with = "spec")]
    oracle: Option<PathBuf>,
    /// Oracle: the criterion mapped: an id of the table of criteria (`ks`, `ks_frame`, `caging`, `caging_frame`, `immobile`, `transport`; the dataset must have its column) or `both`
    /// (`ks` and `caging`).
    #[arg(long, default_value = "both")]
    criterion: String,
    /// Oracle: runs in all.
    #[arg(long, default_value_t = 100)]
    budget: usize,
    /// Oracle: runs per round after round 0.
    #[arg(long, default_value_t = 10)]
    batch: usize,
    /// Oracle: runs of round 0 (maximin Latin hypercube snapped to the oracle's points).
    #[arg(long, default_value_t = 20)]
    initial: usize,
    /// Oracle: explorations with seeds S..S+K, S = --first-seed (mean ± SD over them).
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Oracle: the first seed S (the rules were chosen on S = 100, the figures of
    /// docs/explore.md are S = 0).
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Oracle: `full` (each answer the dataset's full-protocol run) or `decided` (each answer
    /// mimics a `stop = "decided"` run: the periods the rule would analyse, the extra scatter
    /// of that shorter average, its known error; docs/explore.md).
    #[arg(long, default_value = "full")]
    stop: String,
    /// Oracle: how a batch is picked: `straddle` (P(wrong), the largest over the criteria),
    /// `sum` (summed over the criteria) or `integrated` (the expected reduction of the summed
    /// P(wrong) over the candidates).
    #[arg(long, default_value = "straddle")]
    acquisition: String,
    /// Oracle: random restarts of each hyper-parameter fit.
    #[arg(long, default_value_t = 1)]
    restarts: usize,
    /// Oracle: which uncertainty decides P(wrong), `latent` or `run`.
    #[arg(long, default_value = "latent")]
    uncertainty: String,
    /// Oracle: print the curve as JSON.
    #[arg(long)]
    json: bool,
    /// Oracle: also write the curve JSON here (the report's learning-curve figure reads it).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(path) = &args.oracle {
        return run_oracle(path, &args);
    }
    let (Some(spec), Some(dir)) = (&args.spec, &args.dir) else {
        return Err(bad_input(
            "give --spec FILE --dir DIR, or --oracle DATASET.csv",
        ));
    };
    let explore = Explore::from_file(spec).map_err(sweep_error)?;
    if args.jobs == 0 {
        return Err(bad_input("--jobs 0: give at least 1 point at a time"));
    }
    let mut options = RunOptions {
        jobs: args.jobs,
        ..RunOptions::default()
    };
    if let Some(t) = args.threads {
        if t == 0 {
            return Err(bad_input("--threads 0: give at least 1"));
        }
        options.threads = t;
    }
    let mut proposed = 0usize;
    loop {
        match explore::step(dir, &explore).map_err(sweep_error)? {
            Next::Run(indices) => {
                if args.slurm {
                    return slurm_round(dir, &explore, &indices, &args);
                }
                run_with_progress(dir, Points::Indices(&indices), options, args.no_progress)?;
            }
            Next::Proposed(round) => {
                proposed += 1;
                let share = round.proposal.as_ref().map_or(String::new(), |p| {
                    format!(", uncertain share before it {:.4}", p.uncertain_share)
                });
                eprintln!(
                    "{}: round {} proposed: {} runs (plan indices {}){share}",
                    dir.display(),
                    round.round,
                    round.indices.len(),
                    slurm::array_spec(&round.indices)
                );
                if args.max_rounds.is_some_and(|m| proposed >= m) {
                    eprintln!("--max-rounds {proposed}: stopping; rerun to go on");
                    return Ok(ExitCode::SUCCESS);
                }
            }
            Next::Finished(round) => {
                let runs = round.runs_before;
                let share = round
                    .proposal
                    .as_ref()
                    .map_or(f64::NAN, |p| p.uncertain_share);
                println!(
                    "{}: finished after round {} with {runs} runs: {} (uncertain share {share:.4})",
                    dir.display(),
                    round.round.saturating_sub(1),
                    round.stopped.as_deref().unwrap_or("stopped"),
                );
                if let Some(k) = args.check {
                    return run_check(dir, &explore, k, options, args.no_progress);
                }
                println!(
                    "next: granclust sweep collect --dir {} --out DATASET.csv; granclust report --explore {} --out REPORT",
                    dir.display(),
                    dir.display()
                );
                return Ok(ExitCode::SUCCESS);
            }
        }
    }
}

/// Plans (or resumes) the check points, runs them and prints predicted against simulated.
fn run_check(
    dir: &Path,
    explore: &Explore,
    count: usize,
    options: RunOptions,
    no_progress: bool,
) -> anyhow::Result<ExitCode> {
    let preds = explore::plan_check(dir, explore, count).map_err(sweep_error)?;
    let check_dir = dir.join(explore::CHECK_DIR);
    eprintln!(
        "{}: {} check points drawn after the exploration (map of {} runs; predictions in {})",
        check_dir.display(),
        preds.points.len(),
        preds.runs,
        check_dir.join(explore::CHECK_PREDICTIONS).display()
    );
    run_with_progress(
        &check_dir,
        Points::Selection(granclust_dataset::sweep::Selection::All),
        options,
        no_progress,
    )?;
    let (points, planned) = explore::check_result(dir).map_err(sweep_error)?;
    let mut agree = vec![0usize; explore.criteria.len()];
    for p in &points {
        let cells: Vec<String> = p
            .criteria
            .iter()
            .enumerate()
            .map(|(k, c)| {
                if c.predicted == c.simulated {
                    agree[k] += 1;
                }
                format!(
                    "{}: predicted {} ({:.4}, P(wrong) {:.3}), simulated {} ({:.4})",
                    c.criterion.name(),
                    c.predicted,
                    c.predicted_value,
                    c.p_wrong,
                    c.simulated,
                    c.simulated_value
                )
            })
            .collect();
        println!(
            "N = {}, A = {:.3} mm, θ/π = {}{}: {}",
            p.point[0],
            p.point[1],
            p.point[2],
            p.point
                .get(3)
                .map_or(String::new(), |l| format!(", ℓ = {l:.3}")),
            cells.join("; ")
        );
    }
    for (k, c) in explore.criteria.iter().enumerate() {
        println!(
            "{}: {} of {} check points agree ({} planned)",
            c.name(),
            agree[k],
            points.len(),
            planned
        );
    }
    let result = serde_json::json!({
        "points": points,
        "planned": planned,
        "agree": explore.criteria.iter().zip(&agree).map(|(c, a)| (c.name(), *a)).collect::<std::collections::BTreeMap<_, _>>(),
    });
    let path = check_dir.join("result.json");
    granclust_cell::atomic::write(&path, &serde_json::to_vec_pretty(&result)?, true)
        .map_err(|e| sweep_error(e.into()))?;
    Ok(ExitCode::SUCCESS)
}

fn slurm_round(
    dir: &Path,
    explore: &Explore,
    indices: &[usize],
    args: &Args,
) -> anyhow::Result<ExitCode> {
    let binary = std::env::current_exe().context("locating the granclust binary")?;
    let name: String = explore
        .spec
        .name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let opts = args
        .job
        .options(&binary, dir, format!("granclust-explore-{name}"))?;
    let script = slurm::sbatch_script(&opts, indices).map_err(sweep_error)?;
    let log_dir = dir.join(slurm::SLURM_LOG_DIR);
    std::fs::create_dir_all(&log_dir)
        .with_context(|| format!("creating the task log folder {}", log_dir.display()))?;
    print!("{script}");
    eprintln!(
        "{}: the job array runs this round's {} points; after it finished, rerun \
         `granclust explore --spec … --dir {} --slurm` for the next round",
        dir.display(),
        indices.len(),
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn run_oracle(path: &Path, args: &Args) -> anyhow::Result<ExitCode> {
    let criteria = match args.criterion.as_str() {
        "both" => vec![Criterion::Ks, Criterion::Caging],
        c => vec![Criterion::parse(c).ok_or_else(|| {
            bad_input(format!(
                "--criterion {c}: expected one of {} or both (= ks and caging)",
                granclust_criteria::ids()
            ))
        })?],
    };
    let uncertainty = Uncertainty::parse(&args.uncertainty).ok_or_else(|| {
        bad_input(format!(
            "--uncertainty {}: expected latent or run",
            args.uncertainty
        ))
    })?;
    let stop = match args.stop.as_str() {
        "full" => None,
        "decided" => Some(oracle::StopModel::decided()),
        other => {
            return Err(bad_input(format!(
                "--stop {other}: expected full or decided"
            )));
        }
    };
    let acquisition = Acquisition::parse(&args.acquisition).ok_or_else(|| {
        bad_input(format!(
            "--acquisition {}: expected straddle, sum or integrated",
            args.acquisition
        ))
    })?;
    if args.seeds == 0 {
        return Err(bad_input(
            "--seeds 0: give at least 1 seed, e.g. --seeds 10",
        ));
    }
    let oracle = Oracle::from_csv(path).map_err(bad_input)?;
    if let Some(c) = criteria.iter().find(|c| !oracle.has(**c)) {
        return Err(bad_input(format!(
            "--criterion {}: {} has no {} column on every row; collect it again with \
             `granclust sweep collect`, or map another criterion",
            c.name(),
            path.display(),
            c.column()
        )));
    }
    let start = Instant::now();
    let options = CurveOptions {
        criteria: criteria.clone(),
        budget: args.budget,
        batch: args.batch,
        initial: args.initial,
        seeds: (args.first_seed..args.first_seed.saturating_add(args.seeds)).collect(),
        restarts: args.restarts,
        uncertainty,
        stop,
        acquisition,
    };
    let curve = oracle::learning_curve(&oracle, &options).map_err(|e| match e {
        oracle::OracleError::BadOption(_) => bad_input(e),
        other => anyhow::Error::new(other),
    })?;
    let wall = start.elapsed().as_secs_f64();
    let mut value = serde_json::to_value(&curve)?;
    value["oracle"] = serde_json::json!(path.display().to_string());
    value["wall_seconds"] = serde_json::json!(wall);
    value["uncertainty"] = serde_json::json!(args.uncertainty);
    value["restarts"] = serde_json::json!(args.restarts);
    if acquisition != Acquisition::Straddle {
        value["acquisition"] = serde_json::json!(args.acquisition);
    }
    if let Some(out) = &args.out {
        let bytes = serde_json::to_vec_pretty(&value)?;
        granclust_cell::atomic::write(out, &bytes, true).map_err(|e| sweep_error(e.into()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "oracle {}: {} points; round 0 = {} runs, then {} per round, budget {}; {} seeds; \
         accuracy of the predicted state on the points not yet run (mean ± SD over the seeds)",
        path.display(),
        curve.points,
        curve.initial,
        curve.batch,
        curve.budget,
        curve.seeds.len()
    );
    if curve.stop.is_some() {
        println!(
            "answers mimic stop = \"decided\" runs; analysed periods per run (mean over the runs \
             so far): explore | random"
        );
    }
    for c in &criteria {
        let n = c.name();
        println!("\n{n}: runs | explore | random | sub-grid (its runs) | uncertain share");
        for r in &curve.rows {
            let periods = match (&r.explore_periods, &r.random_periods) {
                (Some(e), Some(q)) => format!(" | {:.1} | {:.1}", e.mean, q.mean),
                _ => String::new(),
            };
            println!(
                "{:>4} | {:.4} ± {:.4} | {:.4} ± {:.4} | {:.4} ({}) | {:.3}{periods}",
                r.runs,
                r.explore[n].mean,
                r.explore[n].sd,
                r.random[n].mean,
                r.random[n].sd,
                r.subgrid[n].mean,
                r.subgrid_runs,
                r.uncertain_share.mean
            );
        }
    }
    println!("\nwall time {wall:.1} s");
    Ok(ExitCode::SUCCESS)
}
