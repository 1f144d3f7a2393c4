//! Rebuild policies of the Verlet list, replayed on one trajectory: each policy gives
//! every bead a skin s_i at a build (a pair enters the list when its distance is below
//! 2R + s_i + s_j) and rebuilds when some bead has moved more than its own s_i. The
//! trajectory is the engine's own (one step per `advance`), from a saved state; for each
//! policy it prints the mean steps between builds and the mean list pairs per bead.
//!
//! ```text
//! cargo run --release -p granclust-dem --example rebuild_policy -- STATE STEPS
//! ```

use granclust_dem::{SimConfig, World, read_state};

const D: f64 = 1.0e-3;

#[derive(Clone, Copy)]
enum Rule {
    /// s_i = s for every bead.
    Uniform(f64),
    /// s_i = clamp(|v_i|·steps·δt, lo, hi).
    Speed { steps: f64, lo: f64, hi: f64 },
    /// s_i = hi within `band` of a piston's sweep, lo elsewhere.
    Piston { lo: f64, hi: f64 },
}

struct Policy {
    name: String,
    rule: Rule,
    x_ref: Vec<[f64; 3]>,
    s: Vec<f64>,
    builds: u64,
    pairs: u64,
    fast: u64,
    last: u64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let s = read_state(&std::fs::read_to_string(&args[0])?)?;
    let steps: u64 = args[1].parse()?;
    let mut cfg = SimConfig::vipgran(s.pos.len(), 0.005, std::f64::consts::PI);
    cfg.threads = 1;
    let setup = cfg.validate()?;
    let dt = setup.dt();
    let mut w = World::from_state(setup, &s.pos, &s.vel, &s.spin)?;
    w.advance(200)?;
    let n = w.len();
    let r = D / 2.0;
    let mut rules: Vec<(String, Rule)> = vec![
        ("uniform 0.4".into(), Rule::Uniform(0.2 * D)),
        ("uniform 0.6".into(), Rule::Uniform(0.3 * D)),
        (
            "piston 0.2/0.5".into(),
            Rule::Piston {
                lo: 0.2 * D,
                hi: 0.5 * D,
            },
        ),
    ];
    for steps in [100.0, 200.0, 300.0, 500.0] {
        for lo in [0.1, 0.15, 0.2] {
            for hi in [0.4, 0.6, 1.0] {
                rules.push((
                    format!("speed {steps} [{lo},{hi}]"),
                    Rule::Speed {
                        steps,
                        lo: lo * D,
                        hi: hi * D,
                    },
                ));
            }
        }
    }
    let mut pol: Vec<Policy> = rules
        .iter()
        .map(|(name, rule)| Policy {
            name: name.clone(),
            rule: *rule,
            x_ref: vec![[0.0; 3]; n],
            s: vec![0.0; n],
            builds: 0,
            pairs: 0,
            fast: 0,
            last: 0,
        })
        .collect();
    let mut intervals: Vec<Vec<u64>> = vec![Vec::new(); pol.len()];
    for step in 0..=steps {
        if step > 0 {
            w.advance(1)?;
        }
        let (x, y, z) = (w.x(), w.y(), w.z());
        let (vx, vy, vz) = (w.vx(), w.vy(), w.vz());
        let (lo, hi) = w.pistons();
        for (pi, p) in pol.iter_mut().enumerate() {
            let need = step == 0
                || (0..n).any(|i| {
                    let d2 = (x[i] - p.x_ref[i][0]).powi(2)
                        + (y[i] - p.x_ref[i][1]).powi(2)
                        + (z[i] - p.x_ref[i][2]).powi(2);
                    d2 > p.s[i] * p.s[i]
                });
            if !need {
                continue;
            }
            if step > 0 {
                intervals[pi].push(step - p.last);
            }
            p.last = step;
            p.builds += 1;
            for i in 0..n {
                p.x_ref[i] = [x[i], y[i], z[i]];
                let v = (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]).sqrt();
                p.s[i] = match p.rule {
                    Rule::Uniform(s) => s,
                    Rule::Speed { steps, lo, hi } => (v * steps * dt).clamp(lo, hi),
                    Rule::Piston { lo: l, hi: h } => {
                        // The piston sweeps 2A about its mean; near = within 3 d of it.
                        if x[i] - lo < 0.010 + 3.0 * D || hi - x[i] < 0.010 + 3.0 * D {
                            h
                        } else {
                            l
                        }
                    }
                };
            }
            // Pairs within 2R + s_i + s_j (brute force over a sorted x).
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
            let smax = p.s.iter().cloned().fold(0.0, f64::max);
            let mut count = 0u64;
            for (k, &a) in order.iter().enumerate() {
                for &b in &order[k + 1..] {
                    if x[b] - x[a] > 2.0 * r + 2.0 * smax {
                        break;
                    }
                    let c = 2.0 * r + p.s[a] + p.s[b];
                    let d2 = (x[b] - x[a]).powi(2) + (y[b] - y[a]).powi(2) + (z[b] - z[a]).powi(2);
                    count += u64::from(d2 < c * c);
                }
            }
            p.pairs += count;
            p.fast += p.s.iter().filter(|&&s| s > 0.2 * D * (1.0 + 1e-9)).count() as u64;
        }
    }
    let v: Vec<f64> = (0..n)
        .map(|i| (w.vx()[i].powi(2) + w.vy()[i].powi(2) + w.vz()[i].powi(2)).sqrt())
        .collect();
    let mut vs = v.clone();
    vs.sort_by(f64::total_cmp);
    println!(
        "speeds (m/s): median {:.3}, 90 % {:.3}, 99 % {:.3}, max {:.3}; δt {dt:.3e}",
        vs[n / 2],
        vs[n * 9 / 10],
        vs[n * 99 / 100],
        vs[n - 1]
    );
    for (p, iv) in pol.iter().zip(&intervals) {
        println!(
            "{:<24} {:>5} builds, {:>7.1} steps between, {:.2} pairs per bead, {:.2} % fast",
            p.name,
            p.builds,
            steps as f64 / (p.builds - 1).max(1) as f64,
            p.pairs as f64 / p.builds as f64 / n as f64,
            100.0 * p.fast as f64 / p.builds as f64 / n as f64,
        );
        let _ = iv;
    }
    Ok(())
}
