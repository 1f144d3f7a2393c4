//! Draws one figure of every kind from synthetic data into the folder given as the first
//! argument (default `target/gallery`), to look at them, and prints the time each took:
//! `cargo run --release -p granclust-report --example gallery -- DIR`.

use std::path::PathBuf;
use std::time::Instant;

use granclust_report::{Figure, ReportError, gallery, save_figure};

fn timed<F: Figure>(figure: &F, dir: &std::path::Path, stem: &str) -> Result<(), ReportError> {
    let start = Instant::now();
    let files = save_figure(figure, dir, stem)?;
    let size = |p: &std::path::Path| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    println!(
        "{stem:10} {:>5}×{:<5} PNG {:>8} B  SVG {:>8} B  {:>7.1} ms (both files)",
        figure.size().0,
        figure.size().1,
        size(&files.png),
        size(&files.svg),
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}

fn main() -> Result<(), ReportError> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/gallery".into()),
    );
    timed(&gallery::parity_example(), &dir, "parity")?;
    timed(&gallery::map_example(), &dir, "map")?;
    timed(&gallery::roc_example(), &dir, "roc")?;
    timed(&gallery::confusion_example(), &dir, "confusion")?;
    timed(&gallery::profile_example(), &dir, "profile")?;
    timed(&gallery::snapshot_example(), &dir, "snapshot")?;
    Ok(())
}
