//! Bad input: every error names the row, the column or the value.

use std::path::Path;

use granclust_ml::study::{NoProgress, StudyConfig, run_study};
use granclust_ml::{Criterion, MlError, SplitKind, Table};

fn parse(text: &str) -> Result<Table, MlError> {
    Table::from_csv_bytes(Path::new("test.csv"), text.as_bytes())
}

#[test]
fn a_missing_column_is_named() {
    let e = parse("n_particles,amplitude_mm,phase_shift_pi,delta_min\n1834,2,0,0.1\n").unwrap_err();
    assert!(matches!(e, MlError::MissingColumn { .. }));
    assert!(e.to_string().contains("phi_caged"), "{e}");
}

#[test]
fn a_nan_or_text_cell_names_row_and_column() {
    let e = parse("N,A,theta,y\n1834,2,0,0.1\n2214,NaN,0,0.2\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("row 2") && e.contains("`A`") && e.contains("NaN"),
        "{e}"
    );
    let e = parse("N,A,theta,y\n1834,2,zero,0.1\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("row 1") && e.contains("`theta`") && e.contains("zero"),
        "{e}"
    );
}

#[test]
fn a_label_contradicting_its_target_is_refused() {
    let e = parse(
        "n_particles,amplitude_mm,phase_shift_pi,delta_min,phi_caged,label_ks\n1834,2,0,0.1,0.0,1\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("label_ks") && e.contains("delta_min"), "{e}");
}

#[test]
fn a_split_leaving_a_class_empty_is_an_error() {
    let mut csv = String::from("N,A,theta,y\n");
    for n in [1834, 2214, 2595, 2976, 3357] {
        for a in [2.0, 3.0, 4.0, 5.0] {
            for t in [0.0, 1.0, 2.0] {
                csv.push_str(&format!("{n},{a},{t},0.5\n"));
            }
        }
    }
    let table = parse(&csv).unwrap();
    let config = StudyConfig {
        criteria: vec![Criterion::Synthetic],
        splits: vec![SplitKind::Interpolation],
        seed: 0,
        all_rows: false,
        with_replicas: false,
    };
    let e = run_study(&table, &config, &NoProgress).unwrap_err();
    assert!(matches!(e, MlError::EmptySplit { .. }), "{e}");
    assert!(e.to_string().contains("no cluster row"), "{e}");
}

#[test]
fn unknown_criterion_split_or_model_names_are_listed() {
    let e = Criterion::parse("kss").unwrap_err().to_string();
    assert!(e.contains("kss") && e.contains("caging"), "{e}");
    let e = SplitKind::parse("extrap").unwrap_err().to_string();
    assert!(e.contains("extrapolation-n"), "{e}");
}
