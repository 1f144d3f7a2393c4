//! The accumulator over a synthetic run: phase bookkeeping, states, caging_every, bad input.

use std::f64::consts::{PI, TAU};

use granclust_analysis::{
    AnalysisError, CriteriaAccumulator, CriteriaConfig, State, Walls, caged_fraction, ks_delta,
    packing_profile, voronoi_volumes,
};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::common::{Beads, CELL, RADIUS, uniform_beads};

const F: f64 = 15.0;
const A: f64 = 0.005;

fn walls_at(t: f64) -> Walls {
    Walls::piston_law(t, CELL, A, F, PI)
}

/// Time of frame `phase` of period `period` with `phases` frames per period.
fn time(period: usize, phase: usize, phases: usize) -> f64 {
    (period * phases + phase) as f64 / (F * phases as f64)
}

/// A synthetic run: `periods × phases` frames of `n` beads, uniform in the walls (gas) or in
/// the slab |x| < 2 mm (cluster).
fn run(
    cfg: &CriteriaConfig,
    periods: usize,
    n: usize,
    cluster: bool,
) -> (CriteriaAccumulator, Vec<(usize, usize, f64, Beads)>) {
    let mut acc = CriteriaAccumulator::new(cfg.clone()).unwrap();
    let mut frames = vec![];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(99);
    for period in 0..periods {
        for phase in 0..cfg.phases {
            let t = time(period, phase, cfg.phases);
            let w = walls_at(t);
            let mut beads = uniform_beads(n, w, rng.random());
            if cluster {
                for x in beads.x.iter_mut() {
                    *x = rng.random_range(-0.002..0.002);
                }
            }
            acc.add_frame(period, phase, &beads.frame(t, w)).unwrap();
            frames.push((period, phase, t, beads));
        }
    }
    (acc, frames)
}

#[test]
fn uniform_gas_is_gas_and_slab_is_cluster_under_ks() {
    let cfg = CriteriaConfig {
        phases: 6,
        ..CriteriaConfig::default()
    };
    let gas = run(&cfg, 2, 3000, false).0.finish().unwrap();
    assert_eq!(gas.state_ks, State::Gas, "delta_min {}", gas.delta_min);
    let cluster = run(&cfg, 2, 3000, true).0.finish().unwrap();
    assert_eq!(
        cluster.state_ks,
        State::Cluster,
        "delta_min {}",
        cluster.delta_min
    );
    // The slab holds all material in 4 of the 40 mm at rest: Dmax ≥ 0.4 in the fixed window.
    assert!(
        cluster.delta_min_fixed < -0.2,
        "{}",
        cluster.delta_min_fixed
    );
    for c in [&gas, &cluster] {
        assert_eq!(
            (c.delta.len(), c.delta_fixed.len(), c.caged_fraction.len()),
            (6, 6, 6)
        );
        assert_eq!((c.profile.len(), c.profile[0].len()), (6, 40));
        assert_eq!((c.frames, c.voronoi_frames), (12, 12));
        let p = c.delta.iter().position(|d| *d == c.delta_min).unwrap();
        assert_eq!(c.delta_min_phase, TAU * p as f64 / 6.0);
        let q = c
            .caged_fraction
            .iter()
            .position(|d| *d == c.phi_caged)
            .unwrap();
        assert_eq!(c.phi_caged_phase, TAU * q as f64 / 6.0);
    }
}

#[test]
fn caging_every_uses_exactly_the_frames_of_every_mth_period() {
    let cfg = CriteriaConfig {
        phases: 3,
        caging_every: 2,
        ..CriteriaConfig::default()
    };
    let (acc, frames) = run(&cfg, 5, 800, true);
    let c = acc.finish().unwrap();
    assert_eq!((c.frames, c.voronoi_frames), (15, 9)); // periods 0, 2, 4
    for phase in 0..3 {
        let used: Vec<f64> = frames
            .iter()
            .filter(|(p, ph, _, _)| *ph == phase && p % 2 == 0)
            .map(|(_, _, t, b)| {
                let f = b.frame(*t, walls_at(*t));
                caged_fraction(&f, &voronoi_volumes(&f).unwrap(), cfg.caged_threshold)
            })
            .collect();
        let want = used.iter().sum::<f64>() / used.len() as f64;
        assert_eq!(c.caged_fraction[phase], want, "phase {phase}");
    }
    // The slab packs 800 beads in 4 × 30 × 30 mm³: Φ ≈ 0.12 there, so some are caged.
    assert!(c.phi_caged > 0.0);
}

#[test]
fn bad_input_is_a_typed_error() {
    for (cfg, name) in [
        (
            CriteriaConfig {
                slices: 1,
                ..Default::default()
            },
            "slices",
        ),
        (
            CriteriaConfig {
                alpha: 1.0,
                ..Default::default()
            },
            "alpha",
        ),
        (
            CriteriaConfig {
                alpha: 0.0,
                ..Default::default()
            },
            "alpha",
        ),
        (
            CriteriaConfig {
                caging_every: 0,
                ..Default::default()
            },
            "caging_every",
        ),
    ] {
        match CriteriaAccumulator::new(cfg) {
            Err(AnalysisError::InvalidConfig { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected InvalidConfig, got {other:?}"),
        }
    }
    let cfg = CriteriaConfig {
        phases: 2,
        ..Default::default()
    };
    let mut acc = CriteriaAccumulator::new(cfg).unwrap();
    let w = walls_at(0.0);
    let beads = uniform_beads(50, w, 5);
    acc.add_frame(0, 0, &beads.frame(0.01, w)).unwrap();
    assert!(matches!(
        acc.add_frame(0, 1, &beads.frame(0.01, w)),
        Err(AnalysisError::NonMonotonicTime { .. })
    ));
    assert!(matches!(
        acc.add_frame(0, 2, &beads.frame(0.02, w)),
        Err(AnalysisError::PhaseOutOfRange { .. })
    ));
    let fewer = uniform_beads(49, w, 6);
    assert!(matches!(
        acc.add_frame(0, 1, &fewer.frame(0.02, w)),
        Err(AnalysisError::BeadCountChanged { .. })
    ));
    assert!(matches!(
        acc.finish(),
        Err(AnalysisError::MissingPhases { .. })
    ));
    let mut outside = beads.clone();
    outside.z[3] = 0.0151;
    assert!(matches!(
        acc.add_frame(0, 1, &outside.frame(0.02, w)),
        Err(AnalysisError::BeadOutsideWalls { index: 3, .. })
    ));
    // The refused frames left no trace.
    assert_eq!(acc.frames(), 1);
    let _ = RADIUS;
}

#[test]
fn config_round_trips_through_json_with_defaults() {
    let cfg: CriteriaConfig = serde_json::from_str(r#"{"slices": 20}"#).unwrap();
    assert_eq!(
        cfg,
        CriteriaConfig {
            slices: 20,
            ..Default::default()
        }
    );
    assert!(serde_json::from_str::<CriteriaConfig>(r#"{"slice": 20}"#).is_err());
    assert_eq!(
        serde_json::to_string(&State::Cluster).unwrap(),
        "\"cluster\""
    );
}

#[test]
fn period_series_tracks_a_gas_turning_into_a_cluster_and_matches_single_period_runs() {
    let cfg = CriteriaConfig {
        phases: 4,
        caging_every: 2,
        ..CriteriaConfig::default()
    };
    // Periods 0–1 gas, 2–3 slab; each period's series entry must equal the criteria of a
    // run made of that period's frames alone.
    let mut acc = CriteriaAccumulator::new(cfg.clone()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let mut per_period = vec![];
    for period in 0..4 {
        let mut alone = CriteriaAccumulator::new(CriteriaConfig {
            caging_every: 1,
            ..cfg.clone()
        })
        .unwrap();
        for phase in 0..cfg.phases {
            let t = time(period, phase, cfg.phases);
            let w = walls_at(t);
            let mut beads = uniform_beads(1500, w, rng.random());
            if period >= 2 {
                for x in beads.x.iter_mut() {
                    *x = rng.random_range(-0.002..0.002);
                }
            }
            acc.add_frame(period, phase, &beads.frame(t, w)).unwrap();
            alone.add_frame(0, phase, &beads.frame(t, w)).unwrap();
        }
        per_period.push(alone);
    }
    let c = acc.finish().unwrap();
    assert_eq!(c.series.len(), 4);
    for (p, s) in c.series.iter().enumerate() {
        assert_eq!(s.period, p);
        let lone = per_period[p].finish().unwrap();
        // δ of the lone run = KS on the same single-frame profiles.
        assert_eq!(s.delta_min, Some(lone.delta_min), "period {p}");
        if p % 2 == 0 {
            let mean = lone.caged_fraction.iter().sum::<f64>() / 4.0;
            assert!((s.caged_mean.unwrap() - mean).abs() < 1e-15, "period {p}");
            assert_eq!(s.caged_max.unwrap(), lone.phi_caged, "period {p}");
        } else {
            assert!(
                s.caged_mean.is_none() && s.caged_max.is_none(),
                "period {p}"
            );
        }
    }
    let d: Vec<f64> = c.series.iter().map(|s| s.delta_min.unwrap()).collect();
    assert!(
        d[0] > 0.0 && d[1] > 0.0 && d[2] < 0.0 && d[3] < 0.0,
        "{d:?}"
    );
    // The run's δmin (all four periods averaged) lies above the cluster periods'.
    assert!(c.delta_min > d[2], "{} vs {d:?}", c.delta_min);
}

#[test]
fn frame_wise_estimators_are_the_extremes_over_single_frames() {
    // Three periods × 6 phases: gas, one frame of period 1 a slab, gas. The frame-wise δmin is
    // the δ of that one frame's own profile (computed here without the accumulator), and the
    // phase-averaged δmin, which averages the slab with two gas frames, lies above it.
    let cfg = CriteriaConfig {
        phases: 6,
        caging_every: 1,
        ..CriteriaConfig::default()
    };
    let mut acc = CriteriaAccumulator::new(cfg.clone()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let (mut best_delta, mut best_at) = (f64::INFINITY, (0, 0));
    let (mut best_caged, mut caged_at) = (f64::NEG_INFINITY, (0, 0));
    for period in 0..3 {
        for phase in 0..cfg.phases {
            let t = time(period, phase, cfg.phases);
            let w = walls_at(t);
            let mut beads = uniform_beads(1500, w, rng.random());
            if (period, phase) == (1, 4) {
                for x in beads.x.iter_mut() {
                    *x = rng.random_range(-0.002..0.002);
                }
            }
            let frame = beads.frame(t, w);
            let d = ks_delta(
                &packing_profile(&frame, w.x_lo, w.x_hi, cfg.slices),
                cfg.alpha,
            )
            .delta;
            if d < best_delta {
                (best_delta, best_at) = (d, (period, phase));
            }
            let volumes = voronoi_volumes(&frame).unwrap();
            let c = caged_fraction(&frame, &volumes, cfg.caged_threshold);
            if c > best_caged {
                (best_caged, caged_at) = (c, (period, phase));
            }
            acc.add_frame(period, phase, &frame).unwrap();
        }
    }
    let c = acc.finish().unwrap();
    let fw = c.frame_wise;
    assert_eq!(best_at, (1, 4));
    assert_eq!(fw.delta_min, Some(best_delta));
    assert_eq!(fw.delta_min_period, Some(1));
    assert_eq!(fw.delta_min_phase, Some(TAU * 4.0 / 6.0));
    assert_eq!(fw.phi_caged, Some(best_caged));
    assert_eq!(fw.phi_caged_period, Some(caged_at.0));
    assert_eq!(fw.phi_caged_phase, Some(TAU * caged_at.1 as f64 / 6.0));
    assert!(best_delta < 0.0 && c.state_ks_frame == State::Cluster);
    assert!(c.delta_min > best_delta, "{} vs {best_delta}", c.delta_min);
    assert!(c.phi_caged <= best_caged);
    // The same estimators follow from the series alone (how older records are re-derived).
    assert_eq!(granclust_analysis::frame_wise(&c.series), fw);
}
