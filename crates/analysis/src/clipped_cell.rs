//! Bounded Voronoi cell volumes by direct cell clipping (the method of voro++, Rycroft 2009):
//! each bead's cell starts as the box of the walls and is cut by the bisector planes of its
//! neighbours in order of grid shells, until no farther neighbour can cut it (a neighbour at
//! distance ρ cuts only if ρ < 2 R_max, R_max the farthest vertex of the cell from its bead).
//!
//! Cells are independent, so they are built in parallel (rayon) with bit-for-bit the same
//! result on any thread count. Coordinates are taken relative to the bead, so a vertex's
//! distance is its norm and round-off is relative to the cell size. The cell is convex and
//! contains its bead, so its volume is the sum over faces of the fan tetrahedra from the bead,
//! `|det(a, b, c)|/6`, without any orientation bookkeeping.
//!
//! The volumes are bit for bit those of the first version of this file (5c5077d), whose
//! volumes the dataset holds: the speed-ups since keep every operation that feeds a volume, in
//! the same order (`examples/voronoi_bitcheck` compares the two on every bead).

use rayon::prelude::*;

use crate::Frame;

/// Grid occupancy aimed at: mean beads per grid cell of the neighbour search (voro++ uses ~5).
const BEADS_PER_GRID_CELL: f64 = 3.0;

/// Vertex coordinates, one array per axis so that the plane test over all vertices, the bulk
/// of the clipping, runs in SIMD lanes (the same operations, in the same order, on each vertex).
/// The first `n` entries are the vertices; the arrays only grow, so that a clip writes its
/// output by index, without the capacity check of a push.
#[derive(Default)]
struct Verts {
    n: usize,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl Verts {
    /// Room for `len` vertices.
    fn reserve(&mut self, len: usize) {
        if self.x.len() < len {
            self.x.resize(len, 0.0);
            self.y.resize(len, 0.0);
            self.z.resize(len, 0.0);
        }
    }

    fn set(&mut self, i: usize, v: [f64; 3]) {
        self.x[i] = v[0];
        self.y[i] = v[1];
        self.z[i] = v[2];
    }

    fn get(&self, i: usize) -> [f64; 3] {
        [self.x[i], self.y[i], self.z[i]]
    }
}

/// A convex polyhedron: vertices (relative to the bead) and faces as cyclic vertex lists,
/// stored flat with double buffers reused from cell to cell. Face f is
/// `face_verts[face_start[f]..face_start[f + 1]]`; `face_verts` may be longer (as `Verts`).
#[derive(Default)]
struct Cell {
    verts: Verts,
    face_start: Vec<usize>,
    face_verts: Vec<u32>,
    // Scratch for clipping.
    dist: Vec<f64>,
    map: Vec<u32>,
    new_verts: Verts,
    new_start: Vec<usize>,
    new_face_verts: Vec<u32>,
    cut_edges: Vec<(u32, u32, u32)>,
    cap: Vec<(u32, u32)>,
    /// Neighbours of the current shell: (squared distance, relative position), in grid order.
    candidates: Vec<(f64, [f64; 3])>,
    /// Their sort keys: the high bits of the squared distance, then the index in `candidates`.
    keys: Vec<u64>,
}

/// Index marking a vertex that the clip removed.
const GONE: u32 = u32::MAX;

/// Low bits of a candidate's sort key that hold its index (the rest: the high bits of its
/// squared distance, ≥ 0, whose bit patterns order as the values do).
const KEY_INDEX: u64 = (1 << 16) - 1;

/// The cut's view of the old and new vertices, as slices (lengths kept in registers).
struct Rebuild<'a> {
    dist: &'a [f64],
    old: [&'a [f64]; 3],
    new: [&'a mut [f64]; 3],
    /// New vertices so far.
    n: usize,
    cut_edges: &'a mut Vec<(u32, u32, u32)>,
}

impl Rebuild<'_> {
    fn get(&self, i: usize) -> [f64; 3] {
        [self.old[0][i], self.old[1][i], self.old[2][i]]
    }

    fn push(&mut self, v: [f64; 3]) -> u32 {
        let [x, y, z] = &mut self.new;
        (x[self.n], y[self.n], z[self.n]) = (v[0], v[1], v[2]);
        self.n += 1;
        self.n as u32 - 1
    }

    /// Intersection vertex on edge (a inside, b outside), shared between the edge's two faces:
    /// made at the first of them, found in `cut_edges` at the other.
    #[inline]
    fn edge_point(&mut self, a: u32, b: u32) -> u32 {
        let key = (a.min(b), a.max(b));
        if let Some(&(_, _, idx)) = self.cut_edges.iter().find(|e| (e.0, e.1) == key) {
            return idx;
        }
        self.new_edge_point(a, b, key)
    }

    // Out of line: half the calls only find the vertex made by the edge's other face.
    #[inline(never)]
    fn new_edge_point(&mut self, a: u32, b: u32, key: (u32, u32)) -> u32 {
        let (da, db) = (self.dist[a as usize], self.dist[b as usize]);
        let t = da / (da - db);
        let (pa, pb) = (self.get(a as usize), self.get(b as usize));
        let p = [
            pa[0] + t * (pb[0] - pa[0]),
            pa[1] + t * (pb[1] - pa[1]),
            pa[2] + t * (pb[2] - pa[2]),
        ];
        let idx = self.push(p);
        self.cut_edges.push((key.0, key.1, idx));
        idx
    }
}

impl Cell {
    /// The box `[lo, hi]` relative to the bead.
    fn reset(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.verts.reserve(8);
        for i in 0..8 {
            let pick = |a: usize| if i >> a & 1 == 0 { lo[a] } else { hi[a] };
            self.verts.set(i, [pick(0), pick(1), pick(2)]);
        }
        self.verts.n = 8;
        // Vertex i has bit a set when at hi along axis a. Each face: a cycle of 4 corners.
        const FACES: [[u32; 4]; 6] = [
            [0, 2, 6, 4],
            [1, 5, 7, 3],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 1, 3, 2],
            [4, 6, 7, 5],
        ];
        self.face_start.clear();
        self.face_verts.clear();
        for f in FACES {
            self.face_start.push(self.face_verts.len());
            self.face_verts.extend_from_slice(&f);
        }
        self.face_start.push(self.face_verts.len());
    }

    /// Largest squared vertex distance from the bead.
    fn max_r2(&self) -> f64 {
        let v = &self.verts;
        v.x[..v.n]
            .iter()
            .zip(&v.y[..v.n])
            .zip(&v.z[..v.n])
            .map(|((x, y), z)| x * x + y * y + z * z)
            .fold(0.0, f64::max)
    }

    /// Keeps the part with `p·v ≤ |p|²/2`: the bisector plane of the bead (origin) and a
    /// neighbour at relative position `p`. A vertex exactly on the plane stays. Returns whether
    /// the plane cut the cell.
    #[inline]
    fn clip(&mut self, p: [f64; 3]) -> bool {
        let half = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        let v = &self.verts;
        let n = v.n;
        if self.dist.len() < n {
            self.dist.resize(n, 0.0);
        }
        let mut any_out = false;
        for (((d, x), y), z) in self.dist[..n]
            .iter_mut()
            .zip(&v.x[..n])
            .zip(&v.y[..n])
            .zip(&v.z[..n])
        {
            *d = x * p[0] + y * p[1] + z * p[2] - half;
            any_out |= *d > 0.0;
        }
        if !any_out {
            return false;
        }
        self.cut();
        true
    }

    /// The rebuild of `clip` once the plane cuts (`dist` set). The outputs are written by index
    /// into buffers sized for the worst case (a new vertex per face slot, at most two output
    /// slots per input slot and one per cap segment), and the fields are borrowed apart, so
    /// that the loops keep their lengths in registers.
    // Out of line: about two clips in three do not cut, and the plane test stays small.
    #[inline(never)]
    fn cut(&mut self) {
        let Cell {
            verts,
            face_start,
            face_verts,
            dist,
            map,
            new_verts,
            new_start,
            new_face_verts,
            cut_edges,
            cap,
            ..
        } = self;
        let (n, faces) = (verts.n, face_start.len() - 1);
        let slots = face_start[faces];
        new_verts.reserve(n + slots);
        if new_face_verts.len() < 3 * slots {
            new_face_verts.resize(3 * slots, 0);
        }
        cut_edges.clear();
        let mut r = Rebuild {
            dist,
            old: [&verts.x[..n], &verts.y[..n], &verts.z[..n]],
            new: [&mut new_verts.x, &mut new_verts.y, &mut new_verts.z].map(|v| &mut v[..]),
            n: 0,
            cut_edges,
        };
        map.clear();
        map.resize(n, GONE);
        let [x, y, z] = r.old;
        for (((m, &d), x), (y, z)) in map.iter_mut().zip(&dist[..n]).zip(x).zip(y.iter().zip(z)) {
            if d <= 0.0 {
                *m = r.push([*x, *y, *z]);
            }
        }
        let (map, fs, fv) = (&map[..], &face_start[..], &face_verts[..]);
        cap.clear();
        new_start.clear();
        let out = &mut new_face_verts[..];
        let mut len = 0;
        for w in fs.windows(2) {
            let face = &fv[w[0]..w[1]];
            let start = len;
            // Most faces lie wholly inside: renumbered without the transition bookkeeping.
            if face.iter().all(|&v| map[v as usize] != GONE) {
                for (o, &v) in out[len..len + face.len()].iter_mut().zip(face) {
                    *o = map[v as usize];
                }
                len += face.len();
                new_start.push(start);
                continue;
            }
            // Transitions in order around the face: each run of removed vertices goes from an
            // exit point to the next entry point (one run for a convex face; round-off on
            // vertices a hair from the plane may split it, and every run is kept).
            let (first_cap, mut first_is_entry, mut pending) = (cap.len(), None, GONE);
            let (mut a, mut a_map) = (face[0], map[face[0] as usize]);
            for k in 0..face.len() {
                let b = face[if k + 1 == face.len() { 0 } else { k + 1 }];
                let b_map = map[b as usize];
                let (a_in, b_in) = (a_map != GONE, b_map != GONE);
                if a_in {
                    out[len] = a_map;
                    len += 1;
                }
                if a_in && !b_in {
                    pending = r.edge_point(a, b);
                    out[len] = pending;
                    len += 1;
                    first_is_entry.get_or_insert(false);
                } else if !a_in && b_in {
                    let entry = r.edge_point(b, a);
                    out[len] = entry;
                    len += 1;
                    if pending == GONE {
                        first_is_entry.get_or_insert(true);
                        // Closed by the last exit of the face, after the loop.
                        cap.push((GONE, entry));
                    } else {
                        cap.push((pending, entry));
                        pending = GONE;
                    }
                }
                (a, a_map) = (b, b_map);
            }
            if first_is_entry == Some(true) && pending != GONE {
                cap[first_cap].0 = pending;
            }
            if len - start >= 3 {
                new_start.push(start);
            } else {
                len = start;
            }
        }
        // The new face: chain the cut segments into a cycle. Each new vertex ends two segments
        // (one per face of its cut edge); face orientations are not tracked, so the segments
        // are followed as undirected edges.
        if cap.len() >= 3 {
            let start = len;
            let (first, mut at) = cap[0];
            let mut used = 0;
            out[len] = first;
            len += 1;
            for _ in 1..cap.len() {
                if at == first {
                    break;
                }
                out[len] = at;
                len += 1;
                let next = cap
                    .iter()
                    .enumerate()
                    .find(|&(k, c)| k != used && (c.0 == at || c.1 == at));
                match next {
                    Some((k, c)) => {
                        used = k;
                        at = if c.0 == at { c.1 } else { c.0 };
                    }
                    None => break,
                }
            }
            new_start.push(start);
        }
        new_start.push(len);
        new_verts.n = r.n;
        std::mem::swap(verts, new_verts);
        std::mem::swap(face_start, new_start);
        std::mem::swap(face_verts, new_face_verts);
    }

    /// Volume: Σ over faces of the fan tetrahedra from the bead (origin), each |det|/6.
    fn volume(&self) -> f64 {
        let mut six_v = 0.0;
        for f in 0..self.face_start.len() - 1 {
            let (s, e) = (self.face_start[f], self.face_start[f + 1]);
            let a = self.verts.get(self.face_verts[s] as usize);
            for k in s + 1..e - 1 {
                let b = self.verts.get(self.face_verts[k] as usize);
                let c = self.verts.get(self.face_verts[k + 1] as usize);
                let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]);
                six_v += det.abs();
            }
        }
        six_v / 6.0
    }
}

/// Uniform grid of the bead centres over the box of the walls, for the shell search.
struct Grid {
    lo: [f64; 3],
    h: [f64; 3],
    n: [usize; 3],
    start: Vec<usize>,
    beads: Vec<u32>,
    /// Centres of `beads`, in the same order (the shell loop reads them in sequence).
    pos: Vec<[f64; 3]>,
}

impl Grid {
    fn new(frame: &Frame) -> Self {
        let w = frame.walls;
        let lo = [w.x_lo, w.y_lo, w.z_lo];
        let len = [w.x_hi - w.x_lo, w.y_hi - w.y_lo, w.z_hi - w.z_lo];
        let side = (len[0] * len[1] * len[2] * BEADS_PER_GRID_CELL / frame.len() as f64).cbrt();
        let n = len.map(|l| ((l / side).round() as usize).clamp(1, 1 << 10));
        let h = [
            len[0] / n[0] as f64,
            len[1] / n[1] as f64,
            len[2] / n[2] as f64,
        ];
        let mut g = Self {
            lo,
            h,
            n,
            start: vec![0; n[0] * n[1] * n[2] + 1],
            beads: vec![0; frame.len()],
            pos: vec![[0.0; 3]; frame.len()],
        };
        let cells: Vec<usize> = (0..frame.len())
            .map(|i| g.cell_of([frame.x[i], frame.y[i], frame.z[i]]))
            .collect();
        for &c in &cells {
            g.start[c + 1] += 1;
        }
        for c in 0..g.start.len() - 1 {
            g.start[c + 1] += g.start[c];
        }
        let mut fill = g.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            g.beads[fill[c]] = i as u32;
            g.pos[fill[c]] = [frame.x[i], frame.y[i], frame.z[i]];
            fill[c] += 1;
        }
        g
    }

    fn coord(&self, p: [f64; 3]) -> [usize; 3] {
        [0, 1, 2].map(|a| {
            (((p[a] - self.lo[a]) / self.h[a]).floor().max(0.0) as usize).min(self.n[a] - 1)
        })
    }

    /// The squared distance along axis `a` from point `g` to the slab of grid cells `k`,
    /// the slab widened by 1e-6 of a grid step (far beyond the round-off of a cell index).
    fn gap2(&self, g: [f64; 3], a: usize, k: usize) -> f64 {
        let slack = 1e-6 * self.h[a];
        let lo = self.lo[a] + k as f64 * self.h[a] - slack;
        let hi = self.lo[a] + (k + 1) as f64 * self.h[a] + slack;
        let gap = (lo - g[a]).max(g[a] - hi).max(0.0);
        gap * gap
    }

    fn cell_of(&self, p: [f64; 3]) -> usize {
        let c = self.coord(p);
        (c[0] * self.n[1] + c[1]) * self.n[2] + c[2]
    }
}

/// Voronoi cell volumes of the frame's beads, bounded by its walls (frame already validated).
pub(crate) fn clipped_volumes(frame: &Frame) -> Vec<f64> {
    let grid = Grid::new(frame);
    (0..frame.len())
        .into_par_iter()
        .map_init(Cell::default, |cell, i| cell_volume(frame, &grid, cell, i))
        .collect()
}

/// The Voronoi cell volumes of the beads that could be caged at `threshold`, NaN for the others:
/// the beads whose cell is shown to hold more than V_bead/threshold without building it
/// ([`surely_uncaged`]) have a local packing fraction of at most `threshold` and are not
/// caged, whatever their cell; they get no cell. The volumes computed are bit for bit those
/// of [`clipped_volumes`] (each cell is independent of the others).
pub fn clipped_volumes_cageable(frame: &Frame, threshold: f64) -> Vec<f64> {
    let grid = Grid::new(frame);
    (0..frame.len())
        .into_par_iter()
        .map_init(Cell::default, |cell, i| {
            if surely_uncaged(frame, &grid, i, threshold) {
                f64::NAN
            } else {
                cell_volume(frame, &grid, cell, i)
            }
        })
        .collect()
}

/// The radii R (in units of ρ*, (4/3)πρ*³ = V_bead/threshold) at which [`surely_uncaged`]
/// bounds the part of a cell inside the ball B(R): ρ* itself (the ball of the issue's
/// pre-filter: no neighbour within 2ρ*, no wall within ρ*) and 1.25 ρ* (≈ 0.95 d at 0.285,
/// where a bead touching one neighbour keeps a bound of 3.1 mm³ against the 1.84 mm³ it must
/// exceed at d = 1 mm: room for a few more caps). On the clustered and the gas frame of docs/benchmarks.md (N = 5643, 2026-12-25,
/// "The caging pre-filter's caps") the pass builds 5185 and 5378 of the 5643 cells with ρ*
/// alone, 2719 and 774 with these two, and 2651 and 699 with nine radii up to 1.8 ρ*, whose
/// longer neighbour scan costs what the fewer cells save.
const CAP_RADII: [f64; 2] = [1.0, 1.25];

/// The volume of the ball B(R) beyond a plane at signed distance `a` from its centre (the cap
/// of height R − a; zero for a ≥ R, the whole ball for a ≤ −R: a centre beyond a wall, which a
/// validated frame does not hold, leaves no room).
fn cap_volume(radius: f64, a: f64) -> f64 {
    if a >= radius {
        return 0.0;
    }
    if a <= -radius {
        return crate::caging::sphere_volume(radius);
    }
    let h = radius - a;
    std::f64::consts::PI * h * h * (2.0 * radius + a) / 3.0
}

/// True when bead `i` cannot be caged at `threshold`: its cell is shown to be larger than
/// V* = V_bead/threshold without building it. For any R the cell holds the ball B(R) less
/// the part of it beyond each neighbour's bisector plane and beyond each wall: a neighbour at
/// distance d cuts B(R) only when d < 2R, and then removes at most the cap beyond the plane at
/// d/2; a wall at distance w the cap beyond w. So V_cell ≥ (4/3)πR³ − Σ caps (the caps may
/// overlap: their sum removes at least their union), and the bead is not caged when that
/// exceeds V* at some R of [`CAP_RADII`]. At R = ρ* with no neighbour within 2ρ* and no wall
/// within ρ* this is the ball of the pre-filter ((4/3)πρ*³ = V*); a gas bead with a
/// neighbour or two within 2ρ* (a collision) passes at a larger R.
///
/// The neighbours are visited by grid shells around the bead, and the test gives up once no
/// R is left above V* (each neighbour only lowers the bounds): a bead in a cluster is let go
/// after its few nearest neighbours. Widened against round-off: ρ* by 10⁻⁹, and the bound
/// must exceed V* by 10⁻⁹ of it, far above the rounding of the bound and of a cell's volume
/// (relative, ~10⁻¹⁵), so that a bead skipped is one whose computed cell would not be caged.
fn surely_uncaged(frame: &Frame, grid: &Grid, i: usize, threshold: f64) -> bool {
    if threshold.is_nan() || threshold <= 0.0 {
        return false;
    }
    let r = frame.radius[i];
    let rho = r * (1.0 / threshold).cbrt() * (1.0 + 1e-9);
    let v_star = crate::caging::sphere_volume(r) / threshold * (1.0 + 1e-9);
    let g = [frame.x[i], frame.y[i], frame.z[i]];
    let w = frame.walls;
    let walls = [
        g[0] - w.x_lo,
        w.x_hi - g[0],
        g[1] - w.y_lo,
        w.y_hi - g[1],
        g[2] - w.z_lo,
        w.z_hi - g[2],
    ];
    let radii = CAP_RADII.map(|k| rho * k);
    let mut bound = radii.map(|radius| {
        crate::caging::sphere_volume(radius)
            - walls.iter().map(|&a| cap_volume(radius, a)).sum::<f64>()
    });
    let room = |bound: &[f64]| bound.iter().any(|&b| b > v_star);
    if !room(&bound) {
        return false;
    }
    let reach = 2.0 * radii[radii.len() - 1];
    let c = grid.coord(g);
    let k: [usize; 3] = std::array::from_fn(|a| (reach / grid.h[a]).ceil() as usize);
    let range = |a: usize, s: usize| {
        c[a].saturating_sub(s.min(k[a]))..=(c[a] + s.min(k[a])).min(grid.n[a] - 1)
    };
    // A grid cell whose box is farther than the reach holds no neighbour to count.
    let gap2 = |a: usize, kk: usize| grid.gap2(g, a, kk);
    let reach2 = reach * reach;
    for s in 0..=k.iter().copied().max().unwrap_or(0) {
        for ix in range(0, s) {
            let gx = gap2(0, ix);
            for iy in range(1, s) {
                let gy = gx + gap2(1, iy);
                for iz in range(2, s) {
                    let shell = ix
                        .abs_diff(c[0])
                        .max(iy.abs_diff(c[1]))
                        .max(iz.abs_diff(c[2]));
                    if shell != s || gy + gap2(2, iz) >= reach2 {
                        continue;
                    }
                    let gc = (ix * grid.n[1] + iy) * grid.n[2] + iz;
                    let run = grid.start[gc]..grid.start[gc + 1];
                    for (&j, q) in grid.beads[run.clone()].iter().zip(&grid.pos[run]) {
                        let d = [q[0] - g[0], q[1] - g[1], q[2] - g[2]];
                        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        if j as usize == i || d2 >= reach2 {
                            continue;
                        }
                        let half = 0.5 * d2.sqrt();
                        for (b, &radius) in bound.iter_mut().zip(&radii) {
                            *b -= cap_volume(radius, half);
                        }
                        if !room(&bound) {
                            return false;
                        }
                    }
                }
            }
        }
    }
    true
}

/// The clipped Voronoi cell volume of bead `i`.
fn cell_volume(frame: &Frame, grid: &Grid, cell: &mut Cell, i: usize) -> f64 {
    let w = frame.walls;
    let g = [frame.x[i], frame.y[i], frame.z[i]];
    cell.reset(
        [w.x_lo - g[0], w.y_lo - g[1], w.z_lo - g[2]],
        [w.x_hi - g[0], w.y_hi - g[1], w.z_hi - g[2]],
    );
    let c = grid.coord(g);
    let mut r2 = cell.max_r2();
    let max_shell = grid.n.iter().copied().max().unwrap_or(1);
    for s in 0..=max_shell {
        // Nearest a bead of shell s can be: the distance from g to the outside of the
        // cube of shells < s (conservative on every side).
        if s > 0 {
            let mut bound = f64::INFINITY;
            for a in 0..3 {
                let inner_lo = grid.lo[a] + (c[a] as f64 - (s as f64 - 1.0)) * grid.h[a];
                let inner_hi = grid.lo[a] + (c[a] as f64 + s as f64) * grid.h[a];
                bound = bound.min(g[a] - inner_lo).min(inner_hi - g[a]);
            }
            if bound > 0.0 && bound * bound > 4.0 * r2 {
                break;
            }
        }
        // Gather the shell's beads, nearest first, so that the cell shrinks fast and
        // the farther ones are skipped by the 2 R_max test.
        let range = |a: usize| c[a].saturating_sub(s)..=(c[a] + s).min(grid.n[a] - 1);
        let candidates = &mut cell.candidates;
        candidates.clear();
        let mut nearest = f64::INFINITY;
        // Grid cells (or whole rows and slabs of them) whose box is farther than 2 R_max
        // are skipped: none of their beads would pass the test below. The box is widened
        // by 1e-6 of a grid step and the bound by 1e-9, far beyond the round-off of the
        // bead's cell index and of the distances, so that the candidates are exactly
        // those of the full scan.
        let reach = 4.0 * r2 * (1.0 + 1e-9);
        let gap2 = |a: usize, k: usize| grid.gap2(g, a, k);
        for ix in range(0) {
            let gx = gap2(0, ix);
            if gx > reach {
                continue;
            }
            for iy in range(1) {
                let gy = gx + gap2(1, iy);
                if gy > reach {
                    continue;
                }
                for iz in range(2) {
                    let shell = ix
                        .abs_diff(c[0])
                        .max(iy.abs_diff(c[1]))
                        .max(iz.abs_diff(c[2]));
                    if shell != s || gy + gap2(2, iz) > reach {
                        continue;
                    }
                    let gc = (ix * grid.n[1] + iy) * grid.n[2] + iz;
                    let run = grid.start[gc]..grid.start[gc + 1];
                    for (&j, q) in grid.beads[run.clone()].iter().zip(&grid.pos[run]) {
                        if j as usize == i {
                            continue;
                        }
                        let p = [q[0] - g[0], q[1] - g[1], q[2] - g[2]];
                        let d2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
                        if d2 < 4.0 * r2 {
                            candidates.push((d2, p));
                            nearest = nearest.min(d2);
                        }
                    }
                }
            }
        }
        // The clip order is that of `sort_unstable_by` on the squared distances (the order
        // the volumes of the dataset were computed with), but sorting packed u64 keys is
        // much cheaper. Both give the same sequence while the squared distances are
        // distinct, which holds where a key's distance bits differ from the next key's:
        // where they do not (a tie, or two distances within 2^-36 of each other), the rest
        // of the shell goes in the order of `sort_unstable_by` itself.
        //
        // Most candidates of a shell are too far once the nearest have cut the cell, so
        // they are sorted in two rounds: those within three times the nearest distance,
        // then, of the others (all farther), only those still nearer than 2 R_max. Each
        // one left out is beyond all those kept, where the shell would end anyway.
        let mut candidates = std::mem::take(&mut cell.candidates);
        let mut keys = std::mem::take(&mut cell.keys);
        // Candidates clipped so far: the `done` nearest, in the order of the full sort.
        let mut done = 0;
        // The rest in the order of `sort_unstable_by`: at a tie, or with too many
        // candidates for the index bits of a key.
        let mut full_sort = candidates.len() > KEY_INDEX as usize + 1;
        if !full_sort {
            keys.clear();
            keys.extend(
                candidates
                    .iter()
                    .enumerate()
                    .map(|(k, c)| (c.0.to_bits() & !KEY_INDEX) | k as u64),
            );
            // Round 1: keys[..split], below a key with no index bits, so that every key
            // after differs from them in its distance bits.
            let near = (9.0 * nearest).to_bits() & !KEY_INDEX;
            let mut split = 0;
            for k in 0..keys.len() {
                if keys[k] < near {
                    keys.swap(split, k);
                    split += 1;
                }
            }
            let mut from = 0;
            'rounds: for round in 0..2 {
                if round == 1 {
                    // With the margin of the grid-cell test above: rounding in a
                    // cut could raise R_max by an ulp, never by 1e-9 of it.
                    let keep = 4.0 * r2 * (1.0 + 1e-9);
                    let mut kept = split;
                    for k in split..keys.len() {
                        if candidates[(keys[k] & KEY_INDEX) as usize].0 < keep {
                            keys.swap(kept, k);
                            kept += 1;
                        }
                    }
                    (from, split) = (split, kept);
                }
                let round_keys = &mut keys[from..split];
                round_keys.sort_unstable();
                for (k, &key) in round_keys.iter().enumerate() {
                    let (d2, p) = candidates[(key & KEY_INDEX) as usize];
                    if d2 >= 4.0 * r2 {
                        break 'rounds;
                    }
                    if round_keys
                        .get(k + 1)
                        .is_some_and(|next| (key ^ next) & !KEY_INDEX == 0)
                    {
                        full_sort = true;
                        break 'rounds;
                    }
                    if cell.clip(p) {
                        r2 = cell.max_r2();
                    }
                    done += 1;
                }
            }
        }
        if full_sort {
            // The candidates before `done` are the smallest, each alone in its key, so they
            // also come first, in the same order, in the full sort.
            candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            for &(d2, p) in &candidates[done..] {
                if d2 >= 4.0 * r2 {
                    break;
                }
                if cell.clip(p) {
                    r2 = cell.max_r2();
                }
            }
        }
        cell.candidates = candidates;
        cell.keys = keys;
    }
    cell.volume()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Walls;

    /// A cubic lattice of `n`³ beads of radius 0.5 mm, spacing `s`, centred in a box whose walls
    /// are `margin` beyond the outer beads.
    fn lattice(n: usize, s: f64, margin: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Walls) {
        let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
        let half = 0.5 * (n - 1) as f64 * s;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    x.push(i as f64 * s - half);
                    y.push(j as f64 * s - half);
                    z.push(k as f64 * s - half);
                }
            }
        }
        let w = 2.0 * (half + margin);
        (x, y, z, Walls::piston_law(0.0, [w; 3], 0.0, 15.0, 0.0))
    }

    fn frame_of<'a>(
        x: &'a [f64],
        y: &'a [f64],
        z: &'a [f64],
        r: &'a [f64],
        walls: Walls,
    ) -> Frame<'a> {
        Frame {
            time: 0.0,
            x,
            y,
            z,
            radius: r,
            walls,
        }
    }

    #[test]
    fn the_prefilter_skips_the_lattices_that_cannot_be_caged() {
        // At Tcaged = 0.285, V* = V_bead/0.285 = 1.837 mm³ (beads of radius 0.5 mm) and
        // ρ* = 0.7598 mm. Spacing 1.6 mm (> 2ρ*), 0.8 mm from the walls (> ρ*): every bead
        // has room for the ball. Spacing 1.5 mm: the ball fails (neighbours at 1.5 mm < 2ρ*),
        // the caps pass (cells of 3.375 mm³; at R = 1 mm the six nearest cut caps of
        // 0.18 mm³ each from a ball of 4.19 mm³). 0.7 mm from the walls (< ρ*) the outer
        // shell fails the ball and passes the caps. Spacing 1.2 mm, 0.6 mm from the walls:
        // every cell a cube of 1.728 mm³ < V*, every bead caged: none skipped. The cells
        // built are those of the full pass.
        for (s, margin, skipped) in [
            (1.6e-3, 0.8e-3, 216),
            (1.5e-3, 0.8e-3, 216),
            (1.6e-3, 0.7e-3, 216),
            (1.2e-3, 0.6e-3, 0),
        ] {
            let (x, y, z, walls) = lattice(6, s, margin);
            let r = vec![0.5e-3; x.len()];
            let f = frame_of(&x, &y, &z, &r, walls);
            let v = clipped_volumes_cageable(&f, 0.285);
            assert_eq!(
                v.iter().filter(|v| v.is_nan()).count(),
                skipped,
                "spacing {s}, margin {margin}"
            );
            let full = clipped_volumes(&f);
            assert!(
                v.iter()
                    .zip(&full)
                    .all(|(a, b)| a.is_nan() || a.to_bits() == b.to_bits())
            );
        }
    }

    /// Bead by bead, on jittered lattices from touching to dilute and at several thresholds:
    /// every bead the pre-filter skips has a cell larger than V_bead/threshold (so it is not
    /// caged), and near the threshold it skips some but not all.
    #[test]
    fn every_bead_the_prefilter_skips_has_a_cell_above_the_threshold() {
        // A small deterministic generator (xorshift), jitter ±0.3 mm per axis.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut jitter = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 0.6e-3 - 0.3e-3
        };
        let (mut skipped_total, mut built_total) = (0usize, 0usize);
        for k in 0..17 {
            let spacing = 1.4e-3 + 0.05e-3 * k as f64;
            let (mut x, mut y, mut z, walls) = lattice(7, spacing, 0.9e-3);
            for v in x.iter_mut().chain(y.iter_mut()).chain(z.iter_mut()) {
                *v += jitter();
            }
            let r = vec![0.5e-3; x.len()];
            let f = frame_of(&x, &y, &z, &r, walls);
            let full = clipped_volumes(&f);
            for threshold in [0.1, 0.2, 0.285, 0.4] {
                let v = clipped_volumes_cageable(&f, threshold);
                let v_star = crate::caging::sphere_volume(0.5e-3) / threshold;
                for (i, (a, b)) in v.iter().zip(&full).enumerate() {
                    if a.is_nan() {
                        skipped_total += 1;
                        assert!(
                            *b > v_star,
                            "spacing {spacing}, threshold {threshold}, bead {i}: skipped with a cell of {b} <= {v_star}"
                        );
                    } else {
                        built_total += 1;
                        assert_eq!(a.to_bits(), b.to_bits());
                    }
                }
            }
        }
        assert!(
            skipped_total > 0 && built_total > 0,
            "{skipped_total} / {built_total}"
        );
    }

    /// The cap of the ball beyond a plane: none beyond the ball, half at the centre, all of it
    /// when the plane lies beyond the far side (Archimedes: a cap of height h has volume
    /// πh²(3R − h)/3).
    #[test]
    fn cap_volume_goes_from_nothing_to_the_whole_ball() {
        let ball = crate::caging::sphere_volume(2.0);
        assert_eq!(cap_volume(2.0, 2.0), 0.0);
        assert_eq!(cap_volume(2.0, 5.0), 0.0);
        assert!((cap_volume(2.0, 0.0) - 0.5 * ball).abs() < 1e-12 * ball);
        let h: f64 = 0.5;
        let archimedes = std::f64::consts::PI * h * h * (3.0 * 2.0 - h) / 3.0;
        assert!((cap_volume(2.0, 1.5) - archimedes).abs() < 1e-12 * ball);
        assert_eq!(cap_volume(2.0, -2.0), ball);
        assert_eq!(cap_volume(2.0, -7.0), ball);
    }

    #[test]
    fn one_clip_halves_a_cube() {
        let mut c = Cell::default();
        c.reset([-1.0; 3], [1.0; 3]);
        assert!((c.volume() - 8.0).abs() < 1e-14);
        assert!(c.clip([1.0, 0.0, 0.0])); // plane x = 0.5
        assert!((c.volume() - 6.0).abs() < 1e-14, "{}", c.volume());
        assert!(c.clip([1.0, 1.0, 1.0])); // plane x + y + z = 1.5
        let v = c.volume();
        assert!(v > 0.0 && v < 6.0, "{v}");
        let mut c = Cell::default();
        c.reset([-1.0; 3], [1.0; 3]);
        assert!(c.clip([1.0, 0.0, 0.0]));
        assert!(c.clip([0.0, 1.0, 0.0]));
        assert!((c.volume() - 4.5).abs() < 1e-14, "{}", c.volume());
        assert!(c.clip([0.0, 0.0, -1.0]));
        assert!(
            (c.volume() - 1.5 * 1.5 * 1.5).abs() < 1e-14,
            "{}",
            c.volume()
        );
        assert!(c.clip([-1.0, 0.0, 0.0]));
        assert!((c.volume() - 1.5 * 1.5).abs() < 1e-14, "{}", c.volume());
    }
}
