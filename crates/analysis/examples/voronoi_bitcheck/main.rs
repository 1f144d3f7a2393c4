//! Bit-identity harness and fixed workload for the cell clipper (`src/clipped_cell.rs`).
//!
//! `cargo run --release --example voronoi_bitcheck -- check FILE...` compares
//! `voronoi_volumes` with the frozen copy of the clipper before its speed-ups (`old.rs`), bead
//! by bead on the `f64` bits, on 1 and 2 rayon threads, for each FILE and for hard-sphere frames
//! (5 seeds at N = 5643, 5 at N = 1834, the study's range of packing fractions) and cubic
//! lattices (ties in the candidate sort). Volumes of old
//! and new code are mixed in the dataset, so any difference in the last bit is a failure.
//!
//! `work REPS FILE...` only tessellates each FILE REPS times on one thread with the library: the
//! fixed workload that callgrind counts (`valgrind --tool=callgrind`), before and after a change.
//!
//! `fromdump DUMP PREFIX` writes each frame of a LAMMPS dump (`granclust simulate --dump`) as
//! `PREFIX<k>.txt`, the FILE format here: an optional first line `walls x_lo x_hi y_lo y_hi
//! z_lo z_hi` (m), then one bead a line, its first three columns x y z (m). Without the walls
//! line the walls are those of the cell at rest, 40 × 30 × 30 mm, widened along x to the beads'
//! range plus a radius where a bead lies outside.

#[path = "../hard_spheres.rs"]
mod hard_spheres;
mod old;

use std::io::Write;

use granclust_analysis::{Frame, Walls, voronoi_volumes};

const RADIUS: f64 = 5e-4;

struct Owned {
    name: String,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    walls: Walls,
}

impl Owned {
    fn frame(&self) -> Frame<'_> {
        Frame {
            time: 0.0,
            x: &self.x,
            y: &self.y,
            z: &self.z,
            radius: &self.r,
            walls: self.walls,
        }
    }
}

fn read(path: &str) -> Owned {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
    let mut walls = None;
    for line in text.lines() {
        let mut words = line.split_whitespace().peekable();
        if words.peek() == Some(&"walls") {
            let v: Vec<f64> = words.skip(1).map(|s| s.parse().unwrap()).collect();
            walls = Some(Walls {
                x_lo: v[0],
                x_hi: v[1],
                y_lo: v[2],
                y_hi: v[3],
                z_lo: v[4],
                z_hi: v[5],
            });
            continue;
        }
        let v: Vec<f64> = words.take(3).map(|s| s.parse().unwrap()).collect();
        x.push(v[0]);
        y.push(v[1]);
        z.push(v[2]);
    }
    let walls = walls.unwrap_or_else(|| {
        let mut w = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
        let (lo, hi) = x
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        if lo < w.x_lo || hi > w.x_hi {
            w.x_lo = w.x_lo.min(lo - RADIUS);
            w.x_hi = w.x_hi.max(hi + RADIUS);
        }
        w
    });
    let r = vec![RADIUS; x.len()];
    Owned {
        name: path.into(),
        x,
        y,
        z,
        r,
        walls,
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn check(files: &[String]) {
    let mut frames: Vec<Owned> = files.iter().map(|f| read(f)).collect();
    for (n, seeds) in [(5643, 1000..1005), (1834, 2000..2005)] {
        let walls = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
        for seed in seeds {
            let b = hard_spheres::insert(n, walls, 2.0 * RADIUS, seed);
            frames.push(Owned {
                name: format!("hard spheres N = {n} seed {seed}"),
                x: b.x,
                y: b.y,
                z: b.z,
                r: b.r,
                walls,
            });
        }
    }
    // Cubic lattices: squared distances tie everywhere, so the clip order there is that of the
    // ties in the candidate sort.
    for (spacing, n) in [(2e-3, [20, 15, 15]), (3e-3, [13, 10, 10])] {
        let walls = Walls::piston_law(0.0, granclust_cell::CELL_M, 0.0, 15.0, 0.0);
        let mut o = Owned {
            name: format!("cubic lattice {} mm", spacing * 1e3),
            x: vec![],
            y: vec![],
            z: vec![],
            r: vec![],
            walls,
        };
        for i in 0..n[0] {
            for j in 0..n[1] {
                for k in 0..n[2] {
                    o.x.push(-0.5 * (n[0] - 1) as f64 * spacing + i as f64 * spacing);
                    o.y.push(-0.5 * (n[1] - 1) as f64 * spacing + j as f64 * spacing);
                    o.z.push(-0.5 * (n[2] - 1) as f64 * spacing + k as f64 * spacing);
                    o.r.push(RADIUS);
                }
            }
        }
        frames.push(o);
    }
    let (mut beads, mut bad) = (0, 0);
    for o in &frames {
        let f = o.frame();
        f.validate().unwrap();
        let reference = pool(1).install(|| old::clipped_volumes(&f));
        for threads in [1, 2] {
            for (what, v) in [
                ("old", pool(threads).install(|| old::clipped_volumes(&f))),
                (
                    "new",
                    pool(threads).install(|| voronoi_volumes(&f).unwrap()),
                ),
            ] {
                let differ = reference
                    .iter()
                    .zip(&v)
                    .filter(|(a, b)| a.to_bits() != b.to_bits())
                    .count();
                if what == "new" {
                    beads += v.len();
                    bad += differ;
                }
                println!(
                    "{}: {what} on {threads} thread(s): {differ} of {} volumes differ",
                    o.name,
                    v.len()
                );
                assert_eq!(v.len(), reference.len());
            }
        }
    }
    println!(
        "{} frames, {beads} volumes compared (1 and 2 threads): {bad} differ",
        frames.len()
    );
    assert_eq!(bad, 0);
}

fn work(reps: usize, files: &[String]) {
    let frames: Vec<Owned> = files.iter().map(|f| read(f)).collect();
    let mut sum = 0.0;
    pool(1).install(|| {
        for o in &frames {
            for _ in 0..reps {
                sum += voronoi_volumes(&o.frame()).unwrap().iter().sum::<f64>();
            }
        }
    });
    println!("{sum:e}");
}

fn from_dump(dump: &str, prefix: &str) {
    let mut k = 0;
    for d in granclust_analysis::dump::open(dump).unwrap() {
        let d = d.unwrap();
        let b = d.box_bounds;
        let mut f =
            std::io::BufWriter::new(std::fs::File::create(format!("{prefix}{k}.txt")).unwrap());
        writeln!(
            f,
            "walls {} {} {} {} {} {}",
            b[0][0], b[0][1], b[1][0], b[1][1], b[2][0], b[2][1]
        )
        .unwrap();
        for i in 0..d.len() {
            writeln!(f, "{} {} {}", d.x[i], d.y[i], d.z[i]).unwrap();
        }
        k += 1;
    }
    println!("{k} frames");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("check") => check(&args[2..]),
        Some("work") => work(args[2].parse().unwrap(), &args[3..]),
        Some("fromdump") => from_dump(&args[2], &args[3]),
        _ => eprintln!(
            "usage: voronoi_bitcheck check FILE... | work REPS FILE... | fromdump DUMP PREFIX"
        ),
    }
}
