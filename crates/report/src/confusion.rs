//! Confusion matrices of the classifiers of one split and criterion, drawn as small 2 × 2
//! tables (rows: true state, columns: predicted state; cluster = positive, SPEC §4).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;

/// Pixel size of one small table.
const TABLE: (u32, u32) = (300, 250);
/// Tables per row.
const COLUMNS: usize = 5;
/// Height of the title band (px).
const TITLE_BAND: u32 = 44;

/// One classifier's confusion matrix (counts of test rows).
#[derive(Clone, Debug, PartialEq)]
pub struct ConfusionTable {
    /// Model name.
    pub model: String,
    /// Cluster predicted as cluster.
    pub tp: usize,
    /// Gas predicted as cluster.
    pub fp: usize,
    /// Gas predicted as gas.
    pub tn: usize,
    /// Cluster predicted as gas.
    pub fn_: usize,
}

/// All confusion matrices of one split and criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfusionData {
    /// Caption, e.g. "KS · interpolation".
    pub title: String,
    /// One table per classifier.
    pub tables: Vec<ConfusionTable>,
}

impl ConfusionData {
    fn layout(&self) -> (usize, usize) {
        let n = self.tables.len().max(1);
        let cols = n.min(COLUMNS);
        (cols, n.div_ceil(cols))
    }
}

impl Figure for ConfusionData {
    fn size(&self) -> (u32, u32) {
        let (cols, rows) = self.layout();
        (cols as u32 * TABLE.0, TITLE_BAND + rows as u32 * TABLE.1)
    }

    fn describe(&self) -> String {
        format!("confusion matrices {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (band, body) = root.split_vertically(TITLE_BAND);
        band.draw(&Text::new(self.title.clone(), (14, 10), text(21.0)))
            .ctx()?;
        let (cols, rows) = self.layout();
        for (table, area) in self
            .tables
            .iter()
            .zip(body.split_evenly((rows, cols)).iter())
        {
            draw_table(area, table)?;
        }
        Ok(())
    }
}

fn draw_table<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, t: &ConfusionTable) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let centre = |s: f64| text(s).pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(t.model.clone(), (w / 2, 16), centre(17.0)))
        .ctx()?;
    // Grid: a header column (true state) 70 px wide and a header row (predicted) 46 px high.
    let (left, top, right, bottom) = (88, 66, w - 14, h - 14);
    let (cw, ch) = ((right - left) / 2, (bottom - top) / 2);
    area.draw(&Text::new("predicted", (left + cw, 40), centre(14.0)))
        .ctx()?;
    let total = (t.tp + t.fp + t.tn + t.fn_).max(1) as f64;
    // Rows: true cluster, true gas; columns: predicted cluster, predicted gas.
    let cells = [
        [(t.tp, "TP", true), (t.fn_, "FN", false)],
        [(t.fp, "FP", false), (t.tn, "TN", true)],
    ];
    for (r, (row, row_label)) in cells.iter().zip(["cluster", "gas"]).enumerate() {
        let y0 = top + r as i32 * ch;
        area.draw(&Text::new(
            format!("true {row_label}"),
            (left - 6, y0 + ch / 2),
            text(14.0).pos(Pos::new(HPos::Right, VPos::Center)),
        ))
        .ctx()?;
        for (c, &(count, tag, correct)) in row.iter().enumerate() {
            let x0 = left + c as i32 * cw;
            if r == 0 {
                area.draw(&Text::new(
                    ["cluster", "gas"][c],
                    (x0 + cw / 2, top - 10),
                    centre(14.0),
                ))
                .ctx()?;
            }
            // Shade by the share of the test rows: green when correct, red when wrong.
            let share = count as f64 / total;
            let base = if correct {
                (44.0, 160.0, 44.0)
            } else {
                (214.0, 39.0, 40.0)
            };
            let mix =
                |b: f64| (255.0 - (255.0 - b) * (0.15 + 0.85 * share).min(1.0) * 0.6).round() as u8;
            let fill = RGBColor(mix(base.0), mix(base.1), mix(base.2));
            area.draw(&Rectangle::new(
                [(x0, y0), (x0 + cw, y0 + ch)],
                fill.filled(),
            ))
            .ctx()?;
            area.draw(&Rectangle::new(
                [(x0, y0), (x0 + cw, y0 + ch)],
                BLACK.stroke_width(1),
            ))
            .ctx()?;
            area.draw(&Text::new(
                format!("{count}"),
                (x0 + cw / 2, y0 + ch / 2 - 8),
                centre(22.0),
            ))
            .ctx()?;
            area.draw(&Text::new(
                tag,
                (x0 + cw / 2, y0 + ch / 2 + 16),
                centre(13.0),
            ))
            .ctx()?;
        }
    }
    Ok(())
}
