//! Exploring an analytic 2-D boundary: a circle of radius 0.3 around the centre of the
//! unit box (the "criterion" is r − 0.3, a cluster inside, as δmin < 0), noise-free
//! apart from a 1e-3 prior. With 12 space-filling runs and 4 rounds of 6 (36 runs) the
//! explored map's state must be right on ≥ 99 % of a 100 × 100 grid, and the
//! predicted boundary (where the mean crosses 0) must lie within 0.02 box widths of
//! the circle everywhere it is sampled.

use granclust_explore::acquire::{Criterion, Uncertainty};
use granclust_explore::domain::{Axis, Domain};
use granclust_explore::propose::{Observation, ProposeOptions, propose};

const RADIUS: f64 = 0.3;

fn radius_gap(p: &[f64]) -> f64 {
    ((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2)).sqrt() - RADIUS
}

fn observe(p: &[f64]) -> Observation {
    Observation {
        point: p.to_vec(),
        delta_min: radius_gap(p),
        phi_caged: 0.0,
        delta_min_frame: None,
        phi_caged_frame: None,
        other: Default::default(),
        delta_min_error: None,
        phi_caged_error: None,
    }
}

fn domain() -> Domain {
    let axis = |name: &str| Axis {
        name: name.into(),
        lo: 0.0,
        hi: 1.0,
        integer: false,
    };
    Domain {
        axes: vec![axis("a"), axis("b")],
    }
}

fn explore(seed: u64) -> (Domain, Vec<Observation>, Vec<granclust_explore::Hyper>) {
    let dom = domain();
    let mut runs: Vec<Observation> = granclust_explore::design::maximin_lhs(12, 2, seed)
        .iter()
        .map(|u| observe(&dom.from_unit(u)))
        .collect();
    let mut warm = Vec::new();
    let mut last = Vec::new();
    for round in 1..=5 {
        let options = ProposeOptions {
            criteria: vec![Criterion::Ks],
            batch: if round == 5 { 0 } else { 6 },
            candidates: 4000,
            seed: seed ^ round,
            noise_sd: vec![Some(1e-3)],
            restarts: 2,
            uncertain_p: 0.05,
            uncertainty: Uncertainty::Latent,
        };
        let proposal = propose(&dom, &runs, &options, &warm).unwrap();
        warm = proposal
            .fits
            .iter()
            .map(|f| Some(f.hyper.clone()))
            .collect();
        last = proposal.fits.iter().map(|f| f.hyper.clone()).collect();
        runs.extend(proposal.points.iter().map(|p| observe(p)));
    }
    (dom, runs, last)
}

#[test]
fn a_circle_is_located_within_two_hundredths_after_36_runs() {
    let (dom, runs, hyper) = explore(3);
    assert_eq!(runs.len(), 36);
    let x: Vec<Vec<f64>> = runs.iter().map(|o| dom.to_unit(&o.point)).collect();
    let y: Vec<f64> = runs.iter().map(|o| o.delta_min).collect();
    let gp = granclust_explore::Gp::condition(&x, &y, hyper[0].clone()).unwrap();
    let grid: Vec<Vec<f64>> = (0..100)
        .flat_map(|i| {
            (0..100).map(move |j| vec![(i as f64 + 0.5) / 100.0, (j as f64 + 0.5) / 100.0])
        })
        .collect();
    let posts = gp.predict(&grid);
    let right = grid
        .iter()
        .zip(&posts)
        .filter(|(p, post)| (post.mean < 0.0) == (radius_gap(p) < 0.0))
        .count();
    let share = right as f64 / grid.len() as f64;
    assert!(share >= 0.99, "state right on {share}");
    // Boundary cells: a sign change of the mean between grid neighbours.
    let mut worst: f64 = 0.0;
    for i in 0..99 {
        for j in 0..100 {
            let (a, b) = (i * 100 + j, (i + 1) * 100 + j);
            if (posts[a].mean < 0.0) != (posts[b].mean < 0.0) {
                let mid = [(grid[a][0] + grid[b][0]) / 2.0, grid[a][1]];
                worst = worst.max(radius_gap(&mid).abs());
            }
        }
    }
    assert!(
        worst < 0.02,
        "predicted boundary up to {worst} from the circle"
    );
}

#[test]
fn batches_hold_no_near_copies() {
    let dom = domain();
    let runs: Vec<Observation> = granclust_explore::design::maximin_lhs(12, 2, 1)
        .iter()
        .map(|u| observe(&dom.from_unit(u)))
        .collect();
    let options = ProposeOptions {
        criteria: vec![Criterion::Ks],
        batch: 8,
        candidates: 4000,
        seed: 1,
        noise_sd: vec![Some(1e-3)],
        restarts: 1,
        uncertain_p: 0.05,
        uncertainty: Uncertainty::Latent,
    };
    let p = propose(&dom, &runs, &options, &[]).unwrap();
    assert_eq!(p.points.len(), 8);
    let min_d = granclust_explore::acquire::MIN_BATCH_DISTANCE * 2f64.sqrt();
    for i in 0..8 {
        for j in 0..i {
            let d = ((p.points[i][0] - p.points[j][0]).powi(2)
                + (p.points[i][1] - p.points[j][1]).powi(2))
            .sqrt();
            assert!(d >= min_d, "picks {i} and {j} are {d} apart");
        }
    }
}

#[test]
fn the_same_runs_and_seed_propose_the_same_round() {
    let dom = domain();
    let runs: Vec<Observation> = granclust_explore::design::maximin_lhs(10, 2, 5)
        .iter()
        .map(|u| observe(&dom.from_unit(u)))
        .collect();
    let options = ProposeOptions {
        criteria: vec![Criterion::Ks],
        batch: 5,
        candidates: 2000,
        seed: 9,
        noise_sd: vec![Some(1e-3)],
        restarts: 2,
        uncertain_p: 0.05,
        uncertainty: Uncertainty::Latent,
    };
    assert_eq!(
        propose(&dom, &runs, &options, &[]).unwrap(),
        propose(&dom, &runs, &options, &[]).unwrap()
    );
}
