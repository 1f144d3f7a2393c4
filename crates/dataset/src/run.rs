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

use thiserror::Error;

use crate::record::RunConfig;
pub use crate::record::RunRecord;

/// The code version written into every record: `CARGO_PKG_VERSION+git hash`.
pub fn version() -> String {
    format!(
        "{}+{}",
        env!("CARGO_PKG_VERSION"),
        env!("GRANCLUST_GIT_HASH")
    )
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
    /// Writing the trajectory dump failed.
    #[error("writing the dump: {0}")]
    Io(#[from] std::io::Error),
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
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            threads: 0,
            dump: None,
            dump_every: 1,
        }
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
    // PENDING: wired to granclust-dem and granclust-analysis as their APIs land.
    let _ = (&mut opts, progress);
    check_protocol(cfg)?;
    Err(RunError::Failed(
        "run_point is not wired to the engine yet".into(),
    ))
}
