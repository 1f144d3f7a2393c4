//! The report crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while drawing a figure or writing the report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The plotting backend refused to draw (message from plotters).
    #[error("drawing {figure}: {message}")]
    Draw { figure: String, message: String },
    /// The data handed to a figure cannot be drawn; the message says what is wrong and how to fix it.
    #[error("{0}")]
    BadData(String),
    /// An input file (results.json, run.json, dump, per-particle CSV) could not be parsed.
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    /// The embedded font could not be registered with plotters.
    #[error("the embedded DejaVu Sans font could not be registered with plotters")]
    Font,
}

impl ReportError {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ReportError::Io {
            path: path.into(),
            source,
        }
    }

    /// A parse error naming the file.
    pub fn parse(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        ReportError::Parse {
            path: path.into(),
            message: message.to_string(),
        }
    }

    /// True when the error comes from the user's input (bad data or an unreadable input file),
    /// so that the binary can exit with code 2.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, ReportError::BadData(_) | ReportError::Parse { .. })
    }
}
