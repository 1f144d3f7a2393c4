//! Every figure kind, drawn from the synthetic gallery.

use std::path::Path;

use granclust_report::gallery;
use granclust_report::iso::iso_lines;
use granclust_report::{Figure, save_figure};

/// Width and height from a PNG's IHDR chunk (PNG spec §11.2.2: bytes 16..24, big-endian).
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    (be(16), be(20))
}

fn check<F: Figure>(figure: &F, stem: &str, labels: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let files = save_figure(figure, dir.path(), stem).unwrap();
    assert!(
        std::fs::metadata(&files.png).unwrap().len() > 1000,
        "{stem}.png is (nearly) empty"
    );
    assert_eq!(
        png_size(&files.png),
        figure.size(),
        "{stem}.png has the wrong pixel size"
    );
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
        "{stem}.svg is not a complete SVG"
    );
    for label in labels {
        assert!(svg.contains(label), "{stem}.svg lacks the label {label:?}");
    }
    // Nothing half-written stays behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 2, "unexpected files: {leftovers:?}");
}

#[test]
fn parity_plot_files_have_the_size_and_axis_labels() {
    let p = gallery::parity_example();
    check(
        &p,
        "parity",
        &[&p.x_label, &p.y_label, "y = x (perfect prediction)"],
    );
}

#[test]
fn phase_map_files_have_the_size_axis_labels_and_both_state_labels() {
    check(
        &gallery::map_example(),
        "map",
        &[
            "number of beads N",
            "amplitude A (mm)",
            "fill fraction Φ (%)",
            "δmin (KS margin, dimensionless)",
            "\ngas\n</text>",
            "\ncluster\n</text>",
            "edge of the training domain",
        ],
    );
}

#[test]
fn roc_files_have_the_size_axis_labels_and_auc_legend() {
    check(
        &gallery::roc_example(),
        "roc",
        &[
            "false-positive rate FP / (FP + TN)",
            "true-positive rate TP / (TP + FN)",
            "chance (AUC 0.5)",
            "SVC (AUC 0.",
        ],
    );
}

#[test]
fn confusion_files_have_the_size_and_the_cell_names() {
    check(
        &gallery::confusion_example(),
        "confusion",
        &[
            "true cluster",
            "true gas",
            "predicted",
            "\nTP\n</text>",
            "\nFN\n</text>",
        ],
    );
}

#[test]
fn profile_files_have_the_size_and_axis_labels() {
    check(
        &gallery::profile_example(),
        "profile",
        &[
            "position across the gap (x − x₂)/(x₁ − x₂)",
            "packing fraction (dimensionless)",
            "phase ψ / π",
        ],
    );
}

#[test]
fn snapshot_files_have_the_size_and_axis_labels() {
    check(
        &gallery::snapshot_example(),
        "snapshot",
        &[
            "x (mm), excitation axis",
            "y (mm)",
            "z (mm)",
            "local packing fraction",
        ],
    );
}

#[test]
fn snapshot_is_drawn_to_scale() {
    // The figure is sized from the cell: both views share one pixel-per-millimetre scale.
    let s = gallery::snapshot_example();
    let (w, _) = s.size();
    let span_mm = (s.pistons.1 - s.pistons.0) * 1e3;
    assert!(w as f64 > 2.0 * span_mm * granclust_report::SNAPSHOT_PX_PER_MM);
}

#[test]
fn transition_of_a_plane_field_on_the_reference_grid_lies_on_its_analytic_line() {
    // δ(N, A) = (4000 − N)/1000 + 0.2 (A − 3.5): the level 0 line is N = 4000 + 200 (A − 3.5).
    let ns = gallery::reference_n_values();
    let a_s = gallery::reference_a_values_mm();
    let values: Vec<Vec<f64>> = a_s
        .iter()
        .map(|&a| {
            ns.iter()
                .map(|&n| (4000.0 - n) / 1000.0 + 0.2 * (a - 3.5))
                .collect()
        })
        .collect();
    let lines = iso_lines(&ns, &a_s, &values, 0.0).unwrap();
    assert_eq!(lines.len(), 1);
    for &(n, a) in &lines[0] {
        assert!(
            (n - (4000.0 + 200.0 * (a - 3.5))).abs() < 1e-9,
            "({n}, {a}) is off the analytic transition"
        );
    }
    assert_eq!(lines[0].first().unwrap().1, 2.0);
    assert_eq!(lines[0].last().unwrap().1, 5.0);
}
