//! granclust-report: the figures of SPEC §4 (parity plots, phase-diagram maps, ROC curves,
//! packing-fraction profiles, frame snapshots, confusion tables) as PNG + SVG, and the
//! self-contained HTML report with its Markdown twin.
//!
//! The crate depends on no other granclust crate: every figure takes plain data
//! ([`ParityData`], …), and the adapters in [`inputs`] read the JSON files of the other
//! stages with their own tolerant serde structs.

mod boundaries;
mod cell;
mod colour;
mod colour_bar;
mod confusion;
mod criteria_compare;
mod document;
mod error;
mod explore_report;
mod explorer;
mod figure;
mod font;
mod frame_report;
pub mod gallery;
pub mod inputs;
pub mod iso;
mod map;
mod parity;
mod period_series;
mod phase_curves;
mod profile;
mod roc;
mod run_report;
mod snapshot;
mod stroke;
mod study_report;

pub use boundaries::{Boundary, BoundaryMap};
pub use cell::fill_fraction;
pub use colour::{DivergingMap, series_colour, viridis};
pub use confusion::{ConfusionData, ConfusionTable};
pub use document::{Document, DocumentFiles, FigureEntry, Section, Table, base64};
pub use error::ReportError;
pub use explore_report::{
    Beside, CurveSeries, ExploreMap, ExplorePanel, ExploreReportInput, LearningCurve, MapCheck,
    MapRun, write_explore_report,
};
pub use explorer::{
    EXPLORER_FILE, ExplorerCriterion, ExplorerData, ExplorerModel, ExplorerRun, write_explorer,
};
pub use figure::{DrawResult, Figure, FigureFiles, save_figure, write_atomic};
pub use font::{FONT_FAMILY, ensure_font};
pub use frame_report::{FrameInput, PistonSource, piston_positions, write_frame_snapshot};
pub use map::{MapCriterion, MapData, TrainingEdge};
pub use parity::ParityData;
pub use period_series::{PeriodPanel, PeriodSeries};
pub use phase_curves::{PhaseCurve, PhaseCurves};
pub use profile::ProfileData;
pub use roc::{RocCurve, RocData};
pub use run_report::write_run_report;
pub use snapshot::{SNAPSHOT_PX_PER_MM, Snapshot};
pub use study_report::{
    DEFAULT_PHASE_PI, FIGURES_DIR, GridPredictor, StudyReportInput, criterion_scale,
    write_study_report, write_study_report_with,
};
