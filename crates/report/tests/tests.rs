//! Integration tests of granclust-report: every figure kind is written as a non-empty PNG of the
//! expected size and an SVG carrying its axis labels; the report links every figure it lists;
//! the adapters read the other stages' files.

mod figures;
mod reports;
