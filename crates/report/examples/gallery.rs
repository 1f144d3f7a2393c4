//! Draws one figure of every kind from synthetic data into the folder given as the first
//! argument (default `target/gallery`), to look at them: `cargo run -p granclust-report --example gallery`.

use std::path::PathBuf;

use granclust_report::*;

fn main() -> Result<(), ReportError> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/gallery".into()),
    );
    for (stem, files) in granclust_report::gallery::draw_all(&dir)? {
        println!("{stem}: {} {}", files.png.display(), files.svg.display());
    }
    Ok(())
}
