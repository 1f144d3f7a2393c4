//! `granclust bench`: engine throughput in particle-steps per second, for the
//! VIP-Gran cell at the default (auto) δt, from a fresh random insertion.

use std::process::ExitCode;
use std::time::Instant;

use granclust_dataset::host::{CpuTicks, HostCpu};
use granclust_dem::{SimConfig, World};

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
    // Validate every size first: bad input fails before any output.
    let mut setups = Vec::with_capacity(args.particles.len());
    for &n in &args.particles {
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
        let mut world = World::new(setup).map_err(bad_input)?;
        let before = load_average();
        let ticks = CpuTicks::now();
        let t0 = Instant::now();
        world.advance(steps)?;
        let wall = t0.elapsed().as_secs_f64();
        let share = HostCpu::since(ticks);
        let rate = n as f64 * steps as f64 / wall;
        let load = format!("{before} -> {}", load_average());
        if args.json {
            println!(
                "{}",
                serde_json::json!({
                    "n_particles": n, "threads": threads, "dt": dt, "steps": steps,
                    "periods": args.periods, "wall_seconds": wall,
                    "rebuilds": world.rebuild_count(), "particle_steps_per_second": rate,
                    "load_average": load, "host_cpu_percent": share,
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
