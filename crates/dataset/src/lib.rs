//! Parameter grids, one idempotent run per point, sweeps (local, sharded, Slurm)
//! and the dataset CSV.
//!
//! `run` drives one simulation of the engine (`granclust-dem`) and feeds every
//! analysed frame to the criteria (`granclust-analysis`); `record` is what a run
//! writes. The sweep modules plan, run, inspect and collect many such runs.

pub mod collect;
pub mod explore;
pub mod grid;
pub mod host;
pub mod plan;
pub mod protocol;
pub mod record;
pub mod rods;
pub mod run;
pub mod slurm;
pub mod stop;
pub mod store;
pub mod sweep;

pub use record::RunRecord;
pub use record::{DEFAULT_SEED, RunConfig};
pub use run::{RunError, RunOptions, RunProgress, run_point, run_point_with, version};
