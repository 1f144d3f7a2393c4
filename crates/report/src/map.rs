//! Phase-diagram maps over (N, A) at fixed θ: the true criterion and each model's prediction
//! side by side, colour-filled on a diverging map centred on the threshold, the transition as
//! a dashed iso-line, the edge of the training domain (extrapolation splits) as a dash-dot
//! line, the fill fraction Φ on the top axis, "gas" and "cluster" written in their regions.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::ReportError;
use crate::cell::fill_fraction;
use crate::colour::DivergingMap;
use crate::colour_bar::ColourBar;
use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;
use crate::iso::iso_lines;
use crate::stroke::{DASH_DOT, DASHED, pattern_pieces};

/// Pixel size of one map panel.
const PANEL: (u32, u32) = (500, 420);
/// Panels per row.
const COLUMNS: usize = 3;
/// Height of the title band with the line key (px).
const TITLE_BAND: u32 = 64;
/// Width of the colour-bar column (px).
const BAR_COLUMN: u32 = 150;
/// Sub-cells per grid cell and direction for the bilinear colour fill.
const FILL_SUBDIVISION: usize = 6;
/// Colour of cells with a missing corner value.
const MISSING: RGBColor = RGBColor(200, 200, 200);
/// Half side of the square marking a grid point with a value (px).
const NODE_MARK: i32 = 4;
/// Distance of the "gas"/"cluster" labels from the plot border (px).
const LABEL_INSET: f64 = 6.0;

/// The criterion a map shows: its label with unit, threshold and direction.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCriterion {
    /// Short symbol for the key, e.g. "δmin".
    pub symbol: String,
    /// Colour-bar label with unit, e.g. "δmin (KS margin, dimensionless)".
    pub label: String,
    /// Transition value: 0 for δmin, 0.05 for φcaged (SPEC §2).
    pub threshold: f64,
    /// True when values above the threshold are clusters (φcaged); false for δmin.
    pub cluster_above: bool,
}

/// Edge of the training domain of an extrapolation split.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrainingEdge {
    /// Trained on N ≤ this value (beads).
    MaxParticles(f64),
    /// Trained on A ≤ this value (mm).
    MaxAmplitudeMm(f64),
}

/// One phase diagram: grids are indexed `grid[ia][in]` (one row per amplitude, one value per
/// N); missing points are NaN.
#[derive(Clone, Debug, PartialEq)]
pub struct MapData {
    /// Caption, e.g. "δmin at θ = 1.00π · extrapolation in N".
    pub title: String,
    /// Numbers of beads N of the grid columns (increasing).
    pub n_values: Vec<f64>,
    /// Amplitudes A (mm) of the grid rows (increasing).
    pub a_values_mm: Vec<f64>,
    /// The criterion shown.
    pub criterion: MapCriterion,
    /// The simulated (true) criterion; NaN where no run exists.
    pub true_grid: Vec<Vec<f64>>,
    /// Each model's prediction, `(model name, grid)`.
    pub predicted_grids: Vec<(String, Vec<Vec<f64>>)>,
    /// Training-domain edge for extrapolation splits; `None` for interpolation.
    pub training_edge: Option<TrainingEdge>,
    /// Reference points drawn on every panel as a black cross with a label, `(N, A mm,
    /// label)`: e.g. the transitions the reference study states at θ = π.
    pub references: Vec<(f64, f64, String)>,
}

impl MapData {
    /// Checks shapes and axes; the message names what is wrong.
    pub fn validate(&self) -> Result<(), ReportError> {
        let (nx, ny) = (self.n_values.len(), self.a_values_mm.len());
        if nx < 2 || ny < 2 {
            return Err(ReportError::BadData(format!(
                "a phase map needs at least 2 values of N and of A, got {nx} × {ny}; sweep a larger grid"
            )));
        }
        let grids = std::iter::once(("true", &self.true_grid))
            .chain(self.predicted_grids.iter().map(|(m, g)| (m.as_str(), g)));
        for (name, g) in grids {
            if g.len() != ny || g.iter().any(|r| r.len() != nx) {
                return Err(ReportError::BadData(format!(
                    "phase map '{name}': the grid must be {ny} rows (A) × {nx} columns (N)"
                )));
            }
        }
        crate::iso::iso_lines(
            &self.n_values,
            &self.a_values_mm,
            &self.true_grid,
            self.criterion.threshold,
        )
        .map(|_| ())
    }

    fn panels(&self) -> Vec<(String, &Vec<Vec<f64>>)> {
        std::iter::once(("simulation (true)".to_string(), &self.true_grid))
            .chain(self.predicted_grids.iter().map(|(m, g)| (m.clone(), g)))
            .collect()
    }

    fn layout(&self) -> (usize, usize) {
        let n = 1 + self.predicted_grids.len();
        let cols = n.min(COLUMNS);
        (cols, n.div_ceil(cols))
    }

    fn colour_map(&self) -> DivergingMap {
        let values = self
            .panels()
            .into_iter()
            .flat_map(|(_, g)| g.iter().flatten().copied().collect::<Vec<_>>());
        DivergingMap::covering(
            values,
            self.criterion.threshold,
            self.criterion.cluster_above,
        )
    }
}

impl Figure for MapData {
    fn size(&self) -> (u32, u32) {
        let (cols, rows) = self.layout();
        (
            cols as u32 * PANEL.0 + BAR_COLUMN,
            TITLE_BAND + rows as u32 * PANEL.1,
        )
    }

    fn describe(&self) -> String {
        format!("phase map {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        self.validate().map_err(|e| e.to_string())?;
        let map = self.colour_map();
        let (width, _) = self.size();
        let (band, body) = root.split_vertically(TITLE_BAND);
        draw_title_band(
            &band,
            &self.title,
            &self.criterion,
            self.training_edge.is_some(),
            !self.references.is_empty(),
        )?;
        let (panels_area, bar_area) = body.split_horizontally(width - BAR_COLUMN);
        let (cols, rows) = self.layout();
        let cells = panels_area.split_evenly((rows, cols));
        for ((name, grid), area) in self.panels().into_iter().zip(cells.iter()) {
            draw_panel(area, self, &name, grid, &map)?;
        }
        draw_colour_bar(&bar_area, &self.criterion, &map)
    }
}

fn draw_title_band<DB: DrawingBackend>(
    band: &DrawingArea<DB, Shift>,
    title: &str,
    criterion: &MapCriterion,
    with_edge: bool,
    with_references: bool,
) -> DrawResult {
    band.draw(&Text::new(title.to_string(), (16, 10), text(22.0)))
        .ctx()?;
    let key_y = 44;
    let mut x = 16;
    let black = ShapeStyle::from(&BLACK).stroke_width(2);
    let mut keys = vec![(
        DASHED.to_vec(),
        format!("transition {} = {}", criterion.symbol, criterion.threshold),
    )];
    if with_edge {
        keys.push((DASH_DOT.to_vec(), "edge of the training domain".to_string()));
    }
    for (pattern, label) in keys {
        let line = [(x as f64, key_y as f64), (x as f64 + 44.0, key_y as f64)];
        for piece in pattern_pieces(&line, &pattern, |p| p) {
            let px: Vec<(i32, i32)> = piece
                .iter()
                .map(|p| (p.0.round() as i32, p.1.round() as i32))
                .collect();
            band.draw(&PathElement::new(px, black)).ctx()?;
        }
        band.draw(&Text::new(label.clone(), (x + 52, key_y - 8), text(16.0)))
            .ctx()?;
        x += 52 + 9 * label.chars().count() as i32 + 40;
    }
    if with_references {
        band.draw(&Text::new(
            "× = reference transition".to_string(),
            (x, key_y - 8),
            text(16.0),
        ))
        .ctx()?;
        x += 9 * 26 + 40;
    }
    let note = "colour: blue = gas side, white = threshold, red = cluster side; squares = grid points with a value; grey = no value";
    band.draw(&Text::new(note, (x, key_y - 8), text(14.0)))
        .ctx()?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &MapData,
    name: &str,
    grid: &[Vec<f64>],
    map: &DivergingMap,
) -> DrawResult {
    let (xs, ys) = (&data.n_values, &data.a_values_mm);
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    let mut chart = ChartBuilder::on(area)
        .caption(name, text(18.0))
        .margin(10)
        .margin_right(18)
        .x_label_area_size(46)
        .top_x_label_area_size(44)
        .y_label_area_size(58)
        .build_cartesian_2d(x0..x1, y0..y1)
        .ctx()?
        .set_secondary_coord(100.0 * fill_fraction(x0)..100.0 * fill_fraction(x1), y0..y1);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("number of beads N")
        .y_desc("amplitude A (mm)")
        .x_labels(6)
        .y_labels(7)
        .x_label_formatter(&|v| crate::figure::tick_label(*v, 0))
        .y_label_formatter(&|v| crate::figure::tick_label(*v, 1))
        .label_style(text(13.0))
        .axis_desc_style(text(14.0))
        .draw()
        .ctx()?;
    chart
        .configure_secondary_axes()
        .x_desc("fill fraction Φ (%)")
        .x_labels(6)
        .x_label_formatter(&|v| crate::figure::tick_label(*v, 1))
        .label_style(text(13.0))
        .axis_desc_style(text(14.0))
        .draw()
        .ctx()?;

    // Colour fill: bilinear interpolation of the node values, the same interpolant the
    // iso-line follows along the cell edges.
    let s = FILL_SUBDIVISION;
    let mut rects = Vec::new();
    for j in 0..ys.len() - 1 {
        for i in 0..xs.len() - 1 {
            let c = [
                grid[j][i],
                grid[j][i + 1],
                grid[j + 1][i + 1],
                grid[j + 1][i],
            ];
            let (dx, dy) = (
                (xs[i + 1] - xs[i]) / s as f64,
                (ys[j + 1] - ys[j]) / s as f64,
            );
            if c.iter().any(|v| !v.is_finite()) {
                rects.push(Rectangle::new(
                    [(xs[i], ys[j]), (xs[i + 1], ys[j + 1])],
                    MISSING.filled(),
                ));
                continue;
            }
            for b in 0..s {
                for a in 0..s {
                    let (u, v) = ((a as f64 + 0.5) / s as f64, (b as f64 + 0.5) / s as f64);
                    let value = c[0] * (1.0 - u) * (1.0 - v)
                        + c[1] * u * (1.0 - v)
                        + c[2] * u * v
                        + c[3] * (1.0 - u) * v;
                    let (rx, ry) = (xs[i] + a as f64 * dx, ys[j] + b as f64 * dy);
                    rects.push(Rectangle::new(
                        [(rx, ry), (rx + dx, ry + dy)],
                        map.colour(value).filled(),
                    ));
                }
            }
        }
    }
    chart.draw_series(rects).ctx()?;

    let plot = chart.plotting_area().clone();
    let to_px = |p: (f64, f64)| {
        let q = plot.map_coordinate(&p);
        (q.0 as f64, q.1 as f64)
    };
    let black = ShapeStyle::from(&BLACK).stroke_width(2);
    draw_boundary(&mut chart, xs, ys, grid, data.criterion.threshold)?;
    if let Some(edge) = data.training_edge {
        let line = match edge {
            TrainingEdge::MaxParticles(n) => vec![(n, y0), (n, y1)],
            TrainingEdge::MaxAmplitudeMm(a) => vec![(x0, a), (x1, a)],
        };
        for piece in pattern_pieces(&line, &DASH_DOT, to_px) {
            chart
                .draw_series(std::iter::once(PathElement::new(piece, black)))
                .ctx()?;
        }
    }
    // Every grid point with a value: a square in its own colour, so that sparse grids (the test
    // rows of a random split) still show each value.
    let mut marks = Vec::new();
    for (j, &y) in ys.iter().enumerate() {
        for (i, &x) in xs.iter().enumerate() {
            let v = grid[j][i];
            if v.is_finite() {
                let c = map.colour(v);
                marks.push(
                    EmptyElement::at((x, y))
                        + Rectangle::new(
                            [(-NODE_MARK, -NODE_MARK), (NODE_MARK, NODE_MARK)],
                            c.filled(),
                        ),
                );
                marks.push(
                    EmptyElement::at((x, y))
                        + Rectangle::new(
                            [(-NODE_MARK, -NODE_MARK), (NODE_MARK, NODE_MARK)],
                            BLACK.mix(0.6).stroke_width(1),
                        ),
                );
            }
        }
    }
    chart.draw_series(marks).ctx()?;
    let crosses = data.references.iter().map(|(n, a, label)| {
        let arm = REFERENCE_ARM;
        EmptyElement::at((*n, *a))
            + PathElement::new(vec![(-arm, -arm), (arm, arm)], black)
            + PathElement::new(vec![(-arm, arm), (arm, -arm)], black)
            // Below the cross in the upper half of the map, above it in the lower half.
            + Text::new(
                label.clone(),
                (arm + 3, if *a > (y0 + y1) / 2.0 { arm } else { -arm - 12 }),
                text(13.0),
            )
    });
    chart.draw_series(crosses).ctx()?;
    draw_state_labels(&mut chart, xs, ys, grid, map)
}

/// Half arm of the cross marking a reference point (px).
const REFERENCE_ARM: i32 = 7;

/// Writes "gas" and "cluster" at the most extreme node of each side, if that side exists.
fn draw_state_labels<DB: DrawingBackend, CT: plotters::coord::CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'_, DB, CT>,
    xs: &[f64],
    ys: &[f64],
    grid: &[Vec<f64>],
    map: &DivergingMap,
) -> DrawResult {
    let mut extremes: [Option<(f64, usize, usize)>; 2] = [None, None]; // [gas, cluster]
    for (j, row) in grid.iter().enumerate() {
        for (i, &v) in row.iter().enumerate() {
            if !v.is_finite() || v == map.threshold {
                continue;
            }
            let p = map.cluster_position(v);
            let (side, score) = if p > 0.5 { (1, p) } else { (0, 1.0 - p) };
            if extremes[side].is_none_or(|(best, _, _)| score > best) {
                extremes[side] = Some((score, i, j));
            }
        }
    }
    for (side, label) in [(0, "gas"), (1, "cluster")] {
        let Some((_, i, j)) = extremes[side] else {
            continue;
        };
        let h = if i == 0 {
            HPos::Left
        } else if i + 1 == xs.len() {
            HPos::Right
        } else {
            HPos::Center
        };
        let v = if j == 0 {
            VPos::Bottom
        } else if j + 1 == ys.len() {
            VPos::Top
        } else {
            VPos::Center
        };
        // White on dark backgrounds, black on light ones (relative luminance, ITU-R BT.709).
        let RGBColor(r, g, b) = map.colour(grid[j][i]);
        let luminance = (0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64) / 255.0;
        let ink = if luminance < 0.5 { WHITE } else { BLACK };
        let style = text(17.0).pos(Pos::new(h, v)).color(&ink);
        // Nudge the label LABEL_INSET px inside the plot from its node.
        let (w, h_px) = chart.plotting_area().dim_in_pixel();
        let (sx, sy) = (
            (xs[xs.len() - 1] - xs[0]) / w as f64,
            (ys[ys.len() - 1] - ys[0]) / h_px as f64,
        );
        let nudge = |p: f64, lo_side: bool, hi_side: bool| {
            if lo_side {
                p
            } else if hi_side {
                -p
            } else {
                0.0
            }
        };
        let at = (
            xs[i] + nudge(LABEL_INSET * sx, i == 0, i + 1 == xs.len()),
            ys[j] + nudge(LABEL_INSET * sy, j == 0, j + 1 == ys.len()),
        );
        chart
            .draw_series(std::iter::once(Text::new(label.to_string(), at, style)))
            .ctx()?;
    }
    Ok(())
}

fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    criterion: &MapCriterion,
    map: &DivergingMap,
) -> DrawResult {
    let (top, bottom) = if criterion.cluster_above {
        ("cluster", "gas")
    } else {
        ("gas", "cluster")
    };
    ColourBar {
        min: map.min,
        max: map.max,
        label: &criterion.label,
        colour: &|v| map.colour(v),
        tick: &tick,
        marks: vec![(map.threshold, BLACK)],
        ends: (top, bottom),
    }
    .draw(area)
}

/// A colour-bar tick: three decimals, never "-0.000".
fn tick(v: f64) -> String {
    crate::figure::tick_label(v, 3)
}

/// The boundary of a map: the iso-line of `grid` (rows along `ys`, columns along `xs`) at
/// `threshold`, dashed black, on `chart` (the study's phase maps and the explored maps).
pub(crate) fn draw_boundary<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    xs: &[f64],
    ys: &[f64],
    grid: &[Vec<f64>],
    threshold: f64,
) -> DrawResult {
    let plot = chart.plotting_area().clone();
    let to_px = |p: (f64, f64)| {
        let q = plot.map_coordinate(&p);
        (q.0 as f64, q.1 as f64)
    };
    let black = ShapeStyle::from(&BLACK).stroke_width(2);
    for line in &iso_lines(xs, ys, grid, threshold).map_err(|e| e.to_string())? {
        for piece in pattern_pieces(line, &DASHED, to_px) {
            chart
                .draw_series(std::iter::once(PathElement::new(piece, black)))
                .ctx()?;
        }
    }
    Ok(())
}
