//! Dashed and dash-dot strokes. plotters 0.3.7 has a dashed series but no dash-dot; both
//! patterns are cut here in pixel space so that they look the same on every axis scale.

/// Transition iso-line: dashes of 9 px, gaps of 5 px.
pub const DASHED: [f64; 2] = [9.0, 5.0];
/// Edge of the training domain: dash 12 px, gap 4 px, dot 2 px, gap 4 px.
pub const DASH_DOT: [f64; 4] = [12.0, 4.0, 2.0, 4.0];

/// Cuts `line` (data coordinates) into the "on" pieces of `pattern` (alternating on/off
/// lengths in pixels, starting with "on"); `to_px` maps data to pixel coordinates (affine).
pub fn pattern_pieces(
    line: &[(f64, f64)],
    pattern: &[f64],
    to_px: impl Fn((f64, f64)) -> (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut pieces = Vec::new();
    if line.len() < 2 || pattern.is_empty() || pattern.iter().any(|&p| p <= 0.0) {
        return pieces;
    }
    let (mut k, mut left) = (0usize, pattern[0]); // current pattern slot, pixels left in it
    let mut current: Vec<(f64, f64)> = vec![line[0]];
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (pa, pb) = (to_px(a), to_px(b));
        let length = ((pb.0 - pa.0).powi(2) + (pb.1 - pa.1).powi(2)).sqrt();
        let mut done = 0.0;
        while length - done > left {
            done += left;
            let t = done / length;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if k % 2 == 0 {
                current.push(p);
                pieces.push(std::mem::take(&mut current));
            } else {
                current = vec![p];
            }
            k = (k + 1) % pattern.len();
            left = pattern[k];
        }
        left -= length - done;
        if k % 2 == 0 {
            current.push(b);
        }
    }
    if k % 2 == 0 && current.len() >= 2 {
        pieces.push(current);
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dashes_of_a_straight_line_have_the_pattern_lengths() {
        let line = [(0.0, 0.0), (10.0, 0.0), (28.0, 0.0)];
        let pieces = pattern_pieces(&line, &DASHED, |p| p);
        // 28 px with 9 on / 5 off: on [0,9], [14,23], [28,28] (empty, dropped).
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.0), (9.0, 0.0)]);
        assert_eq!(pieces[1], vec![(14.0, 0.0), (23.0, 0.0)]);
    }

    #[test]
    fn dash_dot_alternates_long_and_short_pieces() {
        let pieces = pattern_pieces(&[(0.0, 0.0), (0.0, 44.0)], &DASH_DOT, |p| p);
        let lengths: Vec<f64> = pieces
            .iter()
            .map(|p| p.last().unwrap().1 - p[0].1)
            .collect();
        assert_eq!(lengths, vec![12.0, 2.0, 12.0, 2.0]);
    }
}
