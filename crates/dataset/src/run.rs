//! One run: insertion, transient, analysed periods with the criteria computed
//! live on every frame, and the record.

use thiserror::Error;

use crate::record::RunConfig;
pub use crate::record::RunRecord;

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
    /// The configuration is invalid (bad input).
    #[error("{0}")]
    Config(String),
    /// The simulation became unstable or the analysis failed.
    #[error("{0}")]
    Failed(String),
}

/// Runs one point. (Wired to the engine and the criteria as they land.)
pub fn run_point(
    _cfg: &RunConfig,
    _progress: &mut dyn FnMut(RunProgress),
) -> Result<RunRecord, RunError> {
    Err(RunError::Failed(
        "run_point is not wired to the engine yet".into(),
    ))
}
