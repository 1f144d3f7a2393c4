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

/// Updates the history `xi` (m) and returns the tangential force.
/// `n`: unit normal (a → b), `vt`: tangential slip velocity of a relative to b (m/s),
/// `s_t`: tangential stiffness (N/m), `gamma_t`: damping (kg/s), `f_max` = μ Fn (N).
#[inline(always)]
pub fn mindlin(
    xi: &mut [f64; 3],
    n: [f64; 3],
    vt: [f64; 3],
    s_t: f64,
    gamma_t: f64,
    f_max: f64,
    dt: f64,
) -> TangentialOut {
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
