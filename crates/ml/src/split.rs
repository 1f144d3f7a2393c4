//! The three splits of SPEC §4, seeded and reproducible, made over parameter *points* so that the
//! replicated seeds of one point never straddle train and test.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::{MlError, Table};

/// Interpolation split: fraction of the points sent to the test set (SPEC §4).
pub const INTERP_TEST_FRACTION: f64 = 0.25;
/// Interpolation split: fraction of the points (of the whole) sent to the validation set.
pub const INTERP_VAL_FRACTION: f64 = 0.10;
/// Extrapolation splits: fraction of the training-domain points kept for validation (90 % / 10 %).
pub const EXTRAP_VAL_FRACTION: f64 = 0.10;
/// Extrapolation splits: how many of the largest distinct values of N (or A) form the test set
/// (N ∈ {5262, 5643} and A ∈ {4.5, 5.0} mm on the reference grid).
pub const EXTRAP_TEST_LEVELS: usize = 2;

/// Which split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SplitKind {
    /// 25 % random test, 65 % train, 10 % validation (of the whole).
    Interpolation,
    /// Test on the two largest N, train + validation (90/10) on the rest.
    ExtrapolationN,
    /// Test on the two largest A, train + validation (90/10) on the rest.
    ExtrapolationA,
}

impl SplitKind {
    /// All splits, in report order.
    pub const ALL: [SplitKind; 3] = [
        SplitKind::Interpolation,
        SplitKind::ExtrapolationN,
        SplitKind::ExtrapolationA,
    ];

    /// Stable id: `interpolation`, `extrapolation-n`, `extrapolation-a`.
    pub fn id(self) -> &'static str {
        match self {
            SplitKind::Interpolation => "interpolation",
            SplitKind::ExtrapolationN => "extrapolation-n",
            SplitKind::ExtrapolationA => "extrapolation-a",
        }
    }

    /// Parses an id (also the reference's `interp`, `extrapN`, `extrapA`).
    pub fn parse(name: &str) -> Result<SplitKind, MlError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "interpolation" | "interp" => Ok(SplitKind::Interpolation),
            "extrapolation-n" | "extrapn" => Ok(SplitKind::ExtrapolationN),
            "extrapolation-a" | "extrapa" => Ok(SplitKind::ExtrapolationA),
            _ => Err(MlError::Unknown {
                what: "split".into(),
                name: name.into(),
                known: "interpolation, extrapolation-n, extrapolation-a".into(),
            }),
        }
    }

    /// A per-split constant mixed into the seed, so that the splits' shuffles differ.
    fn salt(self) -> u64 {
        match self {
            SplitKind::Interpolation => 0x1e7e_2b01,
            SplitKind::ExtrapolationN => 0x1e7e_2b02,
            SplitKind::ExtrapolationA => 0x1e7e_2b03,
        }
    }
}

/// Row indices (into the [`Table`]) of one split's train, validation and test sets, sorted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Split {
    /// Which split.
    pub kind: SplitKind,
    /// Training rows.
    pub train: Vec<usize>,
    /// Validation rows (model selection, epoch choice); may be empty for an explicit split.
    pub val: Vec<usize>,
    /// Test rows (touched once).
    pub test: Vec<usize>,
}

fn shuffled(mut groups: Vec<Vec<usize>>, seed: u64) -> Vec<Vec<usize>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    groups.shuffle(&mut rng);
    groups
}

fn flatten(groups: &[Vec<usize>]) -> Vec<usize> {
    let mut v: Vec<usize> = groups.iter().flatten().copied().collect();
    v.sort_unstable();
    v
}

/// Set size for a fraction, rounded up as scikit-learn's `train_test_split` does.
fn round_count(fraction: f64, n: usize) -> usize {
    ((fraction * n as f64) - 1e-9).ceil().max(0.0) as usize
}

impl Split {
    /// Makes the split `kind` of `rows` (a criterion's rows of `table`), seeded by `seed`.
    pub fn make(
        table: &Table,
        rows: &[usize],
        kind: SplitKind,
        seed: u64,
    ) -> Result<Split, MlError> {
        let points = table.points(rows);
        let seed = seed ^ kind.salt();
        let (train, val, test) = match kind {
            SplitKind::Interpolation => {
                let groups = shuffled(points, seed);
                let n = groups.len();
                let n_test = round_count(INTERP_TEST_FRACTION, n);
                let n_val = round_count(INTERP_VAL_FRACTION, n);
                (
                    flatten(&groups[(n_test + n_val).min(n)..]),
                    flatten(&groups[n_test.min(n)..(n_test + n_val).min(n)]),
                    flatten(&groups[..n_test.min(n)]),
                )
            }
            SplitKind::ExtrapolationN | SplitKind::ExtrapolationA => {
                let k = if kind == SplitKind::ExtrapolationN {
                    0
                } else {
                    1
                };
                let mut levels: Vec<f64> = points.iter().map(|g| table.x[g[0]][k]).collect();
                levels.sort_by(f64::total_cmp);
                levels.dedup();
                if levels.len() <= EXTRAP_TEST_LEVELS {
                    return Err(MlError::Dataset(format!(
                        "split `{}` needs more than {EXTRAP_TEST_LEVELS} distinct values of {}, the dataset has {}",
                        kind.id(),
                        crate::table::FEATURES[k],
                        levels.len()
                    )));
                }
                let cut = levels[levels.len() - EXTRAP_TEST_LEVELS];
                let (test_g, rest): (Vec<_>, Vec<_>) =
                    points.into_iter().partition(|g| table.x[g[0]][k] >= cut);
                let rest = shuffled(rest, seed);
                let n_val = round_count(EXTRAP_VAL_FRACTION, rest.len());
                (
                    flatten(&rest[n_val..]),
                    flatten(&rest[..n_val]),
                    flatten(&test_g),
                )
            }
        };
        Ok(Split {
            kind,
            train,
            val,
            test,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_table(replicas: usize) -> Table {
        let mut csv = String::from("N,A,theta,y\n");
        for n in [1834, 2214, 2595, 2976, 3357, 3738] {
            for a in [2.0, 2.5, 3.0, 3.5, 4.0] {
                for t in [0.0, 0.25, 0.5] {
                    for k in 0..replicas {
                        let y = 0.05 - 1e-5 * f64::from(n) + 0.01 * a + 1e-3 * k as f64;
                        csv.push_str(&format!("{n},{a},{},{y}\n", t * std::f64::consts::PI));
                    }
                }
            }
        }
        Table::from_csv_bytes(std::path::Path::new("grid.csv"), csv.as_bytes()).unwrap()
    }

    #[test]
    fn splits_are_reproducible_and_partition_the_rows() {
        let t = grid_table(1);
        let rows: Vec<usize> = (0..t.len()).collect();
        for kind in SplitKind::ALL {
            let a = Split::make(&t, &rows, kind, 7).unwrap();
            assert_eq!(a, Split::make(&t, &rows, kind, 7).unwrap());
            let mut all: Vec<usize> = a
                .train
                .iter()
                .chain(&a.val)
                .chain(&a.test)
                .copied()
                .collect();
            all.sort_unstable();
            assert_eq!(all, rows, "{kind:?}");
        }
        let i = Split::make(&t, &rows, SplitKind::Interpolation, 7).unwrap();
        assert_eq!((i.test.len(), i.val.len(), i.train.len()), (23, 9, 58));
        assert_ne!(
            i,
            Split::make(&t, &rows, SplitKind::Interpolation, 8).unwrap()
        );
    }

    #[test]
    fn extrapolation_tests_on_the_two_largest_levels() {
        let t = grid_table(1);
        let rows: Vec<usize> = (0..t.len()).collect();
        let n = Split::make(&t, &rows, SplitKind::ExtrapolationN, 0).unwrap();
        assert!(n.test.iter().all(|&r| t.x[r][0] >= 3357.0));
        assert!(n.train.iter().chain(&n.val).all(|&r| t.x[r][0] <= 2976.0));
        let a = Split::make(&t, &rows, SplitKind::ExtrapolationA, 0).unwrap();
        assert!(a.test.iter().all(|&r| t.x[r][1] >= 3.5));
        assert_eq!(a.val.len(), 6); // 10 % of the 54 training-domain points, rounded up
    }

    #[test]
    fn replicated_seeds_of_a_point_never_straddle_train_and_test() {
        let t = grid_table(3);
        let rows: Vec<usize> = (0..t.len()).collect();
        let s = Split::make(&t, &rows, SplitKind::Interpolation, 1).unwrap();
        for g in t.points(&rows) {
            let in_test = g.iter().filter(|r| s.test.contains(r)).count();
            assert!(in_test == 0 || in_test == g.len());
        }
        let floor =
            crate::NoiseFloor::estimate(&t, t.target(crate::Criterion::Synthetic).unwrap(), &rows)
                .unwrap();
        // Replicas differ by 0, 1e-3, 2e-3: the pooled sample standard deviation is 1e-3.
        assert!((floor.sigma - 1e-3).abs() < 1e-12);
        assert_eq!(floor.replicated_points, 90);
    }
}
