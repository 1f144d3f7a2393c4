//! A frame as the experiment's cameras see it: the beads projected on the x–y and x–z planes,
//! drawn to scale, coloured by local packing fraction (bead volume / Voronoi cell volume),
//! the pistons drawn at their positions.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ReportError;
use crate::cell::{CELL_LY, CELL_LZ};
use crate::colour::viridis;
use crate::colour_bar::ColourBar;
use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;

/// Pixels per millimetre of both views (the same in x, y and z: drawn to scale).
pub const SNAPSHOT_PX_PER_MM: f64 = 14.0;
/// Space around the cell in each view (m).
const VIEW_MARGIN: f64 = 1.5e-3;
/// Upper end of the colour scale of the local packing fraction (dimensionless).
const PACKING_SCALE_MAX: f64 = 0.6;
/// Caging threshold Tcaged on the local packing fraction (SPEC §2), marked on the colour bar.
const T_CAGED: f64 = 0.285;
/// Label areas and margins of a view (px).
const Y_LABEL_AREA: u32 = 62;
const X_LABEL_AREA: u32 = 50;
const VIEW_MARGIN_PX: u32 = 12;
const TITLE_BAND: u32 = 62;
const VIEW_TITLE: u32 = 28;
const BAR_COLUMN: u32 = 170;
/// Piston plate drawn thickness (m), outside the gap.
const PISTON_THICKNESS: f64 = 1.5e-3;

/// One frame of beads. Positions in metres, origin at the cell centre at rest, x along the
/// excitation.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Caption, e.g. "frame 120 · t = 4.000 s · N = 5643".
    pub title: String,
    /// Bead centres (m).
    pub positions: Vec<[f64; 3]>,
    /// Bead radii (m).
    pub radii: Vec<f64>,
    /// Local packing fraction per bead (dimensionless); NaN where unknown (drawn grey).
    pub local_packing: Vec<f64>,
    /// Left and right piston positions x₂, x₁ at this frame (m).
    pub pistons: (f64, f64),
}

impl Snapshot {
    /// Checks that every bead has a radius and a packing value and that the pistons are ordered.
    pub fn validate(&self) -> Result<(), ReportError> {
        let n = self.positions.len();
        if self.radii.len() != n || self.local_packing.len() != n {
            return Err(ReportError::BadData(format!(
                "snapshot: {n} positions but {} radii and {} packing values; give one of each per bead",
                self.radii.len(),
                self.local_packing.len()
            )));
        }
        if self.pistons.0.partial_cmp(&self.pistons.1) != Some(std::cmp::Ordering::Less) {
            return Err(ReportError::BadData(format!(
                "snapshot: left piston x₂ = {} m must lie left of the right piston x₁ = {} m",
                self.pistons.0, self.pistons.1
            )));
        }
        Ok(())
    }

    fn x_range(&self) -> (f64, f64) {
        (
            self.pistons.0 - PISTON_THICKNESS - VIEW_MARGIN,
            self.pistons.1 + PISTON_THICKNESS + VIEW_MARGIN,
        )
    }

    /// Pixel size of one view's plotting area for a transverse extent `lt` (m).
    fn plot_px(&self, lt: f64) -> (u32, u32) {
        let (x0, x1) = self.x_range();
        let mm = |m: f64| m * 1.0e3 * SNAPSHOT_PX_PER_MM;
        (
            mm(x1 - x0).round() as u32,
            mm(lt + 2.0 * VIEW_MARGIN).round() as u32,
        )
    }

    fn view_px(&self) -> (u32, u32) {
        let (w, h) = self.plot_px(CELL_LY.max(CELL_LZ));
        (
            w + Y_LABEL_AREA + 2 * VIEW_MARGIN_PX,
            h + X_LABEL_AREA + 2 * VIEW_MARGIN_PX + VIEW_TITLE,
        )
    }
}

impl Figure for Snapshot {
    fn size(&self) -> (u32, u32) {
        let (w, h) = self.view_px();
        (2 * w + BAR_COLUMN, TITLE_BAND + h)
    }

    fn describe(&self) -> String {
        format!("snapshot {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        self.validate().map_err(|e| e.to_string())?;
        let (band, body) = root.split_vertically(TITLE_BAND);
        band.draw(&Text::new(self.title.clone(), (14, 10), text(20.0)))
            .ctx()?;
        let note = "white line on the colour bar: Tcaged = 0.285 (a bead above it is caged); grey plates: pistons";
        band.draw(&Text::new(note, (14, 38), text(14.0))).ctx()?;
        let (w, _) = self.view_px();
        let (left, rest) = body.split_horizontally(w);
        let (right, bar) = rest.split_horizontally(w);
        self.draw_view(&left, 1, CELL_LY, "top camera: x–y plane", "y (mm)")?;
        self.draw_view(&right, 2, CELL_LZ, "side camera: x–z plane", "z (mm)")?;
        draw_packing_bar(&bar)
    }
}

impl Snapshot {
    /// Draws the projection on the plane (x, axis); beads are drawn back to front along the
    /// remaining axis so that the nearest ones stay visible, as in a photograph.
    fn draw_view<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        axis: usize,
        lt: f64,
        title: &str,
        t_label: &str,
    ) -> DrawResult {
        let (area_t, area) = area.split_vertically(VIEW_TITLE);
        area_t
            .draw(&Text::new(
                title.to_string(),
                (Y_LABEL_AREA as i32 + 12, 4),
                text(16.0),
            ))
            .ctx()?;
        let (x0, x1) = self.x_range();
        let half = 0.5 * lt + VIEW_MARGIN;
        let mm = 1.0e3;
        let mut chart = ChartBuilder::on(&area)
            .margin(VIEW_MARGIN_PX)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x0 * mm..x1 * mm, -half * mm..half * mm)
            .ctx()?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (mm), excitation axis")
            .y_desc(t_label)
            .x_label_formatter(&|v| crate::figure::tick_label(*v, 0))
            .y_label_formatter(&|v| crate::figure::tick_label(*v, 0))
            .label_style(text(13.0))
            .axis_desc_style(text(15.0))
            .draw()
            .ctx()?;
        // Pixel scale actually obtained (px per mm along x): the bead radius uses it.
        let (pw, _) = chart.plotting_area().dim_in_pixel();
        let px_per_mm = pw as f64 / ((x1 - x0) * mm);
        // Walls at ±lt/2 and pistons as grey plates.
        let wall = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(2);
        for t in [-0.5 * lt, 0.5 * lt] {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(self.pistons.0 * mm, t * mm), (self.pistons.1 * mm, t * mm)],
                    wall,
                )))
                .ctx()?;
        }
        let plate = RGBColor(150, 150, 150).filled();
        for (xa, xb) in [
            (self.pistons.0 - PISTON_THICKNESS, self.pistons.0),
            (self.pistons.1, self.pistons.1 + PISTON_THICKNESS),
        ] {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(xa * mm, -0.5 * lt * mm), (xb * mm, 0.5 * lt * mm)],
                    plate,
                )))
                .ctx()?;
        }
        let depth = if axis == 1 { 2 } else { 1 };
        let mut order: Vec<usize> = (0..self.positions.len()).collect();
        order.sort_by(|&a, &b| self.positions[a][depth].total_cmp(&self.positions[b][depth]));
        let outline = ShapeStyle::from(&RGBColor(30, 30, 30).mix(0.6)).stroke_width(1);
        for i in order {
            let p = self.positions[i];
            let centre = (p[0] * mm, p[axis] * mm);
            let r = self.radii[i] * mm * px_per_mm;
            let fill = viridis(self.local_packing[i], 0.0, PACKING_SCALE_MAX);
            chart
                .plotting_area()
                .draw(&Circle::new(centre, r, fill.filled()))
                .ctx()?;
            chart
                .plotting_area()
                .draw(&Circle::new(centre, r, outline))
                .ctx()?;
        }
        Ok(())
    }
}

fn draw_packing_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> DrawResult {
    ColourBar {
        min: 0.0,
        max: PACKING_SCALE_MAX,
        label: "local packing fraction (bead / Voronoi cell volume)",
        colour: &|v| viridis(v, 0.0, PACKING_SCALE_MAX),
        tick: &|v| crate::figure::tick_label(v, 2),
        marks: vec![(T_CAGED, WHITE)],
        ends: ("", ""),
    }
    .draw(area)
}
