//! Space-filling designs in the unit cube: the maximin Latin hypercube of round 0 and
//! the dense candidate set the acquisition scores.
//!
//! A Latin hypercube of n points puts exactly one point in each of the n slices of
//! every axis (McKay, Beckman & Conover 1979); of [`MAXIMIN_TRIES`] random ones the
//! design keeps the one whose closest pair is farthest apart (maximin, Johnson, Moore &
//! Ylvisaker 1990). Seeded: the same seed gives the same design.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Random Latin hypercubes drawn per maximin design.
pub const MAXIMIN_TRIES: usize = 200;

/// One random Latin hypercube of `n` points in `[0, 1]^dim` (each point jittered in its cell).
pub fn latin_hypercube(n: usize, dim: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<Vec<f64>> {
    let mut points = vec![vec![0.0; dim]; n];
    for d in 0..dim {
        let mut perm: Vec<usize> = (0..n).collect();
        // Fisher–Yates.
        for i in (1..n).rev() {
            let j = rng.random_range(0..=i);
            perm.swap(i, j);
        }
        for (i, p) in points.iter_mut().enumerate() {
            p[d] = (perm[i] as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    points
}

/// Smallest squared distance between two points of a design.
pub fn min_sq_distance(points: &[Vec<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..points.len() {
        for j in 0..i {
            let d: f64 = points[i]
                .iter()
                .zip(&points[j])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            best = best.min(d);
        }
    }
    best
}

/// The maximin Latin hypercube of `n` points: the best of [`MAXIMIN_TRIES`] by
/// [`min_sq_distance`].
pub fn maximin_lhs(n: usize, dim: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut best = latin_hypercube(n, dim, &mut rng);
    let mut best_d = min_sq_distance(&best);
    for _ in 1..MAXIMIN_TRIES {
        let cand = latin_hypercube(n, dim, &mut rng);
        let d = min_sq_distance(&cand);
        if d > best_d {
            best = cand;
            best_d = d;
        }
    }
    best
}

/// The dense candidate set: one Latin hypercube of `n` points (stratified on every
/// axis; no maximin search, which costs O(n²)).
pub fn candidates(n: usize, dim: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xC0FF_EE00_D15C_0DE5);
    latin_hypercube(n, dim, &mut rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_hypercube_has_one_point_per_slice_of_every_axis() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let pts = latin_hypercube(13, 3, &mut rng);
        for d in 0..3 {
            let mut slices: Vec<usize> = pts.iter().map(|p| (p[d] * 13.0) as usize).collect();
            slices.sort_unstable();
            assert_eq!(slices, (0..13).collect::<Vec<_>>());
        }
    }

    #[test]
    fn maximin_design_spreads_better_than_a_random_hypercube_and_is_seeded() {
        let a = maximin_lhs(20, 3, 1);
        assert_eq!(a, maximin_lhs(20, 3, 1));
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let random = latin_hypercube(20, 3, &mut rng);
        assert!(min_sq_distance(&a) >= min_sq_distance(&random));
    }
}
