//! Adapters that read the other stages' files with this crate's own tolerant serde structs
//! (unknown fields ignored, missing ones defaulted), so that the report never compiles
//! against the crates that write them.

pub mod dataset;
pub mod dump;
pub mod particles;
pub mod results;
pub mod run;

use serde::{Deserialize, Deserializer};

/// A number that JSON may carry as `null` (serde_json writes NaN and ±∞ as `null`): `null` → NaN.
pub(crate) fn f64_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Reads a whole file, naming it on failure.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, crate::ReportError> {
    std::fs::read_to_string(path).map_err(|e| crate::ReportError::io(path, e))
}
