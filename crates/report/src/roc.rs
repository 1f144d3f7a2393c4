//! ROC curves of all classifiers of one split and criterion on one plot, with the chance
//! diagonal and each AUC in the legend.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::colour::series_colour;
use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;
use crate::stroke::{DASHED, pattern_pieces};

/// Side of the square ROC plot (px).
const ROC_SIZE: u32 = 700;

/// One classifier's ROC curve.
#[derive(Clone, Debug, PartialEq)]
pub struct RocCurve {
    /// Model name for the legend.
    pub model: String,
    /// (false-positive rate, true-positive rate) points, both in [0, 1], in threshold order.
    pub points: Vec<(f64, f64)>,
    /// Area under the curve (dimensionless, 0.5 = chance).
    pub auc: f64,
}

/// All classifiers of one split and criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct RocData {
    /// Caption, e.g. "caging · extrapolation in A".
    pub title: String,
    /// One curve per classifier.
    pub curves: Vec<RocCurve>,
}

impl Figure for RocData {
    fn size(&self) -> (u32, u32) {
        (ROC_SIZE, ROC_SIZE)
    }

    fn describe(&self) -> String {
        format!("ROC curves {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, text(20.0))
            .margin(16)
            .x_label_area_size(56)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.01..1.01, -0.01..1.01)
            .ctx()?;
        chart
            .configure_mesh()
            .x_desc("false-positive rate FP / (FP + TN)")
            .y_desc("true-positive rate TP / (TP + FN)")
            .x_label_formatter(&|v| crate::figure::tick_label(*v, 1))
            .y_label_formatter(&|v| crate::figure::tick_label(*v, 1))
            .label_style(text(15.0))
            .axis_desc_style(text(17.0))
            .draw()
            .ctx()?;
        let plot = chart.plotting_area().clone();
        let to_px = |p: (f64, f64)| {
            let q = plot.map_coordinate(&p);
            (q.0 as f64, q.1 as f64)
        };
        let grey = ShapeStyle::from(&RGBColor(110, 110, 110)).stroke_width(2);
        for (k, piece) in pattern_pieces(&[(0.0, 0.0), (1.0, 1.0)], &DASHED, to_px)
            .into_iter()
            .enumerate()
        {
            let series = chart
                .draw_series(std::iter::once(PathElement::new(piece, grey)))
                .ctx()?;
            if k == 0 {
                series
                    .label("chance (AUC 0.5)")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], grey));
            }
        }
        for (i, curve) in self.curves.iter().enumerate() {
            let style = ShapeStyle::from(&series_colour(i)).stroke_width(3);
            let points: Vec<(f64, f64)> = curve
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(points, style)))
                .ctx()?
                .label(format!("{} (AUC {:.3})", curve.model, curve.auc))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
        // Lower right lies below the chance line, where a useful classifier never goes.
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(text(15.0))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .ctx()?;
        Ok(())
    }
}
