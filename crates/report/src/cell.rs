//! The VIP-Gran cell's geometry (SPEC §1), as far as the figures need it: the facts of
//! [`granclust_cell`], in the names the figures use.

/// Piston distance at rest Lx (m).
pub const CELL_LX: f64 = granclust_cell::CELL_M[0];
/// Cell cross-section Ly (m), walls at y = ±Ly/2.
pub const CELL_LY: f64 = granclust_cell::CELL_M[1];
/// Cell cross-section Lz (m), walls at z = ±Lz/2.
pub const CELL_LZ: f64 = granclust_cell::CELL_M[2];

/// Fill fraction Φ = N π d³ / (6 Lx Ly Lz) of the VIP-Gran cell (dimensionless; SPEC §1), e.g.
/// 0.0267 for N = 1834; `n_particles` may be a non-integer axis value of a map.
pub fn fill_fraction(n_particles: f64) -> f64 {
    granclust_cell::vipgran_fill_fraction(n_particles)
}
