//! `granclust sweep plan|run|status|collect|slurm|compare`: parameter sweeps that a
//! laptop, a shard of machines or a Slurm job array runs through the same code,
//! and the protocol study's comparison of two datasets.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use anyhow::Context;
use clap::Subcommand;
use granclust_dataset::collect;
use granclust_dataset::grid::{Grid, GridPoint};
use granclust_dataset::plan::Status;
use granclust_dataset::plan::{Plan, PlanWrite};
use granclust_dataset::protocol;
use granclust_dataset::slurm::{self, SlurmOptions};
use granclust_dataset::store::{self, PointState, SweepError};
use granclust_dataset::sweep::{self, PointEvent, RunOptions, Selection};
use granclust_dataset::{RunError, RunProgress};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::checks;
use crate::error::bad_input;

/// Progress-bar units per point (the bar advances within a point as its periods go).
const BAR_UNITS_PER_POINT: u64 = 1000;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

/// What an sbatch job array asks Slurm for (`sweep slurm`, `explore --slurm`).
#[derive(clap::Args, Debug)]
pub(crate) struct SlurmArgs {
    /// Partition. Default: the cluster's default.
    #[arg(long)]
    pub partition: Option<String>,
    /// Wall-clock limit per task, [D-]HH:MM:SS.
    #[arg(long, default_value = slurm::DEFAULT_TIME)]
    pub time: String,
    /// CPUs per task (the run's threads).
    #[arg(long, default_value_t = slurm::DEFAULT_CPUS)]
    pub cpus: u32,
    /// Tasks running at once (the array's %M).
    #[arg(long, default_value_t = slurm::DEFAULT_MAX_PARALLEL)]
    pub max_parallel: u32,
}

impl SlurmArgs {
    /// The script options for the tasks of `binary` on the folder `dir`.
    pub(crate) fn options(
        &self,
        binary: &Path,
        dir: &Path,
        job_name: String,
    ) -> anyhow::Result<SlurmOptions> {
        Ok(SlurmOptions {
            partition: self.partition.clone(),
            time: self.time.clone(),
            cpus: self.cpus,
            max_parallel: self.max_parallel,
            binary: absolute(binary)?,
            dir: absolute(dir)?,
            job_name,
        })
    }
}

impl Args {
    /// Whether the subcommand only prints (status, compare, slurm): a reader that closes
    /// the pipe early (`| head`) may end it (`main`'s SIGPIPE).
    pub fn only_prints(&self) -> bool {
        matches!(
            self.command,
            Command::Status { .. } | Command::Compare { .. } | Command::Slurm { .. }
        )
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Write the plan of a grid (every point with its index, seed and config) into DIR.
    Plan {
        /// Grid TOML (e.g. configs/vipgran-693.toml).
        #[arg(long)]
        grid: PathBuf,
        /// Sweep folder (created if needed).
        #[arg(long)]
        dir: PathBuf,
    },
    /// Run the points of DIR that are not done yet (finished points are skipped).
    Run {
        /// Sweep folder.
        #[arg(long)]
        dir: PathBuf,
        /// Run only this plan index (what a Slurm array task runs).
        #[arg(long, conflicts_with = "shard")]
        index: Option<usize>,
        /// Run only shard I of N: the points with index % N == I.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Points run at once. Default: 1.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Threads in all, shared by the jobs (each run gets threads/jobs). Default: all cores.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar (batch jobs): one line per finished point instead.
        #[arg(long)]
        no_progress: bool,
    },
    /// Show done / running / failed / missing points, and the failures' errors.
    Status {
        /// Sweep folder.
        #[arg(long)]
        dir: PathBuf,
    },
    /// Write the dataset CSV (one row per finished run, SPEC §3 columns).
    Collect {
        /// Sweep folder.
        #[arg(long)]
        dir: PathBuf,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
        /// Fail (exit 1) unless every point of the plan is done.
        #[arg(long)]
        complete: bool,
    },
    /// Compare datasets of other protocols with a reference dataset at the same points,
    /// against the reference's seed-to-seed scatter (the protocol study; Markdown table).
    Compare {
        /// Reference dataset CSV (e.g. the full 60 + 60 protocol).
        #[arg(long)]
        reference: PathBuf,
        /// Candidate dataset CSVs (repeat the flag for several).
        #[arg(long, required = true)]
        candidate: Vec<PathBuf>,
    },
    /// Print an sbatch script: a job array whose task i runs `sweep run --index i`.
    Slurm {
        /// Sweep folder.
        #[arg(long)]
        dir: PathBuf,
        #[command(flatten)]
        job: SlurmArgs,
        /// Submit only the points not done yet (default: every point).
        #[arg(long)]
        missing: bool,
        /// granclust binary the tasks run. Default: this binary.
        #[arg(long)]
        binary: Option<PathBuf>,
    },
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Command::Plan { grid, dir } => {
            checks::input_file("--grid", &grid)?;
            checks::output_dir("--dir", &dir)?;
            plan(&grid, &dir)
        }
        Command::Run {
            dir,
            index,
            shard,
            jobs,
            threads,
            no_progress,
        } => {
            checks::input_dir("--dir", &dir)?;
            checks::count("--jobs", jobs, false)?;
            if let Some(t) = threads {
                checks::count("--threads", t, false)?;
            }
            let selection = match (index, shard) {
                (Some(i), _) => Selection::Index(i),
                (None, Some(s)) => Selection::parse_shard(&s).map_err(sweep_error)?,
                (None, None) => Selection::All,
            };
            let mut options = RunOptions {
                jobs,
                ..RunOptions::default()
            };
            if let Some(t) = threads {
                if t == 0 {
                    return Err(bad_input("--threads 0: give at least 1"));
                }
                options.threads = t;
            }
            run_points(&dir, selection, options, no_progress)
        }
        Command::Status { dir } => {
            checks::input_dir("--dir", &dir)?;
            status(&dir)
        }
        Command::Collect { dir, out, complete } => {
            checks::input_dir("--dir", &dir)?;
            checks::output_file("--out", &out)?;
            collect_csv(&dir, &out, complete)
        }
        Command::Compare {
            reference,
            candidate,
        } => {
            checks::input_file("--reference", &reference)?;
            for c in &candidate {
                checks::input_file("--candidate", c)?;
            }
            compare(&reference, &candidate)
        }
        Command::Slurm {
            dir,
            job,
            missing,
            binary,
        } => {
            checks::input_dir("--dir", &dir)?;
            let binary = match binary {
                Some(b) => b,
                None => std::env::current_exe().context("locating the granclust binary")?,
            };
            slurm_script(job.options(&binary, &dir, String::new())?, missing)
        }
    }
}

/// Maps a sweep error to exit code 2 (bad input) or 1.
pub(crate) fn sweep_error(e: SweepError) -> anyhow::Error {
    if e.is_bad_input() {
        bad_input(e)
    } else {
        anyhow::Error::new(e)
    }
}

pub(crate) fn absolute(path: &Path) -> anyhow::Result<PathBuf> {
    std::path::absolute(path).with_context(|| format!("resolving {}", path.display()))
}

fn plan(grid_path: &Path, dir: &Path) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(grid_path)
        .map_err(|e| bad_input(format!("cannot read grid {}: {e}", grid_path.display())))?;
    let grid = Grid::from_toml(&text, &grid_path.display().to_string()).map_err(bad_input)?;
    let plan = Plan::from_grid(&grid, &grid_path.display().to_string(), &text);
    let outcome = plan.write(dir).map_err(sweep_error)?;
    let what = match outcome {
        PlanWrite::Created => "planned".to_string(),
        PlanWrite::Unchanged => "already planned, unchanged".to_string(),
        PlanWrite::Extended(k) => format!("plan extended by {k} points"),
    };
    println!(
        "{}: {what}: grid {:?}, {} points ({} grid points × {} seed(s) + {} replica runs)",
        dir.display(),
        grid.spec.name,
        plan.points.len(),
        grid.grid_len(),
        grid.spec.seeds.per_point,
        plan.points.len() - grid.grid_len() * grid.spec.seeds.per_point as usize
    );
    println!(
        "next: granclust sweep run --dir {}   (or: granclust sweep slurm --dir {} > sweep.sbatch)",
        dir.display(),
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Runs one point through the real engine and criteria.
fn real_runner(
    point: &GridPoint,
    threads: usize,
    on_progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<serde_json::Value, String> {
    let opts = granclust_dataset::run::RunOptions {
        threads,
        ..Default::default()
    };
    let mut progress = |p: RunProgress| {
        let total = f64::from(p.periods_total.max(1));
        on_progress(point.index, (p.periods_done / total).clamp(0.0, 1.0));
    };
    match granclust_dataset::run_point_with(&point.config, opts, &mut progress) {
        Ok(record) => serde_json::to_value(&record).map_err(|e| e.to_string()),
        Err(RunError::Config(msg)) => Err(format!("invalid config: {msg}")),
        Err(e) => Err(e.to_string()),
    }
}

fn run_points(
    dir: &Path,
    selection: Selection,
    options: RunOptions,
    no_progress: bool,
) -> anyhow::Result<ExitCode> {
    let summary = run_with_progress(dir, Points::Selection(selection), options, no_progress)?;
    if summary.failed.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        anyhow::bail!(
            "{} point(s) failed ({}); see `granclust sweep status --dir {}`",
            summary.failed.len(),
            slurm::array_spec(&summary.failed),
            dir.display()
        )
    }
}

/// Which points [`run_with_progress`] runs.
pub(crate) enum Points<'a> {
    /// A selection of the plan.
    Selection(Selection),
    /// These plan indices (an explore round).
    Indices(&'a [usize]),
}

/// Runs points with the progress bar (or one line per point) and prints the summary.
pub(crate) fn run_with_progress(
    dir: &Path,
    points: Points,
    options: RunOptions,
    no_progress: bool,
) -> anyhow::Result<sweep::RunSummary> {
    let bar = if no_progress {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {msg} (ETA {eta_precise})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    // Fraction done of each point in progress; finished points count whole.
    let fractions: Mutex<HashMap<usize, f64>> = Mutex::new(HashMap::new());
    let counts = Mutex::new((0usize, 0usize, 0usize)); // finished, failed, to run
    let redraw = |fractions: &HashMap<usize, f64>| {
        let (done, failed, to_run) = *counts.lock().unwrap_or_else(|e| e.into_inner());
        let partial: f64 = fractions.values().sum();
        bar.set_position(
            (done + failed) as u64 * BAR_UNITS_PER_POINT
                + (partial * BAR_UNITS_PER_POINT as f64) as u64,
        );
        bar.set_message(format!(
            "{}/{to_run} points done, {failed} failed, {} running",
            done,
            fractions.len()
        ));
    };
    let on_progress = |index: usize, f: f64| {
        let mut fr = fractions.lock().unwrap_or_else(|e| e.into_inner());
        fr.insert(index, f);
        redraw(&fr);
    };
    let threads = options.threads_per_job();
    let runner = |p: &GridPoint| real_runner(p, threads, &on_progress);
    let on_event = |event: PointEvent| {
        let mut fr = fractions.lock().unwrap_or_else(|e| e.into_inner());
        match event {
            PointEvent::Planned {
                to_run,
                already_done,
            } => {
                counts.lock().unwrap_or_else(|e| e.into_inner()).2 = to_run;
                bar.set_length(to_run as u64 * BAR_UNITS_PER_POINT);
                bar.println(format!(
                    "{}: {to_run} points to run ({already_done} already done), {} at once, {threads} thread(s) each",
                    dir.display(),
                    options.jobs.min(to_run.max(1))
                ));
            }
            PointEvent::Started { index } => {
                fr.insert(index, 0.0);
            }
            PointEvent::Done { index, seconds } => {
                fr.remove(&index);
                counts.lock().unwrap_or_else(|e| e.into_inner()).0 += 1;
                let line = format!("point {index:05} done in {seconds:.1} s");
                if no_progress {
                    eprintln!("{line}");
                } else {
                    bar.println(line);
                }
            }
            PointEvent::Failed { index, error } => {
                fr.remove(&index);
                counts.lock().unwrap_or_else(|e| e.into_inner()).1 += 1;
                let line = format!("point {index:05} FAILED: {error}");
                if no_progress {
                    eprintln!("{line}");
                } else {
                    bar.println(line);
                }
            }
            PointEvent::Busy { index } => {
                let line = format!("point {index:05} is running in another process: left alone");
                if no_progress {
                    eprintln!("{line}");
                } else {
                    bar.println(line);
                }
            }
        }
        redraw(&fr);
    };
    let summary = match points {
        Points::Selection(selection) => sweep::run(dir, selection, options, &runner, &on_event),
        Points::Indices(indices) => sweep::run_indices(dir, indices, options, &runner, &on_event),
    }
    .map_err(sweep_error)?;
    bar.finish_and_clear();
    eprintln!(
        "{}: {} selected, {} already done, {} finished now, {} failed, {} busy elsewhere",
        dir.display(),
        summary.selected,
        summary.already_done,
        summary.finished.len(),
        summary.failed.len(),
        summary.busy.len()
    );
    Ok(summary)
}

fn status(dir: &Path) -> anyhow::Result<ExitCode> {
    let st = Status::read(dir).map_err(sweep_error)?;
    let (done, running, failed, missing, corrupt) = st.counts();
    println!(
        "{}: grid {:?} ({}), {} points",
        dir.display(),
        st.plan.grid_name,
        st.plan.grid_path,
        st.plan.points.len()
    );
    println!("  done     {done}");
    println!("  running  {running}");
    println!("  failed   {failed}");
    let interrupted = st
        .states
        .iter()
        .filter(|s| matches!(s, PointState::Missing { interrupted: true }))
        .count();
    println!("  missing  {missing} ({interrupted} interrupted: stale lock of a killed run)");
    if corrupt > 0 {
        println!("  corrupt  {corrupt}");
    }
    // Runs with stop = "decided": how many of the done ones stopped early, and when.
    if st
        .plan
        .points
        .iter()
        .any(|p| p.config.stop == granclust_dataset::record::Stop::Decided)
    {
        let (mut after, mut transients, mut periods, mut full) = (Vec::new(), Vec::new(), 0, 0);
        let mut fallbacks = 0;
        for (p, s) in st.plan.points.iter().zip(&st.states) {
            if matches!(s, PointState::Done)
                && let Some(f) = store::read_point(dir, p).map_err(sweep_error)?
            {
                let d = &f.record["stop_decision"];
                // A run that fell back to the grid's window ran the grid's transient too.
                let fell_back = d["full_window"].as_bool() == Some(true);
                fallbacks += usize::from(fell_back);
                let transient = d["transient"]["periods"]
                    .as_u64()
                    .filter(|_| !fell_back)
                    .unwrap_or(u64::from(p.config.transient));
                let analysed = f.record["stopped_after"]
                    .as_u64()
                    .unwrap_or(u64::from(p.config.periods - p.config.transient));
                if f.record["stopped_after"].is_u64() {
                    after.push(analysed);
                    transients.push(transient);
                }
                periods += transient + analysed;
                full += u64::from(p.config.periods);
            }
        }
        let mean = |v: &[u64]| v.iter().sum::<u64>() as f64 / v.len().max(1) as f64;
        println!(
            "  stopped early (stop = \"decided\")  {} of {done}, after {:.1} transient + {:.1} analysed periods on average; {fallbacks} undecided went the full protocol; {periods} of the full protocols' {full} periods ({:.0} %)",
            after.len(),
            mean(&transients),
            mean(&after),
            100.0 * periods as f64 / full.max(1) as f64
        );
    }
    let now = store::unix_now();
    let mut missing_idx = Vec::new();
    for (p, s) in st.plan.points.iter().zip(&st.states) {
        match s {
            PointState::Running(l) => println!(
                "running {:05}: pid {} on {}, for {} s — {}",
                p.index,
                l.pid,
                l.host,
                now.saturating_sub(l.unix_time),
                store::describe(&p.config)
            ),
            PointState::Failed(f) => println!(
                "failed  {:05}: {} — {} (pid {} on {})",
                p.index,
                f.error,
                store::describe(&p.config),
                f.pid,
                f.host
            ),
            PointState::Corrupt(m) => println!(
                "corrupt {:05}: {} — {m}",
                p.index,
                store::point_path(dir, p.index).display()
            ),
            PointState::Missing { .. } => missing_idx.push(p.index),
            PointState::Done => {}
        }
    }
    if !missing_idx.is_empty() {
        println!("missing indices: {}", slurm::array_spec(&missing_idx));
    }
    if corrupt > 0 {
        return Err(bad_input(format!(
            "{corrupt} corrupt point file(s) in {}: they are left untouched; move them away to \
             rerun those points",
            store::points_dir(dir).display()
        )));
    }
    Ok(ExitCode::SUCCESS)
}

fn collect_csv(dir: &Path, out: &Path, complete: bool) -> anyhow::Result<ExitCode> {
    if complete {
        let st = Status::read(dir).map_err(sweep_error)?;
        let (done, ..) = st.counts();
        if done < st.plan.points.len() {
            anyhow::bail!(
                "--complete: {} of {} points are not done; run `granclust sweep status --dir {}`",
                st.plan.points.len() - done,
                st.plan.points.len(),
                dir.display()
            );
        }
    }
    let summary = collect::collect(dir, out).map_err(sweep_error)?;
    eprintln!(
        "{}: {} rows{}",
        out.display(),
        summary.rows,
        if summary.missing.is_empty() {
            String::new()
        } else {
            format!(
                "; {} points not done and left out ({})",
                summary.missing.len(),
                slurm::array_spec(&summary.missing)
            )
        }
    );
    Ok(ExitCode::SUCCESS)
}

fn read_dataset(path: &Path) -> anyhow::Result<Vec<collect::DatasetRow>> {
    let rows = protocol::read_dataset(path).map_err(|e| {
        bad_input(format!(
            "{e}; give a CSV written by `granclust sweep collect`"
        ))
    })?;
    if rows.is_empty() {
        return Err(bad_input(format!(
            "{}: no rows; run and collect the sweep first",
            path.display()
        )));
    }
    Ok(rows)
}

fn protocol_name(rows: &[collect::DatasetRow]) -> String {
    let r = &rows[0];
    format!(
        "{} + {} periods, δt = {:.4e} s",
        r.transient,
        r.periods - r.transient,
        r.dt
    )
}

fn compare(reference: &Path, candidates: &[PathBuf]) -> anyhow::Result<ExitCode> {
    let reference_rows = read_dataset(reference)?;
    println!(
        "Reference: {} ({}, {} runs). Rule: a candidate agrees at a point when |Δ| ≤ the \
         reference's seed-to-seed SD for δmin and φcaged, and every candidate label equals \
         the reference majority. Δ = candidate mean − reference mean; \"paired\" = mean ± SD \
         of the per-seed difference (same seed: the same trajectory when δt is the same).",
        reference.display(),
        protocol_name(&reference_rows),
        reference_rows.len()
    );
    for path in candidates {
        let rows = read_dataset(path)?;
        let points = protocol::compare(&reference_rows, &rows);
        println!(
            "\n### {} ({}, {} runs)\n",
            path.display(),
            protocol_name(&rows),
            rows.len()
        );
        println!(
            "| N | A (mm) | θ/π | δmin ref | δmin cand | Δ | paired | ≤ SD | φcaged ref | \
             φcaged cand | Δ | paired | ≤ SD | KS labels | caging labels |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        let ms = |s: &protocol::Scatter| format!("{:+.4} ± {:.4}", s.mean, s.sd);
        let paired =
            |c: &protocol::CriterionComparison| c.paired.as_ref().map_or("—".to_string(), ms);
        let yes = |b: bool| if b { "yes" } else { "**no**" };
        let state = |l: u8| if l == 1 { "cluster" } else { "gas" };
        for p in &points {
            println!(
                "| {} | {} | {} | {} | {} | {:+.4} | {} | {} | {} | {} | {:+.4} | {} | {} | {}/{} {} | {}/{} {} |",
                p.n_particles,
                p.amplitude_mm,
                p.phase_shift_pi,
                ms(&p.delta_min.reference),
                ms(&p.delta_min.candidate),
                p.delta_min.difference(),
                paired(&p.delta_min),
                yes(p.delta_min.within_scatter()),
                ms(&p.phi_caged.reference),
                ms(&p.phi_caged.candidate),
                p.phi_caged.difference(),
                paired(&p.phi_caged),
                yes(p.phi_caged.within_scatter()),
                p.agree_ks.0,
                p.agree_ks.1,
                state(p.label_ks),
                p.agree_caging.0,
                p.agree_caging.1,
                state(p.label_caging),
            );
        }
        let agree = points.iter().filter(|p| p.agrees()).count();
        let cost = |rows: &[collect::DatasetRow]| rows.iter().map(|r| r.wall_seconds).sum::<f64>();
        println!(
            "\n{agree} of {} points agree. Cost: {:.0} s of runs (reference: {:.0} s).",
            points.len(),
            cost(&rows),
            cost(&reference_rows)
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn slurm_script(mut opts: SlurmOptions, missing_only: bool) -> anyhow::Result<ExitCode> {
    let dir = opts.dir.clone();
    let indices: Vec<usize> = if missing_only {
        let st = Status::read(&dir).map_err(sweep_error)?;
        st.plan
            .points
            .iter()
            .zip(&st.states)
            .filter(|(_, s)| !matches!(s, PointState::Done))
            .map(|(p, _)| p.index)
            .collect()
    } else {
        let plan = Plan::read(&dir).map_err(sweep_error)?;
        (0..plan.points.len()).collect()
    };
    let plan = Plan::read(&dir).map_err(sweep_error)?;
    opts.job_name = format!(
        "granclust-{}",
        plan.grid_name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            })
            .collect::<String>()
    );
    let script = slurm::sbatch_script(&opts, &indices).map_err(sweep_error)?;
    let log_dir = dir.join(slurm::SLURM_LOG_DIR);
    std::fs::create_dir_all(&log_dir)
        .with_context(|| format!("creating the task log folder {}", log_dir.display()))?;
    print!("{script}");
    Ok(ExitCode::SUCCESS)
}
