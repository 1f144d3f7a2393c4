//! A vertical colour bar with its ticks and label on the right, and optional marks
//! (the threshold of a diverging map, Tcaged on the packing scale) with end labels.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figure::{DrawContext, DrawResult};
use crate::font::text;

/// Number of colour steps drawn along the bar.
const STEPS: usize = 200;
/// Width of the label area right of the bar (px).
const LABEL_AREA: u32 = 86;

/// A colour bar over `[min, max]`.
pub struct ColourBar<'a> {
    /// Lowest value (bottom of the bar).
    pub min: f64,
    /// Highest value (top of the bar).
    pub max: f64,
    /// Axis label with unit.
    pub label: &'a str,
    /// Colour of a value.
    pub colour: &'a dyn Fn(f64) -> RGBColor,
    /// Tick formatter.
    pub tick: &'a dyn Fn(f64) -> String,
    /// Horizontal marks across the bar: (value, colour).
    pub marks: Vec<(f64, RGBColor)>,
    /// Text above the top and below the bottom of the bar (e.g. "cluster" / "gas").
    pub ends: (&'a str, &'a str),
}

impl ColourBar<'_> {
    /// Draws the bar into `area` (a narrow column).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let mut chart = ChartBuilder::on(area)
            .margin_top(52)
            .margin_bottom(66)
            .margin_left(14)
            .margin_right(6)
            .right_y_label_area_size(LABEL_AREA)
            .build_cartesian_2d(0.0..1.0, self.min..self.max)
            .ctx()?
            .set_secondary_coord(0.0..1.0, self.min..self.max);
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .disable_y_axis()
            .draw()
            .ctx()?;
        chart
            .configure_secondary_axes()
            .y_desc(self.label)
            .y_labels(8)
            .y_label_formatter(&|v| (self.tick)(*v))
            .label_style(text(13.0))
            .axis_desc_style(text(14.0))
            .draw()
            .ctx()?;
        let dv = (self.max - self.min) / STEPS as f64;
        chart
            .draw_series((0..STEPS).map(|k| {
                let v = self.min + k as f64 * dv;
                Rectangle::new(
                    [(0.0, v), (1.0, v + dv)],
                    (self.colour)(v + 0.5 * dv).filled(),
                )
            }))
            .ctx()?;
        for &(v, c) in &self.marks {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, v), (1.0, v)],
                    ShapeStyle::from(&c).stroke_width(3),
                )))
                .ctx()?;
        }
        let style = |v: VPos| text(15.0).pos(Pos::new(HPos::Center, v));
        chart
            .draw_series([
                Text::new(
                    self.ends.0.to_string(),
                    (0.5, self.max + 0.02 * (self.max - self.min)),
                    style(VPos::Bottom),
                ),
                Text::new(
                    self.ends.1.to_string(),
                    (0.5, self.min - 0.02 * (self.max - self.min)),
                    style(VPos::Top),
                ),
            ])
            .ctx()?;
        Ok(())
    }
}
