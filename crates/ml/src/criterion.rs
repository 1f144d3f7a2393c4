//! The clustering criteria the study learns: what the regression target is and when a value means "cluster".

use serde::{Deserialize, Serialize};

use crate::MlError;

/// KS criterion threshold: cluster when δmin < 0 (SPEC §2).
pub const KS_CLUSTER_BELOW: f64 = 0.0;
/// Caging criterion threshold: cluster when φcaged > 0.05 (SPEC §2).
pub const CAGING_CLUSTER_ABOVE: f64 = 0.05;
/// Synthetic reference sets: cluster when y < 0 (`reference/README.md`).
pub const SYNTHETIC_CLUSTER_BELOW: f64 = 0.0;

/// One clustering criterion: a regression target and the rule that turns it into a label.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Kolmogorov–Smirnov margin δmin (column `delta_min`); cluster when δmin < 0.
    Ks,
    /// Caged fraction φcaged (column `phi_caged`); cluster when φcaged > 0.05.
    Caging,
    /// The synthetic stand-in target `y` of the reference sets (not physics); cluster when y < 0.
    #[serde(rename = "y")]
    Synthetic,
}

impl Criterion {
    /// All criteria, in report order.
    pub const ALL: [Criterion; 3] = [Criterion::Ks, Criterion::Caging, Criterion::Synthetic];

    /// Stable id used on the command line and in files: `ks`, `caging`, `y`.
    pub fn id(self) -> &'static str {
        match self {
            Criterion::Ks => "ks",
            Criterion::Caging => "caging",
            Criterion::Synthetic => "y",
        }
    }

    /// Human name for tables.
    pub fn title(self) -> &'static str {
        match self {
            Criterion::Ks => "KS criterion (δmin, cluster if δmin < 0)",
            Criterion::Caging => "caging criterion (φcaged, cluster if φcaged > 0.05)",
            Criterion::Synthetic => "synthetic target y (cluster if y < 0; not physics)",
        }
    }

    /// The regression target's name (the dataset column).
    pub fn target(self) -> &'static str {
        match self {
            Criterion::Ks => "delta_min",
            Criterion::Caging => "phi_caged",
            Criterion::Synthetic => "y",
        }
    }

    /// True when a target value means "cluster" (label 1).
    pub fn is_cluster(self, value: f64) -> bool {
        match self {
            Criterion::Ks => value < KS_CLUSTER_BELOW,
            Criterion::Caging => value > CAGING_CLUSTER_ABOVE,
            Criterion::Synthetic => value < SYNTHETIC_CLUSTER_BELOW,
        }
    }

    /// The rule in words, e.g. `delta_min < 0`.
    pub fn rule(self) -> String {
        match self {
            Criterion::Ks => format!("delta_min < {KS_CLUSTER_BELOW}"),
            Criterion::Caging => format!("phi_caged > {CAGING_CLUSTER_ABOVE}"),
            Criterion::Synthetic => format!("y < {SYNTHETIC_CLUSTER_BELOW}"),
        }
    }

    /// Parses an id (`ks`, `caging`, `y`; `synthetic` is accepted for `y`).
    pub fn parse(name: &str) -> Result<Criterion, MlError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "ks" | "delta_min" => Ok(Criterion::Ks),
            "caging" | "phi_caged" => Ok(Criterion::Caging),
            "y" | "synthetic" => Ok(Criterion::Synthetic),
            _ => Err(MlError::Unknown {
                what: "criterion".into(),
                name: name.into(),
                known: "ks, caging, y".into(),
            }),
        }
    }
}
