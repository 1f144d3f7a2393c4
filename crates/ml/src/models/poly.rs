//! Polynomial regression of degree 2 by least squares (Householder QR).
//!
//! The reference (scikit-learn `PolynomialFeatures(2)` + `LinearRegression`) expands the *raw*
//! inputs. The fitted values of a least-squares fit depend only on the span of the design
//! columns, and an affine change of the inputs maps degree-2 polynomials onto degree-2
//! polynomials, so expanding the *standardised* inputs spans the same space and gives the same
//! predictions in exact arithmetic — with a far better conditioned design (raw N² ~ 3·10⁷ next to
//! a column of ones).
//!
//! Finding (checked against `ml_results_synthetic_693.json`): scikit-learn **1.9** changed
//! `LinearRegression` so that its `tol = 1e-6` is passed as `cond` to `scipy.linalg.lstsq` on dense
//! data: singular values below 1e-6 × σ_max of the centred raw design are dropped. With raw
//! N² in the design (σ_max ≈ 1.9·10⁸) that keeps only 4 of the 9 directions (its `rank_ = 4`), so
//! the reference's "poly2_linreg" numbers are a truncated-SVD fit, not least squares (its training
//! RMSE, 0.01064, is above the least-squares minimum, 0.00613, on the interpolation split).
//! The study uses true least squares ([`Poly2::fit`]); [`Poly2Sklearn19`] reproduces the
//! reference's truncated fit exactly, for the reference test.

use serde::{Deserialize, Serialize};

use crate::MlError;
use crate::scaling::Standardizer;

/// Number of degree-2 monomials of three inputs (1, x, y, z, x², xy, xz, y², yz, z²).
pub const POLY2_TERMS: usize = 10;

/// A fitted degree-2 polynomial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Poly2 {
    /// Input standardisation applied before the expansion.
    pub scaler: Standardizer,
    /// Coefficients of the monomials of [`expand`].
    pub coef: [f64; POLY2_TERMS],
}

/// The degree-2 monomials of a (scaled) input row, in scikit-learn's order.
pub fn expand(z: &[f64; 3]) -> [f64; POLY2_TERMS] {
    [
        1.0,
        z[0],
        z[1],
        z[2],
        z[0] * z[0],
        z[0] * z[1],
        z[0] * z[2],
        z[1] * z[1],
        z[1] * z[2],
        z[2] * z[2],
    ]
}

/// Least-squares solution of `a x ≈ b` (a: rows × cols, row-major, rows ≥ cols) by Householder QR.
/// A column that is zero once the earlier columns are projected out (a constant input, such as
/// θ in a slice at fixed phase, makes every term with it zero after standardisation) gets the
/// coefficient 0 and no reflection: for a column of zeros that is the minimum-norm solution
/// scikit-learn's `lstsq` gives. With no such column the arithmetic is that of plain QR.
/// Errors when fewer rows than coefficients are given or no column is left.
pub fn lstsq(a: &[f64], rows: usize, cols: usize, b: &[f64]) -> Result<Vec<f64>, String> {
    if rows < cols {
        return Err(format!("{rows} rows for {cols} coefficients"));
    }
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
    // The pivot row of each column that is kept; `r` the next pivot row.
    let mut pivot: Vec<Option<usize>> = vec![None; cols];
    let mut r = 0usize;
    for k in 0..cols {
        let norm = (r..rows)
            .map(|i| a[i * cols + k].powi(2))
            .sum::<f64>()
            .sqrt();
        if norm <= 1e-12 * scale {
            continue;
        }
        let alpha = if a[r * cols + k] > 0.0 { -norm } else { norm };
        let mut v: Vec<f64> = (r..rows).map(|i| a[i * cols + k]).collect();
        v[0] -= alpha;
        let vnorm2: f64 = v.iter().map(|x| x * x).sum();
        for j in k..cols {
            let dot: f64 = (r..rows).map(|i| v[i - r] * a[i * cols + j]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in r..rows {
                a[i * cols + j] -= f * v[i - r];
            }
        }
        let dot: f64 = (r..rows).map(|i| v[i - r] * b[i]).sum();
        let f = 2.0 * dot / vnorm2;
        for i in r..rows {
            b[i] -= f * v[i - r];
        }
        pivot[k] = Some(r);
        r += 1;
    }
    if r == 0 {
        return Err("rank-deficient design (every column is zero)".to_string());
    }
    let mut x = vec![0.0; cols];
    for k in (0..cols).rev() {
        let Some(rk) = pivot[k] else { continue };
        let s: f64 = ((k + 1)..cols).map(|j| a[rk * cols + j] * x[j]).sum();
        x[k] = (b[rk] - s) / a[rk * cols + k];
    }
    Ok(x)
}

impl Poly2 {
    /// Fits by least squares.
    pub fn fit(x: &[[f64; 3]], y: &[f64]) -> Result<Poly2, MlError> {
        let scaler = Standardizer::fit(x);
        let design: Vec<f64> = x.iter().flat_map(|r| expand(&scaler.apply(r))).collect();
        let c = lstsq(&design, x.len(), POLY2_TERMS, y).map_err(|e| MlError::model("poly2", e))?;
        let mut coef = [0.0; POLY2_TERMS];
        coef.copy_from_slice(&c);
        Ok(Poly2 { scaler, coef })
    }

    /// Predicts one row.
    pub fn predict_one(&self, x: &[f64; 3]) -> f64 {
        let t = expand(&self.scaler.apply(x));
        t.iter().zip(&self.coef).map(|(a, b)| a * b).sum()
    }
}

/// scikit-learn's `LinearRegression` default `tol`, used as the SVD cut-off `cond` since 1.9.
pub const SKLEARN19_LSTSQ_COND: f64 = 1e-6;

/// One-sided Jacobi SVD of `a` (rows × cols, row-major): returns the rotated columns
/// `A V = U Σ` (column-major, one Vec per column), `V` (column-major) and the singular values.
/// Jacobi rotations give singular values to high relative accuracy (Demmel & Veselić 1992).
pub fn jacobi_svd(a: &[f64], rows: usize, cols: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    const SWEEPS: usize = 60;
    const TOL: f64 = 1e-15;
    let mut u: Vec<Vec<f64>> = (0..cols)
        .map(|j| (0..rows).map(|i| a[i * cols + j]).collect())
        .collect();
    let mut v: Vec<Vec<f64>> = (0..cols)
        .map(|j| (0..cols).map(|i| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    for _ in 0..SWEEPS {
        let mut rotated = false;
        for p in 0..cols {
            for q in (p + 1)..cols {
                let alpha: f64 = u[p].iter().map(|x| x * x).sum();
                let beta: f64 = u[q].iter().map(|x| x * x).sum();
                let gamma: f64 = u[p].iter().zip(&u[q]).map(|(x, y)| x * y).sum();
                if gamma == 0.0 || gamma.abs() <= TOL * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let t = if zeta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for m in [&mut u, &mut v] {
                    let (lo, hi) = m.split_at_mut(q);
                    for (x, y) in lo[p].iter_mut().zip(hi[0].iter_mut()) {
                        let (xp, xq) = (*x, *y);
                        *x = c * xp - s * xq;
                        *y = s * xp + c * xq;
                    }
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let sigma = u
        .iter()
        .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
        .collect();
    (u, v, sigma)
}

/// Minimum-norm least squares with singular values below `cond × σ_max` dropped, as
/// `scipy.linalg.lstsq(a, b, cond)`. Returns the solution and the effective rank.
pub fn lstsq_cond(a: &[f64], rows: usize, cols: usize, b: &[f64], cond: f64) -> (Vec<f64>, usize) {
    let (u, v, sigma) = jacobi_svd(a, rows, cols);
    let smax = sigma.iter().fold(0.0f64, |m, s| m.max(*s));
    let mut x = vec![0.0; cols];
    let mut rank = 0;
    for i in 0..cols {
        if sigma[i] > cond * smax && sigma[i] > 0.0 {
            rank += 1;
            // u[i] = σ_i û_i, so û_iᵀ b / σ_i = u[i]ᵀ b / σ_i².
            let coef = u[i].iter().zip(b).map(|(p, q)| p * q).sum::<f64>() / (sigma[i] * sigma[i]);
            for k in 0..cols {
                x[k] += coef * v[i][k];
            }
        }
    }
    (x, rank)
}

/// scikit-learn 1.9's `make_pipeline(PolynomialFeatures(2), LinearRegression())` on the raw inputs
/// (N, A in mm, θ in **radians**, the reference's columns): centred design, SVD cut-off
/// `cond`, intercept from the means. Kept to reproduce the reference; the study uses [`Poly2`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Poly2Sklearn19 {
    /// Column means of the raw expanded design.
    pub offset: [f64; POLY2_TERMS],
    /// Coefficients.
    pub coef: [f64; POLY2_TERMS],
    /// Intercept.
    pub intercept: f64,
    /// Effective rank of the centred design.
    pub rank: usize,
}

fn raw_expand(x: &[f64; 3]) -> [f64; POLY2_TERMS] {
    expand(&[x[0], x[1], x[2] * std::f64::consts::PI])
}

impl Poly2Sklearn19 {
    /// Fits like scikit-learn 1.9 with `cond` ([`SKLEARN19_LSTSQ_COND`] for its default).
    pub fn fit(x: &[[f64; 3]], y: &[f64], cond: f64) -> Poly2Sklearn19 {
        let n = x.len() as f64;
        let rows: Vec<[f64; POLY2_TERMS]> = x.iter().map(raw_expand).collect();
        let mut offset = [0.0; POLY2_TERMS];
        for r in &rows {
            for k in 0..POLY2_TERMS {
                offset[k] += r[k];
            }
        }
        // Sum, then divide (as NumPy's mean): the constant column centres to exactly zero.
        offset.iter_mut().for_each(|o| *o /= n);
        let y_mean = y.iter().sum::<f64>() / n;
        let design: Vec<f64> = rows
            .iter()
            .flat_map(|r| (0..POLY2_TERMS).map(move |k| r[k] - offset[k]))
            .collect();
        let yc: Vec<f64> = y.iter().map(|v| v - y_mean).collect();
        let (c, rank) = lstsq_cond(&design, x.len(), POLY2_TERMS, &yc, cond);
        let mut coef = [0.0; POLY2_TERMS];
        coef.copy_from_slice(&c);
        let intercept = y_mean - offset.iter().zip(&coef).map(|(a, b)| a * b).sum::<f64>();
        Poly2Sklearn19 {
            offset,
            coef,
            intercept,
            rank,
        }
    }

    /// Predicts one row (θ given as θ/π, like every input of this crate).
    pub fn predict_one(&self, x: &[f64; 3]) -> f64 {
        raw_expand(x)
            .iter()
            .zip(&self.coef)
            .map(|(a, b)| a * b)
            .sum::<f64>()
            + self.intercept
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lstsq_recovers_an_exact_quadratic() {
        let x: Vec<[f64; 3]> = (0..30)
            .map(|i| {
                let t = i as f64;
                [1834.0 + 100.0 * t, 2.0 + (t * 0.37) % 3.0, (t * 0.61) % 1.0]
            })
            .collect();
        let f = |r: &[f64; 3]| {
            0.1 - 2e-5 * r[0] + 3e-9 * r[0] * r[0] + 0.02 * r[1] * r[2] - 0.01 * r[2]
        };
        let y: Vec<f64> = x.iter().map(f).collect();
        let p = Poly2::fit(&x, &y).unwrap();
        for r in &x {
            assert!((p.predict_one(r) - f(r)).abs() < 1e-12);
        }
        // Without a cut-off the SVD solve is least squares too.
        let full = Poly2Sklearn19::fit(&x, &y, 0.0);
        assert_eq!(full.rank, 9);
        for r in &x {
            assert!((full.predict_one(r) - f(r)).abs() < 1e-9);
        }
    }

    #[test]
    fn a_constant_input_gets_zero_coefficients_and_the_other_terms_still_fit() {
        // A slice at fixed θ (the 30 Hz exploration): every term with θ is zero after
        // standardisation, which plain QR rejects as rank deficient.
        let x: Vec<[f64; 3]> = (0..30)
            .map(|i| {
                let t = i as f64;
                [1834.0 + 100.0 * t, 2.0 + (t * 0.37) % 3.0, 1.0]
            })
            .collect();
        let f = |r: &[f64; 3]| 0.1 - 2e-5 * r[0] + 3e-9 * r[0] * r[0] + 0.02 * r[0] * r[1] * 1e-3;
        let y: Vec<f64> = x.iter().map(f).collect();
        let p = Poly2::fit(&x, &y).unwrap();
        for r in &x {
            assert!((p.predict_one(r) - f(r)).abs() < 1e-12);
        }
        // The terms z_θ, z_N z_θ, z_A z_θ, z_θ² (indices 3, 6, 8, 9 of `expand`).
        for k in [3, 6, 8, 9] {
            assert_eq!(p.coef[k], 0.0, "term {k}");
        }
        // A design with no column left is still an error.
        assert!(lstsq(&[0.0; 6], 3, 2, &[1.0, 2.0, 3.0]).is_err());
    }
}
