//! Grids, plans and sweeps, driven with a fake runner.

mod common;
mod grids;
mod rejects;
mod resume;
