//! Caging criterion of one frame: a bead is caged when its own volume over its Voronoi cell's
//! volume (its local packing fraction) exceeds `Tcaged` (0.285 by default), SPEC §2.

use std::f64::consts::PI;

use crate::Frame;

/// Local packing fraction of every bead: bead volume `4/3 π r³` over its Voronoi cell volume
/// (`volumes` from [`crate::voronoi_volumes`], same order).
pub fn local_packing_fractions(frame: &Frame, volumes: &[f64]) -> Vec<f64> {
    frame
        .radius
        .iter()
        .zip(volumes)
        .map(|(&r, &v)| sphere_volume(r) / v)
        .collect()
}

/// Fraction of the beads whose local packing fraction exceeds `threshold` (strictly), i.e.
/// `Ncaged / N` of the frame.
pub fn caged_fraction(frame: &Frame, volumes: &[f64], threshold: f64) -> f64 {
    let caged = frame
        .radius
        .iter()
        .zip(volumes)
        .filter(|&(&r, &v)| is_caged(r, v, threshold))
        .count();
    caged as f64 / volumes.len() as f64
}

/// True when a bead of radius `r` (m) in a cell of `cell_volume` (m³) is caged:
/// `4/3 π r³ / cell_volume > threshold`.
pub fn is_caged(r: f64, cell_volume: f64, threshold: f64) -> bool {
    sphere_volume(r) / cell_volume > threshold
}

/// Volume of a sphere of radius `r` (m³).
pub fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * PI * r * r * r
}
