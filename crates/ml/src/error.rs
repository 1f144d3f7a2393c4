//! The typed errors of the ML crate. Every message names the value, the row or column, and the fix.

use std::path::PathBuf;

/// What can go wrong reading a dataset, splitting it, fitting a model or using a bundle.
#[derive(Debug, thiserror::Error)]
pub enum MlError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The CSV could not be parsed (broken quoting, ragged rows).
    #[error("{path}: CSV error: {message}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// What the CSV reader said.
        message: String,
    },
    /// A required column is missing.
    #[error(
        "{path}: missing column(s) {missing:?}; a granclust dataset needs {dataset:?}, a synthetic set needs {synthetic:?}",
        dataset = crate::table::DATASET_REQUIRED,
        synthetic = crate::table::SYNTHETIC_REQUIRED
    )]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The columns that were not found.
        missing: Vec<String>,
    },
    /// A cell is not a finite number, or not in its column's range.
    #[error("{path}: row {row} (line {line}), column `{column}`: value {value:?} {why}")]
    BadCell {
        /// The file.
        path: PathBuf,
        /// 1-based data row (the header is row 0).
        row: usize,
        /// 1-based line number in the file.
        line: usize,
        /// The column name.
        column: String,
        /// The raw cell text.
        value: String,
        /// What is wrong and what is allowed.
        why: String,
    },
    /// The dataset is too small or lacks what a split needs.
    #[error("{0}")]
    Dataset(String),
    /// A split leaves a set or a class empty.
    #[error(
        "split `{split}`, criterion `{criterion}`: the {set} set {why}; use a dataset with more points or another split"
    )]
    EmptySplit {
        /// The split id.
        split: String,
        /// The criterion id.
        criterion: String,
        /// "train", "validation" or "test".
        set: String,
        /// What is missing.
        why: String,
    },
    /// A model could not be fitted or evaluated.
    #[error("model `{model}`: {message}")]
    Model {
        /// The model id.
        model: String,
        /// What failed.
        message: String,
    },
    /// An unknown name (model, criterion, split).
    #[error("unknown {what} `{name}`; known: {known}")]
    Unknown {
        /// "model", "criterion" or "split".
        what: String,
        /// The name given.
        name: String,
        /// The allowed names, comma separated.
        known: String,
    },
    /// A bundle is missing, of another format version, or inconsistent.
    #[error("model bundle {path}: {message}")]
    Bundle {
        /// The bundle directory or file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A prediction input outside any sane range.
    #[error("{name} = {value} is outside the sane range {range}")]
    InputRange {
        /// The input name.
        name: String,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        range: String,
    },
}

impl MlError {
    /// Wraps an I/O error with its path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        MlError::Io {
            path: path.into(),
            source,
        }
    }

    /// Wraps a model failure.
    pub fn model(model: &str, message: impl std::fmt::Display) -> Self {
        MlError::Model {
            model: model.to_string(),
            message: message.to_string(),
        }
    }

    /// True for errors caused by the user's input (files, names, values, paths), false for a model that failed to fit.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, MlError::Model { .. })
    }
}
