//! One figure = one drawing routine rendered twice, to PNG and to SVG, written atomically
//! (temporary file in the target folder, then rename).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ReportError;
use crate::font::ensure_font;

/// Result of a drawing routine; the error is the backend's message.
pub type DrawResult = Result<(), String>;

/// Converts any displayable backend error into the drawing routines' `String` error.
pub(crate) trait DrawContext<T> {
    /// Maps the error to its message.
    fn ctx(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> DrawContext<T> for Result<T, E> {
    fn ctx(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// A drawable figure: its pixel size and how to draw it on any plotters backend.
pub trait Figure {
    /// Width × height in pixels of the PNG (the SVG uses the same user units).
    fn size(&self) -> (u32, u32);
    /// What the figure shows, for error messages and the report's captions.
    fn describe(&self) -> String;
    /// Draws the figure on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// The two files of one saved figure.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureFiles {
    /// The PNG (raster, for the report and quick viewing).
    pub png: PathBuf,
    /// The SVG (vector, for papers).
    pub svg: PathBuf,
}

/// Draws `figure` to `dir/stem.png` and `dir/stem.svg` (creating `dir`); each file is
/// written to a temporary file in `dir` first and renamed, so no half-written figure remains.
pub fn save_figure<F: Figure>(
    figure: &F,
    dir: &Path,
    stem: &str,
) -> Result<FigureFiles, ReportError> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
    let size = figure.size();
    let draw_err = |message: String| ReportError::Draw {
        figure: format!("{stem} ({})", figure.describe()),
        message,
    };

    let png = dir.join(format!("{stem}.png"));
    // plotters picks the image encoder from the extension: the temporary file must end in .png.
    let tmp = granclust_cell::atomic::Pending::with_suffix(&png, true, ".png").map_err(io)?;
    {
        let root = BitMapBackend::new(tmp.temp_path(), size).into_drawing_area();
        root.fill(&WHITE).ctx().map_err(draw_err)?;
        figure.draw(&root).map_err(draw_err)?;
        root.present().ctx().map_err(draw_err)?;
    }
    tmp.commit().map_err(io)?;

    let svg = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).ctx().map_err(draw_err)?;
        figure.draw(&root).map_err(draw_err)?;
        root.present().ctx().map_err(draw_err)?;
    }
    write_atomic(&svg, text.as_bytes())?;
    Ok(FigureFiles { png, svg })
}

/// Writes `bytes` to `path` through the one atomic writer ([`granclust_cell::atomic::write`]),
/// creating the folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| ReportError::io(&dir, e))?;
    granclust_cell::atomic::write(path, bytes, true).map_err(io)
}

fn io(e: granclust_cell::atomic::WriteError) -> ReportError {
    ReportError::io(e.path, e.source)
}

/// An axis or colour-bar tick label with `decimals` decimals; a value that rounds to zero is a
/// plain zero ("0.0", not "-0.0"), whatever the sign of the rounding error that brought it.
pub fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

#[cfg(test)]
mod tick_tests {
    use super::tick_label;

    #[test]
    fn ticks_never_print_minus_zero() {
        assert_eq!(tick_label(-1e-17, 1), "0.0");
        assert_eq!(tick_label(-0.0, 3), "0.000");
        assert_eq!(tick_label(-0.04, 1), "0.0");
        assert_eq!(tick_label(-0.06, 1), "-0.1");
        assert_eq!(tick_label(2.5, 0), "2");
        assert_eq!(tick_label(-3.0, 0), "-3");
    }
}
