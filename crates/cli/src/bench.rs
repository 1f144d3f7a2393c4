//! `granclust bench`: engine throughput in particle-steps per second, for the
//! VIP-Gran cell at the default (auto) δt, from a fresh random insertion, or (`--state`)
//! from a saved bead state such as the clustered state, which `--save-state` writes after
//! a measurement from insertion.

use std::process::ExitCode;
use std::time::Instant;

use granclust_dataset::host::{CpuTicks, HostCpu};
use granclust_dem::{SimConfig, World, read_state};

use crate::error::bad_input;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Numbers of beads to measure (repeat or comma-separate). Default: 2214 and 5643.
    #[arg(long, value_delimiter = ',', default_values_t = [2214usize, 5643])]
    particles: Vec<usize>,
    /// Simulated excitation periods per measurement (≥ 1 recommended).
    #[arg(long, default_value_t = 1.0)]
    periods: f64,
    /// Worker threads; 0 = all cores.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Piston amplitude A (mm).
    #[arg(long, default_value_t = 5.0)]
    amplitude_mm: f64,
    /// Phase shift θ/π.
    #[arg(long, default_value_t = 1.0)]
    phase_pi: f64,
    /// Seed of the insertion.
    #[arg(long, default_value_t = granclust_dem::DEFAULT_SEED)]
    seed: u64,
    /// Print one JSON object per measurement instead of a table.
    #[arg(long)]
    json: bool,
    /// Measure from this bead state (`granclust_dem::state_file`, format 1) instead of an
    /// insertion: N is the file's, t = 0, contact histories relaxed, and `--warmup-steps`
    /// untimed steps before the measured periods.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["particles", "save_state"])]
    state: Option<std::path::PathBuf>,
    /// Untimed steps before the measurement from `--state` (the contacts rebuild their
    /// tangential springs).
    #[arg(long, default_value_t = 200, requires = "state")]
    warmup_steps: u64,
    /// After the measurement from insertion, write the final state there (one N only),
    /// e.g. the clustered state after `--periods 30`.
    #[arg(long, value_name = "FILE")]
    save_state: Option<std::path::PathBuf>,
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "n/a".into())
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    crate::checks::count("--threads", args.threads, true)?;
    if !(args.periods.is_finite() && args.periods > 0.0) {
        return Err(bad_input(format!(
            "--periods {} is invalid: allowed a number > 0; use e.g. --periods 1",
            args.periods
        )));
    }
    if args.save_state.is_some() && args.particles.len() != 1 {
        return Err(bad_input(format!(
            "--save-state needs one --particles value, not {}; e.g. --particles 5643",
            args.particles.len()
        )));
    }
    let state = match &args.state {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                bad_input(format!(
                    "cannot read the state file {}: {e}",
                    path.display()
                ))
            })?;
            let s = read_state(&text)
                .map_err(|e| bad_input(format!("state file {}: {e}", path.display())))?;
            Some(s)
        }
        None => None,
    };
    let sizes = match &state {
        Some(s) => vec![s.pos.len()],
        None => args.particles.clone(),
    };
    // Validate every size first: bad input fails before any output.
    let mut setups = Vec::with_capacity(sizes.len());
    for &n in &sizes {
        let mut cfg = SimConfig::vipgran(
            n,
            args.amplitude_mm * 1e-3,
            args.phase_pi * std::f64::consts::PI,
        );
        cfg.threads = args.threads;
        cfg.seed = args.seed;
        setups.push((n, cfg.validate().map_err(bad_input)?));
    }
    if !args.json {
        if let Some(path) = &args.state {
            println!(
                "from the state {} (t = 0, contact histories relaxed, {} untimed steps first)",
                path.display(),
                args.warmup_steps
            );
        }
        println!(
            "{:>6} {:>8} {:>12} {:>9} {:>10} {:>9} {:>14}  {:>16}  load (1/5/15 min)",
            "N",
            "threads",
            "dt (s)",
            "steps",
            "wall (s)",
            "rebuilds",
            "p-steps/s",
            "idle/steal (%)"
        );
    }
    for (n, setup) in setups {
        let steps = (args.periods * setup.steps_per_period() as f64)
            .round()
            .max(1.0) as u64;
        let dt = setup.dt();
        let threads = setup.threads();
        let mut world = match &state {
            Some(s) => {
                let mut w = World::from_state(setup, &s.pos, &s.vel, &s.spin).map_err(bad_input)?;
                w.advance(args.warmup_steps)?;
                w
            }
            None => World::new(setup).map_err(bad_input)?,
        };
        let before = load_average();
        let ticks = CpuTicks::now();
        let t0 = Instant::now();
        world.advance(steps)?;
        let wall = t0.elapsed().as_secs_f64();
        let share = HostCpu::since(ticks);
        let rate = n as f64 * steps as f64 / wall;
        let load = format!("{before} -> {}", load_average());
        if let Some(path) = &args.save_state {
            // Written whole, then renamed into place: never a half-written state file.
            let mut bytes = Vec::new();
            granclust_dem::write_state(&world, &mut bytes)?;
            crate::analyze::write_atomically(path, &bytes)?;
        }
        let from = args
            .state
            .as_ref()
            .map_or_else(|| "insertion".to_string(), |p| p.display().to_string());
        if args.json {
            println!(
                "{}",
                serde_json::json!({
                    "n_particles": n, "threads": threads, "dt": dt, "steps": steps,
                    "periods": args.periods, "wall_seconds": wall,
                    "rebuilds": world.rebuild_count(), "particle_steps_per_second": rate,
                    "load_average": load, "host_cpu_percent": share,
                    "from": from, "contacts": world.contact_count(),
                    // Each thread's share of the pair pass and each block of the bead
                    // pass, seconds from the pass's start to the share's end, summed
                    // since the world was made (the warm-up included): how even the load
                    // balance keeps them (zeros on one thread).
                    "share_seconds": world.share_seconds(),
                })
            );
        } else {
            let share = share.map_or_else(
                || "n/a".to_string(),
                |c| format!("{:.1} / {:.1}", c.idle, c.steal),
            );
            println!(
                "{n:>6} {threads:>8} {dt:>12.5e} {steps:>9} {wall:>10.3} {:>9} {rate:>14.4e}  {share:>16}  {load}",
                world.rebuild_count()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
