//! Two-body impacts against closed-form theory: head-on particle–particle and
//! particle–wall (restitution, Hertz contact duration and maximum overlap, SPEC §1)
//! and oblique impacts on a fixed wall in the manner of Chung & Ooi (2011), test 6:
//! sliding regime (tangential impulse = μ × normal impulse), sticking regime
//! (impulse ratio below μ) and conservation of the angular momentum about the
//! contact point (which holds for any tangential law).

use super::{Check, Criterion};
use crate::config::{Material, PistonMotion, SimConfig};
use crate::hertz_theory;
use crate::world::{SPHERE_INERTIA_FACTOR, World};

/// Impact speeds of the head-on checks (m/s), the validation protocol's.
pub const IMPACT_SPEEDS: [f64; 3] = [0.05, 0.5, 1.0];
/// Tolerance on the restitution coefficient (relative), the validation protocol's.
pub const RESTITUTION_TOLERANCE: f64 = 0.01;
/// Tolerance on the Hertz contact duration and maximum overlap (relative), the validation protocol's.
pub const HERTZ_TOLERANCE: f64 = 0.02;
/// Tolerance on the sliding impulse ratio (relative), the validation protocol's.
pub const SLIDING_TOLERANCE: f64 = 0.01;
/// Relative tolerance on the angular momentum about the contact point (round-off only).
pub const ANGULAR_MOMENTUM_TOLERANCE: f64 = 1e-9;
/// Steps before contact at the start of an impact.
const APPROACH_STEPS: f64 = 5.5;
/// Safety cap on the steps of one impact.
const MAX_IMPACT_STEPS: u64 = 200_000;

/// What one impact measured.
#[derive(Debug, Clone, Copy)]
pub struct ImpactResult {
    /// Normal restitution: rebound normal speed / approach normal speed.
    pub restitution: f64,
    /// Contact duration from the interpolated zero crossings of δ (s).
    pub duration: f64,
    /// Largest overlap, parabola-refined (m).
    pub max_overlap: f64,
    /// Velocity of the (first) bead after the impact (m/s).
    pub v_after: [f64; 3],
    /// Spin of the (first) bead after the impact (rad/s).
    pub w_after: [f64; 3],
    /// Time step used (s).
    pub dt: f64,
}

/// A two-bead (or one bead, for a wall) probe in a closed box with fixed pistons.
pub fn probe_config(n: usize, material: Material) -> SimConfig {
    SimConfig {
        n_particles: n,
        material,
        piston_motion: PistonMotion::Fixed,
        initial_speed: 0.0,
        threads: 1,
        ..SimConfig::default()
    }
}

/// Head-on (and, with `v_t` ≠ 0, oblique for the wall) impact at normal speed `v_n`
/// (m/s; for two beads, their relative speed). The wall is the fixed wall y = −Ly/2;
/// `v_t` is along x.
pub fn impact(material: &Material, wall: bool, v_n: f64, v_t: f64) -> Result<ImpactResult, String> {
    impact_at(material, wall, v_n, v_t, None)
}

/// [`impact`] with a fixed time step `dt` (s) instead of the automatic one (`None`).
pub fn impact_at(
    material: &Material,
    wall: bool,
    v_n: f64,
    v_t: f64,
    dt: Option<f64>,
) -> Result<ImpactResult, String> {
    let n = if wall { 1 } else { 2 };
    let mut cfg = probe_config(n, material.clone());
    if let Some(dt) = dt {
        cfg.dt = crate::config::DtChoice::Fixed(dt);
    }
    let setup = cfg.validate().map_err(|e| e.to_string())?;
    let dt = setup.dt();
    let r = material.radius();
    let ly = cfg.cell.ly;
    let (pos, vel) = if wall {
        let y0 = -0.5 * ly + r + v_n * APPROACH_STEPS * dt;
        (vec![[0.0, y0, 0.0]], vec![[v_t, -v_n, 0.0]])
    } else {
        let gap = 0.5 * v_n * APPROACH_STEPS * dt;
        (
            vec![[-r - gap, 0.0, 0.0], [r + gap, 0.0, 0.0]],
            vec![[0.5 * v_n, 0.0, 0.0], [-0.5 * v_n, 0.0, 0.0]],
        )
    };
    let spin = vec![[0.0; 3]; n];
    let mut w = World::from_state(setup, &pos, &vel, &spin).map_err(|e| e.to_string())?;
    let overlap = |w: &World| -> f64 {
        if wall {
            r - (w.y()[0] - w.walls()[2])
        } else {
            let (dx, dy, dz) = (
                w.x()[1] - w.x()[0],
                w.y()[1] - w.y()[0],
                w.z()[1] - w.z()[0],
            );
            2.0 * r - (dx * dx + dy * dy + dz * dz).sqrt()
        }
    };
    let mut deltas = vec![overlap(&w)];
    let mut t_in = None;
    let mut t_out = None;
    let mut steps = 0;
    while t_out.is_none() {
        w.step().map_err(|e| e.to_string())?;
        steps += 1;
        if steps > MAX_IMPACT_STEPS {
            return Err(format!("no rebound after {MAX_IMPACT_STEPS} steps"));
        }
        let d = overlap(&w);
        let prev = *deltas.last().unwrap_or(&d);
        let t = w.time();
        if t_in.is_none() && prev < 0.0 && d >= 0.0 {
            t_in = Some(t - dt + dt * (-prev) / (d - prev));
        } else if t_in.is_some() && prev >= 0.0 && d < 0.0 {
            t_out = Some(t - dt + dt * prev / (prev - d));
        }
        deltas.push(d);
    }
    // A few free-flight steps so that the velocities are those after the impact.
    w.advance(2).map_err(|e| e.to_string())?;
    let (m_idx, dm) = deltas
        .iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |acc, (k, &d)| if d > acc.1 { (k, d) } else { acc },
        );
    let max_overlap = if m_idx > 0 && m_idx + 1 < deltas.len() {
        let (a, b, c) = (deltas[m_idx - 1], dm, deltas[m_idx + 1]);
        let den = 2.0 * b - a - c;
        if den > 0.0 {
            b + (c - a) * (c - a) / (8.0 * den)
        } else {
            b
        }
    } else {
        dm
    };
    let v_after = [w.vx()[0], w.vy()[0], w.vz()[0]];
    let (sx, sy, sz) = w.spin();
    let w_after = [sx[0], sy[0], sz[0]];
    let restitution = if wall {
        w.vy()[0] / v_n
    } else {
        (w.vx()[1] - w.vx()[0]) / v_n
    };
    Ok(ImpactResult {
        restitution,
        duration: t_out.unwrap_or(f64::NAN) - t_in.unwrap_or(f64::NAN),
        max_overlap,
        v_after,
        w_after,
        dt,
    })
}

/// Restitution at 0.05, 0.5, 1 m/s (e = 0.85) and, with e = 1, Hertz contact duration
/// and maximum overlap; particle–particle and particle–wall.
pub fn head_on_checks() -> Vec<Check> {
    let mut out = Vec::new();
    let base = Material::default();
    let elastic = Material {
        restitution: 1.0,
        ..Material::default()
    };
    for wall in [false, true] {
        let kind = if wall {
            "particle-wall"
        } else {
            "particle-particle"
        };
        let (m_eff, r_eff) = if wall {
            (base.mass(), base.radius())
        } else {
            (0.5 * base.mass(), 0.5 * base.radius())
        };
        let y_eff = crate::contact::PairConstants::particle_wall(&base, &Default::default()).y_eff;
        for v in IMPACT_SPEEDS {
            let name = format!("{kind} restitution at {v} m/s (e = {})", base.restitution);
            match impact(&base, wall, v, 0.0) {
                Ok(r) => out.push(Check::new(
                    name,
                    r.restitution,
                    base.restitution,
                    RESTITUTION_TOLERANCE,
                    Criterion::Relative,
                    "",
                    format!("input e; dt = {:.4e} s", r.dt),
                )),
                Err(e) => out.push(Check::failed(name, e)),
            }
            let tc = hertz_theory::contact_duration(m_eff, r_eff, y_eff, v);
            let dmax = hertz_theory::max_overlap(m_eff, r_eff, y_eff, v);
            let n1 = format!("{kind} contact duration at {v} m/s (e = 1)");
            let n2 = format!("{kind} max overlap at {v} m/s (e = 1)");
            match impact(&elastic, wall, v, 0.0) {
                Ok(r) => {
                    out.push(Check::new(
                        n1,
                        r.duration,
                        tc,
                        HERTZ_TOLERANCE,
                        Criterion::Relative,
                        "s",
                        format!(
                            "Hertz tc = 2.868 (m*²/(R* Y*² v))^(1/5); {:.0} steps per contact",
                            tc / r.dt
                        ),
                    ));
                    out.push(Check::new(
                        n2,
                        r.max_overlap,
                        dmax,
                        HERTZ_TOLERANCE,
                        Criterion::Relative,
                        "m",
                        "Hertz δmax = (15 m* v² / (16 Y* √R*))^(2/5)",
                    ));
                }
                Err(e) => {
                    out.push(Check::failed(n1, e.clone()));
                    out.push(Check::failed(n2, e));
                }
            }
        }
    }
    out
}

/// Normal impact speed of the oblique checks (m/s).
pub const OBLIQUE_NORMAL_SPEED: f64 = 0.5;
/// Tangential/normal speed ratio of the sliding case; gross sliding needs
/// vt/vn > (7/2) μ (1 + e) = 2.59 for μ = 0.4, e = 0.85 (rigid-body theory).
pub const SLIDING_SPEED_RATIO: f64 = 5.0;
/// Tangential/normal speed ratio of the sticking case (well below 2.59).
pub const STICKING_SPEED_RATIO: f64 = 0.5;

/// Oblique impacts of a sphere on a fixed flat wall (Chung & Ooi 2011, test 6).
pub fn oblique_checks() -> Vec<Check> {
    let mut out = Vec::new();
    let m = Material::default();
    let mass = m.mass();
    let r = m.radius();
    let inertia = SPHERE_INERTIA_FACTOR * mass * r * r;
    let vn = OBLIQUE_NORMAL_SPEED;
    for (regime, ratio) in [
        ("sliding", SLIDING_SPEED_RATIO),
        ("sticking", STICKING_SPEED_RATIO),
    ] {
        let vt = ratio * vn;
        let name = format!("oblique {regime} (vt/vn = {ratio}): tangential / normal impulse");
        let res = match impact(&m, true, vn, vt) {
            Ok(r) => r,
            Err(e) => {
                out.push(Check::failed(name, e));
                continue;
            }
        };
        // Impulses on the bead: normal along +y (the wall is at y−), tangential along x.
        let j_n = mass * (res.v_after[1] - (-vn));
        let j_t = mass * (res.v_after[0] - vt);
        let impulse_ratio = j_t.abs() / j_n;
        if regime == "sliding" {
            out.push(Check::new(
                name,
                impulse_ratio,
                m.friction,
                SLIDING_TOLERANCE,
                Criterion::Relative,
                "",
                "Coulomb: Jt = μ Jn in gross sliding",
            ));
            let e_n = res.v_after[1] / vn;
            out.push(Check::new(
                "oblique sliding: rebound tangential velocity",
                res.v_after[0],
                vt - m.friction * (1.0 + e_n) * vn,
                SLIDING_TOLERANCE,
                Criterion::Relative,
                "m/s",
                "rigid-body sliding: vt' = vt − μ (1 + e) vn",
            ));
            out.push(Check::new(
                "oblique sliding: rebound spin",
                res.w_after[2],
                -2.5 * m.friction * (1.0 + e_n) * vn / r,
                SLIDING_TOLERANCE,
                Criterion::Relative,
                "rad/s",
                "rigid-body sliding: ω' = −(5/2) μ (1 + e) vn / R",
            ));
        } else {
            out.push(Check::new(
                name,
                impulse_ratio,
                m.friction,
                0.0,
                Criterion::Below,
                "",
                "sticking: Jt < μ Jn (microslip only)",
            ));
        }
        // Angular momentum about the contact point: L = I ωz − m R vx (wall at y−).
        let l0 = -mass * r * vt;
        let l1 = inertia * res.w_after[2] - mass * r * res.v_after[0];
        out.push(Check::new(
            format!("oblique {regime}: angular momentum about the contact point"),
            l1,
            l0,
            ANGULAR_MOMENTUM_TOLERANCE,
            Criterion::Relative,
            "kg m²/s",
            "contact forces act at the contact point: L_c conserved",
        ));
    }
    out
}
