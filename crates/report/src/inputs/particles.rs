//! The per-particle CSV of `granclust analyze --per-particle` (id, Voronoi cell volume, local
//! packing fraction, caged flag): columns found by name — `id`, and the first column whose
//! name contains `packing`.

use std::collections::HashMap;
use std::path::Path;

use crate::ReportError;

/// Local packing fraction per particle id.
pub fn read_local_packing(path: &Path) -> Result<HashMap<u64, f64>, ReportError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| ReportError::parse(path, e))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| ReportError::parse(path, e))?
        .iter()
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    let id = header.iter().position(|h| h == "id");
    let packing = header.iter().position(|h| h.contains("packing"));
    let (Some(id), Some(packing)) = (id, packing) else {
        return Err(ReportError::parse(
            path,
            format!(
                "needs an `id` column and a local packing fraction column (name containing `packing`); found: {}",
                header.join(", ")
            ),
        ));
    };
    let mut map = HashMap::new();
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| ReportError::parse(path, e))?;
        let parse_err = || {
            ReportError::parse(
                path,
                format!("data row {}: id or packing fraction is not a number", k + 1),
            )
        };
        let i: u64 = record
            .get(id)
            .and_then(|s| s.trim().parse().ok())
            .ok_or_else(parse_err)?;
        let p: f64 = record
            .get(packing)
            .and_then(|s| s.trim().parse().ok())
            .ok_or_else(parse_err)?;
        map.insert(i, p);
    }
    Ok(map)
}
