//! A run's criteria against phase: δ(ψ) with its cluster threshold 0, and the caged fraction
//! Ncaged(ψ)/N with its threshold 0.05 (SPEC §2) — where in the cycle the cluster forms.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;
use crate::stroke::{DASHED, pattern_pieces};

/// Pixel size of one panel.
const PANEL: (u32, u32) = (700, 420);

/// One curve against phase with the threshold that separates gas from cluster.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseCurve {
    /// Vertical axis label with unit, e.g. "δ(ψ) = T − Dmax(ψ) (dimensionless)".
    pub y_label: String,
    /// One value per phase (NaN where missing).
    pub values: Vec<f64>,
    /// Threshold (drawn dashed) and its legend text, e.g. (0.0, "cluster below 0").
    pub threshold: (f64, String),
}

/// Criteria against phase for one run, one panel per curve.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseCurves {
    /// Caption.
    pub title: String,
    /// The curves; phases are ψ_j = 2π j / len for each.
    pub curves: Vec<PhaseCurve>,
}

impl Figure for PhaseCurves {
    fn size(&self) -> (u32, u32) {
        (PANEL.0 * self.curves.len().max(1) as u32, PANEL.1 + 40)
    }

    fn describe(&self) -> String {
        format!("criteria against phase {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let root = root.titled(&self.title, text(20.0)).ctx()?;
        let panels = root.split_evenly((1, self.curves.len().max(1)));
        for (curve, area) in self.curves.iter().zip(panels.iter()) {
            let n = curve.values.len().max(1);
            let finite = curve.values.iter().copied().filter(|v| v.is_finite());
            let (lo, hi) = finite.fold((curve.threshold.0, curve.threshold.0), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let pad = 0.08 * (hi - lo).max(1e-6);
            // The key sits in the caption, never over the curve.
            let key = format!("blue: phase average · red dashed: {}", curve.threshold.1);
            let mut chart = ChartBuilder::on(area)
                .caption(key, text(15.0))
                .margin(14)
                .x_label_area_size(52)
                .y_label_area_size(74)
                .build_cartesian_2d(0.0..2.0, (lo - pad)..(hi + pad))
                .ctx()?;
            chart
                .configure_mesh()
                .x_desc("phase ψ / π")
                .y_desc(&curve.y_label)
                .x_label_formatter(&|v| crate::figure::tick_label(*v, 1))
                .y_label_formatter(&|v| crate::figure::tick_label(*v, 3))
                .label_style(text(14.0))
                .axis_desc_style(text(16.0))
                .draw()
                .ctx()?;
            let plot = chart.plotting_area().clone();
            let to_px = |p: (f64, f64)| {
                let q = plot.map_coordinate(&p);
                (q.0 as f64, q.1 as f64)
            };
            let red = ShapeStyle::from(&RGBColor(178, 24, 43)).stroke_width(2);
            let t = curve.threshold.0;
            for (k, piece) in pattern_pieces(&[(0.0, t), (2.0, t)], &DASHED, to_px)
                .into_iter()
                .enumerate()
            {
                let s = chart
                    .draw_series(std::iter::once(PathElement::new(piece, red)))
                    .ctx()?;
                if k == 0 {
                    s.label(curve.threshold.1.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], red));
                }
            }
            let blue = ShapeStyle::from(&RGBColor(31, 119, 180)).stroke_width(3);
            let points: Vec<(f64, f64)> = curve
                .values
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(j, &v)| (2.0 * j as f64 / n as f64, v))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(points.clone(), blue)))
                .ctx()?;
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&p| Circle::new(p, 3, blue.color.filled())),
                )
                .ctx()?;
        }
        Ok(())
    }
}
