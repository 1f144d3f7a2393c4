//! Synthetic examples of every figure kind, drawn from analytic fields (no simulation):
//! used by the tests and by `cargo run -p granclust-report --example gallery` to look at them.

use std::path::Path;

use crate::*;

/// The reference grid of N (SPEC §3): `floor(1834 + i·380.9)`, i = 0..10.
pub fn reference_n_values() -> Vec<f64> {
    (0..11)
        .map(|i| (1834.0 + i as f64 * 380.9).floor())
        .collect()
}

/// The reference grid of A (mm): 2.0 … 5.0 by 0.5 (SPEC §3).
pub fn reference_a_values_mm() -> Vec<f64> {
    (0..7).map(|i| 2.0 + 0.5 * i as f64).collect()
}

/// A smooth synthetic δmin(N, A): gas at low N and A, cluster beyond a curved transition.
pub fn synthetic_delta_min(n: f64, a_mm: f64) -> f64 {
    let u = (n - 1834.0) / (5643.0 - 1834.0);
    let v = (a_mm - 2.0) / 3.0;
    0.12 - 0.3 * u * (0.4 + v) + 0.03 * (3.0 * u).sin()
}

/// A synthetic parity plot (true δmin vs a biased, noisy prediction).
pub fn parity_example() -> ParityData {
    let points = (0..60)
        .map(|k| {
            let t = -0.2 + 0.33 * k as f64 / 59.0;
            (t, 0.9 * t + 0.01 + 0.02 * (7.0 * k as f64).sin())
        })
        .collect();
    ParityData {
        title: "δmin · interpolation · random forest (synthetic)".into(),
        x_label: "true δmin (simulation, dimensionless)".into(),
        y_label: "predicted δmin (dimensionless)".into(),
        points,
        threshold: Some(0.0),
        note: "RMSE 0.016 · MAE 0.013 · R² 0.95".into(),
    }
}

/// A synthetic phase map with two models and an N-extrapolation edge.
pub fn map_example() -> MapData {
    let ns = reference_n_values();
    let a_s = reference_a_values_mm();
    let grid = |f: &dyn Fn(f64, f64) -> f64| -> Vec<Vec<f64>> {
        a_s.iter()
            .map(|&a| ns.iter().map(|&n| f(n, a)).collect())
            .collect()
    };
    let mut truth = grid(&synthetic_delta_min);
    truth[0][10] = f64::NAN; // one missing run
    MapData {
        title: "δmin at θ = 1.00π · extrapolation in N (synthetic)".into(),
        n_values: ns.clone(),
        a_values_mm: a_s.clone(),
        criterion: MapCriterion {
            symbol: "δmin".into(),
            label: "δmin (KS margin, dimensionless)".into(),
            threshold: 0.0,
            cluster_above: false,
        },
        true_grid: truth,
        predicted_grids: vec![
            (
                "random forest".into(),
                grid(&|n, a| synthetic_delta_min(n, a) + 0.02),
            ),
            (
                "SVR".into(),
                grid(&|n, a| 0.9 * synthetic_delta_min(n, a) - 0.01),
            ),
        ],
        training_edge: Some(TrainingEdge::MaxParticles(4881.0)),
        references: vec![(3700.0, 2.0, "reference".into())],
    }
}

/// Logistic CDF, the score distribution of the synthetic classifiers.
fn logistic(t: f64) -> f64 {
    1.0 / (1.0 + (-t).exp())
}

/// Synthetic ROC curves: gas scores ~ logistic(0), cluster scores ~ logistic(separation).
pub fn roc_example() -> RocData {
    let curve = |model: &str, separation: f64| {
        let mut points: Vec<(f64, f64)> = (0..=80)
            .rev()
            .map(|k| {
                let t = -10.0 + 0.25 * k as f64;
                (1.0 - logistic(t), 1.0 - logistic(t - separation))
            })
            .collect();
        points.insert(0, (0.0, 0.0));
        points.push((1.0, 1.0));
        let auc = points
            .windows(2)
            .map(|w| (w[1].0 - w[0].0) * 0.5 * (w[0].1 + w[1].1))
            .sum();
        RocCurve {
            model: model.into(),
            points,
            auc,
        }
    };
    RocData {
        title: "KS criterion · interpolation (synthetic)".into(),
        curves: vec![
            curve("decision tree", 1.5),
            curve("random forest", 3.0),
            curve("SVC", 4.0),
            curve("gradient boosting", 3.5),
            curve("neural network", 2.5),
        ],
    }
}

/// Synthetic confusion matrices of five classifiers.
pub fn confusion_example() -> ConfusionData {
    let t = |model: &str, tp, fp, tn, fn_| ConfusionTable {
        model: model.into(),
        tp,
        fp,
        tn,
        fn_,
    };
    ConfusionData {
        title: "KS criterion · interpolation (synthetic)".into(),
        tables: vec![
            t("decision tree", 40, 6, 42, 8),
            t("random forest", 44, 3, 45, 4),
            t("SVC", 46, 2, 46, 2),
            t("gradient boosting", 45, 3, 45, 3),
            t("neural network", 43, 5, 43, 5),
        ],
    }
}

/// A synthetic profile: a dense slab in the middle of the gap that breathes with the phase.
pub fn profile_example() -> ProfileData {
    let (rows, k) = (60, 40);
    let profile = (0..rows)
        .map(|j| {
            let psi = std::f64::consts::TAU * j as f64 / rows as f64;
            let w = 0.08 + 0.05 * (1.0 + psi.cos());
            (0..k)
                .map(|s| {
                    let x = (s as f64 + 0.5) / k as f64;
                    0.02 + 0.3 * (-((x - 0.5) / w).powi(2)).exp() * 0.12 / w
                })
                .collect()
        })
        .collect();
    ProfileData::new(
        "N = 5643, A = 5.0 mm, θ = 1.00π (synthetic)".into(),
        vec![],
        profile,
    )
    .expect("the synthetic profile is rectangular")
}

/// A synthetic frame: 2500 beads, denser near the cell centre, pistons at ψ = π/2, A = 4 mm.
pub fn snapshot_example() -> Snapshot {
    let a = 4.0e-3;
    let pistons = (-0.02 - a, 0.02 + a);
    // Deterministic pseudo-random numbers (SplitMix64, Steele et al. 2014).
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let r = 0.5e-3;
    let mut positions = Vec::new();
    let mut packing = Vec::new();
    for i in 0..2500 {
        let clustered = i % 2 == 0;
        let x = if clustered {
            6.0e-3 * (uniform() - 0.5)
        } else {
            (pistons.1 - pistons.0 - 2.0 * r) * (uniform() - 0.5)
        };
        let y = (30.0e-3 - 2.0 * r) * (uniform() - 0.5);
        let z = (30.0e-3 - 2.0 * r) * (uniform() - 0.5);
        positions.push([x, y, z]);
        packing.push(if clustered {
            0.3 + 0.2 * uniform()
        } else {
            0.05 + 0.15 * uniform()
        });
    }
    let n = positions.len();
    Snapshot {
        title: "frame 0 · ψ = 0.50π · N = 2500 (synthetic)".into(),
        positions,
        radii: vec![r; n],
        local_packing: packing,
        pistons,
    }
}

/// Draws every example into `dir`; returns `(stem, files)` per figure.
pub fn draw_all(dir: &Path) -> Result<Vec<(String, FigureFiles)>, ReportError> {
    Ok(vec![
        (
            "parity".to_string(),
            save_figure(&parity_example(), dir, "parity")?,
        ),
        ("map".to_string(), save_figure(&map_example(), dir, "map")?),
        ("roc".to_string(), save_figure(&roc_example(), dir, "roc")?),
        (
            "confusion".to_string(),
            save_figure(&confusion_example(), dir, "confusion")?,
        ),
        (
            "profile".to_string(),
            save_figure(&profile_example(), dir, "profile")?,
        ),
        (
            "snapshot".to_string(),
            save_figure(&snapshot_example(), dir, "snapshot")?,
        ),
    ])
}
