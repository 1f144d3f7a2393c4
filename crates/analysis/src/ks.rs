//! Kolmogorov–Smirnov uniformity margin of a profile along x → δ(ψ), SPEC §2.
//!
//! Definition (the reference is `reference/ks/ks_delta.py`): `k` equal slices with
//! weights `w_j`; `F_j = (w_1 + … + w_j)/Σw` the cumulative distribution at the slice edges,
//! `U_j = j/k` the uniform one; `Dmax = max_j |F_j − U_j|` (= sup_x |F − U| for piecewise-linear
//! cumulatives); `T = Kα/√k`, `Kα` the critical value of the asymptotic Kolmogorov distribution;
//! `δ = T − Dmax` (δ < 0: not uniform → cluster).

use serde::{Deserialize, Serialize};

use crate::profile::slice_edge;

/// Result of the KS margin of one profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KsResult {
    /// `Dmax = max_j |F_j − U_j|` (dimensionless). NaN when the weights sum to zero.
    pub d_max: f64,
    /// 0-based slice `j` (edge `j + 1`) where `Dmax` occurs (the first one on ties).
    pub argmax_slice: usize,
    /// Threshold `T = Kα/√k`.
    pub threshold: f64,
    /// Margin `δ = T − Dmax`.
    pub delta: f64,
}

/// Kolmogorov survival function `Q(K) = P(√n Dn > K)` as n → ∞:
/// `Q(K) = 2 Σ_{j≥1} (−1)^{j−1} exp(−2 j² K²)` for K ≥ 1, and
/// `Q(K) = 1 − (√(2π)/K) Σ_{j≥1} exp(−(2j−1)² π² / (8 K²))` for K < 1 (Kolmogorov 1933; the two
/// forms are equal by the Jacobi theta identity; each converges in a few terms on its side).
pub fn kolmogorov_survival(k: f64) -> f64 {
    /// Where to switch from the theta-function form to the alternating series.
    const SWITCH: f64 = 1.0;
    /// Terms of either series: the 20th term is below e⁻⁸⁰⁰ on its side of `SWITCH`.
    const TERMS: usize = 20;
    if k.is_nan() {
        return f64::NAN;
    }
    if k <= 0.0 {
        return 1.0;
    }
    if k >= SWITCH {
        let mut sum = 0.0;
        for j in (1..=TERMS).rev() {
            let jf = j as f64;
            let term = (-2.0 * jf * jf * k * k).exp();
            sum += if j % 2 == 1 { term } else { -term };
        }
        2.0 * sum
    } else {
        let a = std::f64::consts::PI * std::f64::consts::PI / (8.0 * k * k);
        let mut sum = 0.0;
        for j in (1..=TERMS).rev() {
            let odd = (2 * j - 1) as f64;
            sum += (-odd * odd * a).exp();
        }
        1.0 - (std::f64::consts::TAU.sqrt() / k) * sum
    }
}

/// Critical value `Kα` of the asymptotic Kolmogorov distribution: the `K` with `Q(K) = α`
/// (the inverse survival function, `scipy.special.kolmogi`). 1.3580986393225507 for α = 0.05.
/// Computed by bisection on the monotone `Q` down to adjacent floats, so any α works (no table).
/// Returns NaN for α outside (0, 1).
pub fn kolmogorov_critical_value(alpha: f64) -> f64 {
    /// Q(8) ≈ 2e−56: every α representable above that has its root below.
    const K_UPPER: f64 = 8.0;
    /// Bisection steps: 2⁻²⁰⁰ × 8 is far below one ulp, so the loop ends by convergence.
    const MAX_STEPS: usize = 200;
    if !(alpha > 0.0 && alpha < 1.0) {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (0.0_f64, K_UPPER);
    if kolmogorov_survival(hi) > alpha {
        return hi_search(alpha);
    }
    for _ in 0..MAX_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if kolmogorov_survival(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // The two neighbours bracket the root: take the one whose Q is closer to α.
    if (kolmogorov_survival(lo) - alpha).abs() < (kolmogorov_survival(hi) - alpha).abs() {
        lo
    } else {
        hi
    }
}

/// For α below Q(8) (≈ 2e−56): the leading term `Q ≈ 2 exp(−2K²)` is exact to f64 precision.
fn hi_search(alpha: f64) -> f64 {
    (-(alpha / 2.0).ln() / 2.0).sqrt()
}

/// KS margin of a profile given as per-slice weights (volume, packing fraction or counts; the
/// slices must have equal widths). `k = weights.len()`; `T = Kα/√k` with
/// [`kolmogorov_critical_value`]. NaN `d_max`/`delta` when the weights sum to zero, when
/// `weights` is empty or α is outside (0, 1).
pub fn ks_delta(weights: &[f64], alpha: f64) -> KsResult {
    let k = weights.len();
    let threshold = kolmogorov_critical_value(alpha) / (k as f64).sqrt();
    let total: f64 = weights.iter().sum();
    if k == 0 || total.is_nan() || total <= 0.0 {
        return KsResult {
            d_max: f64::NAN,
            argmax_slice: 0,
            threshold,
            delta: f64::NAN,
        };
    }
    let (mut d_max, mut argmax_slice) = (f64::NEG_INFINITY, 0);
    let mut cum = 0.0;
    for (j, &w) in weights.iter().enumerate() {
        cum += w;
        let f = cum / total;
        let u = (j + 1) as f64 / k as f64;
        let d = (f - u).abs();
        if d > d_max {
            d_max = d;
            argmax_slice = j;
        }
    }
    KsResult {
        d_max,
        argmax_slice,
        threshold,
        delta: threshold - d_max,
    }
}

/// Counts of `values` in `k` equal slices over `[lo, hi]` with NumPy `histogram` semantics:
/// slice `j` holds `e_j ≤ v < e_{j+1}` (edges of `linspace(lo, hi, k + 1)`), the last slice also
/// holds `v = hi`, values outside `[lo, hi]` (and NaN) are ignored. For KS on bead *centres*
/// (the reference vectors); the default criterion uses the volume profile instead.
pub fn histogram_counts(values: &[f64], lo: f64, hi: f64, k: usize) -> Vec<f64> {
    let mut counts = vec![0.0; k];
    if k == 0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return counts;
    }
    let norm = k as f64 / (hi - lo);
    for &v in values {
        if !(lo <= v && v <= hi) {
            continue;
        }
        // First estimate as NumPy does, then the same ±1 corrections against the edges.
        let mut j = (((v - lo) * norm) as usize).min(k - 1);
        if v < slice_edge(lo, hi, k, j) {
            j -= 1;
        } else if j + 1 < k && v >= slice_edge(lo, hi, k, j + 1) {
            j += 1;
        }
        counts[j] += 1.0;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_alpha_for_five_percent_is_the_textbook_value() {
        assert!((kolmogorov_critical_value(0.05) - 1.3580986393225507).abs() < 1e-14);
    }

    #[test]
    fn k_alpha_is_nan_outside_the_open_unit_interval() {
        for a in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
            assert!(kolmogorov_critical_value(a).is_nan());
        }
    }

    #[test]
    fn survival_forms_agree_at_the_switch() {
        let below = 1.0 - 1e-12;
        assert!((kolmogorov_survival(below) - kolmogorov_survival(1.0)).abs() < 1e-11);
    }
}
