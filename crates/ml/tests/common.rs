//! Shared fixtures: the reference files of `reference/ml/` and the study run on them.

use std::sync::OnceLock;

use granclust_ml::study::{NoProgress, StudyConfig, StudyOutcome, run_splits};
use granclust_ml::{Criterion, Split, SplitKind, Table};

/// The reference folder (`reference/ml/` of the repository; provenance in `reference/README.md`).
pub const REFERENCE_ML: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/ml");

/// Path of a reference file.
pub fn reference(name: &str) -> String {
    format!("{REFERENCE_ML}/{name}")
}

/// The reference's split ids in our order.
pub const REFERENCE_SPLITS: [(&str, SplitKind); 3] = [
    ("interp", SplitKind::Interpolation),
    ("extrapN", SplitKind::ExtrapolationN),
    ("extrapA", SplitKind::ExtrapolationA),
];

/// The exact split rows of `splits_synthetic_693.json`.
pub fn reference_splits() -> Vec<(Criterion, Split)> {
    let text = std::fs::read_to_string(reference("splits_synthetic_693.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = |s: &serde_json::Value| -> Vec<usize> {
        s.as_array()
            .map(|a| a.iter().map(|r| r.as_u64().unwrap() as usize).collect())
            .unwrap_or_default()
    };
    REFERENCE_SPLITS
        .iter()
        .map(|(name, kind)| {
            let s = &v[name];
            (
                Criterion::Synthetic,
                Split {
                    kind: *kind,
                    train: rows(&s["train"]),
                    val: rows(&s["val"]),
                    test: rows(&s["test"]),
                },
            )
        })
        .collect()
}

/// `synthetic_693.csv` read once.
pub fn table_693() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| Table::read_csv(reference("synthetic_693.csv")).unwrap())
}

/// The study on the reference splits, run once for all tests.
pub fn study_693() -> &'static StudyOutcome {
    static S: OnceLock<StudyOutcome> = OnceLock::new();
    S.get_or_init(|| {
        let config = StudyConfig {
            criteria: vec![Criterion::Synthetic],
            splits: SplitKind::ALL.to_vec(),
            seed: 0,
            all_rows: false,
            with_replicas: false,
        };
        run_splits(table_693(), reference_splits(), config, &NoProgress).unwrap()
    })
}

/// scikit-learn's results file.
pub fn sklearn_693() -> serde_json::Value {
    let text = std::fs::read_to_string(reference("ml_results_synthetic_693.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}
