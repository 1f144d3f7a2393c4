//! Structural checks: Newton's third law for every pair, the Verlet list against an
//! O(N²) brute force, and the pistons against x(t) = ±Lx/2 + A sin(2πFt [+ θ]).

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Check, Criterion};
use crate::config::{PistonMotion, SimConfig};
use crate::neighbours::{brute_force_pairs, brute_force_pairs_with_skins};
use crate::world::World;

/// Seed of the random packings of these checks.
const PACKING_SEED: u64 = 7;

/// Newton's third law: a dense random packing with overlaps up to 5 % of d, random
/// velocities and spins; every pair force F_ij must be exactly −F_ji.
pub fn newton_checks() -> Vec<Check> {
    let name = "Newton's third law: max |F_ij + F_ji| / max |F_ij| over all pairs";
    let n = 400;
    let mut cfg = SimConfig {
        n_particles: n,
        piston_motion: PistonMotion::Fixed,
        threads: 1,
        ..SimConfig::default()
    };
    cfg.initial_speed = 0.0;
    let setup = match cfg.validate() {
        Ok(s) => s,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    let d = cfg.material.diameter;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(PACKING_SEED);
    // A loose simple-cubic lattice with spacing 0.97 d and random jitter: many overlaps.
    let side = (n as f64).cbrt().ceil() as usize;
    let mut pos = Vec::with_capacity(n);
    'fill: for a in 0..side {
        for b in 0..side {
            for c in 0..side {
                if pos.len() == n {
                    break 'fill;
                }
                let jitter = |rng: &mut Xoshiro256PlusPlus| rng.random_range(-0.02 * d..0.02 * d);
                pos.push([
                    (a as f64 - side as f64 / 2.0) * 0.97 * d + jitter(&mut rng),
                    (b as f64 - side as f64 / 2.0) * 0.97 * d + jitter(&mut rng),
                    (c as f64 - side as f64 / 2.0) * 0.97 * d + jitter(&mut rng),
                ]);
            }
        }
    }
    let vel: Vec<[f64; 3]> = (0..n)
        .map(|_| std::array::from_fn(|_| rng.random_range(-0.1..0.1)))
        .collect();
    let spin: Vec<[f64; 3]> = (0..n)
        .map(|_| std::array::from_fn(|_| rng.random_range(-100.0..100.0)))
        .collect();
    let mut w = match World::from_state(setup, &pos, &vel, &spin) {
        Ok(w) => w,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    if let Err(e) = w.advance(3) {
        return vec![Check::failed(name, e.to_string())];
    }
    let pf = w.pair_forces();
    let mut map = std::collections::HashMap::new();
    for &(i, j, f) in &pf {
        map.insert((i, j), f);
    }
    let mut worst = 0.0f64;
    let mut fmax = 0.0f64;
    let mut missing = 0usize;
    for &(i, j, f) in &pf {
        fmax = fmax.max(f.iter().map(|c| c.abs()).fold(0.0, f64::max));
        match map.get(&(j, i)) {
            Some(g) => {
                for c in 0..3 {
                    worst = worst.max((f[c] + g[c]).abs());
                }
            }
            None => missing += 1,
        }
    }
    vec![
        Check::new(
            name,
            if fmax > 0.0 { worst / fmax } else { f64::NAN },
            0.0,
            0.0,
            Criterion::Absolute,
            "",
            format!(
                "{} contacts; pair evaluated with the lower index as body a",
                pf.len() / 2
            ),
        ),
        Check::new(
            "Newton's third law: pairs seen from one side only",
            missing as f64,
            0.0,
            0.0,
            Criterion::Absolute,
            "",
            "full list: every contact appears in both rows",
        ),
    ]
}

/// The Verlet list equals an O(N²) brute force right after a build, on random
/// packings; after 2000 steps of motion every pair closer than 2R is still listed.
pub fn neighbour_checks() -> Vec<Check> {
    let mut out = Vec::new();
    for (n, seed) in [(500usize, 1u64), (2214, 2), (5643, 3)] {
        let name = format!("neighbour list = brute force (N = {n}, random packing)");
        let cfg = SimConfig {
            n_particles: n,
            seed,
            threads: 1,
            ..SimConfig::default()
        };
        let mut w = match cfg.validate().and_then(World::new) {
            Ok(w) => w,
            Err(e) => {
                out.push(Check::failed(name, e.to_string()));
                continue;
            }
        };
        let mismatches = |w: &World| -> (usize, usize) {
            let mut listed = Vec::new();
            let mut asym = 0;
            for i in 0..w.len() {
                for &j in w.neighbours(i) {
                    if (j as usize) > i {
                        listed.push((i as u32, j));
                    }
                    if !w.neighbours(j as usize).contains(&(i as u32)) {
                        asym += 1;
                    }
                }
            }
            listed.sort_unstable();
            // Every pair closer than 2R + s_i + s_j, with the beads' own skins.
            let skins = w.neighbour_skins();
            let contact = 2.0 * w.radius()[0];
            let brute = brute_force_pairs_with_skins(w.x(), w.y(), w.z(), contact, &skins);
            let diff = listed
                .iter()
                .filter(|p| brute.binary_search(p).is_err())
                .count()
                + brute
                    .iter()
                    .filter(|p| listed.binary_search(p).is_err())
                    .count();
            (diff, asym)
        };
        let (diff, asym) = mismatches(&w);
        out.push(Check::new(
            name,
            (diff + asym) as f64,
            0.0,
            0.0,
            Criterion::Absolute,
            "pairs",
            "pairs in one set and not the other, plus asymmetric entries",
        ));
        if n == 2214 {
            let name = "neighbour list after 2000 steps holds every pair closer than 2R";
            if let Err(e) = w.advance(2000) {
                out.push(Check::failed(name, e.to_string()));
                continue;
            }
            let d = 2.0 * w.radius()[0];
            let close = brute_force_pairs(w.x(), w.y(), w.z(), d);

            let missing = close
                .iter()
                .filter(|&&(i, j)| !w.neighbours(i as usize).contains(&j))
                .count();
            out.push(Check::new(
                name,
                missing as f64,
                0.0,
                0.0,
                Criterion::Absolute,
                "pairs",
                format!(
                    "{} touching pairs, {} list builds",
                    close.len(),
                    w.rebuild_count()
                ),
            ));
            w.rebuild_neighbours();
            let (diff, asym) = mismatches(&w);
            out.push(Check::new(
                "neighbour list = brute force after 2000 steps and a rebuild (N = 2214)",
                (diff + asym) as f64,
                0.0,
                0.0,
                Criterion::Absolute,
                "pairs",
                "pairs in one set and not the other, plus asymmetric entries",
            ));
        }
    }
    out
}

/// The pistons follow x1(t) = Lx/2 + A sin(2πFt), x2(t) = −Lx/2 + A sin(2πFt + θ)
/// exactly, at every step of two periods (θ = π/3), and their velocity is the
/// derivative (checked by a central difference).
pub fn piston_checks() -> Vec<Check> {
    let name = "pistons follow x(t): max |x_engine − x_theory| over 2 periods";
    // One bead at rest in the middle: the pistons move, nothing touches them.
    let cfg = SimConfig {
        n_particles: 1,
        phase_shift: std::f64::consts::PI / 3.0,
        threads: 1,
        ..SimConfig::default()
    };
    let setup = match cfg.validate() {
        Ok(s) => s,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    let dt = setup.dt();
    let steps = 2 * setup.steps_per_period();
    let mut w = match World::from_state(setup, &[[0.0; 3]], &[[0.0; 3]], &[[0.0; 3]]) {
        Ok(w) => w,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    // The deliberate independent copy of the piston law (the one home is
    // `granclust_cell::piston`): the check must not ask the code it checks.
    let om = 2.0 * std::f64::consts::PI * cfg.frequency;
    let (a, th, lx) = (cfg.amplitude, cfg.phase_shift, cfg.cell.lx);
    let mut worst = 0.0f64;
    let mut worst_v = 0.0f64;
    for _ in 0..steps {
        if let Err(e) = w.step() {
            return vec![Check::failed(name, e.to_string())];
        }
        let t = w.step_count() as f64 * dt;
        let (xl, xr) = w.pistons();
        let walls = w.walls();
        let x1 = 0.5 * lx + a * (om * t).sin();
        let x2 = -0.5 * lx + a * (om * t + th).sin();
        worst = worst
            .max((xr - x1).abs())
            .max((xl - x2).abs())
            .max((walls[0] - x2).abs())
            .max((walls[1] - x1).abs());
        let h = 1e-7;
        let (vl, vr) = w.piston_velocities();
        let fd1 = a * ((om * (t + h)).sin() - (om * (t - h)).sin()) / (2.0 * h);
        let fd2 = a * ((om * (t + h) + th).sin() - (om * (t - h) + th).sin()) / (2.0 * h);
        worst_v = worst_v.max((vr - fd1).abs()).max((vl - fd2).abs());
    }
    vec![
        Check::new(
            name,
            worst,
            0.0,
            1e-15,
            Criterion::Absolute,
            "m",
            "closed form, evaluated at t = step · δt (never accumulated)",
        ),
        Check::new(
            "piston velocity = d x(t)/dt: max deviation from a central difference",
            worst_v,
            0.0,
            1e-6 * a * om,
            Criterion::Absolute,
            "m/s",
            "tolerance 1e-6 of the peak speed 2πFA (difference step 1e-7 s)",
        ),
    ]
}
