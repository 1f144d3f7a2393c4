//! The protocol study (`data/README.md`): the criteria of a candidate
//! protocol (shorter, or another δt) against a reference protocol at the same
//! points, measured against the seed-to-seed scatter.
//!
//! The rule is fixed before any number is seen: a candidate protocol agrees with
//! the reference at a point when its mean over seeds differs from the reference
//! mean by no more than the reference's seed-to-seed standard deviation (sample
//! SD over the reference seeds), for δmin and for φcaged, and when the labels it
//! gives agree with the reference majority label. Where the candidate uses the
//! same δt and seeds as the reference, its runs are exact prefixes of the
//! reference runs (the engine is deterministic), and the paired per-seed
//! difference isolates the effect of the window from the scatter between seeds.

use std::collections::BTreeMap;
use std::path::Path;

use crate::collect::DatasetRow;

/// Mean and sample standard deviation of a few values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scatter {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 for n = 1).
    pub sd: f64,
}

impl Scatter {
    /// The scatter of `values` (`None` when empty).
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Some(Self { n, mean, sd })
    }
}

/// One criterion at one point: reference, candidate and, where seeds pair up,
/// the per-seed difference candidate − reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriterionComparison {
    /// Over the reference seeds.
    pub reference: Scatter,
    /// Over the candidate seeds.
    pub candidate: Scatter,
    /// Candidate − reference per seed present in both (same seed).
    pub paired: Option<Scatter>,
}

impl CriterionComparison {
    /// Candidate mean − reference mean.
    pub fn difference(&self) -> f64 {
        self.candidate.mean - self.reference.mean
    }

    /// The rule of the module doc: |difference| ≤ reference seed-to-seed SD.
    pub fn within_scatter(&self) -> bool {
        self.difference().abs() <= self.reference.sd
    }
}

/// The comparison at one (N, A, θ) point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointComparison {
    /// N.
    pub n_particles: usize,
    /// A (mm).
    pub amplitude_mm: f64,
    /// θ/π.
    pub phase_shift_pi: f64,
    /// δmin.
    pub delta_min: CriterionComparison,
    /// φcaged.
    pub phi_caged: CriterionComparison,
    /// Reference majority label (KS), 1 = cluster.
    pub label_ks: u8,
    /// Candidate runs whose KS label equals the reference majority, of all candidate runs.
    pub agree_ks: (usize, usize),
    /// Reference majority label (caging), 1 = cluster.
    pub label_caging: u8,
    /// Candidate runs whose caging label equals the reference majority, of all.
    pub agree_caging: (usize, usize),
}

impl PointComparison {
    /// Both criteria within the scatter and every candidate label agreeing.
    pub fn agrees(&self) -> bool {
        self.delta_min.within_scatter()
            && self.phi_caged.within_scatter()
            && self.agree_ks.0 == self.agree_ks.1
            && self.agree_caging.0 == self.agree_caging.1
    }
}

/// Reads a dataset CSV written by `sweep collect`.
pub fn read_dataset(path: &Path) -> Result<Vec<DatasetRow>, String> {
    let csv = granclust_cell::dataset_csv::DatasetCsv::read(path).map_err(|e| e.to_string())?;
    let mut rows: Vec<DatasetRow> = csv.deserialize().map_err(|e| e.to_string())?;
    // The dynamic criteria's columns, where the dataset has them (by name: they follow the
    // SPEC §3 columns only in datasets of runs that measured them).
    let column = |name: &str| csv.column(name);
    let [layers, ratio, label_layers, label_ratio] = crate::collect::DYNAMIC_COLUMNS.map(column);
    for (row, line) in rows.iter_mut().zip(csv.rows()) {
        let number = |c: Option<usize>| c.and_then(|c| line.number(c));
        row.dynamic = crate::collect::DynamicColumns {
            immobile_layers: number(layers),
            transport_ratio: number(ratio),
            label_immobile: number(label_layers).map(|v| v as u8),
            label_transport: number(label_ratio).map(|v| v as u8),
        };
    }
    Ok(rows)
}

type Key = (usize, u64, u64);

fn key(row: &DatasetRow) -> Key {
    (
        row.n_particles,
        row.amplitude_mm.to_bits(),
        row.phase_shift_pi.to_bits(),
    )
}

fn majority(labels: &[u8]) -> u8 {
    let ones = labels.iter().filter(|&&l| l == 1).count();
    u8::from(2 * ones > labels.len())
}

fn criterion(
    reference: &[&DatasetRow],
    candidate: &[&DatasetRow],
    value: fn(&DatasetRow) -> Option<f64>,
) -> Option<CriterionComparison> {
    let values = |rows: &[&DatasetRow]| rows.iter().filter_map(|r| value(r)).collect::<Vec<_>>();
    let paired: Vec<f64> = candidate
        .iter()
        .filter_map(|c| {
            let r = reference.iter().find(|r| r.seed == c.seed)?;
            Some(value(c)? - value(r)?)
        })
        .collect();
    Some(CriterionComparison {
        reference: Scatter::of(&values(reference))?,
        candidate: Scatter::of(&values(candidate))?,
        paired: Scatter::of(&paired),
    })
}

/// Compares `candidate` with `reference` at every point present in both (in
/// the order of the reference's first appearance). A point missing either
/// criterion in either set is left out.
pub fn compare(reference: &[DatasetRow], candidate: &[DatasetRow]) -> Vec<PointComparison> {
    let mut order: Vec<Key> = Vec::new();
    let mut refs: BTreeMap<Key, Vec<&DatasetRow>> = BTreeMap::new();
    for row in reference {
        let k = key(row);
        if !refs.contains_key(&k) {
            order.push(k);
        }
        refs.entry(k).or_default().push(row);
    }
    let mut cands: BTreeMap<Key, Vec<&DatasetRow>> = BTreeMap::new();
    for row in candidate {
        cands.entry(key(row)).or_default().push(row);
    }
    order
        .into_iter()
        .filter_map(|k| {
            let r = &refs[&k];
            let c = cands.get(&k)?;
            let label_ks = majority(&r.iter().map(|x| x.label_ks).collect::<Vec<_>>());
            let label_caging = majority(&r.iter().map(|x| x.label_caging).collect::<Vec<_>>());
            Some(PointComparison {
                n_particles: r[0].n_particles,
                amplitude_mm: r[0].amplitude_mm,
                phase_shift_pi: r[0].phase_shift_pi,
                delta_min: criterion(r, c, |x| x.delta_min)?,
                phi_caged: criterion(r, c, |x| x.phi_caged)?,
                label_ks,
                agree_ks: (c.iter().filter(|x| x.label_ks == label_ks).count(), c.len()),
                label_caging,
                agree_caging: (
                    c.iter().filter(|x| x.label_caging == label_caging).count(),
                    c.len(),
                ),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(n: usize, seed: u64, delta: f64, phi: f64) -> DatasetRow {
        DatasetRow {
            n_particles: n,
            amplitude_mm: 5.0,
            phase_shift_pi: 1.0,
            fill_fraction: 0.05,
            delta_min: Some(delta),
            delta_min_phase: Some(0.0),
            delta_min_fixed: Some(delta),
            phi_caged: Some(phi),
            phi_caged_phase: Some(0.0),
            state_ks: if delta < 0.0 { "cluster" } else { "gas" }.into(),
            state_caging: if phi > 0.05 { "cluster" } else { "gas" }.into(),
            label_ks: u8::from(delta < 0.0),
            label_caging: u8::from(phi > 0.05),
            seed,
            dt: 1e-6,
            periods: 120,
            transient: 60,
            frames_per_period: 60,
            version: "v".into(),
            wall_seconds: 1.0,
            delta_min_frame: None,
            phi_caged_frame: None,
            label_ks_frame: None,
            label_caging_frame: None,
            dynamic: Default::default(),
            physics: String::new(),
            aspect_ratio: None,
        }
    }

    #[test]
    fn scatter_is_the_sample_mean_and_sd() {
        // 1, 2, 3, 4: mean 2.5, sample variance 5/3.
        let s = Scatter::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(s.n, 4);
        assert!((s.mean - 2.5).abs() < 1e-15);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(Scatter::of(&[7.0]).unwrap().sd, 0.0);
        assert!(Scatter::of(&[]).is_none());
    }

    #[test]
    fn a_shift_beyond_the_reference_sd_is_flagged_and_pairs_by_seed() {
        let reference = vec![
            row(100, 1, -0.05, 0.30),
            row(100, 2, -0.06, 0.32),
            row(100, 3, -0.04, 0.34),
        ];
        // δmin shifted by +0.005 (< SD 0.01), φcaged by −0.05 (> SD 0.02).
        let candidate = vec![
            row(100, 1, -0.045, 0.25),
            row(100, 2, -0.055, 0.27),
            row(100, 3, -0.035, 0.29),
        ];
        let cmp = compare(&reference, &candidate);
        assert_eq!(cmp.len(), 1);
        let p = &cmp[0];
        assert!(p.delta_min.within_scatter());
        assert!(!p.phi_caged.within_scatter());
        assert!(!p.agrees());
        let paired = p.phi_caged.paired.unwrap();
        assert_eq!(paired.n, 3);
        assert!((paired.mean + 0.05).abs() < 1e-12);
        assert!(paired.sd < 1e-12);
        assert_eq!(p.agree_ks, (3, 3));
    }

    #[test]
    fn points_missing_from_the_candidate_are_left_out() {
        let reference = vec![row(100, 1, 0.1, 0.0), row(200, 1, 0.1, 0.0)];
        let candidate = vec![row(200, 9, 0.1, 0.0)];
        let cmp = compare(&reference, &candidate);
        assert_eq!(cmp.len(), 1);
        assert_eq!(cmp[0].n_particles, 200);
        assert!(cmp[0].delta_min.paired.is_none());
    }
}
