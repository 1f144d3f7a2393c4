//! The method against the shipped dataset as an oracle (a regression guard on the
//! acquisition, seconds): at 60 runs the KS map explored adaptively is right on ≥ 99.5 % of
//! the points not yet run (10-seed figure in docs/explore.md: 100.00 %) and beats random
//! sampling at the same budget, on two seeds.

use granclust_explore::acquire::{Criterion, Uncertainty};
use granclust_explore::oracle::{CurveOptions, Oracle, learning_curve};

#[test]
fn adaptive_ks_map_beats_random_sampling_at_60_runs_on_the_shipped_dataset() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let oracle = Oracle::from_csv(std::path::Path::new(path)).unwrap();
    assert_eq!(oracle.points.len(), 693);
    let curve = learning_curve(
        &oracle,
        &CurveOptions {
            criteria: vec![Criterion::Ks],
            budget: 60,
            batch: 10,
            initial: 20,
            seeds: vec![0, 1],
            restarts: 1,
            uncertainty: Uncertainty::Latent,
            stop: None,
            acquisition: Default::default(),
        },
    )
    .unwrap();
    let last = curve.rows.last().unwrap();
    assert_eq!(last.runs, 60);
    let (ex, ra) = (last.explore["ks"].mean, last.random["ks"].mean);
    assert!(ex >= 0.995, "adaptive {ex}");
    assert!(ex > ra, "adaptive {ex} vs random {ra}");
}

#[test]
fn shipped_noise_floor_is_the_pooled_replica_sd() {
    // The defaults of the explore spec's noise priors (granclust_dataset::explore) come
    // from here: 0.002394 (δmin) and 0.013816 (φcaged).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let oracle = Oracle::from_csv(std::path::Path::new(path)).unwrap();
    assert!((oracle.noise(Criterion::Ks).unwrap() - 0.002_394).abs() < 5e-7);
    assert!((oracle.noise(Criterion::Caging).unwrap() - 0.013_816).abs() < 5e-7);
}

#[test]
fn a_scattered_dataset_with_a_dynamic_criterion_is_an_oracle_without_a_sub_grid() {
    // A Latin-hypercube-like dataset: every run at its own N, A and θ, with the dynamic
    // criterion's column; R > 1 (cluster) for large N.
    let dir = std::env::temp_dir().join(format!("granclust-scattered-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lhs.csv");
    let mut text = String::from(
        "n_particles,amplitude_mm,phase_shift_pi,delta_min,phi_caged,transport_ratio\n",
    );
    for i in 0..24 {
        let u = (i as f64 + 0.5) / 24.0;
        let n = 1834.0 + 3809.0 * u;
        let a = 2.0 + 3.0 * ((i * 7 % 24) as f64 + 0.5) / 24.0;
        let t = ((i * 5 % 24) as f64 + 0.5) / 24.0;
        text.push_str(&format!(
            "{n},{a},{t},{},{},{}\n",
            0.05 - u / 10.0,
            u / 3.0,
            0.6 + u
        ));
    }
    std::fs::write(&path, text).unwrap();
    let oracle = Oracle::from_csv(&path).unwrap();
    let transport = Criterion::parse("transport").unwrap();
    assert!(oracle.has(transport) && !oracle.has(Criterion::KsFrame));
    let curve = learning_curve(
        &oracle,
        &CurveOptions {
            criteria: vec![transport],
            budget: 12,
            batch: 2,
            initial: 6,
            seeds: vec![0],
            restarts: 1,
            uncertainty: Uncertainty::Latent,
            stop: None,
            acquisition: Default::default(),
        },
    )
    .unwrap();
    let last = curve.rows.last().unwrap();
    assert_eq!(last.runs, 12);
    assert!(last.explore["transport"].mean > 0.5);
    assert!(last.subgrid["transport"].mean.is_nan() && last.subgrid_runs < 2);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn decided_answers_stop_where_the_rule_would_and_scatter_by_the_shorter_average() {
    use granclust_explore::oracle::{Answers, StopModel};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let oracle = Oracle::from_csv(std::path::Path::new(path)).unwrap();
    let model = StopModel::decided();
    let a = Answers::decided(&oracle, &model, 7).unwrap();
    let (sd_ks, sd_c) = (
        oracle.noise(Criterion::Ks).unwrap(),
        oracle.noise(Criterion::Caging).unwrap(),
    );
    let mut early = 0;
    for i in 0..oracle.points.len() {
        let k = a.periods[i];
        let (dks, dc) = (
            oracle.value(Criterion::Ks, i).abs(),
            (oracle.value(Criterion::Caging, i) - 0.05).abs(),
        );
        let decided_at = |k: u32| {
            let f = (60.0 / f64::from(k)).sqrt();
            dks > 3.0 * sd_ks * f && dc > 3.0 * sd_c * f
        };
        // The first check where both are decided, 60 where none is.
        assert!([10, 20, 30, 40, 50, 60].contains(&k));
        assert!(k == 60 || decided_at(k), "point {i}: k = {k}");
        assert!(
            [10, 20, 30, 40, 50]
                .iter()
                .filter(|&&j| j < k)
                .all(|&j| !decided_at(j))
        );
        for (c, sd) in [(Criterion::Ks, sd_ks), (Criterion::Caging, sd_c)] {
            let err = a.error(c, i).unwrap();
            assert!((err - sd * (60.0 / f64::from(k)).sqrt()).abs() < 1e-15);
            if k == 60 {
                assert_eq!(
                    a.value(c, i),
                    oracle.value(c, i),
                    "a full run answers its own value"
                );
            }
        }
        early += usize::from(k < 60);
    }
    // Most of the dataset is deep in a state: the rule stops most runs early.
    assert!(early > oracle.points.len() / 2, "{early} early stops");
    // The scatter: standardised by its SD, mean ≈ 0 and SD ≈ 1 over the early runs.
    let z: Vec<f64> = (0..oracle.points.len())
        .filter(|&i| a.periods[i] < 60)
        .map(|i| {
            let k = f64::from(a.periods[i]);
            (a.value(Criterion::Caging, i) - oracle.value(Criterion::Caging, i))
                / (sd_c * (60.0 / k - 1.0).sqrt())
        })
        .collect();
    let m = z.iter().sum::<f64>() / z.len() as f64;
    let v = z.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (z.len() - 1) as f64;
    assert!(
        m.abs() < 0.15 && (v.sqrt() - 1.0).abs() < 0.15,
        "mean {m}, SD {}",
        v.sqrt()
    );
    // Seeded: the same seed gives the same answers, another seed others.
    let again = Answers::decided(&oracle, &model, 7).unwrap();
    let other = Answers::decided(&oracle, &model, 8).unwrap();
    let i = (0..oracle.points.len())
        .find(|&i| a.periods[i] < 60)
        .unwrap();
    assert_eq!(
        a.value(Criterion::Caging, i).to_bits(),
        again.value(Criterion::Caging, i).to_bits()
    );
    assert_ne!(
        a.value(Criterion::Caging, i),
        other.value(Criterion::Caging, i)
    );
}

#[test]
fn every_acquisition_runs_each_point_once_and_maps_ks() {
    use granclust_explore::acquire::Acquisition;
    use granclust_explore::oracle::explore_once;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let oracle = Oracle::from_csv(std::path::Path::new(path)).unwrap();
    for acquisition in [
        Acquisition::Straddle,
        Acquisition::Sum,
        Acquisition::Integrated,
    ] {
        let options = CurveOptions {
            criteria: vec![Criterion::Ks, Criterion::Caging],
            budget: 50,
            batch: 10,
            initial: 20,
            seeds: vec![3],
            restarts: 1,
            uncertainty: Uncertainty::Latent,
            stop: None,
            acquisition,
        };
        let ex = explore_once(&oracle, &options, 3).unwrap();
        let mut runs = ex.runs.clone();
        runs.sort_unstable();
        runs.dedup();
        assert_eq!(runs.len(), 50, "{acquisition:?}: every run a new point");
        let (_, acc, _) = ex.rounds.last().unwrap();
        assert!(acc[0] > 0.98, "{acquisition:?}: KS accuracy {}", acc[0]);
    }
}
