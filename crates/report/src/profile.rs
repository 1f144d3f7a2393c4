//! A run's phase-resolved packing-fraction profile (SPEC §2): profiles across the gap at a
//! few phases, and the map of profile against phase — the picture of a cluster.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ReportError;
use crate::colour::{series_colour, viridis};
use crate::colour_bar::ColourBar;
use crate::figure::{DrawContext, DrawResult, Figure};
use crate::font::text;

/// Pixel size of the figure (two panels and a colour bar).
const PROFILE_SIZE: (u32, u32) = (1500, 560);
/// Width of the left (line) panel including its legend column (px).
const LINES_PANEL: u32 = 720;
/// Width of the legend column of the line panel (px).
const LEGEND_COLUMN: i32 = 150;
/// Width of the colour bar column (px).
const BAR_COLUMN: u32 = 150;

/// Phase-averaged packing-fraction profile of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileData {
    /// Caption, e.g. "N = 5643, A = 5.0 mm, θ = 1.00π (seed 20261214)".
    pub title: String,
    /// Phase ψ of each row (rad), in [0, 2π).
    pub phases_rad: Vec<f64>,
    /// Packing fraction per phase and slice, `profile[phase][slice]` (dimensionless); the
    /// slices divide the instantaneous gap between the pistons into equal parts.
    pub profile: Vec<Vec<f64>>,
    /// Indices of the phases drawn as lines in the left panel.
    pub shown_phases: Vec<usize>,
}

impl ProfileData {
    /// A profile with the default phases shown: ψ = 0, π/2, π, 3π/2 and the phase of the
    /// highest slice value (the densest moment of the cluster). `phases_rad` empty means the
    /// rows are evenly spaced phases 2π j / rows.
    pub fn new(
        title: String,
        phases_rad: Vec<f64>,
        profile: Vec<Vec<f64>>,
    ) -> Result<Self, ReportError> {
        let rows = profile.len();
        let k = profile.first().map_or(0, |r| r.len());
        if rows == 0 || k == 0 || profile.iter().any(|r| r.len() != k) {
            return Err(ReportError::BadData(format!(
                "a packing-fraction profile needs phases × slices values with the same number of slices per phase; \
                 got {rows} phases with slice counts {:?}",
                profile
                    .iter()
                    .map(|r| r.len())
                    .collect::<std::collections::BTreeSet<_>>()
            )));
        }
        let phases_rad = if phases_rad.is_empty() {
            (0..rows)
                .map(|j| std::f64::consts::TAU * j as f64 / rows as f64)
                .collect()
        } else if phases_rad.len() == rows {
            phases_rad
        } else {
            return Err(ReportError::BadData(format!(
                "the profile has {rows} phases but {} phase values were given; give one ψ per profile row",
                phases_rad.len()
            )));
        };
        let mut shown: Vec<usize> = (0..4).map(|q| q * rows / 4).collect();
        let densest = (0..rows)
            .max_by(|&a, &b| {
                let peak = |j: usize| profile[j].iter().copied().fold(f64::NEG_INFINITY, f64::max);
                peak(a).total_cmp(&peak(b))
            })
            .unwrap_or(0);
        if !shown.contains(&densest) {
            shown.push(densest);
        }
        shown.sort_unstable();
        shown.dedup();
        Ok(ProfileData {
            title,
            phases_rad,
            profile,
            shown_phases: shown,
        })
    }

    fn slices(&self) -> usize {
        self.profile.first().map_or(0, |r| r.len())
    }

    fn max_value(&self) -> f64 {
        let m = self
            .profile
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        if m > 0.0 { m } else { 1.0 }
    }
}

impl Figure for ProfileData {
    fn size(&self) -> (u32, u32) {
        PROFILE_SIZE
    }

    fn describe(&self) -> String {
        format!("packing-fraction profile {}", self.title)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let k = self.slices();
        if k == 0 {
            return Err("empty profile".into());
        }
        let root = root.titled(&self.title, text(21.0)).ctx()?;
        let (lines_area, rest) = root.split_horizontally(LINES_PANEL);
        let (map_area, bar_area) =
            rest.split_horizontally(PROFILE_SIZE.0 - LINES_PANEL - BAR_COLUMN);
        let vmax = self.max_value();
        let centre = |s: usize| (s as f64 + 0.5) / k as f64;

        // Left: profiles at the chosen phases.
        let (w, _) = lines_area.dim_in_pixel();
        let (plot_area, legend_area) = lines_area.split_horizontally(w as i32 - LEGEND_COLUMN);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption("profiles at chosen phases", text(17.0))
            .margin(12)
            .x_label_area_size(54)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, 0.0..1.05 * vmax)
            .ctx()?;
        chart
            .configure_mesh()
            .x_desc("position across the gap (x − x₂)/(x₁ − x₂)")
            .y_desc("packing fraction (dimensionless)")
            .x_label_formatter(&|v| crate::figure::tick_label(*v, 1))
            .y_label_formatter(&|v| crate::figure::tick_label(*v, 2))
            .label_style(text(14.0))
            .axis_desc_style(text(16.0))
            .draw()
            .ctx()?;
        for (n, &j) in self.shown_phases.iter().enumerate() {
            let Some(row) = self.profile.get(j) else {
                continue;
            };
            let style = ShapeStyle::from(&series_colour(n)).stroke_width(3);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    row.iter()
                        .enumerate()
                        .map(|(s, &v)| (centre(s), v))
                        .collect::<Vec<_>>(),
                    style,
                )))
                .ctx()?;
            // Legend beside the plot, never over the data.
            let y = 80 + 30 * n as i32;
            legend_area
                .draw(&PathElement::new(vec![(4, y), (30, y)], style))
                .ctx()?;
            let label = format!("ψ = {:.2}π", self.phases_rad[j] / std::f64::consts::PI);
            legend_area
                .draw(&Text::new(label, (38, y - 9), text(15.0)))
                .ctx()?;
        }
        legend_area
            .draw(&Text::new("phase", (4, 46), text(15.0)))
            .ctx()?;

        // Right: profile against phase.
        let mut map = ChartBuilder::on(&map_area)
            .caption("profile vs phase", text(17.0))
            .margin(12)
            .x_label_area_size(54)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..2.0, 0.0..1.0)
            .ctx()?;
        map.configure_mesh()
            .disable_mesh()
            .x_desc("phase ψ / π")
            .y_desc("position across the gap (x − x₂)/(x₁ − x₂)")
            .x_label_formatter(&|v| crate::figure::tick_label(*v, 1))
            .y_label_formatter(&|v| crate::figure::tick_label(*v, 1))
            .label_style(text(14.0))
            .axis_desc_style(text(16.0))
            .draw()
            .ctx()?;
        let rows = self.profile.len();
        let mut rects = Vec::with_capacity(rows * k);
        for (j, row) in self.profile.iter().enumerate() {
            // Phase bins centred on ψ_j, one bin wide (2/rows in units of π).
            let x0 = self.phases_rad[j] / std::f64::consts::PI - 1.0 / rows as f64;
            let x1 = x0 + 2.0 / rows as f64;
            for (s, &v) in row.iter().enumerate() {
                let (y0, y1) = (s as f64 / k as f64, (s + 1) as f64 / k as f64);
                rects.push(Rectangle::new(
                    [(x0.max(0.0), y0), (x1.min(2.0), y1)],
                    viridis(v, 0.0, vmax).filled(),
                ));
                if x0 < 0.0 {
                    // The first bin wraps around ψ = 2π.
                    rects.push(Rectangle::new(
                        [(x0 + 2.0, y0), (2.0, y1)],
                        viridis(v, 0.0, vmax).filled(),
                    ));
                }
            }
        }
        map.draw_series(rects).ctx()?;
        for (n, &j) in self.shown_phases.iter().enumerate() {
            let x = self.phases_rad[j] / std::f64::consts::PI;
            let style = ShapeStyle::from(&series_colour(n)).stroke_width(3);
            map.draw_series(std::iter::once(PathElement::new(
                vec![(x, 0.97), (x, 1.0)],
                style,
            )))
            .ctx()?;
        }

        ColourBar {
            min: 0.0,
            max: vmax,
            label: "packing fraction (dimensionless)",
            colour: &|v| viridis(v, 0.0, vmax),
            tick: &|v| crate::figure::tick_label(v, 2),
            marks: vec![],
            ends: ("", ""),
        }
        .draw(&bar_area)?;
        Ok(())
    }
}
