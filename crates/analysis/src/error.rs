//! The one error type of the crate: every message names the value, the allowed range and,
//! where there is one, the fix.

use thiserror::Error;

/// Errors of the clustering-criteria library (bad configuration, a bad frame, a bad dump).
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// A configuration value outside its allowed range.
    #[error("invalid criteria option {name} = {value}: {allowed}")]
    InvalidConfig {
        /// The option's name, e.g. `slices`.
        name: &'static str,
        /// The offending value, as text.
        value: String,
        /// The allowed range and the fix.
        allowed: &'static str,
    },
    /// A frame whose arrays or walls are inconsistent (lengths, empty frame, walls, NaN).
    #[error("bad frame at t = {time} s: {reason}")]
    BadFrame {
        /// The frame's time (s).
        time: f64,
        /// What is wrong with it.
        reason: String,
    },
    /// A bead centre outside the six walls at the frame's instant.
    #[error(
        "bead {index} at t = {time} s lies outside the walls: {axis} = {value} m is not in [{lo}, {hi}] m \
         (check the piston law: amplitude, phase shift, frequency, the time of the frame and the cell size)"
    )]
    BeadOutsideWalls {
        /// The frame's time (s).
        time: f64,
        /// 0-based index of the bead in the frame's arrays.
        index: usize,
        /// `x`, `y` or `z`.
        axis: &'static str,
        /// The bead centre's coordinate (m).
        value: f64,
        /// The lower wall (m).
        lo: f64,
        /// The upper wall (m).
        hi: f64,
    },
    /// Frames must come in increasing time.
    #[error("non-monotonic time: frame at t = {time} s comes after a frame at t = {previous} s")]
    NonMonotonicTime {
        /// The time of the frame that was refused (s).
        time: f64,
        /// The time of the frame before it (s).
        previous: f64,
    },
    /// A phase index outside `0..phases`.
    #[error(
        "phase index {phase} is out of range: the accumulator has {phases} phases (0..{phases})"
    )]
    PhaseOutOfRange {
        /// The phase index given.
        phase: usize,
        /// The number of phases of the configuration.
        phases: usize,
    },
    /// A frame whose bead count differs from the first frame's.
    #[error(
        "frame at t = {time} s has {got} beads, the first frame had {expected}: the bead count must not change"
    )]
    BeadCountChanged {
        /// The frame's time (s).
        time: f64,
        /// The bead count of the first frame.
        expected: usize,
        /// The bead count of this frame.
        got: usize,
    },
    /// `finish` was called while some phase has no frame (or no Voronoi frame).
    #[error(
        "{what}: phases {missing:?} (of {phases}) have no frame; give at least one full period of frames"
    )]
    MissingPhases {
        /// Which accumulator lacks frames (`profile` or `caging`).
        what: &'static str,
        /// The phase indices without a frame (at most the first 10 are listed).
        missing: Vec<usize>,
        /// The number of phases.
        phases: usize,
    },
    /// The Voronoi cells of a frame do not fill the cell between the walls.
    #[error(
        "Voronoi cells at t = {time} s sum to {sum} m³, the walls enclose {expected} m³ \
         (relative error {rel_error:e} > {tolerance:e}): a bead may lie on a wall or two beads coincide"
    )]
    VoronoiVolumeSum {
        /// The frame's time (s).
        time: f64,
        /// Σ cell volumes (m³).
        sum: f64,
        /// Volume enclosed by the six walls (m³).
        expected: f64,
        /// |sum − expected| / expected.
        rel_error: f64,
        /// The tolerance it exceeded.
        tolerance: f64,
    },
    /// The Voronoi backend refused the frame (degenerate input).
    #[error(
        "Voronoi tessellation failed at t = {time} s ({reason}): two bead centres coincide or a centre lies \
         exactly on a wall"
    )]
    VoronoiFailed {
        /// The frame's time (s).
        time: f64,
        /// The backend's message.
        reason: String,
    },
    /// An error while reading a LAMMPS/LIGGGHTS text dump; names the file, frame and line.
    #[error("{file}: frame {frame} (line {line}): {reason}")]
    Dump {
        /// The dump file.
        file: String,
        /// 0-based index of the frame in the file.
        frame: usize,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// An I/O error, with the file it concerns.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl From<granclust_cell::dump::DumpError> for AnalysisError {
    fn from(e: granclust_cell::dump::DumpError) -> Self {
        match e {
            granclust_cell::dump::DumpError::Dump {
                file,
                frame,
                line,
                reason,
            } => Self::Dump {
                file,
                frame,
                line,
                reason,
            },
            granclust_cell::dump::DumpError::Io { file, source } => Self::Io { file, source },
        }
    }
}
