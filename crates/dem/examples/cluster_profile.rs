//! Profiling driver for the contact-heavy (clustered) and the dilute (gas) phase of
//! the VIP-Gran cell at N = 5643, A = 5 mm, θ = π.
//!
//! ```text
//! cargo run --release -p granclust-dem --example cluster_profile -- save STATE PERIODS
//!     run PERIODS periods from the seeded insertion (a cluster forms) and write the
//!     state to STATE (`granclust_dem::state_file`, format 1)
//! cargo run --release -p granclust-dem --example cluster_profile -- time STATE STEPS [OUT]
//!     load STATE (fresh contact history, t = 0) and time STEPS steps (after 200 untimed
//!     ones); OUT: write the final state there (to compare two engines bit for bit)
//! cargo run --release -p granclust-dem --example cluster_profile -- gas STEPS
//!     time STEPS steps from the seeded random insertion (dilute gas)
//! ```
//! `THREADS=k` sets the worker threads (default: all cores), `SKIN=s` the Verlet skin in
//! diameters (default: the engine's). Throughput is printed in particle-steps per second, with the list builds and the
//! contact count at the end.

use std::io::Write;
use std::time::Instant;

use granclust_dem::{SimConfig, World, read_state, write_state};

/// Beads of the densest cell.
const N: usize = 5643;
/// Piston amplitude A (m).
const AMPLITUDE: f64 = 0.005;

/// The cell; worker threads from the environment variable `THREADS` (default 0 = all cores).
fn setup() -> granclust_dem::SimSetup {
    let mut cfg = SimConfig::vipgran(N, AMPLITUDE, std::f64::consts::PI);
    cfg.threads = std::env::var("THREADS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(0);
    if let Some(skin) = std::env::var("SKIN").ok().and_then(|t| t.parse().ok()) {
        cfg.skin_diameters = skin;
    }
    cfg.validate().expect("valid VIP-Gran config")
}

fn report(label: &str, w: &World, steps: u64, wall: f64) {
    println!(
        "{label}: N = {}, {steps} steps in {wall:.3} s = {:.4e} particle-steps/s, {} list builds, {} contacts, {:.2} list neighbours per bead",
        w.len(),
        w.len() as f64 * steps as f64 / wall,
        w.rebuild_count(),
        w.contact_count(),
        (0..w.len()).map(|i| w.neighbours(i).len()).sum::<usize>() as f64 / w.len() as f64
    );
    let s = w.share_seconds();
    if s.pairs.len() > 1 {
        let show = |v: &[f64]| {
            v.iter()
                .map(|t| format!("{t:.3}"))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        println!(
            "  seconds of work per share since the state was loaded: pair pass {} s, bead pass {} s",
            show(&s.pairs),
            show(&s.beads)
        );
    }
}

/// Writes the state in the format of [`granclust_dem::state_file`].
fn save(w: &World, path: &str) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write_state(w, &mut f)?;
    f.flush()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("save") if args.len() == 3 => {
            let periods: f64 = args[2].parse()?;
            let s = setup();
            let steps = (periods * s.steps_per_period() as f64).round() as u64;
            let mut w = World::new(s)?;
            let t0 = Instant::now();
            w.advance(steps)?;
            report("formation", &w, steps, t0.elapsed().as_secs_f64());
            save(&w, &args[1])?;
        }
        Some("time") if args.len() == 3 || args.len() == 4 => {
            let steps: u64 = args[2].parse()?;
            let s = read_state(&std::fs::read_to_string(&args[1])?)?;
            let mut w = World::from_state(setup(), &s.pos, &s.vel, &s.spin)?;
            w.advance(200)?;
            let t0 = Instant::now();
            w.advance(steps)?;
            report("cluster", &w, steps, t0.elapsed().as_secs_f64());
            if let Some(out) = args.get(3) {
                save(&w, out)?;
            }
        }
        Some("gas") if args.len() == 2 => {
            let steps: u64 = args[1].parse()?;
            let mut w = World::new(setup())?;
            w.advance(200)?;
            let t0 = Instant::now();
            w.advance(steps)?;
            report("gas", &w, steps, t0.elapsed().as_secs_f64());
        }
        _ => {
            return Err(
                "usage: cluster_profile save STATE PERIODS | time STATE STEPS [OUT] | gas STEPS"
                    .into(),
            );
        }
    }
    Ok(())
}
