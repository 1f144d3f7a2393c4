//! The uncertain band of an exploration of a dataset, at every point of the dataset: explores
//! it as an oracle (both criteria from shared runs, seed 0, 100 runs, the CLI's defaults) and
//! prints, per dataset point, each criterion's P(wrong) under the last fit's surrogates, the
//! quantity whose value above 5 % marks a point as uncertain (docs/explore.md, "The method").
//! `scripts/stop-replay-live.py` reads it to say whether a stopping rule's disagreements lie in
//! that band.
//!
//!     cargo run --release -p granclust-explore --example band -- data/vipgran-693.csv > band.csv
use granclust_explore::acquire::{Criterion, Uncertainty};
use granclust_explore::oracle::{CurveOptions, Oracle, explore_once};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/vipgran-693.csv".into());
    let oracle = Oracle::from_csv(std::path::Path::new(&path)).expect("a dataset CSV");
    let unit = oracle.unit_points();
    let options = CurveOptions {
        criteria: vec![Criterion::Ks, Criterion::Caging],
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
    let states: Vec<Vec<(bool, f64)>> = ex.surrogates.iter().map(|s| s.states(&unit)).collect();
    println!(
        "n_particles,amplitude_mm,phase_shift_pi,run_in_exploration,p_wrong_ks,p_wrong_caging"
    );
    for (i, p) in oracle.points.iter().enumerate() {
        println!(
            "{},{},{},{},{:.6},{:.6}",
            p[0],
            p[1],
            p[2],
            ex.runs.contains(&i),
            states[0][i].1,
            states[1][i].1
        );
    }
}
