//! Packing-fraction profile along x: each bead's volume split exactly between the slices it
//! straddles (sphere–slab intersection), SPEC §2.

use std::f64::consts::PI;

use crate::Frame;

/// Volume (m³) of the part of a sphere of radius `r` centred at `center` (along x) that lies
/// between the planes `x = lo` and `x = hi` (`lo ≤ hi`).
///
/// With `t` measured from the centre and clamped to `[−r, r]`, the volume below the plane `t` is
/// the cap integral `V(t) = π (r² t − t³/3 + 2r³/3)` (∫ π (r² − s²) ds from −r to t), so the slab
/// holds `V(hi − c) − V(lo − c)`. A plane outside the sphere clamps to the full or empty sphere.
pub fn sphere_slab_volume(center: f64, r: f64, lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        return 0.0;
    }
    below_plane(hi - center, r) - below_plane(lo - center, r)
}

/// `V(t) = π (r² t − t³/3 + 2r³/3)`, the sphere volume on the `x < c + t` side of a plane.
fn below_plane(t: f64, r: f64) -> f64 {
    let t = t.clamp(-r, r);
    PI * (r * r * t - t * t * t / 3.0 + 2.0 * r * r * r / 3.0)
}

/// Edge `j` (0..=k) of `k` equal slices over `[lo, hi]`: `lo + j (hi − lo)/k`, the last edge
/// exactly `hi` (the edges of `numpy.linspace(lo, hi, k + 1)`).
#[inline]
pub(crate) fn slice_edge(lo: f64, hi: f64, k: usize, j: usize) -> f64 {
    if j >= k {
        hi
    } else {
        lo + j as f64 * ((hi - lo) / k as f64)
    }
}

/// Packing-fraction profile of one frame over `[lo, hi]` along x in `k` equal slices: the
/// sphere material in each slice (exact sphere–slab intersection, so a bead straddling two
/// slices counts in both) over the slice volume `(hi − lo)/k × cross-section of the walls`.
/// Material outside `[lo, hi]` is not counted. Returns `k` values (dimensionless); empty for
/// `k = 0` or `hi ≤ lo`.
pub fn packing_profile(frame: &Frame, lo: f64, hi: f64, k: usize) -> Vec<f64> {
    let mut out = vec![0.0; k];
    add_packing_profile(frame, lo, hi, &mut out, 1.0);
    out
}

/// Adds `weight ×` the packing-fraction profile of `frame` over `[lo, hi]` into `out`
/// (`out.len()` slices). The cost is O(N · slices per bead): ~µs per thousand beads.
pub fn add_packing_profile(frame: &Frame, lo: f64, hi: f64, out: &mut [f64], weight: f64) {
    let k = out.len();
    if k == 0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return;
    }
    let width = (hi - lo) / k as f64;
    let scale = weight / (width * frame.walls.cross_section());
    let last = (k - 1) as f64;
    for (&c, &r) in frame.x.iter().zip(frame.radius) {
        if c + r <= lo || c - r >= hi {
            continue;
        }
        // First and last slice the sphere can touch; clamped, so rounding never skips material.
        let j0 = ((c - r - lo) / width).floor().clamp(0.0, last) as usize;
        let j1 = ((c + r - lo) / width).floor().clamp(0.0, last) as usize;
        let mut below = below_plane(slice_edge(lo, hi, k, j0) - c, r);
        for j in j0..=j1 {
            let above = below_plane(slice_edge(lo, hi, k, j + 1) - c, r);
            out[j] += (above - below) * scale;
            below = above;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Walls;

    #[test]
    fn sphere_slab_volume_of_a_half_and_a_whole_sphere() {
        let r = 5e-4;
        let full = 4.0 / 3.0 * PI * r * r * r;
        assert!((sphere_slab_volume(0.0, r, -1.0, 1.0) - full).abs() < 1e-15 * full);
        assert!((sphere_slab_volume(0.0, r, 0.0, 1.0) - 0.5 * full).abs() < 1e-15 * full);
        assert_eq!(sphere_slab_volume(0.0, r, 1.0, 2.0), 0.0);
    }

    #[test]
    fn profile_of_one_bead_in_the_middle_of_a_slice_is_its_volume_over_the_slice() {
        let walls = Walls {
            x_lo: 0.0,
            x_hi: 0.004,
            y_lo: 0.0,
            y_hi: 0.001,
            z_lo: 0.0,
            z_hi: 0.001,
        };
        let (x, y, z, r) = ([0.0015], [0.0005], [0.0005], [5e-4]);
        let f = Frame {
            time: 0.0,
            x: &x,
            y: &y,
            z: &z,
            radius: &r,
            walls,
        };
        let p = packing_profile(&f, 0.0, 0.004, 4);
        let expect = PI / 6.0; // a 1 mm sphere in a 1 mm cube
        assert!((p[1] - expect).abs() < 1e-14, "{p:?}");
        assert_eq!((p[0], p[2], p[3]), (0.0, 0.0, 0.0));
    }
}
