//! Oblique bead–wall impacts in the sticking regime against the theory of Maw, Barber &
//! Fawcett (1976) for a Hertz–Mindlin contact: while the contact sticks, the tangential
//! spring and the sphere's rotation make the contact point's slip velocity oscillate, so the
//! rebound velocity and spin depend on the tangential stiffness St = 8 G* √(R* δ), i.e. on the
//! shear modulus, where the sliding regime (`impact::oblique_checks`) does not. This is the
//! regime where the comparison with LIGGGHTS found the shear modulus to matter
//! (docs/liggghts-compare.md).
//!
//! The reference is the contact's own equations of motion (SPEC §1: Hertz normal force with
//! viscoelastic damping, Fn ≥ 0; Mindlin spring with damping and the Coulomb limit on the
//! whole tangential force) for a sphere on a flat wall, in one tangential direction:
//!
//! ```text
//! m δ̈ = −Fn,    Fn = max(0, kn δ^{3/2} + γn δ̇),     kn = (4/3) Y* √R, γn = c √(2 Y* √(Rδ) m)
//! ξ̇ = w,        Ft = −St ξ − γt w (|Ft| ≤ μ Fn),   St = 8 G* √(Rδ),  γt = c √(St m)
//! ẇ = Ft (1/m + R²/I) = (7/2) Ft / m               (w: slip of the contact point)
//! ```
//!
//! with c = −2 √(5/6) β, β = ln e / √(ln² e + π²), integrated from the SPEC's formulas (no
//! engine code) by semi-implicit Euler with a step 200 times smaller than the engine's, the
//! Coulomb limit applied each sub-step as the SPEC states it (at the end of a contact the
//! clamp Fn ≥ 0 makes the limit act even with μ = 10). The rebound is vx' = vx + Jt/m,
//! ωz' = R Jt / I with Jt = ∫ Ft dt.

use super::{Check, Criterion};
use crate::config::Material;
use crate::validation::impact::{self, OBLIQUE_NORMAL_SPEED};
use crate::world::SPHERE_INERTIA_FACTOR;

/// Tolerance on the rebound tangential velocity and spin against the reference (relative).
pub const STICKING_TOLERANCE: f64 = 0.01;
/// Tangential/normal speed ratio of the sticking cases (rigid-body gross sliding needs
/// vt/vn > (7/2) μ (1 + e) = 2.59 for μ = 0.4, e = 0.85).
pub const STICKING_RATIO: f64 = 0.5;
/// Friction coefficient that keeps the whole contact sticking (|Ft| stays far below μ Fn).
pub const NO_SLIP_FRICTION: f64 = 10.0;
/// Reference sub-steps per automatic engine step.
const SUBSTEPS: f64 = 200.0;
/// The engine runs these checks at the automatic δt divided by this. Its tangential contact
/// is first-order in δt: at the automatic δt (≈ 47 steps per contact here) the rebound spin
/// of these impacts is 2 % (G = 1 MPa) to 7 % (G = 1.92 MPa, a faster tangential
/// oscillation) off the reference, at δt/4 0.4–1.5 %, at δt/16 0.1–0.4 % (measured,
/// 2026-12-22): the checks test the law, at a δt where its discretisation error is small.
pub const DT_DIVISOR: f64 = 16.0;

/// The reference rebound of a sphere hitting a wall at normal speed `vn` with tangential
/// speed `vt` and no spin: (vx', ωz') after the contact, integrated with step `dt`.
pub fn reference_rebound(m: &Material, vn: f64, vt: f64, dt: f64) -> (f64, f64) {
    let (r, mass) = (m.radius(), m.mass());
    let inertia = SPHERE_INERTIA_FACTOR * mass * r * r;
    // Same material on both sides, the wall rigid and of infinite mass: R* = R, m* = m.
    let y_eff = 1.0 / (2.0 * (1.0 - m.poisson_ratio.powi(2)) / m.youngs_modulus);
    let g_eff = 1.0 / (2.0 * (2.0 - m.poisson_ratio) / m.shear_modulus);
    let ln_e = m.restitution.ln();
    let beta = ln_e / (ln_e * ln_e + std::f64::consts::PI.powi(2)).sqrt();
    let c = -2.0 * (5.0_f64 / 6.0).sqrt() * beta;
    let kn = 4.0 / 3.0 * y_eff * r.sqrt();
    let k_t = 1.0 / mass + r * r / inertia;
    // Overlap δ, its rate δ̇, spring ξ, slip w, tangential impulse Jt.
    let (mut d, mut dd, mut xi, mut w, mut jt) = (0.0_f64, vn, 0.0_f64, vt, 0.0_f64);
    let mut steps = 0u64;
    loop {
        // SPEC §1 as it is stated: ξ += w δt, Ft = −St ξ − γt w, capped at μ Fn with
        // ξ = −Ft/St; then the velocities and the overlap (semi-implicit Euler).
        let root = (r * d.max(0.0)).sqrt();
        let (sn, st) = (2.0 * y_eff * root, 8.0 * g_eff * root);
        let f_n = (kn * d.max(0.0).powf(1.5) + c * (sn * mass).sqrt() * dd).max(0.0);
        xi += w * dt;
        let mut f_t = -st * xi - c * (st * mass).sqrt() * w;
        if f_t.abs() > m.friction * f_n {
            f_t = m.friction * f_n * f_t.signum();
            xi = if st > 0.0 { -f_t / st } else { 0.0 };
        }
        dd -= f_n / mass * dt;
        w += k_t * f_t * dt;
        jt += f_t * dt;
        d += dd * dt;
        steps += 1;
        if d < 0.0 && dd < 0.0 {
            break;
        }
        assert!(steps < 100_000_000, "the reference contact never ends");
    }
    (vt + jt / mass, r * jt / inertia)
}

/// The engine against the reference: rebound tangential velocity and spin of a sticking
/// oblique impact on a wall (vt/vn = 0.5, vn = 0.5 m/s), for G = 1 MPa (SPEC §1) and
/// G = Y/2(1+ν) (LIGGGHTS's), without sliding (μ = 10) and with μ = 0.4, the engine at
/// δt/[`DT_DIVISOR`].
pub fn sticking_checks() -> Vec<Check> {
    let mut out = Vec::new();
    let spec = Material::default();
    let g_derived = spec.youngs_modulus / (2.0 * (1.0 + spec.poisson_ratio));
    let vn = OBLIQUE_NORMAL_SPEED;
    let vt = STICKING_RATIO * vn;
    for (label, g) in [
        ("G = 1 MPa", spec.shear_modulus),
        ("G = Y/2(1+ν)", g_derived),
    ] {
        for mu in [NO_SLIP_FRICTION, spec.friction] {
            let m = Material {
                shear_modulus: g,
                friction: mu,
                ..spec.clone()
            };
            let case = format!("oblique sticking (vt/vn = {STICKING_RATIO}, μ = {mu}, {label})");
            let auto_dt = match impact::probe_config(1, m.clone()).validate() {
                Ok(setup) => setup.dt(),
                Err(e) => {
                    out.push(Check::failed(case, e.to_string()));
                    continue;
                }
            };
            let res = match impact::impact_at(&m, true, vn, vt, Some(auto_dt / DT_DIVISOR)) {
                Ok(r) => r,
                Err(e) => {
                    out.push(Check::failed(case, e));
                    continue;
                }
            };
            let (vx_ref, w_ref) = reference_rebound(&m, vn, vt, auto_dt / SUBSTEPS);
            let how =
                "the Hertz–Mindlin contact ODE (Maw et al. 1976) with SPEC §1's damping and limit";
            out.push(Check::new(
                format!("{case}: rebound tangential velocity"),
                res.v_after[0],
                vx_ref,
                STICKING_TOLERANCE,
                Criterion::Relative,
                "m/s",
                format!("{how}; engine at δt/{DT_DIVISOR}, reference at δt/{SUBSTEPS}"),
            ));
            out.push(Check::new(
                format!("{case}: rebound spin"),
                res.w_after[2],
                w_ref,
                STICKING_TOLERANCE,
                Criterion::Relative,
                "rad/s",
                format!("{how}; engine at δt/{DT_DIVISOR}, reference at δt/{SUBSTEPS}"),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference has converged (halving its step moves it by far less than the
    /// tolerance), keeps the contact's angular momentum about the contact point, and
    /// tells the two shear moduli apart by much more than the tolerance: the check can fail.
    #[test]
    fn reference_converges_and_resolves_the_shear_modulus() {
        let spec = Material::default();
        let (vn, vt) = (0.5, 0.25);
        let dt = 5.5e-6 / SUBSTEPS;
        let mut rebound = Vec::new();
        for g in [1e6, 5e6 / 2.6] {
            for mu in [NO_SLIP_FRICTION, 0.4] {
                let m = Material {
                    shear_modulus: g,
                    friction: mu,
                    ..spec.clone()
                };
                let a = reference_rebound(&m, vn, vt, dt);
                let b = reference_rebound(&m, vn, vt, 0.5 * dt);
                assert!((a.0 - b.0).abs() < 1e-3 * a.0.abs(), "{a:?} {b:?}");
                assert!((a.1 - b.1).abs() < 1e-3 * a.1.abs(), "{a:?} {b:?}");
                // L about the contact point: I ω − m R vx is conserved.
                let (r, mass) = (m.radius(), m.mass());
                let inertia = SPHERE_INERTIA_FACTOR * mass * r * r;
                let l0 = -mass * r * vt;
                let l1 = inertia * a.1 - mass * r * a.0;
                assert!((l1 - l0).abs() < 1e-9 * l0.abs(), "{l0} {l1}");
                rebound.push(a.0);
            }
        }
        // G = 1 MPa against G = 1.92 MPa, no slip and μ = 0.4.
        for k in 0..2 {
            let rel = (rebound[k] - rebound[k + 2]).abs() / rebound[k].abs();
            assert!(rel > 5.0 * STICKING_TOLERANCE, "{rebound:?}");
        }
    }
}
