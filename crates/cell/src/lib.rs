//! The facts of the VIP-Gran cell (SPEC §1), each in one place: the cell at rest, the bead
//! diameter, the piston law x(t), v(t), the fill fraction, the (N, A mm, θ/π) point with its
//! conversion to SI, the names of its axes and the amplitude rule that the engine applies
//! ([`max_amplitude`]). The engine, the criteria, the dataset, the report, the CLI and the Python
//! package all ask this crate, which depends on no other granclust crate, so that `report` and
//! `analysis` stay free of the engine.
//!
//! Besides the facts it holds the mechanisms that crates on both sides of the engine need once:
//! the atomic file writer ([`atomic`]) that every crate writing results uses, the LAMMPS /
//! LIGGGHTS dump reader ([`dump`]) of `analyze` and of the report's snapshots, and the
//! dataset-CSV reader ([`dataset_csv`]) of the study, the report, the oracle and `sweep compare`.

pub mod atomic;
pub mod dataset_csv;
pub mod dump;
pub mod piston;

/// Bead diameter d of SPEC §1 (m): 1 mm.
pub const BEAD_DIAMETER_M: f64 = 1.0e-3;

/// The cell at rest (Lx, Ly, Lz) in m, SPEC §1: pistons at x = ±Lx/2, fixed walls at
/// y = ±Ly/2, z = ±Lz/2. 40 × 30 × 30 mm.
pub const CELL_M: [f64; 3] = [0.040, 0.030, 0.030];

/// [`CELL_M`] in mm (the unit of the command line).
pub const CELL_MM: [f64; 3] = [40.0, 30.0, 30.0];

/// (d, Lx, Ly, Lz) in m: what a page that computes the fill fraction itself needs
/// (the interactive phase diagram's `fill`).
pub const VIPGRAN_FILL_INPUTS: [f64; 4] = [BEAD_DIAMETER_M, CELL_M[0], CELL_M[1], CELL_M[2]];

/// Smallest gap between the two pistons, in bead diameters: a run whose pistons come closer
/// than 10 d is refused (SPEC §1: the pistons stay "within 10 d" of each other at the most).
pub const MIN_PISTON_GAP_DIAMETERS: f64 = 10.0;

/// The names of the three axes of a point, as the dataset CSV, the grids, the explore specs
/// and the model bundle spell them: N, A (mm), θ/π.
pub const AXIS_NAMES: [&str; 3] = ["n_particles", "amplitude_mm", "phase_shift_pi"];

/// The axis labels of tables and figures, in the order of [`AXIS_NAMES`].
pub const AXIS_LABELS: [&str; 3] = ["N", "A (mm)", "θ/π"];

/// Fill fraction Φ = N π d³ / (6 Lx Ly Lz) of `n` beads of diameter `d` (m) in a cell of
/// `cell` = (Lx, Ly, Lz) at rest (m), SPEC §1: e.g. 0.0267 for N = 1834 in the VIP-Gran cell.
/// The engine's arithmetic (the fill fraction of every record); `n` is a real number so that a
/// map's axis between two counts has one too.
pub fn fill_fraction(n: f64, d: f64, cell: [f64; 3]) -> f64 {
    let vp = std::f64::consts::PI * d.powi(3) / 6.0;
    n * vp / (cell[0] * cell[1] * cell[2])
}

/// The fill fraction of `n` 1 mm beads in the VIP-Gran cell ([`fill_fraction`]).
pub fn vipgran_fill_fraction(n: f64) -> f64 {
    fill_fraction(n, BEAD_DIAMETER_M, CELL_M)
}

/// The smallest gap between the pistons over a period (m): Lx − 2A|sin(θ/2)| for amplitude A
/// (m) and phase shift θ (rad).
pub fn min_piston_gap(lx: f64, amplitude: f64, phase_shift: f64) -> f64 {
    lx - 2.0 * amplitude * (0.5 * phase_shift).sin().abs()
}

/// Whether amplitude A (m) at phase shift θ (rad) keeps the pistons of a cell of length `lx`
/// (m) at least [`MIN_PISTON_GAP_DIAMETERS`] bead diameters `d` (m) apart: the rule the engine
/// applies (`SimConfig::validate`) and the one every earlier check asks.
pub fn amplitude_allowed(lx: f64, d: f64, amplitude: f64, phase_shift: f64) -> bool {
    let limit = MIN_PISTON_GAP_DIAMETERS * d;
    !(min_piston_gap(lx, amplitude, phase_shift) < limit || lx < limit)
}

/// The largest amplitude (m) that [`amplitude_allowed`] accepts in a cell of length `lx` (m)
/// with beads of diameter `d` (m) at phase shift θ (rad): (Lx − 10 d) / (2 |sin(θ/2)|);
/// infinite where the pistons move in phase (θ = 0, 2π), 0 where the cell itself is shorter
/// than 10 d.
pub fn max_amplitude(lx: f64, d: f64, phase_shift: f64) -> f64 {
    let limit = MIN_PISTON_GAP_DIAMETERS * d;
    let sin_half = (0.5 * phase_shift).sin().abs();
    if lx < limit {
        0.0
    } else if sin_half > 0.0 {
        ((lx - limit) / (2.0 * sin_half)).max(0.0)
    } else {
        f64::INFINITY
    }
}

/// One point of the study: N beads, amplitude A (mm), phase shift θ in units of π (the units
/// of the command line, the grids and the dataset CSV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Number of beads N.
    pub n_particles: usize,
    /// Piston amplitude A (mm).
    pub amplitude_mm: f64,
    /// Phase shift θ / π.
    pub phase_shift_pi: f64,
}

impl Point {
    /// A (m).
    pub fn amplitude_m(&self) -> f64 {
        mm_to_m(self.amplitude_mm)
    }
    /// θ (rad).
    pub fn phase_shift_rad(&self) -> f64 {
        pi_to_rad(self.phase_shift_pi)
    }
}

/// A length in mm, in m (× 1e-3, the conversion every record was computed with).
pub fn mm_to_m(mm: f64) -> f64 {
    mm * 1e-3
}

/// An angle in units of π, in rad.
pub fn pi_to_rad(pi: f64) -> f64 {
    pi * std::f64::consts::PI
}

/// The largest amplitude (mm) that the 10 d rule allows at θ/π = `phase_shift_pi` in a cell of
/// length `lx_mm` (mm) with beads of diameter `d_mm` (mm) ([`max_amplitude`] in the units of the
/// command line).
pub fn max_amplitude_mm(lx_mm: f64, d_mm: f64, phase_shift_pi: f64) -> f64 {
    max_amplitude(mm_to_m(lx_mm), mm_to_m(d_mm), pi_to_rad(phase_shift_pi)) * 1e3
}

/// The message of an amplitude that the 10 d rule refuses at θ/π = `phase_pi` in a cell of
/// length `lx` (m) with beads of diameter `d` (m): it names the largest amplitude allowed there.
pub fn amplitude_refusal(key: &str, a_mm: f64, phase_pi: f64, lx: f64, d: f64) -> String {
    let theta = pi_to_rad(phase_pi);
    let gap_mm = min_piston_gap(lx, mm_to_m(a_mm), theta) * 1e3;
    let max_mm = max_amplitude(lx, d, theta) * 1e3;
    format!(
        "{key}: A = {a_mm} mm at θ/π = {phase_pi} brings the pistons within {gap_mm:.3} mm of \
         each other, below {} d = {:.3} mm; the largest amplitude allowed at θ/π = {phase_pi} is \
         {max_mm:.3} mm (Lx = {:.3} mm, d = {:.3} mm)",
        MIN_PISTON_GAP_DIAMETERS,
        MIN_PISTON_GAP_DIAMETERS * d * 1e3,
        lx * 1e3,
        d * 1e3
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_fraction_spans_the_spec_range() {
        // SPEC §1: N 1834 … 5643 ↔ Φ = 2.7 % … 8.2 %.
        assert!((vipgran_fill_fraction(1834.0) - 0.0267).abs() < 5e-4);
        assert!((vipgran_fill_fraction(5643.0) - 0.0821).abs() < 5e-4);
    }

    #[test]
    fn cell_in_mm_and_m_agree() {
        for k in 0..3 {
            assert_eq!(mm_to_m(CELL_MM[k]), CELL_M[k]);
        }
    }

    #[test]
    fn the_amplitude_rule_at_pi_is_15_mm() {
        let (lx, d) = (CELL_M[0], BEAD_DIAMETER_M);
        let a = max_amplitude(lx, d, std::f64::consts::PI);
        assert!((a - 0.015).abs() < 1e-15);
        assert!(amplitude_allowed(lx, d, 0.015, std::f64::consts::PI));
        assert!(!amplitude_allowed(lx, d, 0.016, std::f64::consts::PI));
        assert!(amplitude_allowed(lx, d, 1.0, 0.0));
        assert_eq!(max_amplitude(lx, d, 0.0), f64::INFINITY);
        assert_eq!(max_amplitude(0.005, d, 1.0), 0.0);
        // θ = π/2: (40 − 10) / (2 sin(π/4)) = 21.2 mm.
        assert!((max_amplitude_mm(40.0, 1.0, 0.5) - 21.213).abs() < 1e-3);
    }
}
