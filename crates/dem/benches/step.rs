//! Criterion benchmark of one engine step of the VIP-Gran cell (A = 5 mm, θ = π,
//! auto δt) at N = 2214 and 5643, from a seeded random insertion after 200 warm-up steps.

use criterion::{Criterion, criterion_group, criterion_main};
use granclust_dem::{SimConfig, World};

fn one_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for n in [2214usize, 5643] {
        let cfg = SimConfig::vipgran(n, 0.005, std::f64::consts::PI);
        let setup = cfg.validate().expect("valid VIP-Gran config");
        let mut world = World::new(setup).expect("insertion");
        world.advance(200).expect("warm-up");
        group.bench_function(format!("N={n}"), |b| {
            b.iter(|| world.step().expect("stable step"))
        });
    }
    group.finish();
}

criterion_group!(benches, one_step);
criterion_main!(benches);
