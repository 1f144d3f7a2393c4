//! Closed-form Hertz results for a head-on elastic impact (SPEC §1; Johnson, *Contact
//! Mechanics*, 1985, §11.1). Used to size δt and by the validation suite.

/// Prefactor of the Hertz contact duration (SPEC §1; 2.943 · (15/16)^{2/5} ≈ 2.868, Johnson 1985).
pub const CONTACT_DURATION_PREFACTOR: f64 = 2.868;

/// Hertz contact duration tc = 2.868 (m*² / (R* Y*² v))^{1/5} (s) for an impact at
/// relative normal speed `v` (m/s), effective mass `m_eff` (kg), radius `r_eff` (m)
/// and modulus `y_eff` (Pa).
pub fn contact_duration(m_eff: f64, r_eff: f64, y_eff: f64, v: f64) -> f64 {
    CONTACT_DURATION_PREFACTOR * (m_eff * m_eff / (r_eff * y_eff * y_eff * v)).powf(0.2)
}

/// Hertz maximum overlap δmax = (15 m* v² / (16 Y* √R*))^{2/5} (m).
pub fn max_overlap(m_eff: f64, r_eff: f64, y_eff: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * y_eff * r_eff.sqrt())).powf(0.4)
}

/// Inverse of [`max_overlap`]: the head-on impact speed v = √(16 Y* √R* δ^{5/2} / (15 m*))
/// (m/s) at which an undamped Hertz contact reaches the overlap `delta` (m).
pub fn impact_speed_for_overlap(m_eff: f64, r_eff: f64, y_eff: f64, delta: f64) -> f64 {
    (16.0 * y_eff * r_eff.sqrt() * delta * delta * delta.sqrt() / (15.0 * m_eff)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impact_speed_for_overlap_inverts_max_overlap() {
        let (m, r, y) = (4.571e-6, 5e-4, 2.747e6);
        let v = 0.7;
        let back = impact_speed_for_overlap(m, r, y, max_overlap(m, r, y, v));
        assert!((back - v).abs() < 1e-12, "{back}");
    }
}
