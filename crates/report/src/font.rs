//! The embedded font: DejaVu Sans, registered once with plotters' `ab_glyph` text backend,
//! so that text renders on a bare machine (no fontconfig, no system fonts).

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::ReportError;

/// Family name under which DejaVu Sans is registered; every figure uses it.
pub const FONT_FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers DejaVu Sans (regular and bold) as [`FONT_FAMILY`]. Idempotent and thread-safe.
pub fn ensure_font() -> Result<(), ReportError> {
    let ok = REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
            && plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold())
                .is_ok()
    });
    if *ok { Ok(()) } else { Err(ReportError::Font) }
}

/// The text style of every label: DejaVu Sans at `size` pixels, black.
pub fn text(size: f64) -> plotters::style::TextStyle<'static> {
    use plotters::style::IntoFont;
    (FONT_FAMILY, size)
        .into_font()
        .color(&plotters::style::BLACK)
}
