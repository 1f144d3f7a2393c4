//! End-to-end tests of the `granclust` binary, run in temporary folders.

mod simulate;
mod study;
mod sweep;
