//! One frame of a LAMMPS / LIGGGHTS text dump for the snapshot, read by the one dump reader
//! ([`granclust_cell::dump`], the reader of `analyze` too), so that the report needs neither the
//! analysis crate nor a reader of its own.

use std::path::Path;

use granclust_cell::dump::{DumpError, DumpReader};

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
    let mut reader = DumpReader::open(path).map_err(|e| dump_error(path, e))?;
    let mut frames = 0usize;
    while let Some(frame) = reader.next_frame().map_err(|e| dump_error(path, e))? {
        if frames == k {
            let positions = (0..frame.len())
                .map(|i| [frame.x[i], frame.y[i], frame.z[i]])
                .collect();
            return Ok(DumpSnapshot {
                timestep: frame.timestep,
                time: frame.time,
                box_bounds: frame.box_bounds,
                ids: frame.id,
                positions,
                radii: frame.radius,
            });
        }
        frames += 1;
    }
    Err(ReportError::BadData(format!(
        "{}: frame {k} asked for, but the dump has {frames} frame(s) (0-based: use --frame 0 … {})",
        path.display(),
        frames.saturating_sub(1)
    )))
}

fn dump_error(path: &Path, e: DumpError) -> ReportError {
    match e {
        DumpError::Io { source, .. } => ReportError::io(path, source),
        DumpError::Dump {
            frame,
            line,
            reason,
            ..
        } => ReportError::parse(path, format!("frame {frame} (line {line}): {reason}")),
    }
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
