//! `granclust report --dump FILE --frame K`: a snapshot of one frame as the cameras see it.

use std::path::Path;

use crate::cell::CELL_LX;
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
    /// From the piston law of SPEC §1 ([`granclust_cell::piston`]) at the frame's time t.
    Law {
        /// Amplitude A (m).
        amplitude_m: f64,
        /// Phase shift θ / π.
        phase_pi: f64,
        /// Frequency F (Hz).
        frequency_hz: f64,
        /// Time step (s): t = TIMESTEP × dt; `None`: the dump's `ITEM: TIME`.
        dt: Option<f64>,
    },
}

/// Piston positions (x₂, x₁) in m at time `t` (s) in the VIP-Gran cell, SPEC §1
/// ([`granclust_cell::piston::positions`]).
pub fn piston_positions(amplitude_m: f64, phase_pi: f64, frequency_hz: f64, t: f64) -> (f64, f64) {
    granclust_cell::piston::positions(
        CELL_LX,
        amplitude_m,
        frequency_hz,
        granclust_cell::pi_to_rad(phase_pi),
        t,
    )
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
    // Frame time (s) and, with the piston law, the excitation phase ψ = 2πFt mod 2π.
    let mut when = frame
        .time
        .map(|t| format!(" · t = {t:.4} s"))
        .unwrap_or_default();
    let pistons = match input.pistons {
        PistonSource::BoxBounds => (frame.box_bounds[0][0], frame.box_bounds[0][1]),
        PistonSource::Given(a, b) => (a, b),
        PistonSource::Law {
            amplitude_m,
            phase_pi,
            frequency_hz,
            dt,
        } => {
            let t = match (dt, frame.time) {
                (Some(dt), _) => frame.timestep as f64 * dt,
                (None, Some(t)) => t,
                (None, None) => {
                    return Err(ReportError::BadData(format!(
                        "{}: the dump has no ITEM: TIME, so the pistons cannot be placed by their law; give the time step \
                         (--timestep DT, t = TIMESTEP × DT) or the positions (--pistons X2,X1)",
                        input.dump.display()
                    )));
                }
            };
            let psi = (frequency_hz * t).fract() * 2.0;
            when = format!(" · t = {t:.4} s · ψ = {psi:.2}π");
            piston_positions(amplitude_m, phase_pi, frequency_hz, t)
        }
    };
    let pistons_mm = format!(
        " · pistons at x₂ = {:.2} mm, x₁ = {:.2} mm",
        pistons.0 * 1e3,
        pistons.1 * 1e3
    );
    let snapshot = Snapshot {
        title: format!(
            "frame {} (step {}){} · N = {}{}",
            input.frame, frame.timestep, when, n, pistons_mm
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

#[cfg(test)]
mod tests {
    #[test]
    fn pistons_follow_the_spec_law() {
        // Anti-phase at a quarter period: the gap is Lx + 2A (SPEC §1: 40 ± 2A mm).
        let (x2, x1) = super::piston_positions(4e-3, 1.0, 15.0, 0.25 / 15.0);
        assert!(
            (x1 - 0.024).abs() < 1e-12 && (x2 + 0.024).abs() < 1e-12,
            "{x2} {x1}"
        );
        // In phase: the cell translates, the gap stays Lx.
        let (x2, x1) = super::piston_positions(4e-3, 0.0, 15.0, 0.01);
        assert!((x1 - x2 - 0.04).abs() < 1e-12);
    }
}
