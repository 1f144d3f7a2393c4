//! The clustering criteria the study learns: what the regression target is and when a value
//! means "cluster". The physical criteria's columns and thresholds are those of
//! `granclust_criteria` (the one table of them); the synthetic stand-in target of the
//! reference sets is this crate's own.

use serde::{Deserialize, Serialize};

use crate::MlError;

/// KS criterion threshold: cluster when δmin < 0 (SPEC §2).
pub const KS_CLUSTER_BELOW: f64 = granclust_criteria::KS.threshold;
/// Caging criterion threshold: cluster when φcaged > 0.05 (SPEC §2).
pub const CAGING_CLUSTER_ABOVE: f64 = granclust_criteria::CAGING.threshold;
/// Synthetic reference sets: cluster when y < 0 (`reference/README.md`).
pub const SYNTHETIC_CLUSTER_BELOW: f64 = 0.0;

/// One clustering criterion: a regression target and the rule that turns it into a label.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Kolmogorov–Smirnov margin δmin, phase-averaged (column `delta_min`); cluster when δmin < 0.
    Ks,
    /// Caged fraction φcaged, phase-averaged (column `phi_caged`); cluster when φcaged > 0.05.
    Caging,
    /// The synthetic stand-in target `y` of the reference sets (not physics); cluster when y < 0.
    #[serde(rename = "y")]
    Synthetic,
    /// δmin, frame-wise: the minimum over every analysed frame (column `delta_min_frame`).
    KsFrame,
    /// φcaged, frame-wise: the maximum over every Voronoi frame (column `phi_caged_frame`).
    CagingFrame,
}

impl Criterion {
    /// All criteria, in report order.
    pub const ALL: [Criterion; 5] = [
        Criterion::Ks,
        Criterion::KsFrame,
        Criterion::Caging,
        Criterion::CagingFrame,
        Criterion::Synthetic,
    ];

    /// The physical criteria of a dataset CSV, in report order.
    pub const DATASET: [Criterion; 4] = [
        Criterion::Ks,
        Criterion::KsFrame,
        Criterion::Caging,
        Criterion::CagingFrame,
    ];

    /// The criterion's entry in the table of criteria (none for the synthetic target).
    pub fn definition(self) -> Option<&'static granclust_criteria::Definition> {
        Some(match self {
            Criterion::Ks => &granclust_criteria::KS,
            Criterion::KsFrame => &granclust_criteria::KS_FRAME,
            Criterion::Caging => &granclust_criteria::CAGING,
            Criterion::CagingFrame => &granclust_criteria::CAGING_FRAME,
            Criterion::Synthetic => return None,
        })
    }

    /// Stable id used on the command line and in files: `ks`, `ks_frame`, `caging`,
    /// `caging_frame`, `y`.
    pub fn id(self) -> &'static str {
        self.definition().map_or("y", |d| d.id)
    }

    /// Human name for tables.
    pub fn title(self) -> String {
        match self.definition() {
            Some(d) => d.title(),
            None => "synthetic target y (cluster if y < 0; not physics)".into(),
        }
    }

    /// The regression target's name (the dataset column).
    pub fn target(self) -> &'static str {
        self.definition().map_or("y", |d| d.column)
    }

    /// The 0/1 label column of a dataset CSV (none for the synthetic target).
    pub fn label_column(self) -> Option<&'static str> {
        self.definition().map(|d| d.label_column)
    }

    /// True when a target value means "cluster" (label 1).
    pub fn is_cluster(self, value: f64) -> bool {
        match self.definition() {
            Some(d) => d.is_cluster(value),
            None => value < SYNTHETIC_CLUSTER_BELOW,
        }
    }

    /// The rule in words, e.g. `delta_min < 0`.
    pub fn rule(self) -> String {
        match self.definition() {
            Some(d) => d.rule(),
            None => format!("y < {SYNTHETIC_CLUSTER_BELOW}"),
        }
    }

    /// Parses an id or a column (`ks`, `delta_min`, `ks_frame`, `caging`, …, `y`;
    /// `synthetic` is accepted for `y`).
    pub fn parse(name: &str) -> Result<Criterion, MlError> {
        let lower = name.trim().to_ascii_lowercase();
        if lower == "y" || lower == "synthetic" {
            return Ok(Criterion::Synthetic);
        }
        granclust_criteria::find(&lower)
            .and_then(|d| {
                Criterion::DATASET
                    .into_iter()
                    .find(|c| c.definition() == Some(d))
            })
            .ok_or_else(|| MlError::Unknown {
                what: "criterion".into(),
                name: name.into(),
                known: format!("{}, y", granclust_criteria::ids()),
            })
    }
}
