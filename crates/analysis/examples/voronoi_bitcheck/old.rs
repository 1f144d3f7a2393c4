//! Frozen copy of `src/clipped_cell.rs` at 5c5077d (main before the speed-ups), the reference
//! that `voronoi_bitcheck` compares the library against bit for bit.

// Bounded Voronoi cell volumes by direct cell clipping (the method of voro++, Rycroft 2009):
// each bead's cell starts as the box of the walls and is cut by the bisector planes of its
// neighbours in order of grid shells, until no farther neighbour can cut it (a neighbour at
// distance ρ cuts only if ρ < 2 R_max, R_max the farthest vertex of the cell from its bead).
//
// Cells are independent, so they are built in parallel (rayon) with bit-for-bit the same
// result on any thread count. Coordinates are taken relative to the bead, so a vertex's
// distance is its norm and round-off is relative to the cell size. The cell is convex and
// contains its bead, so its volume is the sum over faces of the fan tetrahedra from the bead,
// `|det(a, b, c)|/6`, without any orientation bookkeeping.

use rayon::prelude::*;

use granclust_analysis::Frame;

/// Grid occupancy aimed at: mean beads per grid cell of the neighbour search (voro++ uses ~5).
const BEADS_PER_GRID_CELL: f64 = 3.0;

/// A convex polyhedron: vertices (relative to the bead) and faces as cyclic vertex lists,
/// stored flat with double buffers reused from cell to cell.
#[derive(Default)]
struct Cell {
    verts: Vec<[f64; 3]>,
    face_start: Vec<usize>,
    face_verts: Vec<u32>,
    // Scratch for clipping.
    dist: Vec<f64>,
    map: Vec<u32>,
    new_verts: Vec<[f64; 3]>,
    new_start: Vec<usize>,
    new_face_verts: Vec<u32>,
    cut_edges: Vec<(u32, u32, u32)>,
    cap: Vec<(u32, u32)>,
    /// Neighbours of the current shell: (squared distance, relative position).
    candidates: Vec<(f64, [f64; 3])>,
}

/// Index marking a vertex that the clip removed.
const GONE: u32 = u32::MAX;

impl Cell {
    /// The box `[lo, hi]` relative to the bead.
    fn reset(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.verts.clear();
        for i in 0..8 {
            let pick = |a: usize| if i >> a & 1 == 0 { lo[a] } else { hi[a] };
            self.verts.push([pick(0), pick(1), pick(2)]);
        }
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
        self.verts
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .fold(0.0, f64::max)
    }

    /// Intersection vertex on edge (a inside, b outside), shared between the edge's two faces.
    fn edge_point(&mut self, a: u32, b: u32) -> u32 {
        let key = (a.min(b), a.max(b));
        if let Some(&(_, _, idx)) = self.cut_edges.iter().find(|e| (e.0, e.1) == key) {
            return idx;
        }
        let (da, db) = (self.dist[a as usize], self.dist[b as usize]);
        let t = da / (da - db);
        let (pa, pb) = (self.verts[a as usize], self.verts[b as usize]);
        let p = [
            pa[0] + t * (pb[0] - pa[0]),
            pa[1] + t * (pb[1] - pa[1]),
            pa[2] + t * (pb[2] - pa[2]),
        ];
        let idx = self.new_verts.len() as u32;
        self.new_verts.push(p);
        self.cut_edges.push((key.0, key.1, idx));
        idx
    }

    /// Keeps the part with `p·v ≤ |p|²/2`: the bisector plane of the bead (origin) and a
    /// neighbour at relative position `p`. A vertex exactly on the plane stays. Returns whether
    /// the plane cut the cell.
    fn clip(&mut self, p: [f64; 3]) -> bool {
        let half = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        self.dist.clear();
        let mut any_out = false;
        for v in &self.verts {
            let d = v[0] * p[0] + v[1] * p[1] + v[2] * p[2] - half;
            any_out |= d > 0.0;
            self.dist.push(d);
        }
        if !any_out {
            return false;
        }
        self.new_verts.clear();
        self.map.clear();
        for (i, &d) in self.dist.iter().enumerate() {
            if d > 0.0 {
                self.map.push(GONE);
            } else {
                self.map.push(self.new_verts.len() as u32);
                self.new_verts.push(self.verts[i]);
            }
        }
        self.cut_edges.clear();
        self.cap.clear();
        self.new_start.clear();
        self.new_face_verts.clear();
        for f in 0..self.face_start.len() - 1 {
            let (s, e) = (self.face_start[f], self.face_start[f + 1]);
            let start = self.new_face_verts.len();
            // Transitions in order around the face: each run of removed vertices goes from an
            // exit point to the next entry point (one run for a convex face; round-off on
            // vertices a hair from the plane may split it, and every run is kept).
            let (first_cap, mut first_is_entry, mut pending) = (self.cap.len(), None, GONE);
            for k in s..e {
                let a = self.face_verts[k];
                let b = self.face_verts[if k + 1 == e { s } else { k + 1 }];
                let (a_in, b_in) = (self.map[a as usize] != GONE, self.map[b as usize] != GONE);
                if a_in {
                    self.new_face_verts.push(self.map[a as usize]);
                }
                if a_in && !b_in {
                    pending = self.edge_point(a, b);
                    self.new_face_verts.push(pending);
                    first_is_entry.get_or_insert(false);
                } else if !a_in && b_in {
                    let entry = self.edge_point(b, a);
                    self.new_face_verts.push(entry);
                    if pending == GONE {
                        first_is_entry.get_or_insert(true);
                        // Closed by the last exit of the face, after the loop.
                        self.cap.push((GONE, entry));
                    } else {
                        self.cap.push((pending, entry));
                        pending = GONE;
                    }
                }
            }
            if first_is_entry == Some(true) && pending != GONE {
                self.cap[first_cap].0 = pending;
            }
            if self.new_face_verts.len() - start >= 3 {
                self.new_start.push(start);
            } else {
                self.new_face_verts.truncate(start);
            }
        }
        // The new face: chain the cut segments into a cycle. Each new vertex ends two segments
        // (one per face of its cut edge); face orientations are not tracked, so the segments
        // are followed as undirected edges.
        if self.cap.len() >= 3 {
            let start = self.new_face_verts.len();
            let (first, mut at) = self.cap[0];
            let mut used = 0;
            self.new_face_verts.push(first);
            for _ in 1..self.cap.len() {
                if at == first {
                    break;
                }
                self.new_face_verts.push(at);
                let next = self
                    .cap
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
            self.new_start.push(start);
        }
        self.new_start.push(self.new_face_verts.len());
        std::mem::swap(&mut self.verts, &mut self.new_verts);
        std::mem::swap(&mut self.face_start, &mut self.new_start);
        std::mem::swap(&mut self.face_verts, &mut self.new_face_verts);
        true
    }

    /// Volume: Σ over faces of the fan tetrahedra from the bead (origin), each |det|/6.
    fn volume(&self) -> f64 {
        let mut six_v = 0.0;
        for f in 0..self.face_start.len() - 1 {
            let (s, e) = (self.face_start[f], self.face_start[f + 1]);
            let a = self.verts[self.face_verts[s] as usize];
            for k in s + 1..e - 1 {
                let b = self.verts[self.face_verts[k] as usize];
                let c = self.verts[self.face_verts[k + 1] as usize];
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
            fill[c] += 1;
        }
        g
    }

    fn coord(&self, p: [f64; 3]) -> [usize; 3] {
        [0, 1, 2].map(|a| {
            (((p[a] - self.lo[a]) / self.h[a]).floor().max(0.0) as usize).min(self.n[a] - 1)
        })
    }

    fn cell_of(&self, p: [f64; 3]) -> usize {
        let c = self.coord(p);
        (c[0] * self.n[1] + c[1]) * self.n[2] + c[2]
    }
}

/// Voronoi cell volumes of the frame's beads, bounded by its walls (frame already validated).
pub fn clipped_volumes(frame: &Frame) -> Vec<f64> {
    let grid = Grid::new(frame);
    let w = frame.walls;
    let pos = |i: usize| [frame.x[i], frame.y[i], frame.z[i]];
    (0..frame.len())
        .into_par_iter()
        .map_init(Cell::default, |cell, i| {
            let g = pos(i);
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
                for ix in range(0) {
                    for iy in range(1) {
                        for iz in range(2) {
                            let shell = ix
                                .abs_diff(c[0])
                                .max(iy.abs_diff(c[1]))
                                .max(iz.abs_diff(c[2]));
                            if shell != s {
                                continue;
                            }
                            let gc = (ix * grid.n[1] + iy) * grid.n[2] + iz;
                            for &j in &grid.beads[grid.start[gc]..grid.start[gc + 1]] {
                                let j = j as usize;
                                if j == i {
                                    continue;
                                }
                                let q = pos(j);
                                let p = [q[0] - g[0], q[1] - g[1], q[2] - g[2]];
                                let d2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
                                if d2 < 4.0 * r2 {
                                    candidates.push((d2, p));
                                }
                            }
                        }
                    }
                }
                candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
                let candidates = std::mem::take(&mut cell.candidates);
                for &(d2, p) in &candidates {
                    if d2 >= 4.0 * r2 {
                        break;
                    }
                    if cell.clip(p) {
                        r2 = cell.max_r2();
                    }
                }
                cell.candidates = candidates;
            }
            cell.volume()
        })
        .collect()
}
