//! Whole-gas checks: energy conservation (e = 1, μ = 0, closed box), determinism
//! (same seed twice, and across thread counts), and a ten-period run of the densest
//! cell at the strongest drive staying inside the cell.

use super::{Check, Criterion};
use crate::config::{Material, PistonMotion, SimConfig};
use crate::world::World;

/// The largest overlap, as a fraction of d, that the ten-period gas may reach at its frames:
/// the check's own bound, well below any run's instability limit.
const GAS_OVERLAP_BOUND: f64 = 0.10;

/// Steps of the energy check (the validation protocol: 10⁵).
pub const ENERGY_STEPS: u64 = 100_000;
/// Relative tolerance on the energy (the validation protocol: 1e-4).
pub const ENERGY_TOLERANCE: f64 = 1e-4;
/// Beads in the energy check.
pub const ENERGY_PARTICLES: usize = 1000;
/// Initial velocity components of the energy check are uniform in ± this (m/s).
pub const ENERGY_SPEED: f64 = 0.3;

/// e = 1, μ = 0: a gas of 1000 beads in the closed box (pistons fixed) conserves
/// KE + Hertz elastic energy to 1e-4 over 10⁵ steps at the production δt.
pub fn energy_checks() -> Vec<Check> {
    let name = format!(
        "energy drift, e = 1, μ = 0, N = {ENERGY_PARTICLES}, {ENERGY_STEPS} steps: |E(end) − E(0)| / E(0)"
    );
    let cfg = SimConfig {
        n_particles: ENERGY_PARTICLES,
        piston_motion: PistonMotion::Fixed,
        initial_speed: ENERGY_SPEED,
        material: Material {
            restitution: 1.0,
            friction: 0.0,
            ..Material::default()
        },
        seed: 11,
        ..SimConfig::default()
    };
    let mut w = match cfg.validate().and_then(World::new) {
        Ok(w) => w,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    let energy = |w: &World| w.kinetic_energy() + w.elastic_energy();
    let e0 = energy(&w);
    let mut worst = 0.0f64;
    let chunk = 1000;
    let mut contacts = 0usize;
    for _ in 0..ENERGY_STEPS / chunk {
        if let Err(e) = w.advance(chunk) {
            return vec![Check::failed(name, e.to_string())];
        }
        worst = worst.max((energy(&w) - e0).abs() / e0);
        contacts += w.contact_count();
    }
    let e1 = energy(&w);
    vec![
        Check::new(
            name,
            (e1 - e0).abs() / e0,
            0.0,
            ENERGY_TOLERANCE,
            Criterion::Absolute,
            "",
            format!(
                "E = KE (translation + rotation) + Σ (2/5) kn δ^(5/2); {} contacts seen at the 100 samples",
                contacts
            ),
        ),
        Check::new(
            "energy: largest |E(t) − E(0)| / E(0) over the run (sampled every 1000 steps)",
            worst,
            0.0,
            ENERGY_TOLERANCE,
            Criterion::Absolute,
            "",
            "velocity Verlet: bounded error, no drift",
        ),
    ]
}

/// Hash-free comparison: number of differing f64 (bit patterns) between two states.
fn differing(a: &World, b: &World) -> usize {
    let mut n = 0;
    let pairs = [
        (a.x(), b.x()),
        (a.y(), b.y()),
        (a.z(), b.z()),
        (a.vx(), b.vx()),
        (a.vy(), b.vy()),
        (a.vz(), b.vz()),
    ];
    for (p, q) in pairs {
        n += p
            .iter()
            .zip(q)
            .filter(|(u, v)| u.to_bits() != v.to_bits())
            .count();
        n += p.len().abs_diff(q.len());
    }
    n
}

/// The same seed twice gives bit-identical states, with 2 threads and with 1.
pub fn determinism_checks() -> Vec<Check> {
    let name = "same seed twice (N = 1000, 3000 steps, A = 5 mm, θ = π): differing values";
    let run = |threads: usize| -> Result<World, String> {
        let cfg = SimConfig {
            n_particles: 1000,
            threads,
            seed: 99,
            ..SimConfig::default()
        };
        let mut w = cfg
            .validate()
            .and_then(World::new)
            .map_err(|e| e.to_string())?;
        w.advance(3000).map_err(|e| e.to_string())?;
        Ok(w)
    };
    let (a, b, c) = match (run(2), run(2), run(1)) {
        (Ok(a), Ok(b), Ok(c)) => (a, b, c),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => return vec![Check::failed(name, e)],
    };
    vec![
        Check::new(
            name,
            differing(&a, &b) as f64,
            0.0,
            0.0,
            Criterion::Absolute,
            "",
            "bit for bit, 2 threads both times",
        ),
        Check::new(
            "1 thread vs 2 threads, same seed: differing values",
            differing(&a, &c) as f64,
            0.0,
            0.0,
            Criterion::Absolute,
            "",
            "bit for bit: each bead sums its own forces in a fixed order",
        ),
    ]
}

/// Periods of the long run (the validation protocol: 10).
pub const TEN_PERIODS: u64 = 10;

/// N = 5643, A = 5 mm, θ = π for ten periods: no instability, every bead inside the
/// cell at every frame.
pub fn ten_period_checks() -> Vec<Check> {
    let name = "10 periods, N = 5643, A = 5 mm, θ = π: beads outside the cell (all frames)";
    let cfg = SimConfig::vipgran(5643, 0.005, std::f64::consts::PI);
    let setup = match cfg.validate() {
        Ok(s) => s,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    let spf = setup.steps_per_frame();
    let frames = TEN_PERIODS * cfg.frames_per_period as u64;
    let mut w = match World::new(setup) {
        Ok(w) => w,
        Err(e) => return vec![Check::failed(name, e.to_string())],
    };
    let mut outside = 0usize;
    let mut max_overlap = 0.0f64;
    for _ in 0..frames {
        if let Err(e) = w.advance(spf) {
            return vec![Check::failed(name, e.to_string())];
        }
        let walls = w.walls();
        for i in 0..w.len() {
            let p = [w.x()[i], w.y()[i], w.z()[i]];
            if (0..3).any(|a| !(p[a] >= walls[2 * a] && p[a] <= walls[2 * a + 1])) {
                outside += 1;
            }
        }
        max_overlap = max_overlap.max(w.max_overlap());
    }
    let d = cfg.material.diameter;
    vec![
        Check::new(
            name,
            outside as f64,
            0.0,
            0.0,
            Criterion::Absolute,
            "beads",
            format!(
                "{} steps, {} list builds",
                w.step_count(),
                w.rebuild_count()
            ),
        ),
        Check::new(
            "10 periods: largest overlap at the frames / d",
            max_overlap / d,
            GAS_OVERLAP_BOUND,
            0.0,
            Criterion::Below,
            "",
            "a gas at this speed stays below 10 % of d",
        ),
    ]
}
