//! Hertz normal elastic force (Hertz 1882): Fel = kn δ^{3/2}, kn = (4/3) Y* √R*, with
//! the normal stiffness Sn = dFel/dδ = 2 Y* √(R* δ) used by the damping.

use crate::contact::PairConstants;

/// Output of the normal elastic piece.
#[derive(Debug, Clone, Copy)]
pub struct NormalOut {
    /// Elastic normal force kn δ^{3/2} (N), repulsive.
    pub f_elastic: f64,
    /// Normal stiffness Sn = 2 Y* √(R* δ) (N/m).
    pub s_n: f64,
    /// √δ (m^{1/2}), reused by the tangential piece.
    pub sqrt_delta: f64,
    /// δ^{1/4} (m^{1/4}), for the damping coefficients (γ ∝ √S ∝ δ^{1/4}).
    pub quarter_delta: f64,
}

/// Hertz force at overlap `delta` (m) > 0.
#[inline(always)]
pub fn hertz(pc: &PairConstants, delta: f64) -> NormalOut {
    let sqrt_delta = delta.sqrt();
    NormalOut {
        f_elastic: pc.kn_coef * delta * sqrt_delta,
        s_n: pc.sn_coef * sqrt_delta,
        sqrt_delta,
        quarter_delta: sqrt_delta.sqrt(),
    }
}

/// Elastic energy stored at overlap δ: ∫ kn δ^{3/2} dδ = (2/5) kn δ^{5/2} (J).
pub fn hertz_energy(pc: &PairConstants, delta: f64) -> f64 {
    0.4 * pc.kn_coef * delta * delta * delta.sqrt()
}
