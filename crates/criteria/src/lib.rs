//! The clustering criteria by name: the one place that says, for every criterion a run
//! record or a dataset carries, its id (command line, files), its column (dataset CSV and
//! run record field), its threshold, which side of it is "cluster", and the estimator that
//! makes the run's value from its frames (docs/physics.md, "The two KS estimators").
//!
//! Every crate that turns a value into a state (`ml`, `explore`, `report`, `dataset`, the
//! CLI) asks this table, so a criterion is added here once.
//!
//! How to add a criterion: add a `const` [`Definition`] below, list it in [`ALL`], and make
//! the run record (`granclust-dataset`) write its column.

/// Which side of the threshold means "cluster".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// Cluster when the value is below the threshold (KS: δmin < 0).
    Below,
    /// Cluster when the value is above the threshold (caging: φcaged > 0.05).
    Above,
}

/// How a run's value is made from its analysed frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Estimator {
    /// Each phase ψ's profile (or caged fraction) averaged over the analysed periods, then
    /// the extreme over the phases (granclust's estimator since its first version).
    PhaseAveraged,
    /// The extreme over every analysed frame, each frame on its own (the paper's reading:
    /// "when … δ is negative for some ψ, the system is in a clustered state at that phase").
    FrameWise,
    /// Pooled over every analysed frame (the dynamic criteria: sums over the run's frames,
    /// then the value).
    Pooled,
}

impl Estimator {
    /// Its name in words.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::PhaseAveraged => "phase-averaged",
            Estimator::FrameWise => "frame-wise",
            Estimator::Pooled => "pooled over the run",
        }
    }
}

/// One criterion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Definition {
    /// Id on the command line and in files (`ks`, `ks_frame`, `caging`, `caging_frame`).
    pub id: &'static str,
    /// The value's column in the dataset CSV and its field in a run record.
    pub column: &'static str,
    /// The 0/1 label column of the dataset CSV (1 = cluster).
    pub label_column: &'static str,
    /// The quantity's symbol for tables and axes (`δmin`, `φcaged`).
    pub symbol: &'static str,
    /// The threshold (dimensionless, as the value).
    pub threshold: f64,
    /// The side of the threshold that means cluster.
    pub side: Side,
    /// The estimator.
    pub estimator: Estimator,
    /// The family (`ks`, `caging`, `immobile`, `transport`): criteria of one family share a
    /// scale in figures.
    pub family: &'static str,
    /// The criterion's name in words, for tables (`KS criterion`).
    pub noun: &'static str,
    /// True for the criteria of the dynamics (velocities, displacements, collisions), which
    /// records written before the dynamic observables do not carry.
    pub dynamic: bool,
}

impl Definition {
    /// True when `value` means cluster.
    pub fn is_cluster(&self, value: f64) -> bool {
        match self.side {
            Side::Below => value < self.threshold,
            Side::Above => value > self.threshold,
        }
    }

    /// The state `value` means, as run records and reports name it: `"cluster"` or `"gas"`.
    pub fn state(&self, value: f64) -> &'static str {
        if self.is_cluster(value) {
            "cluster"
        } else {
            "gas"
        }
    }

    /// The rule in words, e.g. `delta_min < 0`.
    pub fn rule(&self) -> String {
        let op = match self.side {
            Side::Below => "<",
            Side::Above => ">",
        };
        format!("{} {op} {}", self.column, self.threshold)
    }

    /// A title for tables, e.g. `KS criterion, frame-wise (δmin over every frame, cluster if < 0)`.
    pub fn title(&self) -> String {
        let op = match self.side {
            Side::Below => "<",
            Side::Above => ">",
        };
        format!(
            "{}, {} ({}, cluster if {} {op} {})",
            self.noun,
            self.estimator.name(),
            self.symbol,
            self.symbol,
            self.threshold
        )
    }
}

/// KS, phase-averaged: δmin = min over ψ of δ(ψ) of the profile averaged over the analysed
/// periods at phase ψ (SPEC §2); cluster when δmin < 0.
pub const KS: Definition = Definition {
    id: "ks",
    column: "delta_min",
    label_column: "label_ks",
    symbol: "δmin",
    threshold: 0.0,
    side: Side::Below,
    estimator: Estimator::PhaseAveraged,
    family: "ks",
    noun: "KS criterion",
    dynamic: false,
};

/// KS, frame-wise: the minimum of δ over every analysed frame, each frame's own profile
/// (the estimator the paper's stated transitions follow, docs/physics.md); cluster when < 0.
pub const KS_FRAME: Definition = Definition {
    id: "ks_frame",
    column: "delta_min_frame",
    label_column: "label_ks_frame",
    symbol: "δmin",
    threshold: 0.0,
    side: Side::Below,
    estimator: Estimator::FrameWise,
    family: "ks",
    noun: "KS criterion",
    dynamic: false,
};

/// Caging, phase-averaged: φcaged = max over ψ of the caged fraction averaged over the
/// Voronoi-analysed periods at ψ (SPEC §2); cluster when φcaged > 0.05.
pub const CAGING: Definition = Definition {
    id: "caging",
    column: "phi_caged",
    label_column: "label_caging",
    symbol: "φcaged",
    threshold: 0.05,
    side: Side::Above,
    estimator: Estimator::PhaseAveraged,
    family: "caging",
    noun: "caging criterion",
    dynamic: false,
};

/// Caging, frame-wise: the maximum caged fraction over every Voronoi-analysed frame;
/// cluster when > 0.05.
pub const CAGING_FRAME: Definition = Definition {
    id: "caging_frame",
    column: "phi_caged_frame",
    label_column: "label_caging_frame",
    symbol: "φcaged",
    threshold: 0.05,
    side: Side::Above,
    estimator: Estimator::FrameWise,
    family: "caging",
    noun: "caging criterion",
    dynamic: false,
};

/// Dynamic caging: the beads that moved less than one diameter over one period (at the same
/// phase of two consecutive periods), in close-packed layers across the cell (their number
/// over 2 Ly Lz/(√3 d²)), pooled over the analysed frames; cluster when they could fill one
/// layer from wall to wall (> 1). The threshold is geometry, not a fit (docs/physics.md,
/// "Dynamic observables and criteria").
pub const IMMOBILE: Definition = Definition {
    id: "immobile",
    column: "immobile_layers",
    label_column: "label_immobile",
    symbol: "Limm",
    threshold: 1.0,
    side: Side::Above,
    estimator: Estimator::Pooled,
    family: "immobile",
    noun: "dynamic caging",
    dynamic: true,
};

/// Energy transport (after Noirhomme et al., EPL 123, 14003 (2018)): the dissipative
/// relaxation times that kinetic energy takes to cross the piston gap, R = ∫ dx/(c τ), from
/// the slab profiles of packing fraction, temperature and measured collision rate; cluster
/// when energy injected at one piston has lost more than 1/e of itself before it reaches the
/// other (R > 1).
pub const TRANSPORT: Definition = Definition {
    id: "transport",
    column: "transport_ratio",
    label_column: "label_transport",
    symbol: "R",
    threshold: 1.0,
    side: Side::Above,
    estimator: Estimator::Pooled,
    family: "transport",
    noun: "energy transport",
    dynamic: true,
};

/// Every criterion, in report order.
pub const ALL: [Definition; 6] = [KS, KS_FRAME, CAGING, CAGING_FRAME, IMMOBILE, TRANSPORT];

/// When a `stop = "decided"` run calls its static criteria decided: the run loop's rule
/// (`granclust_dataset::stop`) and the explore oracle's model of it
/// (`granclust_explore::oracle::StopModel`) both read these.
pub mod stop {
    /// Analysed periods between two checks (and periods per block of the transient test).
    pub const CHECK_EVERY: u32 = 10;
    /// Standard errors beyond its threshold that decide a criterion.
    pub const Z: f64 = 3.0;
}

/// The criteria of the dynamics, in report order.
pub fn dynamic() -> impl Iterator<Item = &'static Definition> {
    ALL.iter().filter(|d| d.dynamic)
}

/// The criterion with this id or column (case-insensitive), if any.
pub fn find(name: &str) -> Option<&'static Definition> {
    let name = name.trim().to_ascii_lowercase();
    ALL.iter().find(|d| d.id == name || d.column == name)
}

/// The ids of every criterion, joined by ", " (for error messages).
pub fn ids() -> String {
    ALL.iter().map(|d| d.id).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_columns_are_unique() {
        for (i, a) in ALL.iter().enumerate() {
            for b in &ALL[i + 1..] {
                assert_ne!(a.id, b.id);
                assert_ne!(a.column, b.column);
                assert_ne!(a.label_column, b.label_column);
            }
        }
    }

    #[test]
    fn the_thresholds_are_strict_on_the_spec_side() {
        // SPEC §2: cluster when δmin < 0 (0 itself is gas) and when φcaged > 0.05.
        assert!(KS.is_cluster(-1e-12) && !KS.is_cluster(0.0));
        assert!(CAGING.is_cluster(0.050_001) && !CAGING.is_cluster(0.05));
        assert!(KS_FRAME.is_cluster(-0.0013) && !CAGING_FRAME.is_cluster(0.0));
        assert_eq!((KS.state(-0.01), CAGING.state(0.01)), ("cluster", "gas"));
        assert!(TRANSPORT.is_cluster(1.0001) && !TRANSPORT.is_cluster(1.0));
        assert!(IMMOBILE.is_cluster(1.2) && !IMMOBILE.is_cluster(0.3));
    }

    #[test]
    fn a_criterion_is_found_by_id_or_column() {
        assert_eq!(find("KS_FRAME"), Some(&KS_FRAME));
        assert_eq!(find("phi_caged"), Some(&CAGING));
        assert_eq!(find("nope"), None);
        assert_eq!(KS.rule(), "delta_min < 0");
        assert_eq!(CAGING_FRAME.rule(), "phi_caged_frame > 0.05");
    }
}
