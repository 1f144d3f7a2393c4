//! Parity plot: predicted against true values of a criterion on the test set, with y = x.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;
use crate::stroke::{DASHED, pattern_pieces};

/// Side of the square parity plot (px).
const PARITY_SIZE: u32 = 700;

/// Data of one parity plot (one model, split and criterion).
#[derive(Clone, Debug, PartialEq)]
pub struct ParityData {
    /// Caption, e.g. "δmin · extrapolation in N · random forest".
    pub title: String,
    /// Horizontal axis label with unit, e.g. "true δmin (KS distance, dimensionless)".
    pub x_label: String,
    /// Vertical axis label with unit, e.g. "predicted δmin (dimensionless)".
    pub y_label: String,
    /// (true, predicted) per test row.
    pub points: Vec<(f64, f64)>,
    /// The criterion's threshold (δmin = 0, φcaged = 0.05), drawn as thin dotted guides
    /// so that misclassified points stand out in the off-diagonal quadrants. `None`: no guides.
    pub threshold: Option<f64>,
    /// One line shown in the upper left corner, e.g. "RMSE 0.013 · R² 0.94". Empty: none.
    pub note: String,
}

impl Figure for ParityData {
    fn size(&self) -> (u32, u32) {
        (PARITY_SIZE, PARITY_SIZE)
    }

    fn describe(&self) -> String {
        format!("parity plot {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let finite: Vec<(f64, f64)> = self
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let (mut lo, mut hi) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.0.min(p.1)), hi.max(p.0.max(p.1)))
            });
        if let Some(t) = self.threshold {
            lo = lo.min(t);
            hi = hi.max(t);
        }
        if !lo.is_finite() || hi <= lo {
            (lo, hi) = if lo.is_finite() {
                (lo - 0.5, lo + 0.5)
            } else {
                (0.0, 1.0)
            };
        }
        let pad = 0.05 * (hi - lo);
        let range = (lo - pad)..(hi + pad);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, text(20.0))
            .margin(16)
            .x_label_area_size(56)
            .y_label_area_size(76)
            .build_cartesian_2d(range.clone(), range.clone())
            .ctx()?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| crate::figure::tick_label(*v, 3))
            .y_label_formatter(&|v| crate::figure::tick_label(*v, 3))
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(text(15.0))
            .axis_desc_style(text(17.0))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .ctx()?;
        let plot = chart.plotting_area().clone();
        let to_px = |p: (f64, f64)| {
            let q = plot.map_coordinate(&p);
            (q.0 as f64, q.1 as f64)
        };
        if let Some(t) = self.threshold {
            let guide = ShapeStyle::from(&RGBColor(150, 150, 150)).stroke_width(1);
            for line in [
                vec![(t, range.start), (t, range.end)],
                vec![(range.start, t), (range.end, t)],
            ] {
                for piece in pattern_pieces(&line, &[2.0, 4.0], to_px) {
                    chart
                        .draw_series(std::iter::once(PathElement::new(piece, guide)))
                        .ctx()?;
                }
            }
        }
        let diagonal = vec![(range.start, range.start), (range.end, range.end)];
        let black = ShapeStyle::from(&BLACK).stroke_width(2);
        let mut first = true;
        for piece in pattern_pieces(&diagonal, &DASHED, to_px) {
            let series = chart
                .draw_series(std::iter::once(PathElement::new(piece, black)))
                .ctx()?;
            if first {
                series
                    .label("y = x (perfect prediction)")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], black));
                first = false;
            }
        }
        let blue = RGBColor(31, 119, 180);
        chart
            .draw_series(
                finite
                    .iter()
                    .map(|&p| Circle::new(p, 4, blue.mix(0.75).filled())),
            )
            .ctx()?
            .label(format!("test rows ({})", finite.len()))
            .legend(move |(x, y)| Circle::new((x + 12, y), 4, blue.filled()));
        if !self.note.is_empty() {
            let (x0, y1) = (
                range.start + 0.03 * (range.end - range.start),
                range.end - 0.03 * (range.end - range.start),
            );
            chart
                .draw_series(std::iter::once(Text::new(
                    self.note.clone(),
                    (x0, y1),
                    text(16.0),
                )))
                .ctx()?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(text(15.0))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .ctx()?;
        Ok(())
    }
}
