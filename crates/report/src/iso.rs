//! Iso-lines by marching squares on a rectilinear grid, emitted as open (or closed) polylines.
//!
//! Why not the `contour` crate: it follows d3-contour, whose `lines()` returns the *closed
//! boundary of the region above the level*, stretches along the grid border included, on a
//! uniform grid with a half-cell pixel convention. A phase-diagram transition is an open curve
//! from border to border on a non-uniform N grid; filtering border stretches out of closed rings
//! is fragile. This file is the classic algorithm (Lorensen & Cline 1987, in 2-D), about a hundred
//! lines: linear interpolation of the crossing on every cell edge, saddles resolved by the
//! cell-centre mean (the "asymptotic decider" simplified to the bilinear centre value),
//! segments joined through the edges they share.

use std::collections::HashMap;

use crate::ReportError;

/// A polyline in data coordinates `(x, y)`. Closed loops repeat their first point at the end.
pub type Polyline = Vec<(f64, f64)>;

/// A grid edge: horizontal `H(i, j)` joins nodes (i, j)–(i+1, j), vertical `V(i, j)` joins
/// (i, j)–(i, j+1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

/// Iso-lines of `values` at `level`. `values[j][i]` is the field at `(xs[i], ys[j])`; `xs` and
/// `ys` must be strictly increasing (not necessarily uniform). Cells with a non-finite corner
/// are skipped. A node counts as above the level when its value is `>= level`.
pub fn iso_lines(
    xs: &[f64],
    ys: &[f64],
    values: &[Vec<f64>],
    level: f64,
) -> Result<Vec<Polyline>, ReportError> {
    check_grid(xs, ys, values)?;
    let (nx, ny) = (xs.len(), ys.len());
    let v = |i: usize, j: usize| values[j][i];
    let node = |i: usize, j: usize| (xs[i], ys[j]);
    let crossing = |e: Edge| -> (f64, f64) {
        let (a, b) = match e {
            Edge::H(i, j) => ((i, j), (i + 1, j)),
            Edge::V(i, j) => ((i, j), (i, j + 1)),
        };
        let (va, vb) = (v(a.0, a.1), v(b.0, b.1));
        let t = (level - va) / (vb - va);
        let (pa, pb) = (node(a.0, a.1), node(b.0, b.1));
        (pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1))
    };

    let mut segments: Vec<[Edge; 2]> = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let c = [v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)];
            if c.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let above = c.map(|x| x >= level);
            // Cell edges in order bottom, right, top, left; edge k joins corners k and k+1.
            let edges = [
                Edge::H(i, j),
                Edge::V(i + 1, j),
                Edge::H(i, j + 1),
                Edge::V(i, j),
            ];
            let cut: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
            match cut.len() {
                2 => segments.push([edges[cut[0]], edges[cut[1]]]),
                4 => {
                    // Saddle: diagonal corners agree. The centre decides which corners connect.
                    let centre_above = c.iter().sum::<f64>() / 4.0 >= level;
                    // Corner k is isolated by edges k-1 (left of it) and k.
                    let isolated: [usize; 2] = if above[0] == centre_above {
                        [1, 3]
                    } else {
                        [0, 2]
                    };
                    for k in isolated {
                        segments.push([edges[(k + 3) % 4], edges[k]]);
                    }
                }
                _ => {}
            }
        }
    }
    Ok(join(&segments)
        .into_iter()
        .map(|chain| chain.into_iter().map(crossing).collect())
        .collect())
}

/// Joins segments that share an edge into chains of edges: open chains first (they start on
/// an edge used once, i.e. on the grid border or next to a skipped cell), then closed loops.
fn join(segments: &[[Edge; 2]]) -> Vec<Vec<Edge>> {
    let mut at: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (s, seg) in segments.iter().enumerate() {
        for e in seg {
            at.entry(*e).or_default().push(s);
        }
    }
    let mut used = vec![false; segments.len()];
    let mut chains = Vec::new();
    let follow = |start_seg: usize, start_edge: Edge, used: &mut Vec<bool>| -> Vec<Edge> {
        let mut chain = vec![start_edge];
        let (mut seg, mut edge) = (start_seg, start_edge);
        loop {
            used[seg] = true;
            let next = if segments[seg][0] == edge {
                segments[seg][1]
            } else {
                segments[seg][0]
            };
            chain.push(next);
            match at[&next].iter().find(|&&s| !used[s]) {
                Some(&s) => (seg, edge) = (s, next),
                None => break,
            }
        }
        chain
    };
    // Deterministic order: open chains from their first segment in cell order.
    for s in 0..segments.len() {
        if used[s] {
            continue;
        }
        for e in segments[s] {
            if at[&e].len() == 1 && !used[s] {
                chains.push(follow(s, e, &mut used));
            }
        }
    }
    for s in 0..segments.len() {
        if !used[s] {
            chains.push(follow(s, segments[s][0], &mut used));
        }
    }
    chains
}

fn check_grid(xs: &[f64], ys: &[f64], values: &[Vec<f64>]) -> Result<(), ReportError> {
    let increasing =
        |a: &[f64]| a.windows(2).all(|w| w[1] > w[0]) && a.iter().all(|x| x.is_finite());
    if !increasing(xs) || !increasing(ys) {
        return Err(ReportError::BadData(
            "iso-lines need strictly increasing, finite grid coordinates; sort the grid axes"
                .into(),
        ));
    }
    if values.len() != ys.len() || values.iter().any(|row| row.len() != xs.len()) {
        return Err(ReportError::BadData(format!(
            "iso-lines need values[j][i] with {} rows of {} values (one row per y, one value per x)",
            ys.len(),
            xs.len()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect()
    }

    fn sample(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Vec<f64>> {
        ys.iter()
            .map(|&y| xs.iter().map(|&x| f(x, y)).collect())
            .collect()
    }

    #[test]
    fn iso_line_of_a_plane_is_one_open_straight_line_on_the_exact_level() {
        // f = x + 2y on a non-uniform x grid; the level set x + 2y = 0.83 crosses the domain once
        // (0.83 puts no grid node exactly on the level).
        let xs = vec![-1.0, -0.7, -0.2, 0.0, 0.35, 0.9, 1.0];
        let ys = axis(-1.0, 1.0, 9);
        let lines = iso_lines(&xs, &ys, &sample(&xs, &ys, |x, y| x + 2.0 * y), 0.83).unwrap();
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert!(line.len() >= 3);
        for &(x, y) in line {
            // Linear interpolation is exact on a plane.
            assert!(
                (x + 2.0 * y - 0.83).abs() < 1e-12,
                "({x}, {y}) is off the plane's level"
            );
        }
        // Open: it runs from border to border, and only its end points lie on the border.
        let on_border = |(x, y): (f64, f64)| x <= -1.0 || x >= 1.0 || y <= -1.0 || y >= 1.0;
        assert!(on_border(line[0]) && on_border(*line.last().unwrap()));
        assert!(line[1..line.len() - 1].iter().all(|&p| !on_border(p)));
    }

    #[test]
    fn iso_line_of_a_circle_is_one_closed_loop_within_the_interpolation_error() {
        let h = 0.05;
        let xs = axis(-1.0, 1.0, 41);
        let ys = axis(-1.0, 1.0, 41);
        let r: f64 = 0.6;
        let lines = iso_lines(&xs, &ys, &sample(&xs, &ys, |x, y| x * x + y * y), r * r).unwrap();
        assert_eq!(lines.len(), 1);
        let ring = &lines[0];
        assert_eq!(ring.first(), ring.last(), "a circle's iso-line must close");
        // Linear interpolation of x² along an edge errs by at most h²/(8x) in the crossing;
        // x ≥ r/√2 on the edges the circle crosses in that direction, so h²/r bounds it.
        let bound = h * h / r;
        let worst = ring
            .iter()
            .map(|&(x, y)| ((x * x + y * y).sqrt() - r).abs())
            .fold(0.0, f64::max);
        assert!(worst < bound, "worst radial error {worst} ≥ bound {bound}");
        // The loop goes all the way round: its points span every quadrant.
        for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            assert!(ring.iter().any(|&(x, y)| x * sx > 0.3 && y * sy > 0.3));
        }
    }

    #[test]
    fn iso_line_never_runs_along_the_grid_border() {
        // A field above the level everywhere except a corner: the line cuts the corner only.
        let xs = axis(0.0, 1.0, 11);
        let ys = axis(0.0, 1.0, 11);
        let lines = iso_lines(&xs, &ys, &sample(&xs, &ys, |x, y| x + y), 0.5).unwrap();
        assert_eq!(lines.len(), 1);
        let border_segments = lines[0]
            .windows(2)
            .filter(|w| (w[0].0 == 0.0 && w[1].0 == 0.0) || (w[0].1 == 0.0 && w[1].1 == 0.0))
            .count();
        assert_eq!(border_segments, 0);
    }

    #[test]
    fn saddle_cell_gives_two_separate_segments() {
        let xs = vec![0.0, 1.0];
        let ys = vec![0.0, 1.0];
        // Corners (0,0) and (1,1) above, the centre mean 0.5 is below 0.6: the above corners are cut off.
        let values = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let lines = iso_lines(&xs, &ys, &values, 0.6).unwrap();
        assert_eq!(lines.len(), 2);
    }

    #[test]
    fn iso_lines_reject_a_ragged_grid() {
        let err = iso_lines(&[0.0, 1.0], &[0.0, 1.0], &[vec![0.0, 1.0], vec![0.0]], 0.5);
        assert!(matches!(err, Err(ReportError::BadData(_))));
    }
}
