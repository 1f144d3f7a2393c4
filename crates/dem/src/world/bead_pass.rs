//! The bead pass: each bead of a block sums its touching pairs (in row order) and the six
//! walls, then kicks and drifts; a free bead (no pair, no wall) with gravity alone.

use std::sync::atomic::Ordering;

use super::max_nan;
use super::{ForceCtx, cross};
use crate::error::StepError;

/// Half a kick: velocity and spin `v` advanced by the force and torque `f` over δt/2
/// (`hv` = δt/(2m), `hw` = δt/(2I)). Written as lanes 0–3 and 4–5, which the compiler
/// turns into one 4-wide and one 2-wide operation (fewer instructions than six scalar lines;
/// the same operations per lane, so the same bits).
#[inline(always)]
fn kick(v: &[f64; 6], f: &[f64; 6], hv: f64, hw: f64) -> [f64; 6] {
    let lo: [f64; 4] = std::array::from_fn(|c| v[c] + [hv, hv, hv, hw][c] * f[c]);
    let hi: [f64; 2] = std::array::from_fn(|c| v[4 + c] + hw * f[4 + c]);
    [lo[0], lo[1], lo[2], lo[3], hi[0], hi[1]]
}

/// Mutable view of one block of beads for the force pass.
pub(super) struct ForceBlock<'a> {
    pub(super) first: usize,
    pub(super) wall_hist: &'a mut [[[f64; 3]; 6]],
    pub(super) wall_touch: &'a mut [u8],
    pub(super) vel: [&'a mut [f64]; 6],
    /// v(t − δt/2), ω(t − δt/2) of the block's beads, overwritten in place with
    /// v(t + δt/2), ω(t + δt/2) (the pair pass, which reads the neighbours' values, is over).
    pub(super) half: &'a mut [[f64; 6]],
    pub(super) pos3_next: &'a mut [[f64; 3]],
    /// The block's scratch list of the beads that may be busy, kept from step to step (a
    /// fresh one per step was zeroed and freed at every step: 3 % of the instructions of
    /// a clustered step).
    pub(super) maybe: &'a mut Vec<u32>,
}

/// What a block of the force pass reports.
pub(super) struct BlockOut {
    /// The largest squared displacement in the block over the bead's squared skin (a NaN
    /// stored as ∞).
    pub(super) max_ratio2: f64,
    pub(super) error: Option<StepError>,
}

impl ForceCtx<'_> {
    /// The bead pass over one block; `INITIAL`: keep the given v(t) (the first force
    /// evaluation); `STORE_VEL`: write v(t) (constants, so that the loop has no test of
    /// them).
    // `!(s <= m)` is meant: it is true for a NaN.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub(super) fn run_block<const INITIAL: bool, const STORE_VEL: bool>(
        &self,
        b: ForceBlock,
    ) -> BlockOut {
        let k = &self.k;
        let w = &self.walls;
        let mut error: Option<StepError> = None;
        let mut max_ratio2 = 0.0f64;
        let [bvx, bvy, bvz, bwx, bwy, bwz] = b.vel;
        let hv = 0.5 * k.dt * k.inv_m;
        let hw = 0.5 * k.dt * k.inv_i;
        let g = [
            k.mass * k.gravity[0],
            k.mass * k.gravity[1],
            k.mass * k.gravity[2],
        ];
        // The block's slices of the per-bead inputs, cut once (the loop then indexes
        // them without bounds checks: equal lengths are asserted here).
        let n = b.wall_touch.len();
        let range = b.first..b.first + n;
        let (pos3, x_ref) = (&self.pos3[range.clone()], &self.x_ref[range.clone()]);
        let near_walls = &self.near_walls[range.clone()];
        let in_contact = &self.in_contact[range];
        assert!(b.wall_hist.len() == n && b.half.len() == n && b.pos3_next.len() == n);
        assert!(
            [&bvx, &bvy, &bvz, &bwx, &bwy, &bwz]
                .iter()
                .all(|a| a.len() == n)
        );
        let first = b.first;
        let (half, pos3_next) = (b.half, b.pos3_next);
        // The kick, drift and checks of bead l, given its force and torque `f` and the
        // deepest wall overlap. Written twice by a macro (a closure was not inlined): for
        // a free bead `f` is the loop-invariant gravity alone, which the compiler folds.
        macro_rules! integrate {
            ($l:expr, $f:expr, $max_wall:expr, $spin_check:expr) => {{
                let (l, f, max_wall): (usize, [f64; 6], f64) = ($l, $f, $max_wall);
                let p = pos3[l];
                let h = half[l];
                let v: [f64; 6] = if INITIAL {
                    [bvx[l], bvy[l], bvz[l], bwx[l], bwy[l], bwz[l]]
                } else {
                    kick(&h, &f, hv, hw)
                };
                if STORE_VEL {
                    bvx[l] = v[0];
                    bvy[l] = v[1];
                    bvz[l] = v[2];
                    bwx[l] = v[3];
                    bwy[l] = v[4];
                    bwz[l] = v[5];
                }
                let hn = kick(&v, &f, hv, hw);
                half[l] = hn;
                let q = [
                    p[0] + k.dt * hn[0],
                    p[1] + k.dt * hn[1],
                    p[2] + k.dt * hn[2],
                ];
                pos3_next[l] = q;
                let r0 = &x_ref[l];
                let (dx, dy, dz) = (q[0] - r0[0], q[1] - r0[1], q[2] - r0[2]);
                // The squared displacement over the squared skin (r0[3] = 1/s²).
                let d2 = (dx * dx + dy * dy + dz * dz) * r0[3];
                // A non-finite x(t), v(t) or force makes x(t + δt) (through v(t + δt/2)) or
                // ω(t + δt/2) non-finite. `s` is d2 when the spin is finite and NaN when
                // not (∞·0 and NaN·0 are NaN; d2 ≥ 0, so d2 + (±0) = d2), and one test of
                // it passes most beads: those that move less than the block's largest and
                // are finite (a NaN fails `<=`). Without `$spin_check` the spin is known
                // finite and `s` is d2 (8 instructions less per bead).
                let s = if $spin_check {
                    d2 + (hn[3] + hn[4] + hn[5]) * 0.0
                } else {
                    d2
                };
                if !(s <= max_ratio2) || max_wall > k.max_overlap {
                    // A NaN counts as +∞.
                    max_ratio2 = max_nan(max_ratio2, d2);
                    if (max_wall > k.max_overlap || !s.is_finite()) && error.is_none() {
                        // `diagnose` names what is wrong.
                        error = self.diagnose(first + l, f, v);
                    }
                }
            }};
        }
        let g6 = [g[0], g[1], g[2], 0.0, 0.0, 0.0];
        // The box inside which no bead touches a wall: its centre and half-widths, shrunk
        // by a margin far above the rounding of the wall distances below (so that the
        // test is conservative).
        let margin = k.r * (1.0 + 1e-9);
        let centre: [f64; 3] = std::array::from_fn(|a| 0.5 * (w.pos[2 * a] + w.pos[2 * a + 1]));
        let reach: [f64; 3] =
            std::array::from_fn(|a| 0.5 * (w.pos[2 * a + 1] - w.pos[2 * a]) - margin);
        // Pass A: the forces of the beads in contact or near a wall (out of line, a call
        // per bead), in bead order. Pass B then integrates every bead. Loops with calls
        // keep few values in registers, so the calls have a loop of their own: the test
        // of every bead (bit 0 of `busy`: contact, bit 1: near a wall) and pass B have
        // none (fewer instructions than with the calls inside the test loop).
        //
        // The test first gathers the beads that may be busy (a touching pair, a wall
        // flagged at the list build, a wall contact at the last step) from bytes alone and
        // without a branch (each bead's index is written, the count advances by the test),
        // then tests their distances: most beads of a cluster are far from every wall, and
        // reading their positions for the test cost more than the bytes.
        // Every slot up to `count` is written before it is read: the old contents stay.
        let maybe = &mut *b.maybe;
        if maybe.len() < n {
            maybe.resize(n, 0);
        }
        let mut count = 0usize;
        for l in 0..n {
            maybe[count] = l as u32;
            let flags =
                near_walls[l] | b.wall_touch[l] | u8::from(in_contact[l].load(Ordering::Relaxed));
            count += usize::from(flags != 0);
        }
        let mut busy: Vec<(u32, u8)> = Vec::with_capacity(count);
        for &l in &maybe[..count] {
            let l = l as usize;
            let p = pos3[l];
            // Most of them are far from every wall: one branch (non-short-circuit `|`)
            // before the six. A bead without bit 1 is far from the pistons at any phase,
            // one without bit 0 from the fixed walls.
            let near_piston = near_walls[l] & 2 != 0 && (p[0] - centre[0]).abs() > reach[0];
            let near_wall = near_piston
                || (near_walls[l] & 1 != 0
                    && (((p[1] - centre[1]).abs() > reach[1])
                        | ((p[2] - centre[2]).abs() > reach[2])));
            let contact = in_contact[l].load(Ordering::Relaxed);
            if contact || near_wall || b.wall_touch[l] != 0 {
                busy.push((l as u32, u8::from(contact) | (u8::from(near_wall) << 1)));
            }
        }
        let forced: Vec<(u32, [f64; 6], f64)> = busy
            .into_iter()
            .map(|(l, bits)| {
                let (l, contact, near_wall) = (l as usize, bits & 1 != 0, bits & 2 != 0);
                if contact {
                    in_contact[l].store(false, Ordering::Relaxed);
                }
                let (f, max_wall) = self.bead_forces(
                    b.first + l,
                    &half[l],
                    contact,
                    near_wall,
                    g6,
                    &mut b.wall_hist[l],
                    &mut b.wall_touch[l],
                );
                (l as u32, f, max_wall)
            })
            .collect();
        // Pass B. `next` is the next bead of `forced` (n past its end).
        let at = |k: usize| forced.get(k).map_or(n, |e| e.0 as usize);
        let (mut k, mut next) = (0, at(0));
        for l in 0..n {
            if l == next {
                let (_, f, max_wall) = forced[k];
                k += 1;
                next = at(k);
                integrate!(l, f, max_wall, true);
            } else {
                // A free bead: no pair, no wall now or at the last step. Its torque is
                // zero, so ω(t + δt/2) = ω(t − δt/2) + hw·0 is finite when that was,
                // and that was checked: at the step that last gave this bead a torque,
                // or at the first evaluation (`INITIAL`, from the given state) where the
                // spin is checked for every bead.
                integrate!(l, g6, f64::NEG_INFINITY, INITIAL);
            }
        }
        BlockOut { max_ratio2, error }
    }

    /// The force and torque on bead i (storage index), a bead with touching pairs
    /// (`contact`) or near a wall (`near_wall`) or touching one at the last step: `g6`
    /// plus its pairs (in row order) and walls; and the deepest wall overlap. Updates the
    /// bead's wall histories and touch bits.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn bead_forces(
        &self,
        i: usize,
        h: &[f64; 6],
        contact: bool,
        near_wall: bool,
        g6: [f64; 6],
        wall_hist: &mut [[f64; 3]; 6],
        wall_touch: &mut u8,
    ) -> ([f64; 6], f64) {
        let k = &self.k;
        let w = &self.walls;
        let p = self.pos3[i];
        let mut f = g6;
        // A bead without touching pairs adds nothing: skip its row.
        if contact {
            let (s, u, e) = (
                self.start[i] as usize,
                self.upper[i] as usize,
                self.start[i + 1] as usize,
            );
            // Row order (sorted by j): the lower neighbours' pairs, seen from body b…
            for q in s..u {
                let m = self.pair[q] as usize;
                if self.touching[m] {
                    let po = &self.pair_out[m];
                    for c in 0..3 {
                        f[c] -= po[c];
                        f[3 + c] += po[3 + c];
                    }
                }
            }
            // …then the upper ones, from body a.
            for q in u..e {
                let m = self.pair[q] as usize;
                if self.touching[m] {
                    let po = &self.pair_out[m];
                    for c in 0..3 {
                        f[c] += po[c];
                        f[3 + c] += po[3 + c];
                    }
                }
            }
        }
        // The six walls: lo walls (even index) push +axis, hi walls push −axis.
        let mut max_wall = f64::NEG_INFINITY;
        let mut touch = 0u8;
        if near_wall {
            for wi in 0..6usize {
                let axis = wi / 2;
                let dist = if wi.is_multiple_of(2) {
                    p[axis] - w.pos[wi]
                } else {
                    w.pos[wi] - p[axis]
                };
                if dist < k.r {
                    touch |= 1 << wi;
                    let (fw, tw, delta) = self.wall_contact(h, wi, dist, &mut wall_hist[wi]);
                    for c in 0..3 {
                        f[c] += fw[c];
                        f[3 + c] += tw[c];
                    }
                    max_wall = max_wall.max(delta);
                }
            }
        }
        let gone = *wall_touch & !touch;
        if gone != 0 {
            for wi in 0..6usize {
                if gone & (1 << wi) != 0 {
                    wall_hist[wi] = [0.0; 3];
                }
            }
        }
        *wall_touch = touch;
        (f, max_wall)
    }

    /// Contact of a bead with velocity and spin `h` (v(t − δt/2), ω(t − δt/2)) with wall
    /// `wi` at distance `dist` < R from it.
    #[inline(never)]
    fn wall_contact(
        &self,
        h: &[f64; 6],
        wi: usize,
        dist: f64,
        xi: &mut [f64; 3],
    ) -> ([f64; 3], [f64; 3], f64) {
        let k = &self.k;
        let w = &self.walls;
        let axis = wi / 2;
        let delta = k.r - dist;
        let mut n = [0.0; 3];
        n[axis] = if wi.is_multiple_of(2) { -1.0 } else { 1.0 };
        let mut vw = [0.0; 3];
        if wi == 0 {
            vw[0] = w.v_lo;
        } else if wi == 1 {
            vw[0] = w.v_hi;
        }
        let rot = cross([k.r * h[3], k.r * h[4], k.r * h[5]], n);
        let v_rel = [
            h[0] - vw[0] + rot[0],
            h[1] - vw[1] + rot[1],
            h[2] - vw[2] + rot[2],
        ];
        let out = k.law.force(&k.pw, delta, n, v_rel, xi, k.dt);
        let tq = cross([k.r * n[0], k.r * n[1], k.r * n[2]], out.f_t);
        (out.force, tq, delta)
    }
}
