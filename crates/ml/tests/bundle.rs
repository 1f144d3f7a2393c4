//! The model bundle: saved, reopened, identical predictions; the manifest's provenance.

use granclust_ml::bundle::{self, Bundle};

use crate::common::{study_693, table_693};

#[test]
fn saved_bundle_reloads_to_identical_predictions() {
    let outcome = study_693();
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    let manifest = bundle::save(&models, &outcome.results, &outcome.fitted, table_693()).unwrap();
    assert_eq!(manifest.format_version, bundle::BUNDLE_FORMAT_VERSION);
    assert_eq!(manifest.dataset.fnv1a64, table_693().hash);
    // Saving again replaces the bundle in place.
    bundle::save(&models, &outcome.results, &outcome.fitted, table_693()).unwrap();
    let b = Bundle::open(dir.path()).unwrap();
    let entry = &b.manifest.criteria[0];
    let fitted = outcome
        .fitted
        .iter()
        .find(|f| f.split.kind == entry.trained_on)
        .unwrap();
    let x: Vec<[f64; 3]> = table_693().x.clone();
    for (kind, model) in &fitted.regressors {
        let loaded = b.regressor(entry, kind.id()).unwrap();
        assert_eq!(
            model.predict(&x).unwrap(),
            loaded.predict(&x).unwrap(),
            "{}",
            kind.id()
        );
    }
    for (kind, model) in &fitted.classifiers {
        let loaded = b.classifier(entry, kind.id()).unwrap();
        assert_eq!(
            model.predict(&x).unwrap(),
            loaded.predict(&x).unwrap(),
            "{}",
            kind.id()
        );
    }
}

#[test]
fn predictor_warns_outside_the_training_domain_and_refuses_absurd_values() {
    let outcome = study_693();
    let dir = tempfile::tempdir().unwrap();
    bundle::save(
        &dir.path().join("models"),
        &outcome.results,
        &outcome.fitted,
        table_693(),
    )
    .unwrap();
    let b = Bundle::open(dir.path().join("models")).unwrap();
    let p = b.predictor(None).unwrap();
    let a = p.answer(&[[3000.0, 3.0, 0.5], [8000.0, 3.0, 0.5]]).unwrap();
    assert!(a[0].warnings.is_empty());
    assert!(a[1].warnings.iter().any(|w| w.contains("n_particles")));
    let e = p.answer(&[[-5.0, 3.0, 0.5]]).unwrap_err().to_string();
    assert!(e.contains("n_particles = -5"), "{e}");
    let e = b.predictor(Some("no_such_model")).unwrap_err().to_string();
    assert!(e.contains("no_such_model") && e.contains("poly2"), "{e}");
}

#[test]
fn a_folder_without_a_manifest_says_how_to_make_a_bundle() {
    let dir = tempfile::tempdir().unwrap();
    let e = Bundle::open(dir.path()).unwrap_err().to_string();
    assert!(e.contains("granclust study --dataset"), "{e}");
}
