//! What the step does not need: energies, overlaps and contact counts, the pair forces
//! (Newton's third law), the LAMMPS dump of a frame, and the diagnosis of the bead that
//! made a step unstable.

use super::{ForceCtx, SPHERE_INERTIA_FACTOR, WALL_NAMES, World};
use crate::error::StepError;

impl World {
    /// Kinetic energy, translational + rotational: Σ ½ m v² + ½ I ω² (J).
    pub fn kinetic_energy(&self) -> f64 {
        let i_m = SPHERE_INERTIA_FACTOR * self.k.mass * self.k.r * self.k.r;
        let mut e = 0.0;
        for i in 0..self.len() {
            let v = |c: usize| self.vel[c][i];
            let v2 = v(0) * v(0) + v(1) * v(1) + v(2) * v(2);
            let w2 = v(3) * v(3) + v(4) * v(4) + v(5) * v(5);
            e += 0.5 * self.k.mass * v2 + 0.5 * i_m * w2;
        }
        e
    }

    /// Elastic energy stored in the normal Hertz springs, Σ (2/5) kn δ^{5/2} over
    /// contacts (pairs once, walls) (J). The tangential springs are not included.
    pub fn elastic_energy(&self) -> f64 {
        let mut e = 0.0;
        self.for_each_overlap(|o| {
            let pc = if o.wall.is_some() {
                &self.k.pw
            } else {
                &self.k.pp
            };
            e += crate::contact::normal::hertz::hertz_energy(pc, o.delta);
        });
        e
    }

    /// Largest current overlap (m), over pairs and walls; 0 when nothing touches.
    pub fn max_overlap(&self) -> f64 {
        let mut m = 0.0f64;
        self.for_each_overlap(|o| m = m.max(o.delta));
        m
    }

    /// Number of current contacts (pairs once, plus bead–wall contacts).
    pub fn contact_count(&self) -> usize {
        let mut c = 0;
        self.for_each_overlap(|_| c += 1);
        c
    }

    /// Every current overlap: pairs (i < j) from the Verlet list, then walls.
    pub fn for_each_overlap(&self, mut f: impl FnMut(Overlap)) {
        let walls = self.walls();
        let d = 2.0 * self.k.r;
        let [x, y, z] = &self.pos;
        for i in 0..self.len() {
            // Bead i (an id) and its neighbours of higher id, in id order.
            let k = self.slot[i] as usize;
            let (u, e) = (self.list.upper[k] as usize, self.list.start[k + 1] as usize);
            for &j in &self.list.jid[u..e] {
                let j = j as usize;
                let (dx, dy, dz) = (x[j] - x[i], y[j] - y[i], z[j] - z[i]);
                let r2 = dx * dx + dy * dy + dz * dz;
                if r2 < d * d {
                    f(Overlap {
                        i,
                        j: Some(j),
                        wall: None,
                        delta: d - r2.sqrt(),
                    });
                }
            }
            let p = [x[i], y[i], z[i]];
            for (w, &wp) in walls.iter().enumerate() {
                let dist = if w.is_multiple_of(2) {
                    p[w / 2] - wp
                } else {
                    wp - p[w / 2]
                };
                if dist < self.k.r {
                    f(Overlap {
                        i,
                        j: None,
                        wall: Some(w),
                        delta: self.k.r - dist,
                    });
                }
            }
        }
    }

    /// Pair forces of every current particle–particle contact as evaluated by the
    /// kernel (without updating the history), from x(t) and the half-step velocities the
    /// engine holds between steps, v(t + δt/2): (i, j, force on i from j) for every
    /// ordered entry (i, j) of the list (diagnostic for Newton's third law).
    pub fn pair_forces(&self) -> Vec<(usize, usize, [f64; 3])> {
        let ctx = force_ctx!(
            self,
            self.wall_state(self.time()),
            false,
            &self.list.pair_out,
            &self.list.touching
        );
        let mut out = Vec::new();
        for g in 0..self.len() {
            let k = self.slot[g] as usize;
            for q in self.list.start[k] as usize..self.list.start[k + 1] as usize {
                let h = self.list.jid[q] as usize;
                let mut xi = self.list.hist[self.list.pair[q] as usize];
                if let Some((f, _t, _d)) = ctx.pair(k, self.list.j[q] as usize, &mut xi) {
                    out.push((g, h, f));
                }
            }
        }
        out
    }

    /// Writes one frame as LAMMPS text dump (`ITEM: TIME`, `ITEM: TIMESTEP`, `NUMBER OF ATOMS`,
    /// `BOX BOUNDS ff ff ff` = the walls at time(), `ATOMS id type x y z vx vy vz radius`),
    /// SI units, shortest round-trip precision; ids are 1-based, type 1.
    pub fn write_lammps_dump(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        crate::dump::write_frame(
            w,
            self.time(),
            self.step,
            self.walls(),
            [&self.pos[0], &self.pos[1], &self.pos[2]],
            [&self.vel[0], &self.vel[1], &self.vel[2]],
            &self.radius,
        )
    }
}

/// A current overlap, from [`World::for_each_overlap`].
#[derive(Debug, Clone, Copy)]
pub struct Overlap {
    /// Bead index.
    pub i: usize,
    /// Other bead (pairs, i < j).
    pub j: Option<usize>,
    /// Wall index in [`WALL_NAMES`] order.
    pub wall: Option<usize>,
    /// Overlap δ (m).
    pub delta: f64,
}

impl ForceCtx<'_> {
    /// Pair (i, j) evaluated with a = min(i, j) as body a: returns (force on i,
    /// torque on i, overlap), or None (and clears the history) when not touching.
    #[inline(always)]
    fn pair(&self, i: usize, j: usize, xi: &mut [f64; 3]) -> Option<([f64; 3], [f64; 3], f64)> {
        let k = &self.k;
        let (a, b) = if self.id[i] < self.id[j] {
            (i, j)
        } else {
            (j, i)
        };
        let (dv, r2) = self.separation(a, b);
        let d = 2.0 * k.r;
        if r2 >= d * d {
            if *xi != [0.0; 3] {
                *xi = [0.0; 3];
            }
            return None;
        }
        Some(self.pair_contact(i, a, b, dv, r2, xi))
    }

    /// The first problem of bead i, if any (cold path: re-derives what the hot loop flagged).
    #[cold]
    pub(super) fn diagnose(&self, i: usize, f: [f64; 6], v: [f64; 6]) -> Option<StepError> {
        let k = &self.k;
        let p = self.pos3[i];
        let particle = self.id[i] as usize;
        let step = self.step;
        if !p.iter().all(|c| c.is_finite()) {
            return Some(StepError::NotFinite {
                step,
                particle,
                quantity: "position",
            });
        }
        for wi in 0..6usize {
            let axis = wi / 2;
            let dist = if wi.is_multiple_of(2) {
                p[axis] - self.walls.pos[wi]
            } else {
                self.walls.pos[wi] - p[axis]
            };
            if dist < 0.0 {
                return Some(StepError::OutsideCell {
                    step,
                    particle,
                    x: p[0],
                    y: p[1],
                    z: p[2],
                });
            }
            if k.r - dist > k.max_overlap {
                return Some(StepError::Overlap {
                    step,
                    particle,
                    other: WALL_NAMES[wi].to_string(),
                    overlap: k.r - dist,
                    limit: k.max_overlap,
                    fraction: k.max_overlap_fraction,
                    impact_speed: k.limit_speed_pw,
                });
            }
        }
        if !f.iter().all(|c| c.is_finite()) {
            return Some(StepError::NotFinite {
                step,
                particle,
                quantity: "force",
            });
        }
        if !v.iter().all(|c| c.is_finite()) {
            return Some(StepError::NotFinite {
                step,
                particle,
                quantity: "velocity",
            });
        }
        None
    }
}
