//! Voronoi cell volumes of the bead centres, bounded by the six walls at the frame's instant.
//!
//! Two backends with the same contract. The default, [`voronoi_volumes`], is granclust's own
//! cell clipping ([`crate::clipped_cell`], the voro++ method): as fast as the voro++ command
//! line and faster than meshless_voronoi (docs/benchmarks.md); per cell it agrees with voro++
//! (`reference/voronoi/`) to 1.7e-15 and with meshless_voronoi to 1e-14. It also handles beads exactly on a wall, which meshless_voronoi refuses.
//!
//! [`voronoi_volumes_meshless`] keeps the crate the project chose first, `meshless_voronoi` 0.7.2 (the
//! Meshless Voronoi algorithm of Ray et al. 2018, with arbitrary-precision predicates for
//! degeneracies), as an independent cross-check. It clips every cell by the cuboid of the
//! walls exactly, so no mirror images are needed, and builds the cells in parallel with rayon
//! (the current rayon pool: install a 1-thread pool for single-threaded use). It agrees with
//! voro++ to ~2e-15 per cell (`tests/voronoi_reference.rs`).

use glam027::DVec3;
use meshless_voronoi::{Dimensionality, VoronoiIntegrator, integrals::VolumeIntegral};

use crate::{AnalysisError, Frame};

/// Relative tolerance on `|Σ cell volumes − wall volume| / wall volume`, checked on every frame
/// (an O(N) sum next to the O(N log N) tessellation). Exact cells meet it with round-off to spare
/// (~1e-15 measured at N = 5643); a missing or overlapping cell misses it by orders of magnitude.
pub const VOLUME_SUM_TOLERANCE: f64 = 1e-12;

/// Voronoi cell volume (m³) of every bead centre, the cells bounded by the six walls of the
/// frame, in the frame's bead order. Checks the frame first (a centre outside the walls is an
/// error) and checks that the cells fill the walls to [`VOLUME_SUM_TOLERANCE`].
pub fn voronoi_volumes(frame: &Frame) -> Result<Vec<f64>, AnalysisError> {
    frame.validate()?;
    voronoi_volumes_unchecked(frame)
}

/// [`voronoi_volumes`] for a frame already validated.
pub(crate) fn voronoi_volumes_unchecked(frame: &Frame) -> Result<Vec<f64>, AnalysisError> {
    let volumes = crate::clipped_cell::clipped_volumes(frame);
    check_volume_sum(frame, &volumes)?;
    Ok(volumes)
}

/// The caged fraction φ (SPEC §2) of a frame at `threshold` (Tcaged), as
/// [`crate::caging::caged_fraction`] of [`voronoi_volumes`] gives it, bit for bit, but with no
/// cell for the beads that cannot be caged: a bead whose cell is shown to hold more than
/// V_bead/threshold by a lower bound of it (the ball B(R) less the caps that its neighbours'
/// bisector planes and the walls cut off; at R = ρ*, (4/3)πρ*³ = V_bead/threshold, ρ* ≈ 0.76 d
/// at 0.285, with no neighbour within 2ρ* and no wall within ρ*, the ball itself) has a local
/// packing fraction of at most the threshold (the pre-filter of `clipped_cell`). Checks the
/// frame first. The cells it builds are checked to be finite, positive and together no larger
/// than the walls' volume (the full sum check of [`voronoi_volumes`] needs every cell; it runs
/// when no bead was skipped).
pub fn caged_fraction_prefiltered(frame: &Frame, threshold: f64) -> Result<f64, AnalysisError> {
    frame.validate()?;
    caged_fraction_prefiltered_unchecked(frame, threshold)
}

/// [`caged_fraction_prefiltered`] for a frame already validated.
pub(crate) fn caged_fraction_prefiltered_unchecked(
    frame: &Frame,
    threshold: f64,
) -> Result<f64, AnalysisError> {
    let volumes = crate::clipped_cell::clipped_volumes_cageable(frame, threshold);
    let built: Vec<f64> = volumes.iter().copied().filter(|v| !v.is_nan()).collect();
    if built.len() == volumes.len() {
        check_volume_sum(frame, &volumes)?;
    } else {
        let box_volume = frame.walls.volume();
        let sum: f64 = built.iter().sum();
        if built.iter().any(|v| !(v.is_finite() && *v > 0.0))
            || sum > box_volume * (1.0 + VOLUME_SUM_TOLERANCE)
        {
            return Err(AnalysisError::VoronoiVolumeSum {
                time: frame.time,
                sum,
                expected: box_volume,
                rel_error: (sum - box_volume) / box_volume,
                tolerance: VOLUME_SUM_TOLERANCE,
            });
        }
    }
    let caged = frame
        .radius
        .iter()
        .zip(&volumes)
        .filter(|&(&r, &v)| !v.is_nan() && crate::caging::is_caged(r, v, threshold))
        .count();
    Ok(caged as f64 / volumes.len() as f64)
}

/// [`voronoi_volumes`] computed by meshless_voronoi 0.7.2 instead (same checks): the
/// independent implementation the default is tested against.
pub fn voronoi_volumes_meshless(frame: &Frame) -> Result<Vec<f64>, AnalysisError> {
    frame.validate()?;
    let w = frame.walls;
    let generators: Vec<DVec3> = (0..frame.len())
        .map(|i| DVec3::new(frame.x[i], frame.y[i], frame.z[i]))
        .collect();
    let anchor = DVec3::new(w.x_lo, w.y_lo, w.z_lo);
    let width = DVec3::new(w.x_hi - w.x_lo, w.y_hi - w.y_lo, w.z_hi - w.z_lo);
    // meshless_voronoi asserts on degenerate input (two coincident centres, a centre exactly on
    // a wall): turn its panic into an error instead of aborting a run.
    let build = std::panic::AssertUnwindSafe(|| {
        VoronoiIntegrator::build(
            &generators,
            None,
            anchor,
            width,
            Dimensionality::ThreeD,
            false,
        )
        .compute_cell_integrals::<VolumeIntegral>()
        .into_iter()
        .map(|v| v.volume)
        .collect::<Vec<f64>>()
    });
    let volumes = std::panic::catch_unwind(build).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        AnalysisError::VoronoiFailed {
            time: frame.time,
            reason: what,
        }
    })?;
    check_volume_sum(frame, &volumes)?;
    Ok(volumes)
}

/// Relative error of Σ cell volumes against the volume enclosed by the walls.
pub fn volume_sum_error(frame: &Frame, volumes: &[f64]) -> f64 {
    let expected = frame.walls.volume();
    let sum: f64 = volumes.iter().sum();
    ((sum - expected) / expected).abs()
}

fn check_volume_sum(frame: &Frame, volumes: &[f64]) -> Result<(), AnalysisError> {
    let rel_error = volume_sum_error(frame, volumes);
    if volumes.len() != frame.len() || rel_error.is_nan() || rel_error > VOLUME_SUM_TOLERANCE {
        return Err(AnalysisError::VoronoiVolumeSum {
            time: frame.time,
            sum: volumes.iter().sum(),
            expected: frame.walls.volume(),
            rel_error,
            tolerance: VOLUME_SUM_TOLERANCE,
        });
    }
    Ok(())
}
