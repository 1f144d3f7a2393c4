//! Prints the learning curve against an oracle dataset (development aid; the CLI's
//! `granclust explore --oracle` is the user's way).
use granclust_explore::Criterion;
use granclust_explore::oracle::{CurveOptions, Oracle, learning_curve};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or("data/vipgran-693.csv", String::as_str);
    let crit = args.get(2).map_or("ks", String::as_str);
    let budget: usize = args.get(3).map_or(100, |s| s.parse().unwrap());
    let initial: usize = args.get(4).map_or(20, |s| s.parse().unwrap());
    let seeds: u64 = args.get(5).map_or(3, |s| s.parse().unwrap());
    let seed0: u64 = args.get(6).map_or(0, |s| s.parse().unwrap());
    let oracle = Oracle::from_csv(std::path::Path::new(path)).unwrap();
    let criteria: Vec<Criterion> = crit
        .split(',')
        .map(|c| Criterion::parse(c).unwrap())
        .collect();
    let t = std::time::Instant::now();
    let curve = learning_curve(
        &oracle,
        &CurveOptions {
            criteria: criteria.clone(),
            budget,
            batch: 10,
            initial,
            seeds: (seed0..seed0 + seeds).collect(),
            restarts: 1,
            uncertainty: granclust_explore::acquire::Uncertainty::parse(
                &std::env::var("XUNC").unwrap_or("latent".into()),
            )
            .unwrap(),
        },
    )
    .unwrap();
    println!("noise {:?}", curve.noise_sd);
    for r in &curve.rows {
        for c in &criteria {
            let n = c.name();
            println!(
                "{:>4} {:>6} explore {:.4}±{:.4} random {:.4}±{:.4} subgrid({}) {:.4} unc {:.3}",
                r.runs,
                n,
                r.explore[n].mean,
                r.explore[n].sd,
                r.random[n].mean,
                r.random[n].sd,
                r.subgrid_runs,
                r.subgrid[n].mean,
                r.uncertain_share.mean
            );
        }
    }
    println!("{:.1} s", t.elapsed().as_secs_f64());
    if std::env::var("WRONG").is_ok() {
        let o = CurveOptions {
            criteria,
            budget,
            batch: 10,
            initial,
            seeds: vec![seed0],
            restarts: 1,
            uncertainty: granclust_explore::acquire::Uncertainty::parse(
                &std::env::var("XUNC").unwrap_or("latent".into()),
            )
            .unwrap(),
        };
        wrong_points(&oracle, &o, seed0);
    }
}

/// Lists the test points the last round of one seed's exploration gets wrong.
#[allow(dead_code)]
pub fn wrong_points(oracle: &Oracle, options: &CurveOptions, seed: u64) {
    let ex = granclust_explore::oracle::explore_once(oracle, options, seed).unwrap();
    let unit = oracle.unit_points();
    let mut run = vec![false; unit.len()];
    ex.runs.iter().for_each(|&i| run[i] = true);
    let all: Vec<usize> = (0..unit.len()).collect();
    for s in &ex.surrogates {
        let c = s.criterion;
        let y: Vec<f64> = all
            .iter()
            .map(|&i| c.transform(oracle.value(c, i)))
            .collect();
        let full = granclust_explore::Gp::condition(&unit, &y, s.gp.hyper.clone()).unwrap();
        let posts = full.predict(&unit);
        let dis = all
            .iter()
            .filter(|&&i| c.is_cluster(posts[i].mean) != c.is_cluster(y[i]))
            .count();
        println!(
            "{c:?}: the GP conditioned on all {} points disagrees with {dis} labels",
            unit.len()
        );
    }
    for s in &ex.surrogates {
        let c = s.criterion;
        println!(
            "{:?} ls {:?} noise {:.4} signal {:.4}",
            c,
            s.gp.length_scales(),
            s.gp.noise_sd(),
            s.gp.signal_sd()
        );
        let posts = s.predict(&unit);
        for i in 0..unit.len() {
            let truth = c.is_cluster(c.transform(oracle.value(c, i)));
            if !run[i] && c.is_cluster(posts[i].mean) != truth {
                println!(
                    "  wrong {:?} value {:.4} mu {:.3} sd {:.3} p {:.3}",
                    oracle.points[i],
                    oracle.value(c, i),
                    posts[i].mean,
                    posts[i].sd,
                    granclust_explore::acquire::p_wrong(posts[i], c.threshold())
                );
            }
        }
    }
}
