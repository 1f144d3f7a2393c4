//! The VIP-Gran cell's geometry (SPEC §1), as far as the figures need it.

/// Bead diameter d (m). SPEC §1: 1 mm.
pub const BEAD_DIAMETER: f64 = 1.0e-3;
/// Piston distance at rest Lx (m). SPEC §1: 40 mm.
pub const CELL_LX: f64 = 40.0e-3;
/// Cell cross-section Ly (m), walls at y = ±Ly/2. SPEC §1: 30 mm.
pub const CELL_LY: f64 = 30.0e-3;
/// Cell cross-section Lz (m), walls at z = ±Lz/2. SPEC §1: 30 mm.
pub const CELL_LZ: f64 = 30.0e-3;

/// Fill fraction Φ = N π d³ / (6 Lx Ly Lz) (dimensionless; SPEC §1), e.g. 0.0267 for N = 1834.
pub fn fill_fraction(n_particles: f64) -> f64 {
    n_particles * std::f64::consts::PI * BEAD_DIAMETER.powi(3) / (6.0 * CELL_LX * CELL_LY * CELL_LZ)
}

#[cfg(test)]
mod tests {
    #[test]
    fn fill_fraction_spans_the_spec_range() {
        // SPEC §1: N 1834 … 5643 ↔ Φ = 2.7 % … 8.2 %.
        assert!((super::fill_fraction(1834.0) - 0.0267).abs() < 5e-4);
        assert!((super::fill_fraction(5643.0) - 0.0821).abs() < 5e-4);
    }
}
