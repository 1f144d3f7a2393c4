//! The box an exploration searches: one range per axis (N, A, θ/π), an axis with
//! `lo == hi` held fixed. The surrogate works in the unit cube of the free axes
//! (`u = (x − lo) / (hi − lo)`), so that its length-scales compare across axes.

use serde::{Deserialize, Serialize};

/// One axis of the box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Name as the spec writes it (`n_particles`, `amplitude_mm`, `phase_shift_pi`).
    pub name: String,
    /// Lower bound (in the axis's unit).
    pub lo: f64,
    /// Upper bound (≥ `lo`; equal: the axis is fixed).
    pub hi: f64,
    /// Whether the axis takes integers only (N): design and candidate values are rounded.
    pub integer: bool,
}

impl Axis {
    /// Whether the axis varies (`hi > lo`).
    pub fn is_free(&self) -> bool {
        self.hi > self.lo
    }
}

/// The box: the axes in a fixed order (every point is a `Vec<f64>` in that order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// The axes.
    pub axes: Vec<Axis>,
}

impl Domain {
    /// The free axes' indices.
    pub fn free(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&k| self.axes[k].is_free())
            .collect()
    }

    /// Number of free axes (the surrogate's input dimension).
    pub fn dim(&self) -> usize {
        self.free().len()
    }

    /// A point's coordinates in the unit cube of the free axes.
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        self.free()
            .into_iter()
            .map(|k| {
                let a = &self.axes[k];
                (x[k] - a.lo) / (a.hi - a.lo)
            })
            .collect()
    }

    /// The point of the box at unit-cube coordinates `u` (free axes), integer axes
    /// rounded, fixed axes at their value.
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        let mut free = u.iter();
        self.axes
            .iter()
            .map(|a| {
                if a.is_free() {
                    let v = a.lo + free.next().copied().unwrap_or(0.0) * (a.hi - a.lo);
                    let v = v.clamp(a.lo, a.hi);
                    if a.integer { v.round() } else { v }
                } else {
                    a.lo
                }
            })
            .collect()
    }
}
