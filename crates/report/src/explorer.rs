//! `explorer.html`: the interactive phase diagram, one self-contained file (no network at view
//! time, no JavaScript library: the page draws on a canvas with its own code). The binary
//! precomputes every value the page shows from the model bundle — the same numbers `granclust
//! predict` prints — on a grid of nodes in (θ, A, N); the page picks the θ slice, colours the
//! (N, A) map as the report's maps (the diverging map centred on the threshold), draws the
//! boundary (marching squares at the threshold, dashed), the training-domain edge and the
//! simulated runs, and reads out the node under the pointer.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::{ReportError, write_atomic};

/// The page's template; `/*DATA*/null` is replaced by the data as JSON.
const TEMPLATE: &str = include_str!("explorer.html");

/// File name of the page inside a report folder.
pub const EXPLORER_FILE: &str = "explorer.html";

/// Everything the page shows.
#[derive(Debug, Clone, Serialize)]
pub struct ExplorerData {
    /// Page title.
    pub title: String,
    /// Where the numbers come from (bundle, dataset, version), shown under the title.
    pub source: String,
    /// Grid nodes along N, A (mm) and θ/π.
    pub n: Vec<f64>,
    /// A nodes (mm).
    pub a: Vec<f64>,
    /// θ/π nodes.
    pub theta: Vec<f64>,
    /// Bead diameter (m) and cell (m) for the Φ axis: Φ = N π d³ / (6 Lx Ly Lz).
    pub fill: [f64; 4],
    /// Per criterion.
    pub criteria: Vec<ExplorerCriterion>,
    /// The simulated runs: N, A, θ/π and one value per criterion (NaN: not measured).
    pub runs: Vec<ExplorerRun>,
}

/// One criterion of the page.
#[derive(Debug, Clone, Serialize)]
pub struct ExplorerCriterion {
    /// `ks`, `caging`.
    pub id: String,
    /// δmin, φcaged.
    pub symbol: String,
    /// The threshold of the state.
    pub threshold: f64,
    /// Values above the threshold are clusters.
    pub cluster_above: bool,
    /// The training domain [[N lo, hi], [A lo, hi], [θ/π lo, hi]] of its models.
    pub domain: [[f64; 2]; 3],
    /// Its models, each with one value per node (θ outermost, then A, then N).
    pub models: Vec<ExplorerModel>,
}

/// One model's values on the nodes.
#[derive(Debug, Clone, Serialize)]
pub struct ExplorerModel {
    /// Model id (`svr_eps_scaled`, `svc`, …).
    pub id: String,
    /// Display name.
    pub name: String,
    /// `regressor` (the criterion's value) or `classifier` (P(cluster)).
    pub kind: String,
    /// One value per node, θ outermost, then A, then N.
    pub values: Vec<f64>,
}

/// One simulated run.
#[derive(Debug, Clone, Serialize)]
pub struct ExplorerRun {
    /// N, A (mm), θ/π.
    pub x: [f64; 3],
    /// Value per criterion, in the order of [`ExplorerData::criteria`] (NaN: none).
    pub values: Vec<f64>,
}

impl ExplorerData {
    /// Checks the node counts against the values, so that the page never reads past an array.
    pub fn validate(&self) -> Result<(), ReportError> {
        let nodes = self.n.len() * self.a.len() * self.theta.len();
        for c in &self.criteria {
            for m in &c.models {
                if m.values.len() != nodes {
                    return Err(ReportError::BadData(format!(
                        "explorer: model {} of {} has {} values for {nodes} nodes",
                        m.id,
                        c.id,
                        m.values.len()
                    )));
                }
            }
        }
        for r in &self.runs {
            if r.values.len() != self.criteria.len() {
                return Err(ReportError::BadData(format!(
                    "explorer: a run has {} values for {} criteria",
                    r.values.len(),
                    self.criteria.len()
                )));
            }
        }
        Ok(())
    }
}

/// Writes `dir/explorer.html` (atomically) and returns its path.
pub fn write_explorer(data: &ExplorerData, dir: &Path) -> Result<PathBuf, ReportError> {
    data.validate()?;
    // JSON has no NaN: a missing value is written as null, which the page reads as "none".
    let json = serde_json::to_string(data)
        .map_err(|e| ReportError::BadData(format!("explorer data: {e}")))?
        // `</script>` inside the data would end the script element.
        .replace("</", "<\\/");
    let html = TEMPLATE.replacen("/*DATA*/null", &json, 1);
    std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
    let path = dir.join(EXPLORER_FILE);
    write_atomic(&path, html.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> ExplorerData {
        ExplorerData {
            title: "t".into(),
            source: "s".into(),
            n: vec![1834.0, 5643.0],
            a: vec![2.0, 5.0],
            theta: vec![0.0, 1.0],
            fill: granclust_cell::VIPGRAN_FILL_INPUTS,
            criteria: vec![ExplorerCriterion {
                id: "ks".into(),
                symbol: "δmin".into(),
                threshold: 0.0,
                cluster_above: false,
                domain: [[1834.0, 5643.0], [2.0, 5.0], [0.0, 1.0]],
                models: vec![ExplorerModel {
                    id: "m".into(),
                    name: "M".into(),
                    kind: "regressor".into(),
                    values: vec![0.1, -0.1, 0.05, -0.05, 0.1, -0.1, 0.05, f64::NAN],
                }],
            }],
            runs: vec![ExplorerRun {
                x: [1834.0, 2.0, 1.0],
                values: vec![0.07],
            }],
        }
    }

    #[test]
    fn the_page_holds_its_data_and_no_network_reference() {
        let d = tempfile::tempdir().unwrap();
        let path = write_explorer(&small(), d.path()).unwrap();
        let html = std::fs::read_to_string(path).unwrap();
        assert!(html.contains("\"symbol\":\"δmin\"") && !html.contains("/*DATA*/"));
        assert!(html.contains("null]"), "NaN is written as null");
        for remote in ["http://", "https://", "//cdn", "src=\"http"] {
            assert!(!html.contains(remote), "{remote}");
        }
    }

    #[test]
    fn values_that_do_not_fill_the_grid_are_refused() {
        let mut d = small();
        d.criteria[0].models[0].values.pop();
        assert!(d.validate().is_err());
    }
}
