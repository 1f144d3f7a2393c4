//! granclust-ml: the ML study of SPEC §4 — a dataset table read from CSV with validation, the
//! three seeded splits, the five regressors (+ a scaled-ε SVR) and five classifiers with the
//! reference hyper-parameters, the metrics, selection on the validation set, the noise floor, and
//! a versioned model bundle that `predict` loads. Never depends on the DEM engine.
//!
//! Inputs are always (N, A in mm, θ/π); a synthetic reference set's θ in radians is converted on
//! reading.

pub mod bundle;
pub mod criterion;
pub mod error;
pub mod metrics;
pub mod models;
pub mod scaling;
pub mod split;
pub mod study;
pub mod table;
pub mod tables;

pub use criterion::Criterion;
pub use error::MlError;
pub use split::{Split, SplitKind};
pub use table::{NoiseFloor, Table};
