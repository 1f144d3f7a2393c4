//! Neighbour search: a uniform cell grid builds (rows in parallel) a full Verlet list (every pair (i, j)
//! with |ri − rj| < 2R + skin appears in the lists of both i and j, sorted by j).
//! Each pair is also listed once (`VerletList::pairs`) with its tangential history,
//! which is carried across rebuilds. The engine rebuilds the list when the two largest
//! displacements since the last build add up to more than the skin, so no pair closer
//! than 2R is ever missing.

use rayon::prelude::*;

/// Beads per parallel task of the list build.
const ROW_CHUNK: usize = 256;

/// Largest number of grid cells along one axis (the grid is clamped beyond it).
const MAX_CELLS_PER_AXIS: usize = 512;

/// Uniform grid over a fixed box; beads outside are clamped into the edge cells.
#[derive(Debug, Clone)]
pub struct CellGrid {
    lo: [f64; 3],
    inv_h: [f64; 3],
    dims: [usize; 3],
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

impl CellGrid {
    /// A grid over `[lo, hi]` with cells no smaller than `min_cell` (m).
    pub fn new(lo: [f64; 3], hi: [f64; 3], min_cell: f64) -> Self {
        let mut dims = [1usize; 3];
        let mut inv_h = [0.0; 3];
        for a in 0..3 {
            let ext = (hi[a] - lo[a]).max(min_cell);
            dims[a] = ((ext / min_cell).floor() as usize).clamp(1, MAX_CELLS_PER_AXIS);
            inv_h[a] = dims[a] as f64 / ext;
        }
        Self {
            lo,
            inv_h,
            dims,
            cell_start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            items: Vec::new(),
        }
    }

    #[inline(always)]
    fn coord(&self, a: usize, v: f64) -> usize {
        let c = ((v - self.lo[a]) * self.inv_h[a]).floor();
        if c.is_nan() || c < 0.0 {
            0
        } else {
            (c as usize).min(self.dims[a] - 1)
        }
    }

    #[inline(always)]
    fn cell_of(&self, p: [f64; 3]) -> [usize; 3] {
        [
            self.coord(0, p[0]),
            self.coord(1, p[1]),
            self.coord(2, p[2]),
        ]
    }

    #[inline(always)]
    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Bins the beads (counting sort; within a cell, beads are in index order).
    pub fn bin(&mut self, x: &[f64], y: &[f64], z: &[f64]) {
        let n = x.len();
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        let mut cell_of = Vec::with_capacity(n);
        for i in 0..n {
            let c = self.index(self.cell_of([x[i], y[i], z[i]]));
            cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 1..self.cell_start.len() {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        self.items.resize(n, 0);
        let mut fill = self.cell_start.clone();
        for (i, &c) in cell_of.iter().enumerate() {
            self.items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }

    /// The binned beads in cell order (cells x fastest, then y, then z; within a cell,
    /// in index order).
    pub fn cell_order(&self) -> &[u32] {
        &self.items
    }

    /// After the caller has renumbered the beads in [`CellGrid::cell_order`], bead k
    /// is the k-th of that order: the bins stay valid with the new numbers.
    pub fn renumber_in_cell_order(&mut self) {
        for (k, item) in self.items.iter_mut().enumerate() {
            *item = k as u32;
        }
    }

    /// Calls `f(j)` for every binned bead in the 27 cells around point `p`.
    #[inline(always)]
    pub fn for_each_near(&self, p: [f64; 3], mut f: impl FnMut(u32)) {
        let c = self.cell_of(p);
        let lo = |a: usize| c[a].saturating_sub(1);
        let hi = |a: usize| (c[a] + 1).min(self.dims[a] - 1);
        for cz in lo(2)..=hi(2) {
            for cy in lo(1)..=hi(1) {
                let row = self.index([0, cy, cz]);
                let s = self.cell_start[row + lo(0)] as usize;
                let e = self.cell_start[row + hi(0) + 1] as usize;
                for &j in &self.items[s..e] {
                    f(j);
                }
            }
        }
    }
}

/// Full Verlet list in compressed rows, and the list of its pairs (each once), which
/// hold the tangential histories and the pair pass's results.
///
/// Beads have a storage index (their place in the engine's arrays, which the engine
/// renumbers in cell order for memory locality) and a fixed id (their place in the
/// public arrays). Rows are in storage order and hold storage indices, sorted by the
/// neighbours' ids, so the order in which a bead sums its pairs, and which bead of a
/// pair is body a (the lower id), never depend on the storage order.
#[derive(Debug, Clone, Default)]
pub struct VerletList {
    /// Row starts: the neighbours of i are `j[start[i]..start[i+1]]`.
    pub start: Vec<u32>,
    /// Neighbour storage indices, each row sorted by the neighbours' ids.
    pub j: Vec<u32>,
    /// The id of each entry's neighbour (`id[j[q]]` at the build), ascending within a row.
    pub jid: Vec<u32>,
    /// The id of each row's bead at the build.
    pub owner: Vec<u32>,
    /// Cutoff 2R + skin used at the last build (m).
    pub cutoff: f64,
    /// First entry of row i whose neighbour has a higher id (the entries in which bead
    /// i is body a of the pair).
    pub upper: Vec<u32>,
    /// The pair of each entry: entries (i, j) and (j, i) both name pair c.
    pub pair: Vec<u32>,
    /// The pairs (a, b), storage indices with id(a) < id(b), in the order of their
    /// entries (a, b) in the rows (so in row order of a). The pair pass runs over these
    /// as one flat loop, which avoids a short loop per row whose exit a branch
    /// predictor cannot guess (rows hold 1–5 entries), and reads one 8-byte pair
    /// instead of an entry, its row and its neighbour.
    pub pairs: Vec<[u32; 2]>,
    /// Tangential spring displacement ξ of each pair (m); zero when not in contact.
    pub hist: Vec<[f64; 3]>,
    /// Pair result: force on a (N) and torque on each bead (N·m).
    pub pair_out: Vec<[f64; 6]>,
    /// Whether a pair was touching at the last force evaluation.
    pub touching: Vec<bool>,
}

impl VerletList {
    /// Rebuilds the list with cutoff `cutoff` (m) from positions in storage order and
    /// a `grid` binned with them; `id` gives each stored bead's id. Carries the history
    /// of the pairs that stay in the list (matched by ids, so the storage order may
    /// have changed since the last build).
    pub fn rebuild(
        &mut self,
        grid: &CellGrid,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        id: &[u32],
        cutoff: f64,
    ) {
        let n = x.len();
        let c2 = cutoff * cutoff;
        // Rows in parallel, in fixed chunks of beads (each row is sorted, so the list
        // does not depend on the chunking or the thread count), then concatenated.
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut js: Vec<u32> = Vec::new();
                let mut ends = Vec::with_capacity(ROW_CHUNK);
                for i in c * ROW_CHUNK..n.min((c + 1) * ROW_CHUNK) {
                    let (xi, yi, zi) = (x[i], y[i], z[i]);
                    let row0 = js.len();
                    grid.for_each_near([xi, yi, zi], |j| {
                        let j = j as usize;
                        if j != i {
                            let dx = x[j] - xi;
                            let dy = y[j] - yi;
                            let dz = z[j] - zi;
                            if dx * dx + dy * dy + dz * dz < c2 {
                                js.push(j as u32);
                            }
                        }
                    });
                    js[row0..].sort_unstable_by_key(|&j| id[j as usize]);
                    ends.push(js.len() as u32);
                }
                (js, ends)
            })
            .collect();
        let mut start = Vec::with_capacity(n + 1);
        let mut js: Vec<u32> = Vec::with_capacity(chunks.iter().map(|c| c.0.len()).sum());
        start.push(0u32);
        for (cj, ends) in &chunks {
            let base = js.len() as u32;
            js.extend_from_slice(cj);
            start.extend(ends.iter().map(|&e| base + e));
        }
        let jid: Vec<u32> = js.iter().map(|&j| id[j as usize]).collect();
        // The pairs, numbered in row order of their body a; then each entry (j, i) of
        // the other body b takes the number of its entry (i, j).
        let upper: Vec<u32> = (0..n)
            .map(|i| {
                let (s, e) = (start[i] as usize, start[i + 1] as usize);
                (s + jid[s..e].partition_point(|&g| g < id[i])) as u32
            })
            .collect();
        let mut pair = vec![u32::MAX; js.len()];
        let mut pairs = Vec::with_capacity(js.len() / 2);
        for i in 0..n {
            for q in upper[i] as usize..start[i + 1] as usize {
                pair[q] = pairs.len() as u32;
                pairs.push([i as u32, js[q]]);
            }
        }
        for i in 0..n {
            for q in start[i] as usize..upper[i] as usize {
                let j = js[q] as usize;
                let (uj, ej) = (upper[j] as usize, start[j + 1] as usize);
                if let Ok(p) = jid[uj..ej].binary_search(&id[i]) {
                    pair[q] = pair[uj + p];
                }
            }
        }
        let mut hist = vec![[0.0; 3]; pairs.len()];
        if self.start.len() == n + 1 && self.owner.len() == n {
            // The previous row of each bead, by id; a pair's history is found in the
            // upper part of its body a's rows (old and new), matched by the b's id.
            let mut old_row = vec![0u32; n];
            for (r, &g) in self.owner.iter().enumerate() {
                old_row[g as usize] = r as u32;
            }
            for i in 0..n {
                let r = old_row[id[i] as usize] as usize;
                let (os, oe) = (self.upper[r] as usize, self.start[r + 1] as usize);
                let (ns, ne) = (upper[i] as usize, start[i + 1] as usize);
                let (mut a, mut b) = (os, ns);
                while a < oe && b < ne {
                    match self.jid[a].cmp(&jid[b]) {
                        std::cmp::Ordering::Less => a += 1,
                        std::cmp::Ordering::Greater => b += 1,
                        std::cmp::Ordering::Equal => {
                            hist[pair[b] as usize] = self.hist[self.pair[a] as usize];
                            a += 1;
                            b += 1;
                        }
                    }
                }
            }
        }
        self.pair_out = vec![[0.0; 6]; pairs.len()];
        // A carried non-zero history marks a pair that was touching.
        self.touching = hist.iter().map(|h| *h != [0.0; 3]).collect();
        self.start = start;
        self.j = js;
        self.jid = jid;
        self.owner = id.to_vec();
        self.hist = hist;
        self.upper = upper;
        self.pair = pair;
        self.pairs = pairs;
        self.cutoff = cutoff;
    }
}

/// All pairs (i < j) closer than `cutoff` (m), by O(N²) brute force (for tests).
pub fn brute_force_pairs(x: &[f64], y: &[f64], z: &[f64], cutoff: f64) -> Vec<(u32, u32)> {
    let c2 = cutoff * cutoff;
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let (dx, dy, dz) = (x[j] - x[i], y[j] - y[i], z[j] - z[i]);
            if dx * dx + dy * dy + dz * dz < c2 {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}
