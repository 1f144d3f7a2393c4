//! Benchmarks of the criteria kernels at N = 5643 (the largest N of the study): one Voronoi
//! frame, and one `add_frame` with and without Voronoi. Seeded hard-sphere frames (1 mm beads,
//! random sequential insertion, no overlap) in the cell at rest.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use granclust_analysis::{
    CriteriaAccumulator, CriteriaConfig, Walls, voronoi_volumes, voronoi_volumes_meshless,
};

#[path = "../examples/hard_spheres.rs"]
mod hard_spheres;

fn bench(c: &mut Criterion) {
    let walls = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
    let beads = hard_spheres::insert(5643, walls, 1e-3, 42);
    let frame = beads.frame(0.0, walls);
    let mut g = c.benchmark_group("criteria_n5643");
    g.sample_size(20);
    g.bench_function("voronoi_frame", |b| {
        b.iter(|| black_box(voronoi_volumes(black_box(&frame)).unwrap()))
    });
    g.bench_function("voronoi_frame_meshless", |b| {
        b.iter(|| black_box(voronoi_volumes_meshless(black_box(&frame)).unwrap()))
    });
    for (name, every) in [
        ("add_frame_with_voronoi", 1),
        ("add_frame_profiles_only", 2),
    ] {
        let cfg = CriteriaConfig {
            caging_every: every,
            ..Default::default()
        };
        let mut acc = CriteriaAccumulator::new(cfg).unwrap();
        let mut t = 0.0;
        g.bench_function(name, |b| {
            b.iter(|| {
                t += 1e-3;
                let f = granclust_analysis::Frame { time: t, ..frame };
                // Period 1 is skipped by caging_every = 2: profiles only.
                acc.add_frame(1, 0, black_box(&f)).unwrap();
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
