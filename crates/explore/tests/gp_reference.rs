//! The GP's posterior against a hand-derived two-point case.
//!
//! Matérn 5/2, one input, ℓ = 0.5, σf² = 1, σn² = 0.01; training inputs 0 and 0.5 with
//! targets +1 and −1 (already mean 0 and SD 1, so the GP's standardisation is the identity).
//! With k(r) = (1 + √5 r + 5r²/3) e^{−√5 r}, r = |Δ|/ℓ:
//! K = [[1.01, k(1)], [k(1), 1.01]], k(1) = 0.5239941088318203, det K = 0.7455301739095465;
//! K⁻¹ = [[1.01, −k(1)], [−k(1), 1.01]] / det K (the closed-form 2 × 2 inverse);
//! mean(x*) = k*ᵀ K⁻¹ y, var(x*) = 1 − k*ᵀ K⁻¹ k*, with k* = (k(|x*|/ℓ), k(|x* − 0.5|/ℓ));
//! log marginal likelihood = −½ yᵀK⁻¹y − ½ log det K − log 2π.
//! The numbers below were evaluated from these formulas in double precision (Python's
//! `math`), independently of the crate's Cholesky code.

use granclust_explore::{Gp, Hyper};

fn hyper() -> Hyper {
    Hyper {
        log_length: vec![0.5_f64.ln()],
        log_signal_var: 0.0,
        log_noise_var: 0.01_f64.ln(),
    }
}

#[test]
fn posterior_mean_and_variance_match_the_closed_form_two_point_case() {
    let x = vec![vec![0.0], vec![0.5]];
    let gp = Gp::condition(&x, &[1.0, -1.0], hyper()).unwrap();
    let post = gp.predict(&[vec![0.1], vec![0.75]]);
    let want = [
        (0.665_691_094_242_036, 0.044_863_235_965_116_21),
        (-1.122_385_306_415_069_3, 0.290_966_127_262_873_85),
    ];
    for (p, (mean, var)) in post.iter().zip(want) {
        assert!((p.mean - mean).abs() < 1e-9, "mean {} vs {mean}", p.mean);
        assert!(
            (p.sd * p.sd - var).abs() < 1e-9,
            "var {} vs {var}",
            p.sd * p.sd
        );
    }
    assert!((gp.log_marginal_likelihood - (-3.748_635_458_139_025)).abs() < 1e-9);
}

#[test]
fn fitted_noise_follows_the_scatter_of_replicated_points() {
    // Three points, each run four times with targets 0 ± 0.1 around a line: the fitted
    // noise SD must land near the replicas' own SD (0.1155 sample SD), not at its bounds.
    let mut x = Vec::new();
    let mut y = Vec::new();
    let offsets = [-0.15, -0.05, 0.05, 0.15];
    for (i, &u) in [0.1_f64, 0.5, 0.9].iter().enumerate() {
        for (r, o) in offsets.iter().enumerate() {
            x.push(vec![u]);
            y.push(u + o * if (i + r) % 2 == 0 { 1.0 } else { -1.0 });
        }
    }
    let gp = Gp::fit(&x, &y, &granclust_explore::FitOptions::default()).unwrap();
    let noise = gp.noise_sd();
    assert!((0.06..0.2).contains(&noise), "noise SD {noise}");
}

#[test]
fn a_point_with_a_large_known_error_is_followed_less_than_one_with_a_small_error() {
    // Five points on a flat line at 0 and one outlier at x = 0.5 with target 1: the posterior
    // mean there is pulled towards 1 by as much as the outlier's noise allows.
    let x: Vec<Vec<f64>> = [0.0, 0.2, 0.4, 0.5, 0.6, 0.8, 1.0]
        .iter()
        .map(|&u| vec![u])
        .collect();
    let y = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let at = |extra: &[f64]| {
        let gp = Gp::condition_noisy(&x, &y, hyper(), extra).unwrap();
        gp.predict(&[vec![0.5]])[0]
    };
    let plain = at(&[]);
    let small = at(&[0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0]);
    let large = at(&[0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0]);
    // No extra error, and a zero one, are the homoscedastic GP to the bit.
    let zero = at(&[0.0; 7]);
    assert_eq!(plain.mean.to_bits(), zero.mean.to_bits());
    assert_eq!(plain.sd.to_bits(), zero.sd.to_bits());
    assert!(
        large.mean < small.mean - 0.1,
        "mean at the outlier: large error {} vs small {}",
        large.mean,
        small.mean
    );
    assert!(large.sd > small.sd, "{} vs {}", large.sd, small.sd);
    // A wrong-length or negative error list is refused.
    assert!(Gp::condition_noisy(&x, &y, hyper(), &[0.0; 3]).is_err());
    assert!(Gp::condition_noisy(&x, &y, hyper(), &[0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0]).is_err());
}
