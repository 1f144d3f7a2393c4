//! Colour maps and the series palette.
//!
//! The phase-diagram maps use a diverging map centred on the criterion's threshold
//! (two-slope normalisation, as matplotlib's `TwoSlopeNorm`): blue = gas side, white = on
//! the threshold, red = cluster side, whatever the direction of the criterion
//! (δmin < 0 is a cluster, φcaged > 0.05 is a cluster). Profiles and snapshots use viridis.

use plotters::style::RGBColor;

/// ColorBrewer RdBu (11 classes), reversed: from deep blue (gas) to deep red (cluster).
/// Source: colorbrewer2.org, "RdBu", diverging, 11 classes.
const BLUE_WHITE_RED: [(u8, u8, u8); 11] = [
    (5, 48, 97),
    (33, 102, 172),
    (67, 147, 195),
    (146, 197, 222),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (244, 165, 130),
    (214, 96, 77),
    (178, 24, 43),
    (103, 0, 31),
];

/// Viridis sampled at 9 evenly spaced points (matplotlib's `viridis`, van der Walt & Smith 2015).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// Distinguishable series colours (Tableau 10), one per model in ROC and profile plots.
pub const SERIES: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of series `i` (cycles through [`SERIES`]).
pub fn series_colour(i: usize) -> RGBColor {
    SERIES[i % SERIES.len()]
}

/// Linear interpolation in a table of control points, `u` in [0, 1] (clamped; NaN → grey).
fn interpolate(table: &[(u8, u8, u8)], u: f64) -> RGBColor {
    if !u.is_finite() {
        return RGBColor(160, 160, 160);
    }
    let u = u.clamp(0.0, 1.0) * (table.len() - 1) as f64;
    let i = (u.floor() as usize).min(table.len() - 2);
    let t = u - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    let (a, b) = (table[i], table[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Viridis colour of `value` on `[min, max]`.
pub fn viridis(value: f64, min: f64, max: f64) -> RGBColor {
    let span = max - min;
    let u = if span > 0.0 {
        (value - min) / span
    } else {
        0.5
    };
    interpolate(&VIRIDIS, u)
}

/// A diverging map centred on a threshold: `[min, threshold]` maps to the gas half and
/// `[threshold, max]` to the cluster half (or the reverse when clusters lie below).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergingMap {
    /// Lowest value shown (criterion units).
    pub min: f64,
    /// The criterion's threshold: drawn white.
    pub threshold: f64,
    /// Highest value shown (criterion units).
    pub max: f64,
    /// True when values above the threshold are clusters (φcaged), false when below (δmin).
    pub cluster_above: bool,
}

impl DivergingMap {
    /// A map covering `values` (NaN ignored), widened so that the threshold lies strictly
    /// inside: a side with no data gets the same extent as the other side.
    pub fn covering(
        values: impl IntoIterator<Item = f64>,
        threshold: f64,
        cluster_above: bool,
    ) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            (lo, hi) = (threshold - 1.0, threshold + 1.0);
        }
        let below = (threshold - lo).max(0.0);
        let above = (hi - threshold).max(0.0);
        let fallback = below
            .max(above)
            .max(f64::EPSILON.max(threshold.abs() * 1e-6));
        DivergingMap {
            min: threshold - if below > 0.0 { below } else { fallback },
            threshold,
            max: threshold + if above > 0.0 { above } else { fallback },
            cluster_above,
        }
    }

    /// Position of `value` on the gas (0) → cluster (1) axis, 0.5 at the threshold.
    pub fn cluster_position(&self, value: f64) -> f64 {
        let s = if value <= self.threshold {
            0.5 * (value - self.min) / (self.threshold - self.min)
        } else {
            0.5 + 0.5 * (value - self.threshold) / (self.max - self.threshold)
        };
        let s = s.clamp(0.0, 1.0);
        if self.cluster_above { s } else { 1.0 - s }
    }

    /// The colour of `value`: blue (gas) … white (threshold) … red (cluster).
    pub fn colour(&self, value: f64) -> RGBColor {
        if !value.is_finite() {
            return RGBColor(160, 160, 160);
        }
        interpolate(&BLUE_WHITE_RED, self.cluster_position(value))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_map_is_white_on_the_threshold_and_red_on_the_cluster_side() {
        let ks = DivergingMap::covering([-0.3, 0.1], 0.0, false);
        assert_eq!(ks.colour(0.0), RGBColor(247, 247, 247));
        assert_eq!(ks.colour(-0.3), RGBColor(103, 0, 31));
        assert_eq!(ks.colour(0.1), RGBColor(5, 48, 97));
        let caging = DivergingMap::covering([0.0, 0.6], 0.05, true);
        assert_eq!(caging.colour(0.05), RGBColor(247, 247, 247));
        assert_eq!(caging.colour(0.6), RGBColor(103, 0, 31));
        assert_eq!(caging.colour(0.0), RGBColor(5, 48, 97));
    }

    #[test]
    fn diverging_map_with_data_on_one_side_only_keeps_the_threshold_inside() {
        let m = DivergingMap::covering([0.2, 0.4], 0.05, true);
        assert!(m.min < 0.05 && m.max == 0.4);
        assert!((m.cluster_position(0.05) - 0.5).abs() < 1e-12);
    }
}
