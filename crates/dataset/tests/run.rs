//! One run end to end: the record does not depend on the thread count (the engine's and
//! the live criteria's, which run on the engine's pool).

use granclust_dataset::record::RunConfig;
use granclust_dataset::run::{RunOptions, run_point_with};

/// The fields of a record that a thread count may change: timings, the machine's CPU
/// shares over them, and the count itself.
const TIMING_FIELDS: [&str; 6] = [
    "host_cpu_percent",
    "wall_seconds",
    "criteria_seconds",
    "particle_steps_per_second",
    "threads",
    "version",
];

fn record_at(threads: usize) -> serde_json::Value {
    // A point of configs/quick.toml, with caging at every frame so that the Voronoi
    // cells run on every analysed frame.
    let cfg = RunConfig {
        n_particles: 400,
        amplitude_mm: 2.0,
        phase_shift_pi: 1.0,
        periods: 3,
        transient: 1,
        frames_per_period: 12,
        caging_every: 1,
        seed: 20261214,
        ..RunConfig::default()
    };
    let opts = RunOptions {
        threads,
        ..RunOptions::default()
    };
    let record = run_point_with(&cfg, opts, &mut |_| {}).expect("the quick point runs");
    assert_eq!(record.threads, threads);
    let mut v = serde_json::to_value(&record).expect("a record serialises");
    let map = v.as_object_mut().expect("a record is an object");
    for k in TIMING_FIELDS {
        map.remove(k);
    }
    v
}

#[test]
fn a_run_gives_the_same_record_on_one_and_two_threads() {
    assert_eq!(record_at(1), record_at(2));
}

/// 300 beads in a 12 × 8 × 8 mm cell at A = 1 mm, θ = π: a dense, caged gas whose δmin
/// (+0.044) and φcaged (0.56) are both far from their thresholds after 10 analysed periods.
fn dense(stop: granclust_dataset::record::Stop) -> granclust_dataset::RunRecord {
    dense_run(stop, 30, 0)
}

fn dense_run(
    stop: granclust_dataset::record::Stop,
    periods: u32,
    transient: u32,
) -> granclust_dataset::RunRecord {
    let cfg = RunConfig {
        n_particles: 300,
        amplitude_mm: 1.0,
        phase_shift_pi: 1.0,
        periods,
        transient,
        frames_per_period: 12,
        caging_every: 1,
        cell: granclust_dem::config::Cell {
            lx: 0.012,
            ly: 0.008,
            lz: 0.008,
        },
        stop,
        ..RunConfig::default()
    };
    let opts = RunOptions {
        threads: 1,
        ..RunOptions::default()
    };
    run_point_with(&cfg, opts, &mut |_| {}).expect("the dense point runs")
}

/// `stop = "decided"` ends the run after the first 10 analysed periods where both static
/// criteria are decided, and what it reports is exactly what the full run of the same seed
/// reports for that prefix.
#[test]
fn a_decided_run_stops_and_reports_the_full_runs_prefix() {
    use granclust_dataset::record::Stop;
    let (short, full) = (dense(Stop::Decided), dense(Stop::Full));
    assert_eq!(short.stopped_after, Some(10));
    assert_eq!(full.stopped_after, None);
    // The record says why: the decision at the stop, its errors at least the 60-period SDs ×
    // √(60/10), and the batch-means error of δmin from its two batches of 5 periods.
    let d = short
        .stop_decision
        .clone()
        .expect("a decided run keeps its decision");
    assert!(d.decided && d.periods == 10 && d.z == 3.0);
    assert_eq!(
        (d.delta_min, d.phi_caged),
        (short.delta_min, short.phi_caged)
    );
    let batch = d.delta_min_error_batch.expect("two batches of 5 periods");
    assert_eq!(d.delta_min_error, (0.002394 * 6f64.sqrt()).max(batch));
    assert!(d.delta_min.abs() > 3.0 * d.delta_min_error);
    assert_eq!(d.transient, None, "no transient to watch: the grid's is 0");
    assert_eq!(
        full.stop_decision, None,
        "no decision without stop = \"decided\""
    );
    let prefix = full
        .prefixes
        .iter()
        .find(|p| p.periods == 10)
        .expect("the full run keeps its 10-period prefix");
    assert_eq!(short.delta_min, prefix.delta_min);
    assert_eq!(short.delta_min_fixed, prefix.delta_min_fixed);
    assert_eq!(short.phi_caged, prefix.phi_caged);
    assert_eq!(short.series.len(), 10);
    assert_eq!(short.series[..], full.series[..10]);
    // A third of the periods, a third of the steps.
    assert_eq!(3 * short.steps, full.steps);
    assert_eq!(short.config.stop, Stop::Decided);
}

/// With a transient to watch, a decided run ends it at the first block boundary (from 20
/// periods) where the per-period δmin of the last two blocks of 10 agree (|Welch t| < 2), and
/// from there it is the full run of the same seed with that transient: the same trajectory,
/// the same criteria for the same analysed periods.
#[test]
fn a_decided_run_ends_a_stationary_transient_early_on_the_same_trajectory() {
    use granclust_dataset::record::Stop;
    let short = dense_run(Stop::Decided, 60, 40);
    let d = short.stop_decision.clone().expect("a decision");
    let t = d.transient.expect("the transient watch's end");
    assert!(t.stationary, "the dense gas is stationary: {:?}", t.tests);
    assert_eq!(t.periods, 20, "{:?}", t.tests);
    assert_eq!(t.tests.len(), 1);
    assert!(t.tests[0].0 == 20 && t.tests[0].1.abs() < 2.0);
    assert_eq!(t.delta_min.len(), 20);
    let a = short.stopped_after.expect("it stopped early");
    // The full run of the same seed with that transient: its prefix of `a` periods.
    let full = dense_run(Stop::Full, 20 + 20, 20);
    assert_eq!(short.series[..], full.series[..a as usize]);
    let prefix = full.prefixes.iter().find(|p| p.periods == a as usize);
    let (delta_min, phi_caged) = prefix.map_or((full.delta_min, full.phi_caged), |p| {
        (p.delta_min, p.phi_caged)
    });
    assert_eq!((short.delta_min, short.phi_caged), (delta_min, phi_caged));
    assert_eq!(short.periods[0], full.periods[0], "the same trajectory");
}

/// A decided run whose transient ended early but whose own window stays undecided goes on to
/// the protocol's end and reports the grid's window: the full run's criteria bit for bit.
/// 200 beads at A = 2 mm are a dilute gas with φcaged = 0, 0.05 from the caging threshold:
/// undecided at 10 analysed periods (3 errors there are 0.10).
#[test]
fn an_undecided_decided_run_falls_back_to_the_full_protocol_exactly() {
    use granclust_dataset::record::Stop;
    let run = |stop| {
        let cfg = RunConfig {
            n_particles: 200,
            amplitude_mm: 2.0,
            phase_shift_pi: 1.0,
            periods: 40,
            transient: 30,
            frames_per_period: 12,
            caging_every: 1,
            seed: 20261225,
            stop,
            ..RunConfig::default()
        };
        let opts = RunOptions {
            threads: 1,
            ..RunOptions::default()
        };
        run_point_with(&cfg, opts, &mut |_| {}).expect("the dilute point runs")
    };
    let (decided, full) = (run(Stop::Decided), run(Stop::Full));
    let d = decided.stop_decision.clone().expect("a decision");
    let t = d.transient.clone().expect("the transient watch's end");
    assert_eq!((t.periods, t.stationary), (20, true), "{:?}", t.tests);
    assert!(!d.decided && d.full_window && d.periods == 10, "{d:?}");
    assert_eq!(decided.stopped_after, None);
    assert_eq!(decided.steps, full.steps);
    assert_eq!(
        (decided.delta_min, decided.phi_caged),
        (full.delta_min, full.phi_caged)
    );
    assert_eq!(decided.series, full.series);
    assert_eq!(decided.delta, full.delta);
    assert_eq!(decided.caged_fraction, full.caged_fraction);
    assert_eq!(decided.periods, full.periods);
    assert_eq!(decided.dynamics, full.dynamics);
}

#[test]
fn the_stopping_rule_needs_both_criteria_three_errors_from_their_thresholds() {
    // The replicas' floor alone (no series): the rule as it stands before a run's own errors.
    let decided =
        |d: f64, phi: f64, k: u32| granclust_dataset::run::stop_decision(d, phi, &[], k).decided;
    // A deep gas (δmin 0.05, φcaged 0): KS is decided at once, caging only once
    // 3 · 0.013816 · √(60/k) < 0.05, i.e. k > 41.
    assert!(!decided(0.05, 0.0, 10));
    assert!(!decided(0.05, 0.0, 40));
    assert!(decided(0.05, 0.0, 50));
    // A deep cluster at 10 periods: |δmin| > 0.0176 and φcaged > 0.152.
    assert!(decided(-0.02, 0.16, 10));
    assert!(!decided(-0.015, 0.5, 10));
    assert!(!decided(-0.05, 0.14, 10));
}
