//! The label-noise floor of a dataset for a smooth map: explores it (seed 0, 100 runs, the
//! CLI's defaults), then conditions the last fit's GP on *every* point and counts the
//! dataset labels the smooth map still contradicts. No map of that smoothness can be right
//! on those points unless it runs them.
//!
//!     cargo run --release -p granclust-explore --example label_floor -- data/vipgran-693.csv
use granclust_explore::acquire::{Criterion, Uncertainty};
use granclust_explore::oracle::{CurveOptions, Oracle, explore_once};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/vipgran-693.csv".into());
    let oracle = Oracle::from_csv(std::path::Path::new(&path)).expect("a dataset CSV");
    let unit = oracle.unit_points();
    for criterion in [Criterion::Ks, Criterion::Caging] {
        let options = CurveOptions {
            criteria: vec![criterion],
            budget: 100,
            batch: 10,
            initial: 20,
            seeds: vec![0],
            restarts: 1,
            uncertainty: Uncertainty::Latent,
            stop: None,
            acquisition: Default::default(),
        };
        let ex = explore_once(&oracle, &options, 0).expect("an exploration");
        let s = &ex.surrogates[0];
        let y: Vec<f64> = (0..unit.len())
            .map(|i| criterion.transform(oracle.value(criterion, i)))
            .collect();
        let full = granclust_explore::Gp::condition(&unit, &y, s.gp.hyper.clone()).expect("a fit");
        let posts = full.predict(&unit);
        let contradicted = (0..unit.len())
            .filter(|&i| criterion.is_cluster(posts[i].mean) != criterion.is_cluster(y[i]))
            .count();
        println!(
            "{}: the GP conditioned on all {} points (hyper-parameters of a 100-run exploration, \
             seed 0) contradicts {contradicted} of the dataset's labels",
            criterion.name(),
            unit.len()
        );
    }
}
