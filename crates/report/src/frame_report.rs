//! `granclust report --dump FILE --frame K`: a snapshot of one frame as the cameras see it.

use std::path::Path;

use crate::inputs::dump::read_dump_frame;
use crate::inputs::particles::read_local_packing;
use crate::study_report::FIGURES_DIR;
use crate::*;

/// Where the pistons are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PistonSource {
    /// At the x bounds of the dump's box (granclust dumps write the piston positions there).
    BoxBounds,
    /// Given explicitly: x₂, x₁ (m, the dump's unit).
    Given(f64, f64),
}

/// Inputs of a frame snapshot.
#[derive(Clone, Debug)]
pub struct FrameInput<'a> {
    /// The dump file.
    pub dump: &'a Path,
    /// 0-based frame index.
    pub frame: usize,
    /// Per-particle CSV of `granclust analyze --per-particle` for the colours; `None`: grey beads.
    pub per_particle: Option<&'a Path>,
    /// Bead radius (m) when the dump has no radius column. Default: 0.5 mm.
    pub radius: f64,
    /// Piston positions.
    pub pistons: PistonSource,
}

/// Draws `out/figures/snapshot-frame-K.{png,svg}` and returns the files.
pub fn write_frame_snapshot(
    input: &FrameInput<'_>,
    out: &Path,
) -> Result<FigureFiles, ReportError> {
    let frame = read_dump_frame(input.dump, input.frame)?;
    let n = frame.positions.len();
    let local_packing = match input.per_particle {
        Some(csv) => {
            let map = read_local_packing(csv)?;
            frame
                .ids
                .iter()
                .map(|id| map.get(id).copied().unwrap_or(f64::NAN))
                .collect()
        }
        None => vec![f64::NAN; n],
    };
    let pistons = match input.pistons {
        PistonSource::BoxBounds => (frame.box_bounds[0][0], frame.box_bounds[0][1]),
        PistonSource::Given(a, b) => (a, b),
    };
    let time = frame
        .time
        .map(|t| format!(" · t = {t:.4} s"))
        .unwrap_or_default();
    let snapshot = Snapshot {
        title: format!(
            "frame {} (step {}){} · N = {}",
            input.frame, frame.timestep, time, n
        ),
        radii: frame.radii.clone().unwrap_or_else(|| vec![input.radius; n]),
        positions: frame.positions,
        local_packing,
        pistons,
    };
    snapshot.validate()?;
    save_figure(
        &snapshot,
        &out.join(FIGURES_DIR),
        &format!("snapshot-frame-{}", input.frame),
    )
}
