//! Benchmarks (criterion, seeded): the full study on the 693-row reference set (6 + 5 models ×
//! 3 splits; one criterion there — the real dataset has two, so its study costs about twice this),
//! and predict latency per point for every model.
//!
//! `cargo bench -p granclust-ml --bench ml`

use std::hint::black_box;

use criterion::{Criterion as Bench, criterion_group, criterion_main};
use granclust_ml::models::{Classifier, ClassifierKind, Regressor, RegressorKind};
use granclust_ml::study::{NoProgress, StudyConfig, run_study};
use granclust_ml::{Criterion, SplitKind, Table};

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../reference/ml/synthetic_693.csv"
);

fn study(c: &mut Bench) {
    let table = Table::read_csv(DATA).unwrap();
    let config = StudyConfig {
        criteria: vec![Criterion::Synthetic],
        splits: SplitKind::ALL.to_vec(),
        seed: 0,
        all_rows: false,
        with_replicas: false,
    };
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    g.bench_function("synthetic_693 all models x 3 splits", |b| {
        b.iter(|| black_box(run_study(&table, &config, &NoProgress).unwrap()))
    });
    g.finish();
}

fn predict(c: &mut Bench) {
    let table = Table::read_csv(DATA).unwrap();
    let y = table.target(Criterion::Synthetic).unwrap();
    let labels: Vec<bool> = y.iter().map(|v| *v < 0.0).collect();
    let point = [[3500.0, 3.2, 0.4]];
    let mut g = c.benchmark_group("predict one point");
    for kind in RegressorKind::ALL {
        let (m, _) = Regressor::fit(kind, &table.x, y, &table.x, y, 0).unwrap();
        g.bench_function(format!("regressor {}", kind.id()), |b| {
            b.iter(|| black_box(m.predict(black_box(&point)).unwrap()))
        });
    }
    for kind in ClassifierKind::ALL {
        let (m, _) = Classifier::fit(kind, &table.x, &labels, &table.x, &labels, 0).unwrap();
        g.bench_function(format!("classifier {}", kind.id()), |b| {
            b.iter(|| black_box(m.predict(black_box(&point)).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, study, predict);
criterion_main!(benches);
