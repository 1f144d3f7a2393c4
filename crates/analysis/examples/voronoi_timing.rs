//! Voronoi speed at N = 5643 against voro++ on the same frame (`cargo run --release --example
//! voronoi_timing -- OUT_DIR`): writes `OUT_DIR/frame_<i>.txt` (id x y z in mm, the voro++ input),
//! times `voronoi_volumes` on 1 and 2 rayon threads (median of the repetitions), and the profiles
//! and caging parts of `add_frame`. Time voro++ on the same files with
//! `voro++ -c "%i %v" -20 20 -15 15 -15 15 OUT_DIR/frame_<i>.txt`; compare the volumes with
//! `OUT_DIR/frame_<i>.granclust` (id volume in mm³).

#[path = "hard_spheres.rs"]
mod hard_spheres;

use std::io::Write;
use std::time::Instant;

use granclust_analysis::{
    CriteriaAccumulator, CriteriaConfig, Walls, caged_fraction, caged_fraction_prefiltered,
    voronoi_volumes, voronoi_volumes_meshless,
};

/// Frames timed (different seeds).
const FRAMES: usize = 5;
/// Repetitions per frame and thread count.
const REPS: usize = 5;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The wall times (s) of `reps` runs of `work` on a pool of `threads` threads.
fn times_on(threads: usize, reps: usize, work: impl Fn() + Sync) -> Vec<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        (0..reps)
            .map(|_| {
                let t0 = Instant::now();
                work();
                t0.elapsed().as_secs_f64()
            })
            .collect()
    })
}

/// The points of a voro++ input file (id x y z in mm) in metres, with 0.5 mm radii.
fn read_points(path: &str) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
    for line in text.lines() {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        x.push(v[1] * 1e-3);
        y.push(v[2] * 1e-3);
        z.push(v[3] * 1e-3);
    }
    let r = vec![5e-4; x.len()];
    (x, y, z, r)
}

/// A frame of those points in the cell at rest (the box of `voro++ -20 20 -15 15 -15 15`).
fn frame<'a>(
    x: &'a [f64],
    y: &'a [f64],
    z: &'a [f64],
    r: &'a [f64],
) -> granclust_analysis::Frame<'a> {
    let walls = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
    granclust_analysis::Frame {
        time: 0.0,
        x,
        y,
        z,
        radius: r,
        walls,
    }
}

/// `--frame FILE.txt`: times one frame read from a voro++ input file (id x y z in mm), 3 times on
/// 1 and on 2 threads, for interleaving with voro++ runs on the same file.
fn time_file(path: &str) {
    let (x, y, z, r) = read_points(path);
    let f = frame(&x, &y, &z, &r);
    let a = voronoi_volumes(&f).unwrap();
    let b = voronoi_volumes_meshless(&f).unwrap();
    let worst = a
        .iter()
        .zip(&b)
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0, f64::max);
    for threads in [1, 2] {
        let meshless = times_on(threads, 3, || {
            std::hint::black_box(voronoi_volumes_meshless(&f).unwrap());
        });
        println!("meshless threads {threads} {}", median(meshless));
        let clipped = times_on(threads, 3, || {
            std::hint::black_box(voronoi_volumes(&f).unwrap());
        });
        println!("clipped threads {threads} {}", median(clipped));
    }
    println!("worst relative difference clipped vs meshless {worst:e}");
}

/// `--caging FILE.txt`: the caging criterion of one frame read from a voro++ input file (id x
/// y z in mm, walls at rest, the box of `voro++ -20 20 -15 15 -15 15`): the pre-filtered pass
/// of the runs (`caged_fraction_prefiltered`) and every cell (`voronoi_volumes`, then the
/// count), the fastest of 7 on 1 and on 2 threads, for interleaving with voro++ on the file.
fn time_caging(path: &str) {
    let (x, y, z, r) = read_points(path);
    let f = frame(&x, &y, &z, &r);
    let every = caged_fraction(&f, &voronoi_volumes(&f).unwrap(), 0.285);
    let filtered = caged_fraction_prefiltered(&f, 0.285).unwrap();
    assert_eq!(every, filtered, "the pre-filter changed the caged fraction");
    let fastest = |t: Vec<f64>| 1e3 * t.into_iter().fold(f64::INFINITY, f64::min);
    for threads in [1, 2] {
        let filtered = times_on(threads, 7, || {
            std::hint::black_box(caged_fraction_prefiltered(&f, 0.285).unwrap());
        });
        println!(
            "caging prefiltered threads {threads} {:.1} ms",
            fastest(filtered)
        );
        let every = times_on(threads, 7, || {
            let v = voronoi_volumes(&f).unwrap();
            std::hint::black_box(caged_fraction(&f, &v, 0.285));
        });
        println!(
            "caging every cell threads {threads} {:.1} ms",
            fastest(every)
        );
    }
    let built = granclust_analysis::clipped_cell::clipped_volumes_cageable(&f, 0.285)
        .iter()
        .filter(|v| !v.is_nan())
        .count();
    println!(
        "caged fraction {every}; cells built by the pre-filtered pass {built} of {}",
        x.len()
    );
}

/// `--repeat meshless|clipped|caging THREADS FILE REPS`: only the tessellations (or, `caging`,
/// the pre-filtered caging criterion of the runs), for `perf stat`.
fn repeat(args: &[String]) {
    let (x, y, z, r) = read_points(&args[4]);
    let f = frame(&x, &y, &z, &r);
    let threads: usize = args[3].parse().unwrap();
    let reps: usize = args[5].parse().unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let t0 = Instant::now();
    pool.install(|| {
        for _ in 0..reps {
            if args[2] == "meshless" {
                std::hint::black_box(voronoi_volumes_meshless(&f).unwrap());
            } else if args[2] == "caging" {
                std::hint::black_box(caged_fraction_prefiltered(&f, 0.285).unwrap());
            } else {
                std::hint::black_box(voronoi_volumes(&f).unwrap());
            }
        }
    });
    println!(
        "{} {} threads: {:.1} ms/frame wall",
        args[2],
        threads,
        1e3 * t0.elapsed().as_secs_f64() / reps as f64
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--repeat") {
        return repeat(&args);
    }
    if std::env::args().nth(1).as_deref() == Some("--caging") {
        return time_caging(&std::env::args().nth(2).unwrap());
    }
    if std::env::args().nth(1).as_deref() == Some("--frame") {
        return time_file(&std::env::args().nth(2).unwrap());
    }
    let out = std::env::args().nth(1).unwrap_or_else(|| "/tmp".into());
    let n: usize = std::env::args().nth(2).map_or(5643, |s| s.parse().unwrap());
    let walls = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
    let frames: Vec<_> = (0..FRAMES)
        .map(|s| hard_spheres::insert(n, walls, 1e-3, 1000 + s as u64))
        .collect();
    for (i, b) in frames.iter().enumerate() {
        let mut f =
            std::io::BufWriter::new(std::fs::File::create(format!("{out}/frame_{i}.txt")).unwrap());
        for j in 0..n {
            writeln!(
                f,
                "{} {:.17e} {:.17e} {:.17e}",
                j,
                b.x[j] * 1e3,
                b.y[j] * 1e3,
                b.z[j] * 1e3
            )
            .unwrap();
        }
        let v = voronoi_volumes(&b.frame(0.0, walls)).unwrap();
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(format!("{out}/frame_{i}.granclust")).unwrap(),
        );
        for (j, vol) in v.iter().enumerate() {
            writeln!(f, "{j} {:.17e}", vol * 1e9).unwrap();
        }
    }
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut times = vec![];
        pool.install(|| {
            for b in &frames {
                let f = b.frame(0.0, walls);
                for _ in 0..REPS {
                    let t0 = Instant::now();
                    std::hint::black_box(voronoi_volumes(&f).unwrap());
                    times.push(t0.elapsed().as_secs_f64());
                }
            }
        });
        println!(
            "voronoi_volumes (cell clipping) N = {n}, {threads} thread(s): median {:.1} ms/frame (min {:.1})",
            1e3 * median(times.clone()),
            1e3 * times.iter().cloned().fold(f64::MAX, f64::min)
        );
        for (name, every) in [
            ("add_frame with Voronoi", 1),
            ("add_frame profiles only", 2),
        ] {
            let mut acc = CriteriaAccumulator::new(CriteriaConfig {
                caging_every: every,
                ..Default::default()
            })
            .unwrap();
            let mut times = vec![];
            let mut t = 0.0;
            pool.install(|| {
                for b in &frames {
                    for _ in 0..REPS {
                        t += 1e-3;
                        let f = b.frame(t, walls);
                        let t0 = Instant::now();
                        acc.add_frame(1, 0, &f).unwrap();
                        times.push(t0.elapsed().as_secs_f64());
                    }
                }
            });
            println!("  {name}: median {:.3} ms/frame", 1e3 * median(times));
        }
    }
}
