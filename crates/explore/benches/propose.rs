//! Proposing one round as a live exploration does at its largest (the target:
//! ≤ 1 s): the shipped dataset's δmin and φcaged at 300 of its 693 points (a seeded
//! random choice) in 3 axes, a GP per criterion refitted from the previous round's
//! optimum (the fit to the first 290 of them), and a batch of 10 picked over 20 000
//! candidates. `ks` maps one criterion, `both` the two.

use criterion::{Criterion as Bench, criterion_group, criterion_main};
use granclust_explore::acquire::{Criterion, Uncertainty};
use granclust_explore::oracle::Oracle;
use granclust_explore::propose::{Observation, ProposeOptions, propose};
use std::hint::black_box;

fn bench(c: &mut Bench) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/vipgran-693.csv");
    let oracle = Oracle::from_csv(std::path::Path::new(path)).unwrap();
    let mut order: Vec<usize> = (0..oracle.points.len()).collect();
    let mut state = 11u64;
    for i in (1..order.len()).rev() {
        state = granclust_explore::splitmix64(state);
        order.swap(i, (state % (i as u64 + 1)) as usize);
    }
    let runs: Vec<Observation> = order[..300]
        .iter()
        .map(|&i| Observation {
            point: oracle.points[i].to_vec(),
            delta_min: oracle.value(Criterion::Ks, i),
            phi_caged: oracle.value(Criterion::Caging, i),
            delta_min_frame: None,
            phi_caged_frame: None,
            other: Default::default(),
            delta_min_error: None,
            phi_caged_error: None,
        })
        .collect();
    let mut group = c.benchmark_group("propose_300_runs_20000_candidates");
    group.sample_size(10);
    for (name, criteria) in [
        ("ks", vec![Criterion::Ks]),
        ("both", vec![Criterion::Ks, Criterion::Caging]),
    ] {
        let options = ProposeOptions {
            noise_sd: criteria.iter().map(|&c| oracle.noise(c)).collect(),
            criteria,
            batch: 10,
            candidates: 20_000,
            seed: 3,
            restarts: 2,
            uncertain_p: 0.05,
            uncertainty: Uncertainty::Latent,
        };
        let previous = propose(&oracle.domain, &runs[..290], &options, &[]).unwrap();
        let warm: Vec<_> = previous
            .fits
            .iter()
            .map(|f| Some(f.hyper.clone()))
            .collect();
        group.bench_function(name, |b| {
            b.iter(|| black_box(propose(&oracle.domain, &runs, &options, &warm).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
