//! The bead-state file: a [`World`]'s positions, velocities and spins, to measure or rerun a
//! state (such as the clustered state that `granclust bench --save-state` writes and
//! `granclust bench --state` times) without the periods that formed it.
//!
//! Format 1, UTF-8 text:
//!
//! ```text
//! granclust-state 1
//! particles N
//! x y z vx vy vz wx wy wz      (N lines, bead id order, SI: m, m/s, rad/s)
//! ```
//!
//! Numbers are written with Rust's shortest round-trip digits, so that a state read back is
//! bit for bit the one written. Lines starting with `#` are comments. The file holds no
//! contact history and no time: [`World::from_state`] starts it at t = 0 with every
//! tangential spring relaxed (a state saved after a whole number of periods sees the
//! pistons where they were).

use std::io::Write;

use thiserror::Error;

use crate::World;

/// The first line of a format-1 state file.
pub const STATE_MAGIC: &str = "granclust-state 1";

/// A bead state read from a file: one [x, y, z] (m), velocity (m/s) and spin (rad/s) per
/// bead, in id order.
#[derive(Debug, Clone, PartialEq)]
pub struct BeadState {
    /// Positions (m).
    pub pos: Vec<[f64; 3]>,
    /// Velocities (m/s).
    pub vel: Vec<[f64; 3]>,
    /// Angular velocities (rad/s).
    pub spin: Vec<[f64; 3]>,
}

/// A state file that cannot be read; the message names the line and the fix.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StateFileError {
    /// The first line is not [`STATE_MAGIC`].
    #[error(
        "line 1 is {found:?}, not {STATE_MAGIC:?}: not a granclust state file of format 1 (write one with `granclust bench --save-state FILE`; a headerless file of 9 numbers per line, as cluster_profile wrote before format 1, reads once `granclust-state 1` and `particles N` are put above it)"
    )]
    BadHeader {
        /// What the first line holds.
        found: String,
    },
    /// The second line does not give the number of beads.
    #[error("line 2 is {found:?}: expected `particles N` with N ≥ 1")]
    BadCount {
        /// What the line holds.
        found: String,
    },
    /// A bead line without 9 finite numbers.
    #[error("line {line}: {problem}; a bead line holds 9 finite numbers: x y z vx vy vz wx wy wz")]
    BadBead {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// Fewer or more bead lines than the header says.
    #[error("the header says {expected} particles but the file has {found} bead lines")]
    WrongCount {
        /// From `particles N`.
        expected: usize,
        /// Bead lines found.
        found: usize,
    },
}

/// Writes `w`'s state at time() in format 1.
pub fn write_state(w: &World, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(out, "{STATE_MAGIC}")?;
    writeln!(out, "particles {}", w.len())?;
    let (wx, wy, wz) = w.spin();
    for i in 0..w.len() {
        writeln!(
            out,
            "{} {} {} {} {} {} {} {} {}",
            w.x()[i],
            w.y()[i],
            w.z()[i],
            w.vx()[i],
            w.vy()[i],
            w.vz()[i],
            wx[i],
            wy[i],
            wz[i]
        )?;
    }
    Ok(())
}

/// Reads a format-1 state from its text.
pub fn read_state(text: &str) -> Result<BeadState, StateFileError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.starts_with('#'));
    let first = lines.next().map_or("", |(_, l)| l);
    if first != STATE_MAGIC {
        return Err(StateFileError::BadHeader {
            found: first.chars().take(60).collect(),
        });
    }
    let second = lines.next().map_or("", |(_, l)| l);
    let n = second
        .strip_prefix("particles ")
        .and_then(|c| c.trim().parse::<usize>().ok())
        .filter(|&n| n >= 1)
        .ok_or_else(|| StateFileError::BadCount {
            found: second.chars().take(60).collect(),
        })?;
    let mut s = BeadState {
        pos: Vec::with_capacity(n),
        vel: Vec::with_capacity(n),
        spin: Vec::with_capacity(n),
    };
    for (line, l) in lines.filter(|(_, l)| !l.is_empty()) {
        let v: Vec<f64> = l
            .split_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| StateFileError::BadBead {
                        line,
                        problem: format!("{t:?} is not a finite number"),
                    })
            })
            .collect::<Result<_, _>>()?;
        if v.len() != 9 {
            return Err(StateFileError::BadBead {
                line,
                problem: format!("{} numbers", v.len()),
            });
        }
        s.pos.push([v[0], v[1], v[2]]);
        s.vel.push([v[3], v[4], v[5]]);
        s.spin.push([v[6], v[7], v[8]]);
    }
    if s.pos.len() != n {
        return Err(StateFileError::WrongCount {
            expected: n,
            found: s.pos.len(),
        });
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimConfig;

    fn world(n: usize) -> World {
        let mut c = SimConfig::vipgran(n, 0.005, std::f64::consts::PI);
        c.threads = 1;
        let mut w = World::new(c.validate().unwrap()).unwrap();
        w.advance(50).unwrap();
        w
    }

    #[test]
    fn a_written_state_reads_back_bit_for_bit() {
        let w = world(200);
        let mut buf = Vec::new();
        write_state(&w, &mut buf).unwrap();
        let s = read_state(std::str::from_utf8(&buf).unwrap()).unwrap();
        let (wx, _, wz) = w.spin();
        assert_eq!(s.pos.len(), 200);
        for i in 0..200 {
            assert_eq!(
                s.pos[i].map(f64::to_bits),
                [w.x()[i], w.y()[i], w.z()[i]].map(f64::to_bits)
            );
            assert_eq!(s.vel[i][1].to_bits(), w.vy()[i].to_bits());
            assert_eq!(s.spin[i][0].to_bits(), wx[i].to_bits());
            assert_eq!(s.spin[i][2].to_bits(), wz[i].to_bits());
        }
    }

    #[test]
    fn a_bad_state_file_is_an_error_that_names_the_line() {
        let e = read_state("1 2 3 4 5 6 7 8 9\n").unwrap_err();
        assert!(matches!(e, StateFileError::BadHeader { .. }), "{e}");
        assert!(e.to_string().contains("granclust-state 1"));
        let e = read_state("granclust-state 1\nparticles zero\n").unwrap_err();
        assert!(matches!(e, StateFileError::BadCount { .. }), "{e}");
        let e = read_state("granclust-state 1\nparticles 1\n1 2 3 4 5 6 7 8\n").unwrap_err();
        assert_eq!(
            e,
            StateFileError::BadBead {
                line: 3,
                problem: "8 numbers".into()
            }
        );
        let e = read_state("granclust-state 1\nparticles 1\n1 2 3 4 5 6 7 8 NaN\n").unwrap_err();
        assert!(e.to_string().starts_with("line 3: \"NaN\""), "{e}");
        let e = read_state("granclust-state 1\nparticles 2\n# one bead\n1 2 3 4 5 6 7 8 9\n")
            .unwrap_err();
        assert_eq!(
            e,
            StateFileError::WrongCount {
                expected: 2,
                found: 1
            }
        );
    }
}
