//! The majority-class baseline beside the classifiers' test scores.

use granclust_ml::tables::markdown;

use crate::common::{reference_splits, study_693, table_693};

#[test]
fn baseline_accuracy_is_the_test_share_of_the_training_majority_class() {
    let table = table_693();
    let results = &study_693().results;
    let splits = reference_splits();
    let c = &results.criteria[0];
    assert_eq!(c.splits.len(), splits.len());
    for (s, (criterion, split)) in c.splits.iter().zip(&splits) {
        assert_eq!(s.split, split.kind);
        let target = table.target(*criterion).unwrap();
        let cluster = |r: &usize| criterion.is_cluster(target[*r]);
        let train_clusters = split.train.iter().filter(|r| cluster(r)).count();
        let majority = 2 * train_clusters >= split.train.len();
        let hits = split.test.iter().filter(|r| cluster(r) == majority).count();
        let expect = hits as f64 / split.test.len() as f64;
        assert_eq!(s.baseline_accuracy, expect, "split {:?}", s.split);
        assert!(s.baseline_accuracy > 0.0 && s.baseline_accuracy < 1.0);
    }
}

#[test]
fn a_test_set_of_one_class_is_flagged_in_the_tables() {
    let mut results = study_693().results.clone();
    let plain = markdown(&results);
    assert!(plain.contains("Baseline: the constant classifier"));
    assert!(!plain.contains("hold one class only"));
    let s = &mut results.criteria[0].splits[0];
    s.test_cluster_fraction = 1.0;
    s.baseline_accuracy = 1.0;
    let flagged = markdown(&results);
    assert!(flagged.contains(
        "scores accuracy 1.0000 on these test rows. **The test rows hold one class only**"
    ));
}
