//! `granclust report --explore DIR` / `--curve CURVE.json`: the explored state map with its
//! uncertainty (predicted state, boundary where the mean crosses the threshold, the band
//! where P(wrong) > 5 %, the runs coloured by round, the check points), and the
//! retrospective learning curve (accuracy on the points not yet run against runs, for
//! adaptive, random and sub-grid sampling).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;
use crate::study_report::FIGURES_DIR;
use crate::*;

/// Pixel size of one panel.
const PANEL: (u32, u32) = (620, 500);
/// Height of the title band (px).
const TITLE_BAND: u32 = 70;
/// Fill of the predicted gas and cluster regions.
const GAS_FILL: RGBColor = RGBColor(198, 219, 239);
const CLUSTER_FILL: RGBColor = RGBColor(252, 187, 161);
/// Fill of the uncertain band (drawn over the state, half transparent).
const BAND_FILL: RGBColor = RGBColor(120, 120, 120);

/// One criterion's map over the two free axes: `grid[iy][ix]` at `(xs[ix], ys[iy])`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplorePanel {
    /// Caption, e.g. "KS (δmin < 0: cluster)".
    pub title: String,
    /// Predictive mean of the criterion's value.
    pub mean: Vec<Vec<f64>>,
    /// P(wrong) of the predicted state.
    pub p_wrong: Vec<Vec<f64>>,
    /// Threshold of the criterion (the boundary is mean = threshold).
    pub threshold: f64,
    /// True when values above the threshold are clusters (φcaged).
    pub cluster_above: bool,
    /// Another boundary drawn beside the map's (solid): a reference dataset's measured values of
    /// the same criterion on its own grid of the two axes (e.g. the beads beside a rod map).
    pub beside: Option<Beside>,
}

/// A reference dataset's values on its own grid of the map's two axes: `values[iy][ix]` at
/// `(xs[ix], ys[iy])`; its iso-line at the panel's threshold is drawn solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Beside {
    /// Legend name, e.g. "beads (data/vipgran-693.csv)".
    pub label: String,
    /// Grid values of the horizontal axis (increasing).
    pub xs: Vec<f64>,
    /// Grid values of the vertical axis (increasing).
    pub ys: Vec<f64>,
    /// Measured values (mean over the runs at each node).
    pub values: Vec<Vec<f64>>,
}

/// Colour of a reference boundary.
const BESIDE_COLOUR: RGBColor = RGBColor(0, 120, 60);

/// A run on the map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapRun {
    /// Coordinates on the two free axes.
    pub at: (f64, f64),
    /// Round it was proposed in (0 = the space-filling design).
    pub round: usize,
}

/// A check point on the map: per panel, whether the simulation agreed with the map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCheck {
    /// Coordinates on the two free axes.
    pub at: (f64, f64),
    /// Per panel: Some(agreed) once the check run finished, None before.
    pub agrees: Vec<Option<bool>>,
}

/// The explored map figure.
#[derive(Clone, Debug, PartialEq)]
pub struct ExploreMap {
    /// Caption.
    pub title: String,
    /// Horizontal axis label with unit.
    pub x_label: String,
    /// Vertical axis label with unit.
    pub y_label: String,
    /// Whether each axis (horizontal, vertical) is a count such as N, whose ticks are integers.
    pub integer_axes: (bool, bool),
    /// Grid values of the horizontal axis (increasing).
    pub xs: Vec<f64>,
    /// Grid values of the vertical axis (increasing).
    pub ys: Vec<f64>,
    /// One panel per criterion.
    pub panels: Vec<ExplorePanel>,
    /// The exploration's runs.
    pub runs: Vec<MapRun>,
    /// The check points (never shown to the exploration).
    pub checks: Vec<MapCheck>,
    /// P(wrong) above which a point is in the uncertain band.
    pub uncertain_p: f64,
}

impl ExploreMap {
    fn validate(&self) -> Result<(), String> {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        if nx < 2 || ny < 2 || self.panels.is_empty() {
            return Err(format!(
                "an explore map needs a 2 × 2 grid or more and a panel, got {nx} × {ny} and {}",
                self.panels.len()
            ));
        }
        for p in &self.panels {
            for g in [&p.mean, &p.p_wrong] {
                if g.len() != ny || g.iter().any(|r| r.len() != nx) {
                    return Err(format!("panel {}: grid is not {ny} × {nx}", p.title));
                }
            }
        }
        Ok(())
    }
}

impl Figure for ExploreMap {
    fn size(&self) -> (u32, u32) {
        (
            PANEL.0 * self.panels.len().max(1) as u32,
            PANEL.1 + TITLE_BAND,
        )
    }

    fn describe(&self) -> String {
        format!("explore map {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        self.validate()?;
        let (band, body) = root.split_vertically(TITLE_BAND);
        band.draw(&Text::new(self.title.clone(), (16, 8), text(20.0)))
            .ctx()?;
        let key = format!(
            "blue: predicted gas · red: predicted cluster · grey: uncertain (P(wrong) > {:.0} %) · dashed: boundary (mean = threshold) · dots: runs, colour = round · black ×: check points (ringed = map wrong)",
            100.0 * self.uncertain_p
        );
        band.draw(&Text::new(key, (16, 34), text(13.0))).ctx()?;
        if let Some(b) = self.panels.iter().find_map(|p| p.beside.as_ref()) {
            band.draw(&Text::new(
                format!(
                    "green solid: boundary of {} (measured values, linear between its runs)",
                    b.label
                ),
                (520, 53),
                text(13.0).color(&BESIDE_COLOUR),
            ))
            .ctx()?;
        }
        let rounds = self.runs.iter().map(|r| r.round).max().map_or(0, |m| m + 1);
        for k in 0..rounds {
            let x = 16 + 90 * k as i32;
            band.draw(&Circle::new((x + 5, 60), 5, series_colour(k).filled()))
                .ctx()?;
            band.draw(&Text::new(format!("round {k}"), (x + 14, 53), text(13.0)))
                .ctx()?;
        }
        let areas = body.split_evenly((1, self.panels.len()));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            self.draw_panel(area, panel, self.panels.iter().position(|p| p == panel))?;
        }
        Ok(())
    }
}

/// A tick label: an integer on a count's axis (N), else plotters' own label.
fn axis_tick(v: f64, integer: bool) -> String {
    use plotters::coord::ranged1d::ValueFormatter;
    if integer {
        crate::figure::tick_label(v, 0)
    } else {
        plotters::coord::types::RangedCoordf64::format(&v)
    }
}

impl ExploreMap {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &ExplorePanel,
        index: Option<usize>,
    ) -> DrawResult {
        let (xs, ys) = (&self.xs, &self.ys);
        let (x0, x1) = (xs[0], xs[xs.len() - 1]);
        let (y0, y1) = (ys[0], ys[ys.len() - 1]);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, text(17.0))
            .margin(12)
            .margin_right(20)
            .x_label_area_size(46)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .ctx()?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&|v| axis_tick(*v, self.integer_axes.0))
            .y_label_formatter(&|v| axis_tick(*v, self.integer_axes.1))
            .label_style(text(13.0))
            .axis_desc_style(text(14.0))
            .draw()
            .ctx()?;
        // Cells centred on the grid nodes.
        let half = |v: &[f64], i: usize| {
            let lo = if i == 0 {
                v[0]
            } else {
                0.5 * (v[i - 1] + v[i])
            };
            let hi = if i + 1 == v.len() {
                v[i]
            } else {
                0.5 * (v[i] + v[i + 1])
            };
            (lo, hi)
        };
        let mut rects = Vec::new();
        for (iy, row) in panel.mean.iter().enumerate() {
            for (ix, &m) in row.iter().enumerate() {
                let cluster = if panel.cluster_above {
                    m > panel.threshold
                } else {
                    m < panel.threshold
                };
                let (xa, xb) = half(xs, ix);
                let (ya, yb) = half(ys, iy);
                let fill = if cluster { CLUSTER_FILL } else { GAS_FILL };
                rects.push(Rectangle::new([(xa, ya), (xb, yb)], fill.filled()));
                if panel.p_wrong[iy][ix] > self.uncertain_p {
                    rects.push(Rectangle::new(
                        [(xa, ya), (xb, yb)],
                        BAND_FILL.mix(0.55).filled(),
                    ));
                }
            }
        }
        chart.draw_series(rects).ctx()?;
        crate::map::draw_boundary(&mut chart, xs, ys, &panel.mean, panel.threshold)?;
        if let Some(b) = &panel.beside {
            let style = ShapeStyle::from(&BESIDE_COLOUR).stroke_width(3);
            for line in &crate::iso::iso_lines(&b.xs, &b.ys, &b.values, panel.threshold)
                .map_err(|e| e.to_string())?
            {
                // Clipped to the map's box: the reference grid may reach beyond it.
                let inside: Vec<(f64, f64)> = line
                    .iter()
                    .map(|&(x, y)| (x.clamp(x0, x1), y.clamp(y0, y1)))
                    .collect();
                chart
                    .draw_series(std::iter::once(PathElement::new(inside, style)))
                    .ctx()?;
            }
        }
        let mut marks = Vec::new();
        for r in &self.runs {
            let c = series_colour(r.round);
            marks.push(EmptyElement::at(r.at) + Circle::new((0, 0), 5, c.filled()));
            marks.push(EmptyElement::at(r.at) + Circle::new((0, 0), 5, BLACK.stroke_width(1)));
        }
        chart.draw_series(marks).ctx()?;
        for c in &self.checks {
            let style = ShapeStyle::from(&BLACK).stroke_width(3);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(c.at) + Cross::new((0, 0), 7, style),
                ))
                .ctx()?;
            let wrong = index
                .and_then(|k| c.agrees.get(k).copied().flatten())
                .is_some_and(|a| !a);
            if wrong {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(c.at) + Circle::new((0, 0), 12, BLACK.stroke_width(2)),
                    ))
                    .ctx()?;
            }
        }
        Ok(())
    }
}

/// One strategy's accuracy against runs: `(runs, mean, sd)`.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveSeries {
    /// Legend name.
    pub name: String,
    /// Points.
    pub points: Vec<(f64, f64, f64)>,
}

/// The learning-curve figure: one panel per criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct LearningCurve {
    /// Caption.
    pub title: String,
    /// Per criterion: panel title and its series.
    pub panels: Vec<(String, Vec<CurveSeries>)>,
}

impl Figure for LearningCurve {
    fn size(&self) -> (u32, u32) {
        (620 * self.panels.len().max(1) as u32, 480)
    }

    fn describe(&self) -> String {
        format!("learning curve {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let root = root.titled(&self.title, text(19.0)).ctx()?;
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for ((title, series), area) in self.panels.iter().zip(areas.iter()) {
            let all = series.iter().flat_map(|s| s.points.iter());
            let (mut xmax, mut ymin) = (1.0_f64, 1.0_f64);
            for &(x, m, sd) in all {
                xmax = xmax.max(x);
                ymin = ymin.min(m - sd);
            }
            let ymin = (ymin - 0.005).max(0.0);
            let mut chart = ChartBuilder::on(area)
                .caption(title, text(16.0))
                .margin(12)
                .x_label_area_size(46)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..xmax * 1.03, ymin..1.001)
                .ctx()?;
            chart
                .configure_mesh()
                .x_desc("runs")
                .y_desc("accuracy on the points not yet run")
                .y_label_formatter(&|v| format!("{v:.3}"))
                .label_style(text(13.0))
                .axis_desc_style(text(14.0))
                .draw()
                .ctx()?;
            for (k, s) in series.iter().enumerate() {
                let c = series_colour(k);
                let style = ShapeStyle::from(&c).stroke_width(2);
                let pts: Vec<(f64, f64)> = s.points.iter().map(|&(x, m, _)| (x, m)).collect();
                chart
                    .draw_series(std::iter::once(PathElement::new(pts.clone(), style)))
                    .ctx()?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
                chart
                    .draw_series(
                        s.points.iter().map(|&(x, m, sd)| {
                            PathElement::new(vec![(x, m - sd), (x, m + sd)], style)
                        }),
                    )
                    .ctx()?;
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                    .ctx()?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(text(13.0))
                .draw()
                .ctx()?;
        }
        Ok(())
    }
}

/// What the explore report shows.
#[derive(Clone, Debug, Default)]
pub struct ExploreReportInput {
    /// The map, if an explore folder was given.
    pub map: Option<ExploreMap>,
    /// Paragraphs about the exploration (rounds, cost, stop).
    pub map_notes: Vec<String>,
    /// The rounds table (one row per round).
    pub rounds: Option<Table>,
    /// The check table.
    pub checks: Option<Table>,
    /// A reference dataset's runs in the box against the map.
    pub reference: Option<Table>,
    /// The learning curve, if a curve JSON was given.
    pub curve: Option<LearningCurve>,
    /// Its table.
    pub curve_table: Option<Table>,
    /// Paragraphs about the curve.
    pub curve_notes: Vec<String>,
    /// Commands that produced the inputs.
    pub commands: Vec<String>,
}

/// Draws the figures into `out/figures/` and writes the report.
pub fn write_explore_report(
    input: ExploreReportInput,
    out: &Path,
) -> Result<(Document, DocumentFiles), ReportError> {
    let mut sections = Vec::new();
    if let Some(map) = &input.map {
        let files = save_figure(map, &out.join(FIGURES_DIR), "explore-map")?;
        sections.push(Section {
            heading: "Explored state map".into(),
            paragraphs: input.map_notes.clone(),
            // The binary writes the interactive page first when it has the folder's surrogates.
            links: if out.join(crate::EXPLORER_FILE).is_file() {
                vec![(
                    "Interactive map: switch criterion and surrogate, read the mean and P(cluster) \
                     under the pointer"
                        .into(),
                    crate::EXPLORER_FILE.into(),
                )]
            } else {
                Vec::new()
            },
            commands: input.commands.clone(),
            tables: input
                .rounds
                .iter()
                .chain(&input.checks)
                .chain(&input.reference)
                .cloned()
                .collect(),
            figures: vec![FigureEntry {
                caption: map.title.clone(),
                files,
            }],
        });
    }
    if let Some(curve) = &input.curve {
        let files = save_figure(curve, &out.join(FIGURES_DIR), "learning-curve")?;
        sections.push(Section {
            heading: "Learning curve (retrospective)".into(),
            paragraphs: input.curve_notes.clone(),
            links: Vec::new(),
            commands: if input.map.is_none() {
                input.commands.clone()
            } else {
                Vec::new()
            },
            tables: input.curve_table.iter().cloned().collect(),
            figures: vec![FigureEntry {
                caption: curve.title.clone(),
                files,
            }],
        });
    }
    if sections.is_empty() {
        return Err(ReportError::BadData(
            "nothing to report: give an explore folder or a learning-curve JSON".into(),
        ));
    }
    let doc = Document {
        title: "granclust explore report".into(),
        sections,
    };
    let files = doc.write(out)?;
    Ok((doc, files))
}

#[cfg(test)]
mod tick_tests {
    #[test]
    fn a_count_axis_ticks_integers_and_the_others_keep_their_decimals() {
        assert_eq!(super::axis_tick(2200.0, true), "2200");
        assert_eq!(super::axis_tick(2000.0, true), "2000");
        assert_eq!(super::axis_tick(2.5, false), "2.5");
        assert_eq!(super::axis_tick(3.0, false), "3.0");
    }
}
