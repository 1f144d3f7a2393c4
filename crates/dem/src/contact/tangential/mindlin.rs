//! Mindlin tangential spring with history and the Coulomb limit (Mindlin 1949; the
//! LIGGGHTS "tangential history" model): St = 8 G* √(R* δ), the spring displacement ξ
//! accumulates vt δt over the life of the contact and is rotated into the current
//! tangent plane each step (keeping its length), Ft = −St ξ − γt vt, and when
//! |Ft| > μ Fn the force is capped at μ Fn and ξ rescaled so that the spring alone
//! carries it: ξ = −Ft / St.

/// Output of the tangential piece.
#[derive(Debug, Clone, Copy)]
pub struct TangentialOut {
    /// Tangential force on body a (N).
    pub f_t: [f64; 3],
    /// True when the Coulomb limit was reached this step (sliding).
    pub sliding: bool,
}

/// Input of the tangential piece.
#[derive(Debug, Clone, Copy)]
pub struct TangentialIn {
    /// Unit normal (a → b).
    pub n: [f64; 3],
    /// Tangential slip velocity of a relative to b (m/s).
    pub vt: [f64; 3],
    /// Tangential stiffness St (N/m).
    pub s_t: f64,
    /// Tangential damping γt (kg/s).
    pub gamma_t: f64,
    /// Coulomb limit μ Fn (N).
    pub f_max: f64,
    /// Time step (s).
    pub dt: f64,
}

/// Updates the history `xi` (m) and returns the tangential force.
#[inline(always)]
pub fn mindlin(xi: &mut [f64; 3], c: &TangentialIn) -> TangentialOut {
    let (n, vt, s_t, gamma_t, f_max, dt) = (c.n, c.vt, c.s_t, c.gamma_t, c.f_max, c.dt);
    // Rotate the stored displacement into the current tangent plane, keeping its length.
    let xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
    if xn != 0.0 {
        let old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
        for k in 0..3 {
            xi[k] -= xn * n[k];
        }
        let new2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
        if new2 > 0.0 {
            let s = (old2 / new2).sqrt();
            for k in 0..3 {
                xi[k] *= s;
            }
        }
    }
    for k in 0..3 {
        xi[k] += vt[k] * dt;
    }
    let mut f_t = [
        -s_t * xi[0] - gamma_t * vt[0],
        -s_t * xi[1] - gamma_t * vt[1],
        -s_t * xi[2] - gamma_t * vt[2],
    ];
    let f2 = f_t[0] * f_t[0] + f_t[1] * f_t[1] + f_t[2] * f_t[2];
    let mut sliding = false;
    if f2 > f_max * f_max {
        sliding = true;
        let scale = f_max / f2.sqrt();
        for k in 0..3 {
            f_t[k] *= scale;
        }
        if s_t > 0.0 {
            for k in 0..3 {
                xi[k] = -f_t[k] / s_t;
            }
        } else {
            *xi = [0.0; 3];
        }
    }
    TangentialOut { f_t, sliding }
}

/// LIGGGHTS 3.8's `tangential history` (`src/tangential_model_history.h`), for comparisons
/// only (not SPEC §1): ξ += vt δt, then ξ is projected on the tangent plane (its length not
/// kept); the spring force −St ξ alone is compared with `f_max` = μ|Fn| — above it the spring
/// force is scaled to `f_max` and ξ = −Ft / St with no damping; below it the damping −γt vt is
/// added, so |Ft| may exceed μ|Fn| while the spring sticks.
#[inline(always)]
pub fn mindlin_liggghts(xi: &mut [f64; 3], c: &TangentialIn) -> TangentialOut {
    let (n, vt, s_t, gamma_t, f_max, dt) = (c.n, c.vt, c.s_t, c.gamma_t, c.f_max, c.dt);
    for k in 0..3 {
        xi[k] += vt[k] * dt;
    }
    let xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
    for k in 0..3 {
        xi[k] -= xn * n[k];
    }
    let mag = (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]).sqrt();
    let mut f_t = [-s_t * xi[0], -s_t * xi[1], -s_t * xi[2]];
    let sliding = s_t * mag > f_max;
    if sliding {
        if mag != 0.0 && s_t > 0.0 {
            let ratio = f_max / (s_t * mag);
            for k in 0..3 {
                f_t[k] *= ratio;
                xi[k] = -f_t[k] / s_t;
            }
        } else {
            f_t = [0.0; 3];
        }
    } else {
        for k in 0..3 {
            f_t[k] -= gamma_t * vt[k];
        }
    }
    TangentialOut { f_t, sliding }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Below the limit both laws give spring + damping; the LIGGGHTS law keeps the damping
    /// even when it lifts |Ft| above μ Fn, where the SPEC law caps the sum.
    #[test]
    fn liggghts_law_caps_the_spring_alone() {
        // Spring 1000 × 1e-4 = 0.1 N, damping 0.05 N: limit 0.12 N.
        let c = TangentialIn {
            n: [0.0, 1.0, 0.0],
            vt: [0.1, 0.0, 0.0],
            s_t: 1000.0,
            gamma_t: 0.5,
            f_max: 0.12,
            dt: 1e-3,
        };
        let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
        let spec = mindlin(&mut a, &c);
        let lig = mindlin_liggghts(&mut b, &c);
        assert!(spec.sliding && !lig.sliding);
        assert!((spec.f_t[0] + 0.12).abs() < 1e-12, "{:?}", spec.f_t);
        assert!((lig.f_t[0] + 0.15).abs() < 1e-12, "{:?}", lig.f_t);
        // Above the limit on the spring alone: both give μ Fn, with no damping in LIGGGHTS.
        let lig = mindlin_liggghts(&mut b, &c);
        assert!(
            lig.sliding && (lig.f_t[0] + 0.12).abs() < 1e-12,
            "{:?}",
            lig.f_t
        );
        assert!((b[0] - 1.2e-4).abs() < 1e-15, "{b:?}");
    }
}
