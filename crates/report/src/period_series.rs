//! A run's criteria against time, period by period (`report --run`): each analysed period's own
//! extreme over its frames (δmin of its frames; the largest caged fraction of its Voronoi
//! frames) as dots, and the phase-averaged estimate of the run's first 10, 20, … analysed periods
//! (its `prefixes`) as a line, with the threshold — so that a reader sees whether the state is
//! stationary over the window and when the estimate settles (the question of a stopping rule).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;
use crate::stroke::{DASHED, pattern_pieces};

/// Pixel size of one panel.
const PANEL: (u32, u32) = (700, 420);

/// One criterion against the analysed period.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodPanel {
    /// Vertical axis label with unit.
    pub y_label: String,
    /// `(period since the start of the excitation, value)` of each period's own extreme.
    pub per_period: Vec<(f64, f64)>,
    /// `(period since the start of the excitation, value)` of each transient period's own
    /// extreme (a `stop = "decided"` run's transient watch; empty otherwise).
    pub transient: Vec<(f64, f64)>,
    /// `(period since the start, estimate)` of the phase-averaged estimate over the first
    /// analysed periods (empty in records without prefixes).
    pub cumulative: Vec<(f64, f64)>,
    /// Threshold (drawn dashed) and its legend text.
    pub threshold: (f64, String),
}

/// The criteria of one run against its analysed periods, one panel per criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodSeries {
    /// Caption.
    pub title: String,
    /// The panels.
    pub panels: Vec<PeriodPanel>,
    /// Where a `stop = "decided"` run's transient test started the analysis (periods since the
    /// start of the excitation), drawn as a vertical line; `None` for a protocol's fixed
    /// transient.
    pub analysis_start: Option<f64>,
}

impl Figure for PeriodSeries {
    fn size(&self) -> (u32, u32) {
        (PANEL.0 * self.panels.len().max(1) as u32, PANEL.1 + 40)
    }

    fn describe(&self) -> String {
        format!("criteria per period {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let root = root.titled(&self.title, text(20.0)).ctx()?;
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            let all = panel
                .per_period
                .iter()
                .chain(&panel.transient)
                .chain(&panel.cumulative);
            let (mut x0, mut x1, mut lo, mut hi) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                panel.threshold.0,
                panel.threshold.0,
            );
            for &(x, y) in all.filter(|p| p.0.is_finite() && p.1.is_finite()) {
                (x0, x1, lo, hi) = (x0.min(x), x1.max(x), lo.min(y), hi.max(y));
            }
            if self.analysis_start.is_some() {
                // The transient from the start of the excitation, in every panel.
                x0 = x0.min(0.0);
            }
            if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) {
                (x0, x1) = (x0.min(0.0), x0.max(0.0) + 1.0);
            }
            let pad = 0.08 * (hi - lo).max(1e-6);
            let key = if self.analysis_start.is_some() {
                "grey: transient periods (line: where its test ended it) · blue: analysed periods · black: average so far · red dashed: threshold"
            } else {
                "blue dots: each period's own frames · black line: phase average of the periods so far · red dashed: threshold"
            };
            let mut chart = ChartBuilder::on(area)
                .caption(
                    key,
                    text(if self.analysis_start.is_some() {
                        10.0
                    } else {
                        13.0
                    }),
                )
                .margin(14)
                .x_label_area_size(52)
                .y_label_area_size(74)
                .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
                .ctx()?;
            chart
                .configure_mesh()
                .x_desc("period since the start of the excitation")
                .y_desc(&panel.y_label)
                .x_label_formatter(&|v| crate::figure::tick_label(*v, 0))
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
            let t = panel.threshold.0;
            for piece in pattern_pieces(&[(x0, t), (x1, t)], &DASHED, to_px) {
                chart
                    .draw_series(std::iter::once(PathElement::new(piece, red)))
                    .ctx()?;
            }
            let grey = RGBColor(130, 130, 130);
            let blue = RGBColor(31, 119, 180);
            // The transient's dots, then the analysed periods' (their own extremes).
            for (points, colour) in [(&panel.transient, grey), (&panel.per_period, blue)] {
                chart
                    .draw_series(
                        points
                            .iter()
                            .filter(|p| p.1.is_finite())
                            .map(|&p| Circle::new(p, 3, colour.filled())),
                    )
                    .ctx()?;
            }
            if let Some(x) = self.analysis_start {
                let (ylo, yhi) = (lo - pad, hi + pad);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x, ylo), (x, yhi)],
                        ShapeStyle::from(&grey).stroke_width(2),
                    )))
                    .ctx()?;
            }
            if !panel.cumulative.is_empty() {
                let black = ShapeStyle::from(&BLACK).stroke_width(3);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        panel.cumulative.clone(),
                        black,
                    )))
                    .ctx()?;
                chart
                    .draw_series(
                        panel
                            .cumulative
                            .iter()
                            .map(|&p| Circle::new(p, 4, BLACK.filled())),
                    )
                    .ctx()?;
            }
        }
        Ok(())
    }
}
