//! One frame of a LAMMPS / LIGGGHTS text dump (`ITEM: TIMESTEP`, `ITEM: NUMBER OF ATOMS`,
//! `ITEM: BOX BOUNDS`, `ITEM: ATOMS id type x y z … radius`), parsed here so that the snapshot
//! needs no analysis crate. Columns by name: `id` (optional), `x y z` / `xu yu zu` / scaled
//! `xs ys zs`, and `radius` or `diameter` (optional).

use std::io::{BufRead, BufReader};
use std::path::Path;

use crate::ReportError;

/// The beads of one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DumpSnapshot {
    /// `ITEM: TIMESTEP`.
    pub timestep: u64,
    /// `ITEM: TIME`, if present (s).
    pub time: Option<f64>,
    /// Box bounds [lo, hi] per axis (dump length unit).
    pub box_bounds: [[f64; 2]; 3],
    /// Atom ids (row number + 1 without an `id` column).
    pub ids: Vec<u64>,
    /// Centres.
    pub positions: Vec<[f64; 3]>,
    /// Radii, when the dump has them.
    pub radii: Option<Vec<f64>>,
}

/// Reads frame `k` (0-based) of a dump file.
pub fn read_dump_frame(path: &Path, k: usize) -> Result<DumpSnapshot, ReportError> {
    let file = std::fs::File::open(path).map_err(|e| ReportError::io(path, e))?;
    let mut lines = BufReader::new(file).lines().enumerate();
    let mut frame = 0usize;
    let mut current = DumpSnapshot::default();
    let mut n_atoms: Option<usize> = None;
    let bad =
        |line: usize, what: &str| ReportError::parse(path, format!("line {}: {what}", line + 1));
    while let Some((ln, line)) = lines.next() {
        let line = line.map_err(|e| ReportError::io(path, e))?;
        let item = line.trim();
        if let Some(rest) = item.strip_prefix("ITEM:") {
            let rest = rest.trim();
            let mut next = || -> Result<(usize, String), ReportError> {
                match lines.next() {
                    Some((n, Ok(l))) => Ok((n, l)),
                    Some((_, Err(e))) => Err(ReportError::io(path, e)),
                    None => Err(bad(ln, "the file ends inside an ITEM block")),
                }
            };
            if rest.starts_with("TIMESTEP") {
                let (n, l) = next()?;
                current.timestep = l
                    .trim()
                    .parse()
                    .map_err(|_| bad(n, "TIMESTEP is not an integer"))?;
            } else if rest.starts_with("TIME") {
                let (n, l) = next()?;
                current.time = Some(
                    l.trim()
                        .parse()
                        .map_err(|_| bad(n, "TIME is not a number"))?,
                );
            } else if rest.starts_with("NUMBER OF ATOMS") {
                let (n, l) = next()?;
                n_atoms = Some(
                    l.trim()
                        .parse()
                        .map_err(|_| bad(n, "NUMBER OF ATOMS is not an integer"))?,
                );
            } else if rest.starts_with("BOX BOUNDS") {
                for axis in 0..3 {
                    let (n, l) = next()?;
                    let v: Vec<f64> = l
                        .split_whitespace()
                        .filter_map(|s| s.parse().ok())
                        .collect();
                    if v.len() < 2 {
                        return Err(bad(n, "a BOX BOUNDS line needs `lo hi`"));
                    }
                    current.box_bounds[axis] = [v[0], v[1]];
                }
            } else if let Some(cols) = rest.strip_prefix("ATOMS") {
                let cols: Vec<&str> = cols.split_whitespace().collect();
                let n =
                    n_atoms.ok_or_else(|| bad(ln, "ITEM: ATOMS before ITEM: NUMBER OF ATOMS"))?;
                if frame != k {
                    for _ in 0..n {
                        next()?;
                    }
                    frame += 1;
                    continue;
                }
                return parse_atoms(path, ln, &cols, n, &mut next, current);
            }
        }
    }
    Err(ReportError::BadData(format!(
        "{}: frame {k} asked for, but the dump has {frame} frame(s) (0-based: use --frame 0 … {})",
        path.display(),
        frame.saturating_sub(1)
    )))
}

fn parse_atoms(
    path: &Path,
    ln: usize,
    cols: &[&str],
    n: usize,
    next: &mut dyn FnMut() -> Result<(usize, String), ReportError>,
    mut frame: DumpSnapshot,
) -> Result<DumpSnapshot, ReportError> {
    let find = |names: &[&str]| {
        names
            .iter()
            .find_map(|name| cols.iter().position(|c| c == name))
    };
    let id = find(&["id"]);
    let (pos, scaled) = if let Some(x) = find(&["x"]) {
        ([Some(x), find(&["y"]), find(&["z"])], false)
    } else if let Some(x) = find(&["xu"]) {
        ([Some(x), find(&["yu"]), find(&["zu"])], false)
    } else {
        (
            [
                find(&["xs", "xsu"]),
                find(&["ys", "ysu"]),
                find(&["zs", "zsu"]),
            ],
            true,
        )
    };
    let Some(pos) = pos.iter().copied().collect::<Option<Vec<usize>>>() else {
        return Err(ReportError::parse(
            path,
            format!(
                "line {}: ITEM: ATOMS needs x y z (or xu yu zu, or xs ys zs) columns",
                ln + 1
            ),
        ));
    };
    let radius = find(&["radius"]);
    let diameter = find(&["diameter"]);
    let mut radii = Vec::new();
    for row in 0..n {
        let (m, l) = next()?;
        let v: Vec<&str> = l.split_whitespace().collect();
        let num = |c: usize| -> Result<f64, ReportError> {
            v.get(c).and_then(|s| s.parse().ok()).ok_or_else(|| {
                ReportError::parse(
                    path,
                    format!(
                        "line {}: column {} is missing or not a number",
                        m + 1,
                        c + 1
                    ),
                )
            })
        };
        let mut p = [num(pos[0])?, num(pos[1])?, num(pos[2])?];
        if scaled {
            for a in 0..3 {
                let [lo, hi] = frame.box_bounds[a];
                p[a] = lo + p[a] * (hi - lo);
            }
        }
        frame.positions.push(p);
        frame.ids.push(match id {
            Some(c) => num(c)? as u64,
            None => row as u64 + 1,
        });
        if let Some(c) = radius {
            radii.push(num(c)?);
        } else if let Some(c) = diameter {
            radii.push(0.5 * num(c)?);
        }
    }
    frame.radii = (radius.is_some() || diameter.is_some()).then_some(radii);
    Ok(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_asked_frame_with_columns_in_any_order() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.dump");
        let frame = |step: u64, x: f64| {
            format!(
                "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-0.02 0.02\n-0.015 0.015\n-0.015 0.015\n\
                 ITEM: ATOMS radius z y x id\n0.0005 0.001 0.002 {x} 7\n0.0005 -0.001 -0.002 0.0 8\n"
            )
        };
        std::fs::write(&path, frame(0, 0.01) + &frame(100, 0.011)).unwrap();
        let f = read_dump_frame(&path, 1).unwrap();
        assert_eq!(f.timestep, 100);
        assert_eq!(f.ids, vec![7, 8]);
        assert_eq!(f.positions[0], [0.011, 0.002, 0.001]);
        assert_eq!(f.radii, Some(vec![0.0005, 0.0005]));
        assert_eq!(f.box_bounds[0], [-0.02, 0.02]);
        assert!(matches!(
            read_dump_frame(&path, 2),
            Err(ReportError::BadData(_))
        ));
    }
}
