//! `granclust simulate`: one DEM run of the VIP-Gran cell with the clustering
//! criteria computed live on every analysed frame.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use granclust_dataset::grid::Physics;
use granclust_dataset::{RunConfig, RunError, RunOptions, RunRecord, run_point_with};
use granclust_rods::Shape;
use indicatif::{ProgressBar, ProgressStyle};

use crate::error::bad_input;

/// Time step: `auto` (from the Hertz collision time) or seconds.
#[derive(Clone, Copy, Debug)]
pub enum DtArg {
    Auto,
    Seconds(f64),
}

impl std::str::FromStr for DtArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Self::Auto);
        }
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(Self::Seconds(v)),
            _ => Err(format!(
                "'{s}' is neither 'auto' nor a positive time step in seconds (e.g. 5e-6)"
            )),
        }
    }
}

#[derive(clap::Args, Debug)]
#[command(
    about = "Run one DEM simulation of the cell and print its clustering criteria",
    long_about = "Run one DEM simulation of the VIP-Gran cell (N beads between two pistons, \
        x1 = +Lx/2 + A sin(2πFt), x2 = −Lx/2 + A sin(2πFt + θ)), discard the transient, and \
        compute the KS criterion (δmin) and the Voronoi caging criterion (φcaged) on every \
        analysed frame while it runs.\n\nExample: granclust simulate --particles 2214 \
        --amplitude-mm 4 --phase-pi 1 --periods 20 --transient 10 --out run.json"
)]
pub struct Args {
    /// Number of beads N (SPEC range 1834 … 5643).
    #[arg(long, default_value_t = 5643)]
    particles: usize,
    /// Piston amplitude A (mm).
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    amplitude_mm: f64,
    /// Phase shift between the pistons in units of π (θ = P·π): 0 = in phase, 1 = anti-phase.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    phase_pi: f64,
    /// Excitation frequency F (Hz).
    #[arg(long, default_value_t = 15.0, allow_negative_numbers = true)]
    frequency_hz: f64,
    /// Total excitation periods, transient included.
    #[arg(long, default_value_t = 120)]
    periods: u32,
    /// Transient periods discarded before the analysis.
    #[arg(long, default_value_t = 60)]
    transient: u32,
    /// Analysed frames (phases) per period.
    #[arg(long, default_value_t = 60)]
    frames_per_period: u32,
    /// Time step: `auto` (from the Hertz collision time, printed) or seconds.
    #[arg(long, default_value = "auto")]
    dt: DtArg,
    /// Seed of the insertion and the initial velocities.
    #[arg(long, default_value_t = granclust_dataset::DEFAULT_SEED)]
    seed: u64,
    /// Worker threads (0 = all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Voronoi caging on every m-th analysed period (all phases kept); 1 = every period.
    /// The default 10 keeps the criteria a small part of a run's wall time.
    #[arg(long, default_value_t = 10)]
    caging_every: u32,
    /// `full`: every period of the protocol; `decided`: end the transient once the packing
    /// profile is stationary (from 20 periods; --transient is the maximum), then the analysis at
    /// the first 10th analysed period where δmin and φcaged both lie 3 standard errors beyond
    /// their thresholds; a run undecided after as many analysed periods as the protocol's goes
    /// on to the protocol's end and reports its window (the record says when and why, as
    /// `stopped_after` and `stop_decision`; docs/explore.md, "Stopping when decided").
    #[arg(long, value_enum, default_value = "full")]
    stop: StopArg,
    /// Stop as unstable when an overlap exceeds this fraction of d (allowed: (0, 0.5]). The
    /// default is every grid's (the shipped dataset's): with Y = 5 MPa a head-on impact at
    /// ~1.4 m/s reaches 0.1 d, which dilute, strongly driven gases reach physically.
    #[arg(long, default_value_t = granclust_dem::config::DEFAULT_MAX_OVERLAP_FRACTION)]
    max_overlap: f64,
    /// Write LAMMPS-style text dump frames here (OVITO and `granclust analyze` read them).
    #[arg(long)]
    dump: Option<PathBuf>,
    /// Dump every K-th frame (frames are 1/(F·frames-per-period) apart, transient included).
    #[arg(long, default_value_t = 1)]
    dump_every: u32,
    /// Write the run record (config, seed, version, cost, criteria, per-frame stats) as JSON.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Do not draw the progress bar.
    #[arg(long)]
    quiet: bool,
    /// The run's physics from the `[physics]` table of this TOML file, as grids and explore
    /// specs take it (frequency_hz, gravity, max_overlap_fraction, material.*, cell.*,
    /// contact.*; a file of the table's keys alone also reads). Its frequency_hz and
    /// max_overlap_fraction replace --frequency-hz and --max-overlap.
    #[arg(long, value_name = "FILE.toml")]
    physics: Option<PathBuf>,
    /// One key of the `[physics]` table, on top of --physics: e.g.
    /// `--set material.shear_modulus=1.923e6`, `--set frequency_hz=30` (repeatable; the value
    /// in TOML, a bare word as a string).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Particle shape: `sphere` (the beads) or `spherocylinder` (rods, with --aspect-ratio;
    /// the rod engine). Overrides a `shape` key of --physics (`shape = { kind =
    /// "spherocylinder", aspect_ratio = 5.0 }`). Default: sphere.
    #[arg(long, value_enum)]
    shape: Option<ShapeArg>,
    /// Aspect ratio ℓ = (L + d)/d of the rods, in [1, 50] and at most half the smallest cell
    /// dimension over d (with --shape spherocylinder).
    #[arg(long, allow_negative_numbers = true)]
    aspect_ratio: Option<f64>,
    /// With rods: the number of rods. Default: as many as fill the volume of --particles beads
    /// (the dataset's N keeps its fill fraction).
    #[arg(long)]
    rods: Option<usize>,
}

/// The `--shape` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShapeArg {
    Sphere,
    Spherocylinder,
}

impl Args {
    /// The run's physics: `--physics` and `--set` over the flags, and the `shape` key of
    /// --physics (the beads' physics has no such key: it is taken out first).
    fn physics(&self) -> anyhow::Result<(Physics, Option<Shape>)> {
        let text = match &self.physics {
            None => None,
            Some(p) => Some(
                std::fs::read_to_string(p)
                    .map_err(|e| bad_input(format!("--physics {}: {e}", p.display())))?,
            ),
        };
        let source = self
            .physics
            .as_ref()
            .map_or_else(|| "--set".to_string(), |p| p.display().to_string());
        let (text, shape) = match text {
            None => (None, None),
            Some(t) => {
                let (rest, shape) = crate::simulate_rods::split_shape(&t, &source)?;
                (Some(rest), shape)
            }
        };
        let physics = Physics::from_table(
            text.as_deref(),
            &source,
            &self.sets,
            &[
                ("frequency_hz", self.frequency_hz),
                ("max_overlap_fraction", self.max_overlap),
            ],
        )
        .map_err(bad_input)?;
        Ok((physics, shape))
    }

    fn run_config(&self) -> anyhow::Result<(RunConfig, Option<Shape>)> {
        let (physics, shape) = self.physics()?;
        Ok((physics.apply_to(self.flags_config()), shape))
    }

    /// The rods' aspect ratio, or `None` for beads: --shape and --aspect-ratio over the
    /// `shape` of --physics.
    fn rod_aspect_ratio(&self, file: Option<Shape>) -> anyhow::Result<Option<f64>> {
        let from_file = file.and_then(|s| s.aspect_ratio());
        match (self.shape, self.aspect_ratio) {
            (Some(ShapeArg::Spherocylinder), Some(l)) => Ok(Some(l)),
            (Some(ShapeArg::Spherocylinder), None) => from_file.map(Some).ok_or_else(|| {
                bad_input(
                    "--shape spherocylinder needs --aspect-ratio: allowed [1, 50]; use e.g. --aspect-ratio 5",
                )
            }),
            (Some(ShapeArg::Sphere), Some(l)) => Err(bad_input(format!(
                "--aspect-ratio {l} with --shape sphere: an aspect ratio is for rods; add --shape spherocylinder or leave --aspect-ratio out"
            ))),
            (Some(ShapeArg::Sphere), None) => Ok(None),
            (None, Some(l)) if from_file.is_none() => Err(bad_input(format!(
                "--aspect-ratio {l} without --shape spherocylinder: add --shape spherocylinder"
            ))),
            (None, Some(l)) => Ok(Some(l)),
            (None, None) => Ok(from_file),
        }
    }

    fn flags_config(&self) -> RunConfig {
        RunConfig {
            n_particles: self.particles,
            amplitude_mm: self.amplitude_mm,
            phase_shift_pi: self.phase_pi,
            frequency_hz: self.frequency_hz,
            periods: self.periods,
            transient: self.transient,
            frames_per_period: self.frames_per_period,
            dt_s: match self.dt {
                DtArg::Auto => None,
                DtArg::Seconds(s) => Some(s),
            },
            seed: self.seed,
            caging_every: self.caging_every,
            stop: match self.stop {
                StopArg::Full => granclust_dataset::record::Stop::Full,
                StopArg::Decided => granclust_dataset::record::Stop::Decided,
            },
            gravity: [0.0; 3],
            max_overlap_fraction: self.max_overlap,
            ..RunConfig::default()
        }
    }
}

/// A file written through a temporary sibling, synced and renamed into place only on success
/// (the one atomic writer's [`granclust_cell::atomic::Pending`]).
pub struct AtomicFile(granclust_cell::atomic::Pending);

impl AtomicFile {
    pub fn create(path: &Path) -> anyhow::Result<Self> {
        granclust_cell::atomic::Pending::create(path, true)
            .map(Self)
            .map_err(|e| {
                bad_input(format!(
                    "cannot write {}: {} (does the folder {} exist and is it writable?)",
                    path.display(),
                    e.source,
                    e.path.display()
                ))
            })
    }

    pub fn writer(&mut self) -> &mut File {
        self.0.file()
    }

    /// A second handle on the same temporary file (shared offset).
    pub fn handle(&self) -> anyhow::Result<File> {
        Ok(self.0.handle()?)
    }

    pub fn commit(self) -> anyhow::Result<()> {
        Ok(self.0.commit()?)
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (cfg, file_shape) = args.run_config()?;
    crate::checks::count("--threads", args.threads, true)?;
    match args.rod_aspect_ratio(file_shape)? {
        Some(aspect_ratio) => {
            return crate::simulate_rods::run(
                &cfg,
                args.threads,
                crate::simulate_rods::RodArgs {
                    aspect_ratio,
                    rods: args.rods,
                    dump: args.dump.as_deref(),
                    dump_every: args.dump_every,
                    out: args.out.as_deref(),
                    quiet: args.quiet,
                },
            );
        }
        None if args.rods.is_some() => {
            return Err(bad_input(
                "--rods is for rods: add --shape spherocylinder --aspect-ratio L, or use --particles for beads",
            ));
        }
        None => {}
    }
    // Check and open outputs first: a bad path fails before hours of computing.
    if let Some(p) = &args.out {
        crate::checks::output_file("--out", p)?;
    }
    if let Some(p) = &args.dump {
        crate::checks::output_file("--dump", p)?;
    }
    let out = args.out.as_deref().map(AtomicFile::create).transpose()?;
    let dump = args.dump.as_deref().map(AtomicFile::create).transpose()?;
    let mut dump_writer = match &dump {
        Some(d) => Some(BufWriter::new(d.handle()?)),
        None => None,
    };

    eprintln!(
        "granclust simulate: N = {}, A = {} mm, θ = {}π, F = {} Hz, {} periods ({} transient), \
         {} frames/period, seed {}{}",
        cfg.n_particles,
        cfg.amplitude_mm,
        cfg.phase_shift_pi,
        cfg.frequency_hz,
        cfg.periods,
        cfg.transient,
        cfg.frames_per_period,
        cfg.seed,
        if args.seed == granclust_dataset::DEFAULT_SEED {
            " (default)"
        } else {
            ""
        }
    );
    let sim = granclust_dataset::run::sim_config(&cfg, args.threads);
    match sim.validate() {
        Ok(setup) => eprintln!(
            "δt = {:.4e} s ({}; Hertz collision time {:.4e} s → {:.0} steps per collision)",
            setup.dt(),
            if cfg.dt_s.is_none() { "auto" } else { "--dt" },
            setup.collision_time(),
            setup.collision_time() / setup.dt()
        ),
        Err(e) => return Err(bad_input(e)),
    }

    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(cfg.periods as u64 * 100)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40.cyan/blue} {msg} periods  [{elapsed_precise} < {eta_precise}]  {prefix}",
        )
        .expect("valid template"),
    );
    let opts = RunOptions {
        threads: args.threads,
        dump: dump_writer.as_mut().map(|w| w as &mut dyn Write),
        dump_every: args.dump_every,
        cancel: None,
        frames: None,
    };
    let result = run_point_with(&cfg, opts, &mut |p| {
        bar.set_position((p.periods_done * 100.0) as u64);
        bar.set_message(format!("{:.1}/{}", p.periods_done, p.periods_total));
        bar.set_prefix(format!(
            "{:.2e} particle-steps/s",
            p.particle_steps_per_second
        ));
    });
    bar.finish_and_clear();
    let record = match result {
        Ok(r) => r,
        Err(RunError::Config(msg)) => return Err(bad_input(msg)),
        Err(RunError::Io(e)) => return Err(dump_failed(args.dump.as_deref(), &e)),
        Err(e) => return Err(e.into()),
    };
    if let Some(w) = dump_writer {
        w.into_inner()
            .map_err(|e| dump_failed(args.dump.as_deref(), e.error()))?;
    }
    if let Some(d) = dump {
        d.commit()?;
    }
    print_summary(&record);
    if let Some(mut out) = out {
        serde_json::to_writer_pretty(BufWriter::new(out.writer()), &record)?;
        out.commit()?;
        eprintln!("wrote {}", args.out.as_ref().expect("set").display());
    }
    Ok(ExitCode::SUCCESS)
}

/// A dump that could not be written: one message, naming the file (a full disk says "No space
/// left on device" once).
fn dump_failed(path: Option<&Path>, e: &std::io::Error) -> anyhow::Error {
    match path {
        Some(p) => anyhow::anyhow!("writing the dump {}: {e}", p.display()),
        None => anyhow::anyhow!("writing the dump: {e}"),
    }
}

fn print_summary(r: &RunRecord) {
    let deg = |psi: f64| psi.to_degrees();
    let host = r.host_cpu_percent.map_or_else(String::new, |h| {
        format!("  (machine: {:.0} % idle, {:.0} % steal)", h.idle, h.steal)
    });
    println!(
        "steps {}  wall {:.1} s  ({:.1} s criteria)  {:.3e} particle-steps/s  on {} threads{host}",
        r.steps, r.wall_seconds, r.criteria_seconds, r.particle_steps_per_second, r.threads
    );
    if let Some(d) = &r.stop_decision {
        if let Some(t) = &d.transient {
            let last = t
                .tests
                .last()
                .map_or_else(String::new, |(p, t)| format!(", Welch t = {t:+.2} at {p}"));
            println!(
                "transient: {} of at most {} periods ({}{last}; --stop decided)",
                t.periods,
                r.config.transient,
                if t.stationary {
                    "the profile stationary"
                } else {
                    "never found stationary"
                }
            );
        }
        let why = format!(
            "δmin = {:+.4} ± {:.4}, φcaged = {:.4} ± {:.4} (each must lie {} standard errors from 0 and 0.05)",
            d.delta_min, d.delta_min_error, d.phi_caged, d.phi_caged_error, d.z
        );
        let max = r.config.periods - r.config.transient;
        match r.stopped_after {
            Some(a) if d.decided && d.periods == a => println!(
                "stopped after {a} of {max} analysed periods: δmin and φcaged both decided (--stop decided): {why}"
            ),
            _ if d.full_window => println!(
                "undecided after {} periods of its own window: went on to the protocol's end and reports the grid's {max} analysed periods (--stop decided): {why}",
                d.periods
            ),
            _ => println!(
                "ran every analysed period ({max}): still undecided after {} (--stop decided): {why}",
                d.periods
            ),
        }
    }
    println!(
        "KS      δmin = {:+.4}  at ψ = {:.0}°  (fixed window: {:+.4})  → {}",
        r.delta_min,
        deg(r.delta_min_phase),
        r.delta_min_fixed,
        r.state_ks
    );
    println!(
        "caging  φcaged = {:.4}  at ψ = {:.0}°  → {}",
        r.phi_caged,
        deg(r.phi_caged_phase),
        r.state_caging
    );
    // The frame-wise estimators (docs/physics.md, "The two KS estimators").
    let state =
        |v: Option<f64>, c: &granclust_criteria::Definition| v.map_or("—", |v| c.state(v));
    let at =
        |psi: Option<f64>| psi.map_or_else(String::new, |p| format!("  at ψ = {:.0}°", deg(p)));
    println!(
        "frame-wise  δmin = {:+.4}{}  → {};  φcaged = {:.4}{}  → {}",
        r.delta_min_frame.unwrap_or(f64::NAN),
        at(r.delta_min_frame_phase),
        state(r.delta_min_frame, &granclust_criteria::KS_FRAME),
        r.phi_caged_frame.unwrap_or(f64::NAN),
        at(r.phi_caged_frame_phase),
        state(r.phi_caged_frame, &granclust_criteria::CAGING_FRAME)
    );
    if let Some(d) = &r.dynamics {
        println!(
            "dynamic  immobile layers = {:.3}  → {};  energy transport R = {:.3}  → {};  \
             T centre/pistons = {:.3};  collisions {:.1} /s per bead",
            r.immobile_layers.unwrap_or(f64::NAN),
            state(r.immobile_layers, &granclust_criteria::IMMOBILE),
            r.transport_ratio.unwrap_or(f64::NAN),
            state(r.transport_ratio, &granclust_criteria::TRANSPORT),
            d.temperature_ratio.unwrap_or(f64::NAN),
            d.collision_rate_mean.unwrap_or(f64::NAN),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_while_dumping_says_so_once_naming_the_dump() {
        let full = std::io::Error::from_raw_os_error(28);
        let e = dump_failed(Some(Path::new("runs/run.dump")), &full);
        let text = format!("{e:#}");
        assert_eq!(text.matches("No space left on device").count(), 1, "{text}");
        assert!(text.contains("runs/run.dump"), "{text}");
        // The run's own error, as a chain, says it once too.
        let run = anyhow::Error::new(RunError::from(std::io::Error::from_raw_os_error(28)));
        let text = format!("{run:#}");
        assert_eq!(text.matches("No space left on device").count(), 1, "{text}");
    }
}

/// `--stop`.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum StopArg {
    Full,
    Decided,
}
