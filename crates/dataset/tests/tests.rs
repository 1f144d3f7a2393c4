//! Integration tests of granclust-dataset: one binary (modules `run.rs` and `tests/sweep/`).

mod run;
mod sweep;
