//! Integration tests of granclust-dataset: one binary (modules under `tests/sweep/`).

mod sweep;
