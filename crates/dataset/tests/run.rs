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
