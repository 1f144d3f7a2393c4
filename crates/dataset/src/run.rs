//! One run (SPEC §1 "Protocol of one run"): random insertion, `transient`
//! periods discarded, then `periods − transient` analysed periods with
//! `frames_per_period` frames each, the criteria computed live on every frame
//! (no trajectory storage), and the record.
//!
//! Frame `j` of period `p` is taken at `t = (p + j / frames) / F`, on the step
//! nearest to that time (exactly on it for `--dt auto`, which puts an integer
//! number of steps in a frame interval). The criteria receive the walls at the
//! frame's actual time, so a frame is never analysed against a wrong gap.

use std::io::Write;
use std::time::Instant;

use granclust_analysis::{
    CriteriaAccumulator, CriteriaConfig, DynamicsAccumulator, DynamicsConfig, Frame, Motion, Walls,
};
use granclust_dem::{DtChoice, SimConfig, World};
use thiserror::Error;

use crate::record::{PeriodStats, RunConfig, RunRecord, Stop};

/// The code version written into every record and printed by `granclust --version`:
/// `CARGO_PKG_VERSION+git hash` (`-dirty` when built from uncommitted sources).
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "+", env!("GRANCLUST_GIT_HASH"));

/// [`VERSION`] as a `String`.
pub fn version() -> String {
    VERSION.to_string()
}

/// Progress of a run, reported once per frame interval.
#[derive(Clone, Copy, Debug)]
pub struct RunProgress {
    /// Periods done (fractional).
    pub periods_done: f64,
    /// Total periods of the run.
    pub periods_total: u32,
    /// Throughput so far (particle-steps per second).
    pub particle_steps_per_second: f64,
}

/// Why a run failed.
#[derive(Debug, Error)]
pub enum RunError {
    /// The configuration is invalid (bad input): the message names the value,
    /// the allowed range and the fix.
    #[error("{0}")]
    Config(String),
    /// The simulation became unstable or the analysis failed.
    #[error("{0}")]
    Failed(String),
    /// Writing the trajectory dump failed. The message holds the I/O error's, so the error
    /// names no source of its own (a full chain then says "No space left on device" once).
    #[error("writing the dump: {0}")]
    Io(std::io::Error),
    /// [`RunOptions::cancel`] was set (Ctrl-C in the Python package).
    #[error("cancelled after {0} frames")]
    Cancelled(u64),
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// Options that change how a run is executed, not its result.
pub struct RunOptions<'a> {
    /// Engine worker threads; 0 = all cores. Results do not depend on it.
    pub threads: usize,
    /// Where to write LAMMPS-style text dump frames, if anywhere.
    pub dump: Option<&'a mut dyn Write>,
    /// Dump every K-th frame (frames are 1/(F·frames_per_period) apart,
    /// transient included). Default: 1.
    pub dump_every: u32,
    /// Checked once per frame: when set, the run stops with [`RunError::Cancelled`].
    pub cancel: Option<&'a std::sync::atomic::AtomicBool>,
    /// Called with each frame's time and bead positions (x, y, z by bead id, m) at the dump's
    /// cadence (every `dump_every`-th frame, transient included): the frames of the Python
    /// package, without a text dump between.
    pub frames: Option<&'a mut FrameSink<'a>>,
}

/// What [`RunOptions::frames`] calls: `(time, [x, y, z])`.
pub type FrameSink<'a> = dyn FnMut(f64, [&[f64]; 3]) + 'a;

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            threads: 0,
            dump: None,
            dump_every: 1,
            cancel: None,
            frames: None,
        }
    }
}

/// The engine configuration of a run (SPEC §1 values, the run's N, A, θ, F,
/// δt and seed).
pub fn sim_config(cfg: &RunConfig, threads: usize) -> SimConfig {
    let mut sim = SimConfig::vipgran(
        cfg.n_particles,
        granclust_cell::mm_to_m(cfg.amplitude_mm),
        granclust_cell::pi_to_rad(cfg.phase_shift_pi),
    );
    sim.frequency = cfg.frequency_hz;
    sim.dt = match cfg.dt_s {
        None => DtChoice::Auto,
        Some(dt) => DtChoice::Fixed(dt),
    };
    sim.frames_per_period = cfg.frames_per_period;
    sim.seed = cfg.seed;
    sim.threads = threads;
    sim.gravity = cfg.gravity;
    sim.max_overlap_fraction = cfg.max_overlap_fraction;
    sim.material = cfg.material.clone();
    sim.cell = cfg.cell.clone();
    sim.contact = cfg.contact;
    sim
}

/// The dynamic observables' options for a run: the run's bead (mass, diameter, solid-sphere
/// inertia 2/5 m r², restitution) and the profile's 40 slabs.
pub fn dynamics_config(cfg: &RunConfig, frames_per_period: usize) -> DynamicsConfig {
    let m = &cfg.material;
    DynamicsConfig {
        slices: CriteriaConfig::default().slices,
        phases: frames_per_period,
        mass: m.mass(),
        inertia: granclust_dem::world::SPHERE_INERTIA_FACTOR * m.mass() * m.radius() * m.radius(),
        diameter: m.diameter,
        restitution: m.restitution,
    }
}

/// Checks the protocol fields that the engine does not see.
fn check_protocol(cfg: &RunConfig) -> Result<(), RunError> {
    if cfg.periods == 0 {
        return Err(RunError::Config(
            "--periods 0: a run needs at least 1 period; use e.g. --periods 120".into(),
        ));
    }
    if cfg.transient >= cfg.periods {
        return Err(RunError::Config(format!(
            "--transient {}: must be below --periods {} so that at least one period is analysed; \
             use e.g. --transient {}",
            cfg.transient,
            cfg.periods,
            cfg.periods / 2
        )));
    }
    if cfg.frames_per_period < 2 {
        return Err(RunError::Config(format!(
            "--frames-per-period {}: need at least 2 phases per period; use 60 (the default)",
            cfg.frames_per_period
        )));
    }
    if cfg.caging_every == 0 {
        return Err(RunError::Config(
            "--caging-every 0: must be ≥ 1 (1 = Voronoi caging on every analysed period)".into(),
        ));
    }
    Ok(())
}

/// One analysis window of a run: the criteria, the dynamic observables and the engine's health
/// per period, from period `first` (the end of the transient) on.
struct Window {
    first: u32,
    criteria: CriteriaAccumulator,
    dynamics: DynamicsAccumulator,
    stats: Vec<PeriodStats>,
}

impl Window {
    fn new(cfg: &RunConfig, first: u32) -> Result<Self, RunError> {
        let frames = cfg.frames_per_period as usize;
        let criteria_cfg = CriteriaConfig {
            phases: frames,
            caging_every: cfg.caging_every as usize,
            ..CriteriaConfig::default()
        };
        Ok(Self {
            first,
            criteria: CriteriaAccumulator::new(criteria_cfg)
                .map_err(|e| RunError::Config(e.to_string()))?,
            dynamics: DynamicsAccumulator::new(dynamics_config(cfg, frames))
                .map_err(|e| RunError::Config(e.to_string()))?,
            // The per-period stats grow as periods arrive; the preallocation is bounded so that
            // a request for billions of periods fails as a long run, not as an allocation abort.
            stats: Vec::with_capacity(((cfg.periods - cfg.transient) as usize).min(1 << 20)),
        })
    }

    /// Adds the frame at `phase` of `period` (≥ `first`), with its caged fraction on the
    /// window's caging periods.
    fn add(
        &mut self,
        world: &World,
        period: u32,
        phase: usize,
        frame: &Frame,
        caged: Option<f64>,
    ) -> Result<(), RunError> {
        let failed = |e: granclust_analysis::AnalysisError| {
            RunError::Failed(format!("frame at t = {} s: {e}", world.time()))
        };
        let analysed = (period - self.first) as usize;
        // The static criteria on one thread, the dynamic observables and the frame's
        // energy and overlap on another: independent accumulators, each fed in frame order
        // as before (so the same bits), in the wall time of the longer one instead of both
        // one after the other, while the engine's threads wait for the next frame.
        let Window {
            criteria, dynamics, ..
        } = self;
        let (static_part, dynamic_part) = world.install(|| {
            rayon::join(
                || criteria.add_frame_with_caged(analysed, phase, frame, caged),
                || {
                    let (spin_x, spin_y, spin_z) = world.spin();
                    let opened = world.contacts_opened();
                    dynamics.add_frame(
                        analysed,
                        phase,
                        frame,
                        &Motion {
                            v: [world.vx(), world.vy(), world.vz()],
                            spin: Some([spin_x, spin_y, spin_z]),
                            contacts_opened: Some(&opened),
                            ids: None,
                        },
                    )?;
                    Ok((world.kinetic_energy(), world.max_overlap()))
                },
            )
        });
        static_part.map_err(failed)?;
        let (kinetic_energy, max_overlap) = dynamic_part.map_err(failed)?;
        let frames = self.criteria.config().phases;
        if phase == 0 || self.stats.is_empty() {
            self.stats.push(PeriodStats {
                time: world.time(),
                kinetic_energy: 0.0,
                max_overlap: 0.0,
            });
        }
        let last = self.stats.last_mut().expect("pushed above");
        last.kinetic_energy += kinetic_energy / frames as f64;
        last.max_overlap = last.max_overlap.max(max_overlap);
        Ok(())
    }
}

/// Runs one point with default options.
pub fn run_point(
    cfg: &RunConfig,
    progress: &mut dyn FnMut(RunProgress),
) -> Result<RunRecord, RunError> {
    run_point_with(cfg, RunOptions::default(), progress)
}

/// Runs one point: simulation, live criteria, record.
pub fn run_point_with(
    cfg: &RunConfig,
    mut opts: RunOptions<'_>,
    progress: &mut dyn FnMut(RunProgress),
) -> Result<RunRecord, RunError> {
    if cfg.shape != granclust_rods::config::Shape::Sphere {
        check_protocol(cfg)?;
        if opts.dump.is_some() || opts.frames.is_some() {
            return Err(RunError::Config(
                "a rod run's dump and frames come from `granclust simulate --shape spherocylinder --dump`; run_point writes rod records only".into(),
            ));
        }
        let threads = if opts.threads == 0 {
            rayon::current_num_threads()
        } else {
            opts.threads
        };
        let record = crate::rods::run_point(cfg, threads)?;
        progress(RunProgress {
            periods_done: cfg.periods as f64,
            periods_total: cfg.periods,
            particle_steps_per_second: record.particle_steps_per_second,
        });
        return Ok(record);
    }
    let started = Instant::now();
    let ticks = crate::host::CpuTicks::now();
    check_protocol(cfg)?;
    let sim = sim_config(cfg, opts.threads);
    let setup = sim
        .validate()
        .map_err(|e| RunError::Config(e.to_string()))?;
    let dt = setup.dt();
    let collision_time = setup.collision_time();
    let fill_fraction = setup.fill_fraction();
    let mut world = World::new(setup).map_err(|e| RunError::Config(e.to_string()))?;
    let threads = if opts.threads == 0 {
        rayon::current_num_threads()
    } else {
        opts.threads
    };

    let frames = cfg.frames_per_period as usize;
    let frame_interval = 1.0 / (cfg.frequency_hz * frames as f64);
    let total_frames = cfg.periods as u64 * frames as u64;
    let n = world.len();
    let mut criteria_seconds = 0.0;
    let dump_every = opts.dump_every.max(1) as u64;
    let analysed_total = cfg.periods - cfg.transient;
    let mut stopped_after = None;
    let mut last_decision: Option<StopDecision> = None;
    // The analysis window: from the grid's transient, or with stop = "decided" from the period
    // where the transient watch finds the profile stationary (crate::stop).
    let mut window = (cfg.stop == Stop::Full || cfg.transient == 0)
        .then(|| Window::new(cfg, cfg.transient))
        .transpose()?;
    let mut watch =
        (window.is_none()).then(|| crate::stop::TransientWatch::new(frames, cfg.transient));
    let mut transient_end: Option<TransientEnd> = None;
    // A decided run whose transient ended early also keeps the grid's window, from the grid's
    // transient on: what it reports when its own window stays undecided.
    let mut reference: Option<Window> = None;
    let mut window_open = true;

    for k in 0..total_frames {
        if opts
            .cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Err(RunError::Cancelled(k));
        }
        // Frame k sits at t = k · frame_interval: advance to the step nearest to it.
        let target_step = (k as f64 * frame_interval / dt).round() as u64;
        if world.step_count() < target_step {
            world
                .advance(target_step - world.step_count())
                .map_err(|e| RunError::Failed(e.to_string()))?;
        }
        if let Some(dump) = opts.dump.as_deref_mut()
            && k % dump_every == 0
        {
            world.write_lammps_dump(&mut &mut *dump)?;
        }
        if let Some(sink) = opts.frames.as_deref_mut()
            && k % dump_every == 0
        {
            sink(world.time(), [world.x(), world.y(), world.z()]);
        }
        let period = (k / frames as u64) as u32;
        let phase = (k % frames as u64) as usize;
        let last_phase = phase == frames - 1;
        let t0 = Instant::now();
        let frame = Frame {
            time: world.time(),
            x: world.x(),
            y: world.y(),
            z: world.z(),
            radius: world.radius(),
            walls: Walls::from_array(world.walls()),
        };
        if window.is_none()
            && let Some(w) = watch.as_mut()
        {
            w.add_frame(phase, &frame);
            if last_phase && let Some(end) = w.close_period() {
                window = Some(Window::new(cfg, end.periods)?);
                if end.periods < cfg.transient {
                    reference = Some(Window::new(cfg, cfg.transient)?);
                }
                transient_end = Some(end);
            }
        } else if let Some(w) = window.as_mut() {
            let own = window_open && period >= w.first;
            let grid = reference.as_ref().is_some_and(|r| period >= r.first);
            // One Voronoi pass for both windows where both sample caging on this period.
            let need = |w: &Window| w.criteria.is_caging_period((period - w.first) as usize);
            let caged = if (own && need(w)) || (grid && reference.as_ref().is_some_and(need)) {
                Some(
                    world
                        .install(|| w.criteria.caged_fraction(&frame))
                        .map_err(|e| {
                            RunError::Failed(format!("frame at t = {} s: {e}", world.time()))
                        })?,
                )
            } else {
                None
            };
            if own {
                w.add(&world, period, phase, &frame, caged.filter(|_| need(w)))?;
            }
            if grid && let Some(r) = reference.as_mut() {
                let c = caged.filter(|_| need(r));
                r.add(&world, period, phase, &frame, c)?;
            }
            // With stop = "decided": after every 10th period of its window, the criteria of the
            // periods so far (those a run of exactly that length reports).
            let done = period + 1 - w.first;
            if own
                && cfg.stop == Stop::Decided
                && last_phase
                && done.is_multiple_of(STOP_EVERY)
                && (done < analysed_total || reference.is_some())
                && let Ok(c) = world.install(|| w.criteria.finish())
            {
                let d = stop_decision(c.delta_min, c.phi_caged, &c.series, done);
                if d.decided {
                    stopped_after = Some(done);
                }
                last_decision = Some(d);
            }
            if own && last_phase && done == analysed_total && stopped_after.is_none() {
                // Undecided over a window of the protocol's length: a window that started
                // early gives way to the grid's, which runs to the protocol's end.
                window_open = false;
            }
        }
        criteria_seconds += t0.elapsed().as_secs_f64();
        let elapsed = started.elapsed().as_secs_f64();
        progress(RunProgress {
            periods_done: (k + 1) as f64 / frames as f64,
            periods_total: cfg.periods,
            particle_steps_per_second: n as f64 * world.step_count() as f64 / elapsed.max(1e-9),
        });
        if stopped_after.is_some() {
            break;
        }
    }
    let own = window.ok_or_else(|| RunError::Failed("the run analysed no period".into()))?;
    // The window reported: the run's own when it decided (or is the grid's), else the grid's.
    let full_window = stopped_after.is_none() && reference.is_some();
    let reported = if full_window {
        reference.expect("checked above")
    } else {
        own
    };
    // Integrate to the end of the last period run.
    let periods_run = reported.first + stopped_after.unwrap_or(analysed_total);
    let end_step = (periods_run as f64 / cfg.frequency_hz / dt).round() as u64;
    if world.step_count() < end_step {
        world
            .advance(end_step - world.step_count())
            .map_err(|e| RunError::Failed(e.to_string()))?;
    }
    if let Some(d) = last_decision.as_mut() {
        d.transient = transient_end;
        d.full_window = full_window;
    }
    let Window {
        criteria,
        dynamics,
        stats,
        ..
    } = reported;
    let result = world
        .install(|| criteria.finish())
        .map_err(|e| RunError::Failed(e.to_string()))?;
    let dyn_result = dynamics.finish();
    let wall_seconds = started.elapsed().as_secs_f64();
    let steps = world.step_count();
    Ok(RunRecord {
        config: cfg.clone(),
        seed: cfg.seed,
        version: version(),
        dt,
        collision_time,
        steps,
        wall_seconds,
        criteria_seconds,
        particle_steps_per_second: n as f64 * steps as f64 / wall_seconds.max(1e-9),
        threads,
        host_cpu_percent: crate::host::HostCpu::since(ticks),
        fill_fraction,
        delta_min: result.delta_min,
        delta_min_phase: result.delta_min_phase,
        delta_min_fixed: result.delta_min_fixed,
        phi_caged: result.phi_caged,
        phi_caged_phase: result.phi_caged_phase,
        delta_min_frame: result.frame_wise.delta_min,
        delta_min_frame_phase: result.frame_wise.delta_min_phase,
        phi_caged_frame: result.frame_wise.phi_caged,
        phi_caged_frame_phase: result.frame_wise.phi_caged_phase,
        state_ks: state_name(&result.state_ks),
        state_caging: state_name(&result.state_caging),
        delta: result.delta,
        delta_fixed: result.delta_fixed,
        caged_fraction: result.caged_fraction,
        profile: result.profile,
        frames: Vec::new(),
        periods: stats,
        immobile_layers: dyn_result.as_ref().and_then(|d| d.immobile_layers),
        transport_ratio: dyn_result.as_ref().and_then(|d| d.transport_ratio),
        dynamics: dyn_result,
        series: result.series,
        prefixes: result.prefixes,
        stopped_after,
        stop_decision: last_decision,
        rods: None,
    })
}

pub use crate::stop::{STOP_EVERY, STOP_NOISE, STOP_Z, StopDecision, TransientEnd, stop_decision};

fn state_name(state: &granclust_analysis::State) -> String {
    state.to_string()
}
