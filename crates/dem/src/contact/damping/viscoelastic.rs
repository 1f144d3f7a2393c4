//! Viscoelastic damping of the LIGGGHTS "hertz" family (Tsuji et al. 1992 form, as
//! LIGGGHTS 3.8 `normal_model_hertz.h`): γ = −2 √(5/6) β √(S m*), β = ln e / √(ln² e + π²).
//! The same coefficient with S = Sn damps the normal motion, with S = St the tangential.

/// √(5/6).
pub const SQRT_5_OVER_6: f64 = 0.912_870_929_175_276_9;

/// β = ln e / √(ln² e + π²) (≤ 0; 0 for e = 1).
pub fn beta(restitution: f64) -> f64 {
    let l = restitution.ln();
    l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

/// The damping prefactor −2 √(5/6) β (≥ 0); 0.0943 for e = 0.85.
pub fn damping_prefactor(restitution: f64) -> f64 {
    -2.0 * SQRT_5_OVER_6 * beta(restitution)
}

/// Damping coefficient γ = prefactor · √(S m*) (kg/s) for a stiffness `s` (N/m).
#[inline(always)]
pub fn gamma(prefactor: f64, s: f64, m_eff: f64) -> f64 {
    prefactor * (s * m_eff).sqrt()
}
