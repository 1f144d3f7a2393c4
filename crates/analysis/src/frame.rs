//! One instant of a trajectory: bead centres, radii, the time and the six walls.
//!
//! A frame borrows its arrays, so the engine (or a dump reader) hands its own buffers over
//! without copying. The analysis never sees engine internals.

use serde::{Deserialize, Serialize};

use crate::AnalysisError;

/// The six walls at one instant (m): `x_lo` = left piston `x2(t)`, `x_hi` = right piston `x1(t)`;
/// `y` and `z` walls are fixed (±15 mm in the VIP-Gran cell).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Walls {
    /// Left piston x2(t) (m).
    pub x_lo: f64,
    /// Right piston x1(t) (m).
    pub x_hi: f64,
    /// Lower y wall (m). VIP-Gran: −0.015.
    pub y_lo: f64,
    /// Upper y wall (m). VIP-Gran: +0.015.
    pub y_hi: f64,
    /// Lower z wall (m). VIP-Gran: −0.015.
    pub z_lo: f64,
    /// Upper z wall (m). VIP-Gran: +0.015.
    pub z_hi: f64,
}

impl Walls {
    /// Walls of the VIP-Gran cell at time `t` (s) under the piston law of SPEC §1
    /// ([`granclust_cell::piston::positions`]), the fixed walls at `y, z = ±L/2`.
    ///
    /// `cell` = (Lx, Ly, Lz) at rest (m), `amplitude` A (m), `frequency` F (Hz), `phase_shift` θ (rad).
    pub fn piston_law(
        t: f64,
        cell: [f64; 3],
        amplitude: f64,
        frequency: f64,
        phase_shift: f64,
    ) -> Self {
        let (x_lo, x_hi) =
            granclust_cell::piston::positions(cell[0], amplitude, frequency, phase_shift, t);
        Self {
            x_lo,
            x_hi,
            y_lo: -0.5 * cell[1],
            y_hi: 0.5 * cell[1],
            z_lo: -0.5 * cell[2],
            z_hi: 0.5 * cell[2],
        }
    }

    /// Walls from `[x_lo, x_hi, y_lo, y_hi, z_lo, z_hi]` (m), the order of the engine's
    /// `World::walls()` and of a dump's BOX BOUNDS.
    pub fn from_array([x_lo, x_hi, y_lo, y_hi, z_lo, z_hi]: [f64; 6]) -> Self {
        Self {
            x_lo,
            x_hi,
            y_lo,
            y_hi,
            z_lo,
            z_hi,
        }
    }

    /// Cross-section `(y_hi − y_lo)(z_hi − z_lo)` (m²).
    pub fn cross_section(&self) -> f64 {
        (self.y_hi - self.y_lo) * (self.z_hi - self.z_lo)
    }

    /// Volume enclosed by the six walls (m³).
    pub fn volume(&self) -> f64 {
        (self.x_hi - self.x_lo) * self.cross_section()
    }

    fn bounds(&self) -> [(&'static str, f64, f64); 3] {
        [
            ("x", self.x_lo, self.x_hi),
            ("y", self.y_lo, self.y_hi),
            ("z", self.z_lo, self.z_hi),
        ]
    }
}

/// One frame: bead centres and radii (m), the time (s) and the walls at that time.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// Time of the frame (s), counted from the start of the excitation.
    pub time: f64,
    /// Bead centres, x (m).
    pub x: &'a [f64],
    /// Bead centres, y (m).
    pub y: &'a [f64],
    /// Bead centres, z (m).
    pub z: &'a [f64],
    /// Bead radii (m).
    pub radius: &'a [f64],
    /// The six walls at `time`.
    pub walls: Walls,
}

impl Frame<'_> {
    /// Number of beads.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the frame has no bead.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Checks the frame: equal array lengths, at least one bead, finite values, walls with
    /// `lo < hi`, positive radii and every bead centre within the walls (`lo ≤ c ≤ hi`).
    /// A bead's sphere may overlap a wall (soft contacts); its centre may not cross it.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |reason: String| AnalysisError::BadFrame {
            time: self.time,
            reason,
        };
        if !self.time.is_finite() {
            return Err(bad(format!("time {} is not finite", self.time)));
        }
        let n = self.x.len();
        if self.y.len() != n || self.z.len() != n || self.radius.len() != n {
            return Err(bad(format!(
                "array lengths differ: x {}, y {}, z {}, radius {} (all must be equal)",
                n,
                self.y.len(),
                self.z.len(),
                self.radius.len()
            )));
        }
        if n == 0 {
            return Err(bad("the frame has no bead".into()));
        }
        for (axis, lo, hi) in self.walls.bounds() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(bad(format!(
                    "walls along {axis} are [{lo}, {hi}] m: need finite lo < hi"
                )));
            }
        }
        for (i, &r) in self.radius.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad(format!(
                    "bead {i} has radius {r} m: need a finite radius > 0"
                )));
            }
        }
        for ((axis, lo, hi), c) in self
            .walls
            .bounds()
            .into_iter()
            .zip([self.x, self.y, self.z])
        {
            for (index, &value) in c.iter().enumerate() {
                // `!(lo <= v && v <= hi)` also catches NaN.
                if !(lo <= value && value <= hi) {
                    return Err(AnalysisError::BeadOutsideWalls {
                        time: self.time,
                        index,
                        axis,
                        value,
                        lo,
                        hi,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Where a frame at time `t` (s) sits on the frame grid of `frames` phases per period at
/// frequency `frequency` (Hz): `Ok(Some((period, phase)))` with the `transient` periods
/// subtracted, `Ok(None)` for a frame of the transient, and `Err(distance)` when `t` lies more
/// than `tolerance` frame intervals from the grid. The grid index is `n = round(t F frames)`
/// (rounding first keeps a frame a hair before a period boundary in its own period); phase =
/// `n mod frames`, period = `floor(n / frames) − transient`. `granclust analyze` and the Python
/// package place frames with this one function, so that both give the same criteria.
pub fn frame_slot(
    t: f64,
    frequency: f64,
    frames: usize,
    transient: usize,
    tolerance: f64,
) -> Result<Option<(usize, usize)>, f64> {
    let u = t * frequency * frames as f64;
    let n = u.round();
    if (u - n).abs() > tolerance {
        return Err((u - n).abs());
    }
    let n = n as i64;
    let period = n.div_euclid(frames as i64) - transient as i64;
    let phase = n.rem_euclid(frames as i64) as usize;
    Ok((period >= 0).then_some((period as usize, phase)))
}

#[cfg(test)]
mod tests {
    #[test]
    fn frame_slot_rounds_to_the_grid_and_skips_the_transient() {
        let (f, frames) = (15.0, 60);
        let dt = 1.0 / (f * frames as f64);
        // A hair before the start of period 2 belongs to phase 0 of period 2, minus 1 transient.
        assert_eq!(
            frame_slot(120.0 * dt - 1e-9, f, frames, 1, 0.05),
            Ok(Some((1, 0)))
        );
        assert_eq!(frame_slot(61.0 * dt, f, frames, 0, 0.05), Ok(Some((1, 1))));
        assert_eq!(frame_slot(59.0 * dt, f, frames, 1, 0.05), Ok(None));
        let off = frame_slot(10.3 * dt, f, frames, 0, 0.05).unwrap_err();
        assert!((off - 0.3).abs() < 1e-9, "{off}");
    }

    use super::*;

    #[test]
    fn piston_law_matches_spec_at_quarter_period() {
        // t = T/4: sin(2πFt) = 1, so x_hi = Lx/2 + A; θ = π gives x_lo = −Lx/2 − A.
        let w = Walls::piston_law(
            0.25 / 15.0,
            granclust_cell::CELL_M,
            0.005,
            15.0,
            std::f64::consts::PI,
        );
        assert!((w.x_hi - 0.025).abs() < 1e-15);
        assert!((w.x_lo + 0.025).abs() < 1e-15);
        assert_eq!((w.y_lo, w.z_hi), (-0.015, 0.015));
    }

    #[test]
    fn bead_outside_walls_is_an_error_naming_the_bead() {
        let w = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
        let (x, y, z, r) = ([0.0, 0.021], [0.0, 0.0], [0.0, 0.0], [5e-4, 5e-4]);
        let f = Frame {
            time: 0.0,
            x: &x,
            y: &y,
            z: &z,
            radius: &r,
            walls: w,
        };
        match f.validate() {
            Err(AnalysisError::BeadOutsideWalls {
                index: 1,
                axis: "x",
                ..
            }) => {}
            other => panic!("expected BeadOutsideWalls, got {other:?}"),
        }
    }
}
