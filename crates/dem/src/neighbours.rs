//! Neighbour search: a uniform cell grid builds (pairs found in parallel from a half
//! stencil) a full Verlet list (every pair (i, j) with |ri − rj| < 2R + s_i + s_j appears in
//! the lists of both i and j, sorted by j, where s_i is bead i's own skin). Each pair is also
//! listed once (`VerletList::pairs`) with its tangential history, which is carried across
//! rebuilds. The engine rebuilds the list when some bead has moved more than its own skin
//! since the last build, so no pair closer than 2R is ever missing: a pair outside the list
//! was farther than 2R + s_i + s_j and has come closer by at most d_i + d_j ≤ s_i + s_j.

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
        // The cell is floor(t) clamped to the grid (a NaN in cell 0). Truncation gives
        // the same: it equals floor(t) for t ≥ 0, and any t < 0 lands in cell 0 either
        // way (`as` saturates, and turns a NaN into 0), at a third of the instructions.
        let t = (v - self.lo[a]) * self.inv_h[a];
        (t as i64).clamp(0, self.dims[a] as i64 - 1) as usize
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
        self.for_each_run_near(p, |run| run.iter().for_each(|&j| f(j)));
    }

    /// The binned beads of the cells x0..=x1 of grid row (cy, cz), one run (cells along x
    /// are adjacent in the bins).
    #[inline(always)]
    fn run(&self, cy: usize, cz: usize, x0: usize, x1: usize) -> &[u32] {
        let row = self.index([0, cy, cz]);
        let s = self.cell_start[row + x0] as usize;
        let e = self.cell_start[row + x1 + 1] as usize;
        &self.items[s..e]
    }

    /// Calls `f(run)` for each of the (up to) 9 runs of binned beads that make up the 27
    /// cells around point `p`.
    #[inline(always)]
    pub fn for_each_run_near(&self, p: [f64; 3], mut f: impl FnMut(&[u32])) {
        let c = self.cell_of(p);
        let lo = |a: usize| c[a].saturating_sub(1);
        let hi = |a: usize| (c[a] + 1).min(self.dims[a] - 1);
        for cz in lo(2)..=hi(2) {
            for cy in lo(1)..=hi(1) {
                f(self.run(cy, cz, lo(0), hi(0)));
            }
        }
    }

    /// Calls `f(run)` for each run of binned beads in the cells that the box of half-width
    /// `reach` (m) about point `p` overlaps (widened by 10⁻⁹ of itself, far beyond the
    /// rounding of the coordinates): a bead within `reach` of `p` is in one of them, as a
    /// bead's cell is a non-decreasing function of each coordinate (beads outside the grid
    /// clamped into its edge cells).
    #[inline(always)]
    pub fn for_each_run_within(&self, p: [f64; 3], reach: f64, mut f: impl FnMut(&[u32])) {
        let reach = reach * (1.0 + 1e-9);
        let lo_p = [p[0] - reach, p[1] - reach, p[2] - reach];
        let hi_p = [p[0] + reach, p[1] + reach, p[2] + reach];
        let (lo, hi) = (self.cell_of(lo_p), self.cell_of(hi_p));
        for cz in lo[2]..=hi[2] {
            for cy in lo[1]..=hi[1] {
                f(self.run(cy, cz, lo[0], hi[0]));
            }
        }
    }

    /// Calls `f(run, own)` for each run of binned beads in the forward half of the 27
    /// cells around point `p`, the cells (dx, dy, dz) after (0, 0, 0) in the order z, y, x,
    /// and the cell of `p` itself (`own` true for that run): two cells of the grid are
    /// each in the other's forward half exactly when they are not the same and adjacent,
    /// so each pair of beads in adjacent cells is seen from one of them, and a pair in one
    /// cell from both (the caller keeps one).
    #[inline(always)]
    pub fn for_each_forward_run(&self, p: [f64; 3], mut f: impl FnMut(&[u32], bool)) {
        let c = self.cell_of(p);
        let lo = |a: usize| c[a].saturating_sub(1);
        let hi = |a: usize| (c[a] + 1).min(self.dims[a] - 1);
        f(self.run(c[1], c[2], c[0], c[0]), true);
        if c[0] + 1 < self.dims[0] {
            f(self.run(c[1], c[2], c[0] + 1, c[0] + 1), false);
        }
        if c[1] + 1 < self.dims[1] {
            f(self.run(c[1] + 1, c[2], lo(0), hi(0)), false);
        }
        if c[2] + 1 < self.dims[2] {
            for cy in lo(1)..=hi(1) {
                f(self.run(cy, c[2] + 1, lo(0), hi(0)), false);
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
    /// Cutoff 2R + 2·base of the last build (m): the cutoff of a pair of two beads whose
    /// skin is the base skin (the grid's cells are no smaller).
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
    /// The blocks of pairs of [`VerletList::sort_by_gap`]: block b is
    /// `pairs[blocks[b]..blocks[b + 1]]`.
    pub blocks: Vec<usize>,
    /// After [`VerletList::sort_by_gap`]: the pairs of block b in gap bin k (gap at the
    /// build over the pair's two skins, (|ra − rb| − 2R) / (s_a + s_b), in [k, k + 1) /
    /// GAP_BINS; touching pairs in bin 0) are `pairs[bin_end[b][k − 1]..bin_end[b][k]]`
    /// (from `blocks[b]` for k = 0).
    pub bin_end: Vec<[usize; GAP_BINS]>,
    /// The width of a gap bin in units of the pair's skins: 1 / GAP_BINS; 0 when the pairs
    /// are not sorted by gap.
    pub bin_width: f64,
}

/// `s` cut at the ascending `bounds` (first 0, last `s.len()`): the slices
/// `s[bounds[k]..bounds[k + 1]]`, for parallel loops over disjoint parts.
pub(crate) fn split_by<'a, T>(mut s: &'a mut [T], bounds: &[usize]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(bounds.len().saturating_sub(1));
    for w in bounds.windows(2) {
        let (h, t) = std::mem::take(&mut s).split_at_mut(w[1] - w[0]);
        out.push(h);
        s = t;
    }
    out
}

/// Gap bins of [`VerletList::sort_by_gap`].
pub const GAP_BINS: usize = 8;

impl VerletList {
    /// Rebuilds the list from positions in storage order and a `grid` binned with them;
    /// `id` gives each stored bead's id, `skin` its own skin s_i (m): the list holds every
    /// pair closer than `contact` + s_i + s_j. Every skin is at least `base`, and the
    /// grid's cells are no smaller than `contact` + 2·`base`. Carries the history of the
    /// pairs that stay in the list (matched by ids, so the storage order may have changed
    /// since the last build).
    ///
    /// The beads whose skin is `base` (*narrow*: all but the few fast ones) find their
    /// pairs among themselves from the half stencil, with the one cutoff `contact` +
    /// 2·`base`; a *wide* bead (skin above `base`) finds all its pairs itself, in the
    /// cells within `contact` + s_i + max s of it (its pairs with narrow beads, and those
    /// with wide beads of a higher storage index). The narrow beads' search reads the
    /// wide beads' x as NaN, so that it finds none of them.
    #[allow(clippy::too_many_arguments)]
    pub fn rebuild(
        &mut self,
        grid: &CellGrid,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        id: &[u32],
        contact: f64,
        skin: &[f64],
        base: f64,
    ) {
        let n = x.len();
        let cutoff = contact + 2.0 * base;
        let c2 = cutoff * cutoff;
        let wide = |i: usize| skin[i] > base;
        let widest = skin.iter().copied().fold(base, f64::max);
        let any_wide = widest > base;
        // x with NaN at the wide beads, for the narrow beads' search (a copy only when
        // some bead is wide).
        let x_narrow: std::borrow::Cow<[f64]> = if any_wide {
            x.iter()
                .zip(skin)
                .map(|(&x, &s)| if s > base { f64::NAN } else { x })
                .collect::<Vec<f64>>()
                .into()
        } else {
            x.into()
        };
        let xn: &[f64] = &x_narrow;
        // Each pair once, from a half stencil (the forward cells and the own cell, where
        // the lower storage index finds it), in parallel in fixed chunks of beads; then
        // each pair goes into the rows of both beads, and each row is sorted. A row's
        // entries are the key id(j) · 2³² + j, so that it sorts by id with plain integer
        // comparisons, and a row's content does not depend on the order it was filled in,
        // so the list does not depend on the chunking or the thread count. Candidates are
        // appended without a branch (the pair is written, the length grows by the test's
        // outcome): about one candidate in six is within the cutoff, a branch its predictor
        // misses often. The half stencil tests half the candidates of the 27 cells.
        let chunks: Vec<Vec<[u32; 2]>> = (0..n.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map(|c| {
                // `found[..len]` are the chunk's pairs; the buffer only grows (a resize
                // per run would clear the run's slots first).
                let mut found: Vec<[u32; 2]> = Vec::new();
                let mut len = 0usize;
                for i in c * ROW_CHUNK..n.min((c + 1) * ROW_CHUNK) {
                    let (xi, yi, zi) = (x[i], y[i], z[i]);
                    if any_wide && wide(i) {
                        let si = skin[i];
                        let reach = contact + si + widest;
                        grid.for_each_run_within([xi, yi, zi], reach, |run| {
                            if found.len() < len + run.len() {
                                found.resize((len + run.len()).max(2 * found.len()), [0; 2]);
                            }
                            for &j in run {
                                let ju = j as usize;
                                let dx = x[ju] - xi;
                                let dy = y[ju] - yi;
                                let dz = z[ju] - zi;
                                let cij = contact + si + skin[ju];
                                let keep = (dx * dx + dy * dy + dz * dz < cij * cij)
                                    & (ju != i)
                                    & (!wide(ju) | (ju > i));
                                found[len] = [i as u32, j];
                                len += usize::from(keep);
                            }
                        });
                        continue;
                    }
                    grid.for_each_forward_run([xi, yi, zi], |run, own| {
                        if found.len() < len + run.len() {
                            found.resize((len + run.len()).max(2 * found.len()), [0; 2]);
                        }
                        for &j in run {
                            let ju = j as usize;
                            let dx = xn[ju] - xi;
                            let dy = y[ju] - yi;
                            let dz = z[ju] - zi;
                            let keep = (dx * dx + dy * dy + dz * dz < c2) & (!own | (ju > i));
                            found[len] = [i as u32, j];
                            len += usize::from(keep);
                        }
                    });
                }
                found.truncate(len);
                found
            })
            .collect();
        let mut start = vec![0u32; n + 1];
        for &[i, j] in chunks.iter().flatten() {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let total = start[n] as usize;
        let mut keys = vec![0u64; total];
        let mut fill: Vec<u32> = start[..n].to_vec();
        let key = |b: u32| (u64::from(id[b as usize]) << 32) | u64::from(b);
        for &[i, j] in chunks.iter().flatten() {
            let (iu, ju) = (i as usize, j as usize);
            keys[fill[iu] as usize] = key(j);
            fill[iu] += 1;
            keys[fill[ju] as usize] = key(i);
            fill[ju] += 1;
        }
        let rows: Vec<usize> = (0..n).step_by(ROW_CHUNK).chain([n]).collect();
        let entry_bounds: Vec<usize> = rows.iter().map(|&r| start[r] as usize).collect();
        split_by(&mut keys, &entry_bounds)
            .into_par_iter()
            .zip(rows.par_windows(2))
            .for_each(|(part, r)| {
                let e0 = start[r[0]] as usize;
                for i in r[0]..r[1] {
                    part[start[i] as usize - e0..start[i + 1] as usize - e0].sort_unstable();
                }
            });
        let js: Vec<u32> = keys.par_iter().map(|&k| k as u32).collect();
        let jid: Vec<u32> = keys.par_iter().map(|&k| (k >> 32) as u32).collect();
        // The pairs, numbered in row order of their body a: row i's upper entries are
        // pairs base[i].. (a prefix sum). Each entry (j, i) of the other body b takes the
        // number of its entry (i, j), found in row j; and a pair that stays in the list
        // keeps its history, found in the upper part of its body a's old row (matched by
        // the b's id). All three fill disjoint ranges per row, so chunks of rows run in
        // parallel (the outcome does not depend on the chunking).
        let upper: Vec<u32> = (0..n)
            .into_par_iter()
            .map(|i| {
                let (s, e) = (start[i] as usize, start[i + 1] as usize);
                (s + jid[s..e].partition_point(|&g| g < id[i])) as u32
            })
            .collect();
        let mut base = Vec::with_capacity(n + 1);
        base.push(0u32);
        for i in 0..n {
            base.push(base[i] + start[i + 1] - upper[i]);
        }
        let n_pairs = base[n] as usize;
        let mut pair = vec![u32::MAX; js.len()];
        let mut pairs = vec![[0u32; 2]; n_pairs];
        let mut hist = vec![[0.0; 3]; n_pairs];
        let mut touching = vec![false; n_pairs];
        // The previous row of each bead, by id (when there is a previous list).
        let carry = self.start.len() == n + 1 && self.owner.len() == n;
        let mut old_row = vec![0u32; if carry { n } else { 0 }];
        for (r, &g) in self.owner.iter().enumerate().filter(|_| carry) {
            old_row[g as usize] = r as u32;
        }
        let pair_bounds: Vec<usize> = rows.iter().map(|&r| base[r] as usize).collect();
        let parts: Vec<_> = split_by(&mut pair, &entry_bounds)
            .into_iter()
            .zip(split_by(&mut pairs, &pair_bounds))
            .zip(split_by(&mut hist, &pair_bounds))
            .zip(split_by(&mut touching, &pair_bounds))
            .zip(rows.windows(2))
            .collect();
        parts
            .into_par_iter()
            .for_each(|((((pair, pairs), hist), touching), r)| {
                let (e0, p0) = (start[r[0]] as usize, base[r[0]] as usize);
                for i in r[0]..r[1] {
                    let (s, u, e) = (start[i] as usize, upper[i] as usize, start[i + 1] as usize);
                    for q in s..u {
                        let j = js[q] as usize;
                        let (uj, ej) = (upper[j] as usize, start[j + 1] as usize);
                        if let Ok(p) = jid[uj..ej].binary_search(&id[i]) {
                            pair[q - e0] = base[j] + p as u32;
                        }
                    }
                    let b0 = base[i] as usize;
                    for q in u..e {
                        let c = b0 + q - u;
                        pair[q - e0] = c as u32;
                        pairs[c - p0] = [i as u32, js[q]];
                    }
                    if carry {
                        let o = old_row[id[i] as usize] as usize;
                        let (os, oe) = (self.upper[o] as usize, self.start[o + 1] as usize);
                        let (mut a, mut b) = (os, u);
                        while a < oe && b < e {
                            match self.jid[a].cmp(&jid[b]) {
                                std::cmp::Ordering::Less => a += 1,
                                std::cmp::Ordering::Greater => b += 1,
                                std::cmp::Ordering::Equal => {
                                    let old = self.pair[a] as usize;
                                    hist[b0 + b - u - p0] = self.hist[old];
                                    touching[b0 + b - u - p0] = self.touching[old];
                                    a += 1;
                                    b += 1;
                                }
                            }
                        }
                    }
                }
            });
        // Not cleared: a pair's result is read only where the pair pass of the same step
        // found it touching, and so wrote it.
        self.pair_out.resize(pairs.len(), [0.0; 6]);
        // Carried with the history: a touching pair's history can be zero (a head-on
        // contact), so the history alone does not tell.
        self.touching = touching;
        self.start = start;
        self.j = js;
        self.jid = jid;
        self.owner = id.to_vec();
        self.hist = hist;
        self.upper = upper;
        self.pair = pair;
        self.pairs = pairs;
        self.cutoff = cutoff;
        // Not sorted by gap: one block, every pair tested.
        self.blocks = vec![0, self.pairs.len()];
        self.bin_end = vec![[self.pairs.len(); GAP_BINS]];
        self.bin_width = 0.0;
    }

    /// Renumbers the pairs by their gap at the build over their two skins, u = (|ra − rb|
    /// − `contact`) / (s_a + s_b) (positions and skins in storage order, as given to
    /// [`VerletList::rebuild`]; u < 1 for every listed pair), within each block of pairs
    /// `blocks[b]..blocks[b + 1]` (bounds in the row order of [`VerletList::rebuild`]): into
    /// [`GAP_BINS`] bins of width 1 / GAP_BINS, in row order within a bin; a touching
    /// pair goes to bin 0 whatever its gap. A pair whose gap exceeds the sum of its two
    /// beads' displacements since the build cannot touch, and when no bead has moved more
    /// than ρ times its own skin, d_a + d_b ≤ ρ (s_a + s_b): only the leading bins of each
    /// block that ρ reaches need a distance test ([`VerletList::bins_within`],
    /// [`VerletList::checked_bounds`]), and a pair once tested stays tested until the next
    /// build (ρ only grows). Where the pairs are numbered does not change any result: each
    /// pair's work is its own. Sorting within blocks keeps each block's pairs among the
    /// rows it had, so the pair pass's threads keep to their parts of the bead arrays.
    pub fn sort_by_gap(
        &mut self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        contact: f64,
        skin: &[f64],
        blocks: Vec<usize>,
    ) {
        let width = 1.0 / GAP_BINS as f64;
        let bin: Vec<u8> = self
            .pairs
            .par_iter()
            .zip(&self.touching)
            .map(|(&[a, b], &touching)| {
                let (a, b) = (a as usize, b as usize);
                let (dx, dy, dz) = (x[b] - x[a], y[b] - y[a], z[b] - z[a]);
                let gap = ((dx * dx + dy * dy + dz * dz).sqrt() - contact) / (skin[a] + skin[b]);
                if touching || gap.is_nan() || gap < 0.0 {
                    0
                } else {
                    // `as` saturates: a gap beyond the skins goes to the last bin.
                    ((gap / width) as usize).min(GAP_BINS - 1) as u8
                }
            })
            .collect();
        // Stable counting sort within each block (the blocks in parallel): new[c] for
        // each old pair number c.
        let mut new = vec![0u32; bin.len()];
        let bin_end: Vec<[usize; GAP_BINS]> = split_by(&mut new, &blocks)
            .into_par_iter()
            .zip(blocks.par_windows(2))
            .map(|(new, w)| {
                let mut end = [0usize; GAP_BINS];
                for &k in &bin[w[0]..w[1]] {
                    end[k as usize] += 1;
                }
                end[0] += w[0];
                for k in 1..GAP_BINS {
                    end[k] += end[k - 1];
                }
                let mut next: [usize; GAP_BINS] =
                    std::array::from_fn(|k| if k == 0 { w[0] } else { end[k - 1] });
                for (c, n) in (w[0]..w[1]).zip(new.iter_mut()) {
                    let k = bin[c] as usize;
                    *n = next[k] as u32;
                    next[k] += 1;
                }
                end
            })
            .collect();
        // Each block's pairs stay in the block: the moves run in parallel by block.
        fn place<T: Copy + Default + Send + Sync>(v: &mut Vec<T>, new: &[u32], blocks: &[usize]) {
            let mut out = vec![T::default(); v.len()];
            split_by(&mut out, blocks)
                .into_par_iter()
                .zip(blocks.par_windows(2))
                .for_each(|(out, w)| {
                    for c in w[0]..w[1] {
                        out[new[c] as usize - w[0]] = v[c];
                    }
                });
            *v = out;
        }
        place(&mut self.pairs, &new, &blocks);
        place(&mut self.hist, &new, &blocks);
        place(&mut self.touching, &new, &blocks);
        self.pair.par_iter_mut().for_each(|m| *m = new[*m as usize]);
        self.blocks = blocks;
        self.bin_end = bin_end;
        self.bin_width = width;
    }

    /// The number of leading bins of each block (after [`VerletList::sort_by_gap`]) that
    /// may hold a touching pair when no bead has moved more than `moved` times its own
    /// skin since the build: every bin whose lower bound is not above `moved`, with a
    /// margin of 10⁻⁶ of a bin, far above the rounding of the gaps and of `moved`. All of
    /// them before the list is sorted, or when `moved` is NaN.
    pub fn bins_within(&self, moved: f64) -> usize {
        if self.bin_width <= 0.0 || moved.is_nan() {
            return GAP_BINS;
        }
        let reach = moved + 1e-6 * self.bin_width;
        // Bin 0 always counts (k = 0 is not above a reach ≥ 0).
        (0..GAP_BINS)
            .take_while(|&k| k as f64 * self.bin_width <= reach)
            .count()
            .max(1)
    }

    /// The pairs to test when the leading `bins` bins of each block are: bounds
    /// `[s0, e0, s1, e1, …]`, block b's tested pairs being `pairs[sb..eb]` (s0 = 0, and
    /// `pairs[eb..sb+1]` are not tested).
    pub fn checked_bounds(&self, bins: usize) -> Vec<usize> {
        let k = bins.clamp(1, GAP_BINS) - 1;
        self.blocks
            .iter()
            .zip(&self.bin_end)
            .flat_map(|(&s, end)| [s, end[k]])
            .collect()
    }
}

/// All pairs (i < j) closer than `cutoff` (m), by O(N²) brute force (for tests).
pub fn brute_force_pairs(x: &[f64], y: &[f64], z: &[f64], cutoff: f64) -> Vec<(u32, u32)> {
    brute_force_pairs_with_skins(x, y, z, cutoff, &vec![0.0; x.len()])
}

/// All pairs (i < j) closer than `contact` + s_i + s_j (m), by O(N²) brute force (for
/// tests): the pairs of a Verlet list whose beads have the skins `skin`.
pub fn brute_force_pairs_with_skins(
    x: &[f64],
    y: &[f64],
    z: &[f64],
    contact: f64,
    skin: &[f64],
) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let (dx, dy, dz) = (x[j] - x[i], y[j] - y[i], z[j] - z[i]);
            let c = contact + skin[i] + skin[j];
            if dx * dx + dy * dy + dz * dz < c * c {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Beads at random in a 10 mm box (an LCG, fixed seed) and their list at cutoff 1.4 mm.
    fn random_list(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, VerletList) {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 1e-2
        };
        let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
        for _ in 0..n {
            x.push(next());
            y.push(next());
            z.push(next());
        }
        let mut grid = CellGrid::new([0.0; 3], [1e-2; 3], 1.4e-3);
        grid.bin(&x, &y, &z);
        let id: Vec<u32> = (0..n as u32).collect();
        let mut list = VerletList::default();
        list.rebuild(&grid, &x, &y, &z, &id, 1e-3, &vec![0.2e-3; n], 0.2e-3);
        (x, y, z, list)
    }

    /// The pairs (lower index first) of a list, sorted.
    fn listed(list: &VerletList) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = (0..list.start.len() - 1)
            .flat_map(|i| {
                list.j[list.start[i] as usize..list.start[i + 1] as usize]
                    .iter()
                    .filter(move |&&j| j as usize > i)
                    .map(move |&j| (i as u32, j))
            })
            .collect();
        out.sort_unstable();
        out
    }

    #[test]
    fn a_list_of_beads_with_their_own_skins_holds_exactly_the_pairs_within_their_two_skins() {
        let (x, y, z, uniform) = random_list(3000);
        let n = x.len();
        assert_eq!(
            listed(&uniform),
            brute_force_pairs(&x, &y, &z, 1.4e-3),
            "uniform skins"
        );
        // One bead in 20 wide, up to three base skins (their searches reach past the
        // 27 cells), in a fixed pattern; ids not in storage order.
        let skin: Vec<f64> = (0..n)
            .map(|i| {
                if i % 20 == 3 {
                    0.2e-3 * (1.0 + 2.0 * ((i * 7919) % 100) as f64 / 99.0)
                } else {
                    0.2e-3
                }
            })
            .collect();
        let id: Vec<u32> = (0..n as u32).rev().collect();
        let mut grid = CellGrid::new([0.0; 3], [1e-2; 3], 1.4e-3);
        grid.bin(&x, &y, &z);
        let mut list = VerletList::default();
        list.rebuild(&grid, &x, &y, &z, &id, 1e-3, &skin, 0.2e-3);
        let brute = brute_force_pairs_with_skins(&x, &y, &z, 1e-3, &skin);
        assert!(
            brute.len() > listed(&uniform).len(),
            "the wide beads add pairs"
        );
        assert_eq!(listed(&list), brute);
        // Every entry (i, j) names the pair of i and j, rows sorted by id, each pair once.
        for i in 0..n {
            let row = &list.jid[list.start[i] as usize..list.start[i + 1] as usize];
            assert!(
                row.windows(2).all(|w| w[0] < w[1]),
                "row {i} not sorted by id"
            );
            for q in list.start[i] as usize..list.start[i + 1] as usize {
                let [a, b] = list.pairs[list.pair[q] as usize];
                let j = list.j[q];
                assert!([a, b] == [i as u32, j] || [a, b] == [j, i as u32]);
                assert!(id[a as usize] < id[b as usize], "body a is the lower id");
            }
        }
        assert_eq!(list.pairs.len(), brute.len());
    }

    fn gap(x: &[f64], y: &[f64], z: &[f64], [a, b]: [u32; 2]) -> f64 {
        let (a, b) = (a as usize, b as usize);
        ((x[b] - x[a]).powi(2) + (y[b] - y[a]).powi(2) + (z[b] - z[a]).powi(2)).sqrt() - 1e-3
    }

    /// Three blocks of unequal sizes.
    fn blocks(pairs: usize) -> Vec<usize> {
        vec![0, pairs / 5, pairs / 2, pairs]
    }

    #[test]
    fn pairs_sorted_by_gap_keep_their_entries_history_and_block_and_lie_in_their_bins() {
        let (x, y, z, mut list) = random_list(3000);
        // Mark every 7th pair touching, with a history that names it.
        for (c, &[a, b]) in list.pairs.iter().enumerate() {
            if c % 7 == 0 {
                list.hist[c] = [a as f64, b as f64, 1.0];
                list.touching[c] = true;
            }
        }
        let bounds = blocks(list.pairs.len());
        let block_sets = |l: &VerletList| -> Vec<std::collections::BTreeSet<[u32; 2]>> {
            bounds
                .windows(2)
                .map(|w| l.pairs[w[0]..w[1]].iter().copied().collect())
                .collect()
        };
        let before = block_sets(&list);
        let skin = vec![0.2e-3; x.len()];
        list.sort_by_gap(&x, &y, &z, 1e-3, &skin, bounds.clone());
        assert_eq!(before, block_sets(&list), "a pair left its block");
        assert!(list.pairs.len() > 1000, "{} pairs", list.pairs.len());
        // Every entry (i, j) names the pair of i and j.
        for i in 0..x.len() {
            for q in list.start[i] as usize..list.start[i + 1] as usize {
                let [a, b] = list.pairs[list.pair[q] as usize];
                let j = list.j[q];
                assert!([a, b] == [i as u32, j] || [a, b] == [j, i as u32]);
            }
        }
        // Gaps over the two skins (0.4 mm) in bins of 1/8.
        let w = 0.4e-3 / GAP_BINS as f64;
        for (blk, end) in list.bin_end.iter().enumerate() {
            let mut lo = bounds[blk];
            let mut bins_used = 0;
            for (k, &e) in end.iter().enumerate() {
                bins_used += usize::from(e > lo);
                for c in lo..e {
                    let [a, b] = list.pairs[c];
                    if list.touching[c] {
                        assert_eq!(k, 0, "a touching pair outside bin 0");
                        assert_eq!(list.hist[c], [a as f64, b as f64, 1.0], "history moved");
                    } else {
                        assert_eq!(list.hist[c], [0.0; 3]);
                        let g = gap(&x, &y, &z, [a, b]);
                        let (glo, ghi) = (k as f64 * w, (k + 1) as f64 * w);
                        assert!(
                            (g < 0.0 && k == 0) || (g >= glo && (g < ghi || k == GAP_BINS - 1)),
                            "pair {c} gap {g} in bin {k}"
                        );
                    }
                }
                lo = e;
            }
            assert_eq!(lo, bounds[blk + 1]);
            assert_eq!(bins_used, GAP_BINS, "every bin holds pairs here");
        }
    }

    #[test]
    fn the_checked_pairs_include_every_pair_whose_gap_is_within_the_displacement() {
        let (x, y, z, mut list) = random_list(3000);
        let all = vec![0, list.pairs.len()];
        assert_eq!(
            list.checked_bounds(list.bins_within(0.0)),
            all,
            "unsorted: all"
        );
        let bounds = blocks(list.pairs.len());
        list.sort_by_gap(&x, &y, &z, 1e-3, &vec![0.2e-3; x.len()], bounds.clone());
        let mut prev = 0;
        for moved in [
            0.0,
            1e-9,
            0.05e-3,
            0.0500001e-3,
            0.13e-3,
            0.2e-3,
            0.39e-3,
            0.4e-3,
        ] {
            // Each bead has moved at most moved / 0.4 mm of its skin (0.2 mm): a pair's
            // two beads at most `moved` in all.
            let bins = list.bins_within(moved / 0.4e-3);
            assert!(bins >= prev, "the checked bins grow with the displacement");
            prev = bins;
            let checked = list.checked_bounds(bins);
            assert_eq!(checked.len(), 2 * (bounds.len() - 1));
            let tested = |c: usize| checked.chunks(2).any(|r| r[0] <= c && c < r[1]);
            let mut count = 0;
            for (c, &p) in list.pairs.iter().enumerate() {
                count += usize::from(tested(c));
                if gap(&x, &y, &z, p) <= moved {
                    assert!(
                        tested(c),
                        "moved {moved}: pair {c} of gap within it is left out"
                    );
                }
            }
            assert!(
                count < list.pairs.len() || moved >= 0.35e-3,
                "moved {moved}: all"
            );
        }
        assert_eq!(list.bins_within(f64::NAN), GAP_BINS);
    }
}
