//! KS margin against `reference/ks/ks_vectors.json` (ks_delta.py, scipy.special.kolmogi):
//! every case to 1e-12, and Kα against its `K_alpha_table`.

use granclust_analysis::{histogram_counts, kolmogorov_critical_value, ks_delta};
use serde_json::Value;

use crate::common::reference;

/// Tolerance of the issue for the KS vectors (absolute, on quantities of order 1).
const TOL: f64 = 1e-12;

fn vectors() -> Value {
    let text = std::fs::read_to_string(reference("ks/ks_vectors.json")).expect("ks_vectors.json");
    serde_json::from_str(&text).expect("valid JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn ks_vectors_match_the_python_reference_to_1e12() {
    let v = vectors();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 10);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let (input, out) = (&case["input"], &case["output"]);
        let alpha = input["alpha"].as_f64().unwrap();
        let counts = if input.get("counts").is_some() {
            floats(&input["counts"])
        } else {
            let k = input["k"].as_u64().unwrap() as usize;
            let c = histogram_counts(
                &floats(&input["x"]),
                input["x1"].as_f64().unwrap(),
                input["x2"].as_f64().unwrap(),
                k,
            );
            assert_eq!(c, floats(&out["counts"]), "{name}: histogram counts");
            assert_eq!(
                c.iter().sum::<f64>(),
                out["n_used"].as_f64().unwrap(),
                "{name}: n_used"
            );
            c
        };
        let r = ks_delta(&counts, alpha);
        let k_alpha = kolmogorov_critical_value(alpha);
        for (what, got, want) in [
            ("D_max", r.d_max, &out["D_max"]),
            ("K_alpha", k_alpha, &out["K_alpha"]),
            ("T", r.threshold, &out["T"]),
            ("delta", r.delta, &out["delta"]),
        ] {
            let want = want.as_f64().unwrap();
            assert!(
                (got - want).abs() <= TOL,
                "{name}: {what} = {got}, reference {want}"
            );
        }
        assert_eq!(
            r.argmax_slice as u64,
            out["argmax_slice"].as_u64().unwrap(),
            "{name}: argmax"
        );
    }
}

#[test]
fn k_alpha_matches_the_kolmogorov_table_to_1e12() {
    let v = vectors();
    for (alpha, want) in v["K_alpha_table"].as_object().unwrap() {
        let alpha: f64 = alpha.parse().unwrap();
        let want = want.as_f64().unwrap();
        let got = kolmogorov_critical_value(alpha);
        assert!(
            (got - want).abs() <= TOL,
            "alpha {alpha}: K = {got}, scipy {want}"
        );
    }
}

#[test]
fn k_alpha_inverts_the_survival_function_over_the_whole_range() {
    for alpha in [0.999, 0.9, 0.5, 0.3, 1e-3, 1e-8, 1e-30, 1e-100] {
        let k = kolmogorov_critical_value(alpha);
        let q = granclust_analysis::kolmogorov_survival(k);
        assert!(
            ((q - alpha) / alpha).abs() < 1e-12,
            "alpha {alpha}: Q(K = {k}) = {q}"
        );
    }
}
