//! The piston law of SPEC §1: the right piston x1(t) = +Lx/2 + A sin(2πFt), the left one
//! x2(t) = −Lx/2 + A sin(2πFt + θ), and their velocities. The engine moves its pistons by it,
//! the criteria and the report place the walls of a dump's frames by it.
//!
//! The arithmetic is that every shipped record was computed with (ω = 2πF first, then ω t):
//! changing the order of the operations changes the last bits of a run.

/// Piston positions (x_left = x2(t), x_right = x1(t)) (m) at time `t` (s), for the cell length
/// at rest `lx` (m), amplitude A (m), frequency F (Hz) and phase shift θ (rad).
#[inline]
pub fn positions(lx: f64, amplitude: f64, frequency: f64, phase_shift: f64, t: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * frequency;
    (
        -0.5 * lx + amplitude * (w * t + phase_shift).sin(),
        0.5 * lx + amplitude * (w * t).sin(),
    )
}

/// Piston velocities (v_left, v_right) (m/s) at time `t` (s): the time derivatives of
/// [`positions`].
#[inline]
pub fn velocities(amplitude: f64, frequency: f64, phase_shift: f64, t: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * frequency;
    (
        amplitude * w * (w * t + phase_shift).cos(),
        amplitude * w * (w * t).cos(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_period_at_pi() {
        // t = T/4: sin(2πFt) = 1, so x1 = Lx/2 + A and, θ = π, x2 = −Lx/2 − A.
        let (lo, hi) = positions(0.04, 0.004, 15.0, std::f64::consts::PI, 0.25 / 15.0);
        assert!((hi - 0.024).abs() < 1e-15);
        assert!((lo + 0.024).abs() < 1e-15);
        let (vl, vr) = velocities(0.004, 15.0, std::f64::consts::PI, 0.0);
        let peak = 2.0 * std::f64::consts::PI * 15.0 * 0.004;
        assert!((vr - peak).abs() < 1e-15 && (vl + peak).abs() < 1e-15);
    }
}
