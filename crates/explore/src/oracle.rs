//! Retrospective mode: an existing dataset answers each requested run, and the
//! learning curve measures the method in seconds.
//!
//! The oracle's points are the dataset's distinct (N, A, θ/π); a point with replicas
//! answers with its first row in file order (the plan's replica 0). The candidates are
//! those points, and each is run at most once. After every round the explored map is
//! scored on the points **not yet run** (the test set): the share whose predicted state
//! equals the dataset's. Beside it, at the same run counts: random sampling (a seeded
//! random order of the points, its prefixes) and the regular sub-grid of the dataset's
//! axes nearest that count, each with the same surrogate.
//!
//! With a [`StopModel`] (`--stop decided`), each answer mimics a `stop = "decided"` run
//! instead of the dataset's full-protocol one: the run stops at the first check k* where
//! both δmin and φcaged lie beyond 3·SD60·√(60/k) of their thresholds (judged on the
//! dataset's 60-period values), and answers the dataset's value plus the extra scatter of a
//! k*-period average over the 60-period one, `e·SD60·√(60/k* − 1)` with e a seeded standard
//! normal, with its known error SD60·√(60/k*) for the surrogate. The map is still scored
//! against the dataset's own (full-protocol) states.

use std::collections::HashMap;
use std::path::Path;

use granclust_cell::dataset_csv::DatasetCsv;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::acquire::{self, Criterion, Surrogate, SurrogateOptions};
use crate::design;
use crate::domain::{Axis, Domain};
use crate::gp::Hyper;
use crate::splitmix64;

/// Why the oracle or the curve failed.
#[derive(Debug, Error)]
pub enum OracleError {
    /// The CSV cannot be read or lacks a column.
    #[error("oracle dataset {path}: {message}")]
    Read { path: String, message: String },
    /// A bad option (names the flag and the fix).
    #[error("{0}")]
    BadOption(String),
    /// A surrogate fit failed.
    #[error("surrogate fit: {0}")]
    Fit(#[from] crate::gp::GpError),
}

/// A dataset as an oracle.
#[derive(Clone, Debug)]
pub struct Oracle {
    /// The box spanned by the dataset's axes.
    pub domain: Domain,
    /// Distinct points (N, A, θ/π), first-seen order.
    pub points: Vec<[f64; 3]>,
    /// Per criterion of the table (by [`Criterion::all`] order): its value at each point
    /// (the point's first row); empty when the CSV lacks the column or some row leaves it
    /// empty.
    pub values: Vec<Vec<f64>>,
    /// Per criterion: the pooled seed-to-seed SD over the points with replicas (None
    /// without, or without the column).
    pub noises: Vec<Option<f64>>,
}

fn pooled_sd(groups: &[Vec<f64>]) -> Option<f64> {
    let (mut ss, mut dof) = (0.0, 0usize);
    for g in groups.iter().filter(|g| g.len() > 1) {
        let m = g.iter().sum::<f64>() / g.len() as f64;
        ss += g.iter().map(|v| (v - m).powi(2)).sum::<f64>();
        dof += g.len() - 1;
    }
    (dof > 0).then(|| (ss / dof as f64).sqrt())
}

impl Oracle {
    /// Reads a dataset CSV (SPEC §3 columns; every criterion of the table whose column it
    /// has, KS and caging required).
    pub fn from_csv(path: &Path) -> Result<Self, OracleError> {
        let err = |message: String| OracleError::Read {
            path: path.display().to_string(),
            message,
        };
        let csv = DatasetCsv::read(path).map_err(|e| err(e.message))?;
        let axes_columns: Vec<usize> = granclust_cell::AXIS_NAMES
            .iter()
            .map(|name| {
                csv.column(name)
                    .ok_or_else(|| err(format!("no column {name}")))
            })
            .collect::<Result<_, _>>()?;
        let criteria: Vec<Criterion> = Criterion::all().collect();
        let columns: Vec<Option<usize>> = criteria.iter().map(|c| csv.column(c.column())).collect();
        for required in [Criterion::Ks, Criterion::Caging] {
            if csv.column(required.column()).is_none() {
                return Err(err(format!(
                    "no column {}; the oracle needs both delta_min and phi_caged",
                    required.column()
                )));
            }
        }
        let mut index: HashMap<[u64; 3], usize> = HashMap::new();
        let mut points = Vec::new();
        // Per criterion: the first row's value at each point and the values of every row
        // of each point (for the noise); a column counts only when every row has it.
        let mut first: Vec<Vec<f64>> = vec![Vec::new(); criteria.len()];
        let mut groups: Vec<Vec<Vec<f64>>> = vec![Vec::new(); criteria.len()];
        let mut complete: Vec<bool> = columns.iter().map(Option::is_some).collect();
        for row in csv.rows() {
            let mut point = [0.0; 3];
            for (k, &c) in axes_columns.iter().enumerate() {
                point[k] = row.number(c).ok_or_else(|| {
                    err(format!(
                        "line {}: {} is not a number",
                        row.line,
                        granclust_cell::AXIS_NAMES[k]
                    ))
                })?;
            }
            let values: Vec<f64> = columns
                .iter()
                .map(|c| c.and_then(|c| row.number(c)).unwrap_or(f64::NAN))
                .collect();
            for (c, v) in values.iter().enumerate() {
                complete[c] &= v.is_finite();
            }
            if !(values[Criterion::Ks.index()].is_finite()
                && values[Criterion::Caging.index()].is_finite())
            {
                return Err(err(format!(
                    "line {}: delta_min or phi_caged is empty; the oracle needs both criteria",
                    row.line
                )));
            }
            let key = point.map(f64::to_bits);
            let k = *index.entry(key).or_insert_with(|| {
                points.push(point);
                for (c, v) in values.iter().enumerate() {
                    first[c].push(*v);
                    groups[c].push(Vec::new());
                }
                points.len() - 1
            });
            for (c, v) in values.iter().enumerate() {
                groups[c][k].push(*v);
            }
        }
        if points.is_empty() {
            return Err(err("no rows".into()));
        }
        let names = granclust_cell::AXIS_NAMES;
        let axes = (0..3)
            .map(|k| Axis {
                name: names[k].into(),
                lo: points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min),
                hi: points
                    .iter()
                    .map(|p| p[k])
                    .fold(f64::NEG_INFINITY, f64::max),
                integer: k == 0,
            })
            .collect();
        Ok(Self {
            domain: Domain { axes },
            points,
            noises: (0..criteria.len())
                .map(|c| complete[c].then(|| pooled_sd(&groups[c])).flatten())
                .collect(),
            values: first
                .into_iter()
                .enumerate()
                .map(|(c, v)| if complete[c] { v } else { Vec::new() })
                .collect(),
        })
    }

    /// Whether the dataset carries `criterion` (only KS and caging must be there).
    pub fn has(&self, criterion: Criterion) -> bool {
        !self.values[criterion.index()].is_empty()
    }

    /// The raw value of `criterion` at point `i` (panics where [`Oracle::has`] is false).
    pub fn value(&self, criterion: Criterion, i: usize) -> f64 {
        self.values[criterion.index()][i]
    }

    /// The seed-to-seed noise SD of `criterion`, if the dataset has replicas.
    pub fn noise(&self, criterion: Criterion) -> Option<f64> {
        self.noises[criterion.index()]
    }

    /// Every point in the unit cube of the domain.
    pub fn unit_points(&self) -> Vec<Vec<f64>> {
        self.points.iter().map(|p| self.domain.to_unit(p)).collect()
    }
}

/// The options of the learning curve.
#[derive(Clone, Debug)]
pub struct CurveOptions {
    /// The criteria whose maps are explored (both: the acquisition serves both).
    pub criteria: Vec<Criterion>,
    /// Largest number of runs.
    pub budget: usize,
    /// Runs per round after round 0.
    pub batch: usize,
    /// Runs of round 0 (the maximin Latin hypercube).
    pub initial: usize,
    /// Seeds of the repeated explorations.
    pub seeds: Vec<u64>,
    /// Random restarts of each hyper-parameter fit.
    pub restarts: usize,
    /// Which uncertainty decides P(wrong).
    pub uncertainty: acquire::Uncertainty,
    /// Answers mimic `stop = "decided"` runs (None: the dataset's full-protocol values).
    pub stop: Option<StopModel>,
    /// How each batch is picked. Default: the pointwise straddle.
    pub acquisition: acquire::Acquisition,
}

/// The stopping rule of a `stop = "decided"` run as the oracle mimics it: checks after
/// `checks` analysed periods, a criterion decided when its value lies beyond
/// `z`·SD60·√(`full`/k) of its threshold, SD60 being the dataset's seed-to-seed SD; the run
/// stops at the first check where δmin and φcaged are both decided, else after `full`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StopModel {
    /// Standard errors each criterion must lie beyond its threshold. The run loop's: 3.
    pub z: f64,
    /// Analysed periods at the checks before the last. The run loop's: 10, 20, …, 50.
    pub checks: Vec<u32>,
    /// Analysed periods of the full protocol (and the SD's reference). The dataset's: 60.
    pub full: u32,
}

impl StopModel {
    /// The rule of `stop = "decided"` on the shipped protocol (`granclust_dataset::stop`:
    /// `granclust_criteria::stop`'s checks and z, the dataset's 60 analysed periods).
    pub fn decided() -> Self {
        use granclust_criteria::stop::{CHECK_EVERY, Z};
        let full = 60;
        Self {
            z: Z,
            checks: (CHECK_EVERY..full).step_by(CHECK_EVERY as usize).collect(),
            full,
        }
    }
}

/// The answers an oracle gives: per criterion of the table, the value at each point, its
/// known standard error (none for full-protocol answers), and the analysed periods of the
/// run that gave it.
#[derive(Clone, Debug)]
pub struct Answers {
    values: Vec<Vec<f64>>,
    errors: Vec<Vec<Option<f64>>>,
    /// Analysed periods of each point's run.
    pub periods: Vec<u32>,
}

/// A standard normal draw from one seed (Box–Muller on two splitmix64 uniforms).
fn standard_normal(seed: u64) -> f64 {
    let a = splitmix64(seed);
    let b = splitmix64(a);
    // Uniforms in (0, 1]: 53 bits, never 0.
    let u1 = ((a >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
    let u2 = (b >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Mixed into the seeds of the decided answers' scatter.
const STOP_TAG: u64 = 0x570F_DEC1_DED0_0000;

impl Answers {
    /// The dataset's own values (its first row per point), with no known error, 60 periods.
    pub fn full(oracle: &Oracle) -> Self {
        Self {
            values: oracle.values.clone(),
            errors: vec![Vec::new(); oracle.values.len()],
            periods: vec![60; oracle.points.len()],
        }
    }

    /// Answers of decided runs (module doc), the scatter seeded by `seed`.
    pub fn decided(oracle: &Oracle, model: &StopModel, seed: u64) -> Result<Self, OracleError> {
        let sd = |c: Criterion| {
            oracle.noise(c).ok_or_else(|| {
                OracleError::BadOption(format!(
                    "--stop decided: the dataset has no replicas to give {}'s seed-to-seed SD;                      give a dataset with replicated points, or leave out --stop",
                    c.column()
                ))
            })
        };
        let (sd_ks, sd_caging) = (sd(Criterion::Ks)?, sd(Criterion::Caging)?);
        let full = f64::from(model.full);
        let periods: Vec<u32> = (0..oracle.points.len())
            .map(|i| {
                let dks =
                    (oracle.value(Criterion::Ks, i) - Criterion::Ks.definition().threshold).abs();
                let dc = (oracle.value(Criterion::Caging, i)
                    - Criterion::Caging.definition().threshold)
                    .abs();
                model
                    .checks
                    .iter()
                    .copied()
                    .find(|&k| {
                        let f = (full / f64::from(k)).sqrt();
                        dks > model.z * sd_ks * f && dc > model.z * sd_caging * f
                    })
                    .unwrap_or(model.full)
            })
            .collect();
        let mut values = oracle.values.clone();
        let mut errors = vec![Vec::new(); values.len()];
        for c in Criterion::all().filter(|c| oracle.has(*c)) {
            // A criterion without replicas keeps its full-protocol value (no SD to scale).
            let Some(sd60) = oracle.noise(c) else {
                continue;
            };
            let ci = c.index();
            errors[ci] = periods
                .iter()
                .enumerate()
                .map(|(i, &k)| {
                    let ratio = full / f64::from(k);
                    let e = standard_normal(
                        STOP_TAG ^ splitmix64(seed) ^ ((i as u64) << 8) ^ ci as u64,
                    );
                    values[ci][i] += e * sd60 * (ratio - 1.0).max(0.0).sqrt();
                    Some(sd60 * ratio.sqrt())
                })
                .collect();
        }
        Ok(Self {
            values,
            errors,
            periods,
        })
    }

    /// The answers for one exploration seed under `options` (its stop model, if any).
    pub fn for_seed(
        oracle: &Oracle,
        options: &CurveOptions,
        seed: u64,
    ) -> Result<Self, OracleError> {
        match &options.stop {
            None => Ok(Self::full(oracle)),
            Some(m) => Self::decided(oracle, m, seed),
        }
    }

    /// The answered value of `criterion` at point `i`.
    pub fn value(&self, criterion: Criterion, i: usize) -> f64 {
        self.values[criterion.index()][i]
    }

    /// Its known standard error (None for a full-protocol answer).
    pub fn error(&self, criterion: Criterion, i: usize) -> Option<f64> {
        self.errors[criterion.index()].get(i).copied().flatten()
    }

    /// Mean analysed periods of the runs `runs`.
    pub fn mean_periods(&self, runs: &[usize]) -> f64 {
        if runs.is_empty() {
            return f64::NAN;
        }
        runs.iter()
            .map(|&i| f64::from(self.periods[i]))
            .sum::<f64>()
            / runs.len() as f64
    }
}

/// Mean ± SD over the seeds of one accuracy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeanSd {
    /// Mean.
    pub mean: f64,
    /// Sample SD (0 for one seed).
    pub sd: f64,
}

fn mean_sd(v: &[f64]) -> MeanSd {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    MeanSd { mean, sd }
}

/// One row of the curve: after a round, the runs used and the accuracy on the points not
/// yet run, per criterion, for the three strategies.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurveRow {
    /// Round (0 = the space-filling design).
    pub round: usize,
    /// Runs used.
    pub runs: usize,
    /// Per criterion name: explore accuracy.
    pub explore: HashMap<String, MeanSd>,
    /// Per criterion: random sampling at the same runs.
    pub random: HashMap<String, MeanSd>,
    /// Per criterion: the regular sub-grid nearest the runs (its own size in `subgrid_runs`).
    pub subgrid: HashMap<String, MeanSd>,
    /// Points of that sub-grid.
    pub subgrid_runs: usize,
    /// Explore's estimated uncertain share of the domain (P(wrong) > 5 %), mean over seeds.
    pub uncertain_share: MeanSd,
    /// With a stop model: the mean analysed periods per run of explore's runs so far (mean ±
    /// SD over the seeds); absent without (every run then has the full protocol's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explore_periods: Option<MeanSd>,
    /// Likewise, random sampling's runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random_periods: Option<MeanSd>,
}

/// The whole curve.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Curve {
    /// Oracle points (the test set is those not yet run).
    pub points: usize,
    /// Criteria explored.
    pub criteria: Vec<Criterion>,
    /// Seeds used.
    pub seeds: Vec<u64>,
    /// Round 0 size, batch, budget.
    pub initial: usize,
    /// Runs per later round.
    pub batch: usize,
    /// Largest number of runs.
    pub budget: usize,
    /// Noise SD priors used per criterion (from the dataset's replicas).
    pub noise_sd: HashMap<String, Option<f64>>,
    /// One row per round.
    pub rows: Vec<CurveRow>,
    /// The stop model the answers mimic (absent: full-protocol answers).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopModel>,
}

/// The accuracy of the surrogate maps on the points where `run` is false.
fn accuracy(oracle: &Oracle, unit: &[Vec<f64>], surrogate: &Surrogate, run: &[bool]) -> f64 {
    let test: Vec<usize> = (0..unit.len()).filter(|&i| !run[i]).collect();
    if test.is_empty() {
        return 1.0;
    }
    let pts: Vec<Vec<f64>> = test.iter().map(|&i| unit[i].clone()).collect();
    let c = surrogate.criterion;
    let posts = surrogate.predict(&pts);
    let right = test
        .iter()
        .zip(&posts)
        .filter(|(i, p)| c.is_cluster(p.mean) == c.is_cluster(c.transform(oracle.value(c, **i))))
        .count();
    right as f64 / test.len() as f64
}

/// Fits one surrogate per criterion to the points in `runs`, answered by `answers`.
#[allow(clippy::too_many_arguments)]
pub fn fit_on(
    oracle: &Oracle,
    answers: &Answers,
    unit: &[Vec<f64>],
    runs: &[usize],
    criteria: &[Criterion],
    restarts: usize,
    seed: u64,
    warm: &[Option<Hyper>],
    uncertainty: acquire::Uncertainty,
) -> Result<Vec<Surrogate>, OracleError> {
    let x: Vec<Vec<f64>> = runs.iter().map(|&i| unit[i].clone()).collect();
    criteria
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let y: Vec<f64> = runs.iter().map(|&i| answers.value(c, i)).collect();
            let options = SurrogateOptions {
                noise_sd: oracle.noise(c),
                restarts,
                seed: splitmix64(seed ^ k as u64),
                uncertainty,
                known_error: runs.iter().map(|&i| answers.error(c, i)).collect(),
            };
            Surrogate::fit(c, &x, &y, &options, warm.get(k).cloned().flatten())
                .map_err(OracleError::from)
        })
        .collect()
}

/// The points nearest (unit-cube distance) to each design point, each used once.
fn snap(unit: &[Vec<f64>], design: &[Vec<f64>], used: &mut [bool]) -> Vec<usize> {
    design
        .iter()
        .filter_map(|d| {
            let best = (0..unit.len()).filter(|&i| !used[i]).min_by(|&a, &b| {
                let da: f64 = unit[a].iter().zip(d).map(|(x, y)| (x - y).powi(2)).sum();
                let db: f64 = unit[b].iter().zip(d).map(|(x, y)| (x - y).powi(2)).sum();
                da.total_cmp(&db)
            })?;
            used[best] = true;
            Some(best)
        })
        .collect()
}

/// The run counts after each round: initial, initial + batch, …, capped at the budget.
pub fn schedule(initial: usize, batch: usize, budget: usize) -> Vec<usize> {
    let mut v = vec![initial.min(budget)];
    while *v.last().unwrap_or(&budget) < budget {
        let next = (v[v.len() - 1] + batch).min(budget);
        v.push(next);
    }
    v
}

/// One seeded exploration against the oracle: the runs in order, and per round the
/// per-criterion accuracy and the uncertain share.
pub fn explore_once(
    oracle: &Oracle,
    options: &CurveOptions,
    seed: u64,
) -> Result<Exploration, OracleError> {
    let unit = oracle.unit_points();
    let answers = Answers::for_seed(oracle, options, seed)?;
    let dim = oracle.domain.dim();
    let mut run = vec![false; unit.len()];
    let design = design::maximin_lhs(options.initial, dim, seed);
    let mut runs = snap(&unit, &design, &mut run);
    let mut out = Vec::new();
    let mut last = Vec::new();
    let mut warm: Vec<Option<Hyper>> = vec![None; options.criteria.len()];
    let mut periods = Vec::new();
    let sched = schedule(options.initial, options.batch, options.budget);
    for (round, &target) in sched.iter().enumerate() {
        if round > 0 {
            // The last round's surrogates were fitted to every run so far.
            let posts: Vec<_> = last.iter().map(|s: &Surrogate| s.predict(&unit)).collect();
            let available: Vec<bool> = run.iter().map(|r| !r).collect();
            let picks = acquire::select_batch_with(
                options.acquisition,
                &last,
                &unit,
                &posts,
                &available,
                target - runs.len(),
            );
            for p in picks {
                run[p] = true;
                runs.push(p);
            }
        }
        let surrogates = fit_on(
            oracle,
            &answers,
            &unit,
            &runs,
            &options.criteria,
            options.restarts,
            splitmix64(seed ^ (round as u64) << 20),
            &warm,
            options.uncertainty,
        )?;
        warm = surrogates
            .iter()
            .map(|s| Some(s.gp.hyper.clone()))
            .collect();
        let acc: Vec<f64> = surrogates
            .iter()
            .map(|s| accuracy(oracle, &unit, s, &run))
            .collect();
        let per: Vec<_> = surrogates.iter().map(|s| s.states(&unit)).collect();
        let share = acquire::uncertain_share(&per, acquire::UNCERTAIN_P);
        out.push((runs.len(), acc, share));
        periods.push(answers.mean_periods(&runs));
        last = surrogates;
    }
    Ok(Exploration {
        rounds: out,
        runs,
        surrogates: last,
        periods,
    })
}

/// What [`explore_once`] did.
#[derive(Clone, Debug)]
pub struct Exploration {
    /// Per round: runs used, accuracy per criterion on the points not yet run, uncertain share.
    pub rounds: Vec<(usize, Vec<f64>, f64)>,
    /// The oracle points run, in order.
    pub runs: Vec<usize>,
    /// The last round's surrogates (fitted to every run).
    pub surrogates: Vec<Surrogate>,
    /// Per round: the mean analysed periods of the runs so far (60 for full-protocol answers).
    pub periods: Vec<f64>,
}

/// The regular sub-grid of the oracle's axes with a point count nearest `target`
/// (ties: the more even spacing). Returns the oracle point indices on it.
pub fn subgrid(oracle: &Oracle, target: usize) -> Vec<usize> {
    let mut values: Vec<Vec<f64>> = (0..3)
        .map(|k| {
            let mut v: Vec<f64> = oracle.points.iter().map(|p| p[k]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        })
        .collect();
    let lens: Vec<usize> = values.iter().map(Vec::len).collect();
    let mut best: Option<(usize, f64, [usize; 3])> = None;
    for a in 1..=lens[0] {
        for b in 1..=lens[1] {
            for c in 1..=lens[2] {
                let count = a * b * c;
                let miss = count.abs_diff(target);
                // Evenness: spread of the per-axis fractions k/len.
                let f = [
                    a as f64 / lens[0] as f64,
                    b as f64 / lens[1] as f64,
                    c as f64 / lens[2] as f64,
                ];
                let spread = f.iter().fold(0.0_f64, |m, x| m.max(*x))
                    - f.iter().fold(1.0_f64, |m, x| m.min(*x));
                if best.is_none_or(|(bm, bs, _)| miss < bm || (miss == bm && spread < bs)) {
                    best = Some((miss, spread, [a, b, c]));
                }
            }
        }
    }
    let Some((_, _, counts)) = best else {
        return Vec::new();
    };
    let chosen: Vec<Vec<f64>> = (0..3)
        .map(|k| {
            let (len, m) = (lens[k], counts[k]);
            (0..m)
                .map(|i| {
                    let j = if m == 1 {
                        len / 2
                    } else {
                        (i as f64 * (len - 1) as f64 / (m - 1) as f64).round() as usize
                    };
                    values[k][j]
                })
                .collect()
        })
        .collect();
    values.clear();
    (0..oracle.points.len())
        .filter(|&i| (0..3).all(|k| chosen[k].contains(&oracle.points[i][k])))
        .collect()
}

/// The learning curve over the seeds: explore, random and sub-grid at each round's run count.
pub fn learning_curve(oracle: &Oracle, options: &CurveOptions) -> Result<Curve, OracleError> {
    if options.batch == 0 {
        return Err(OracleError::BadOption(
            "--batch 0: give at least 1 run per round, e.g. --batch 10".into(),
        ));
    }
    if options.initial < 2 || options.initial > options.budget {
        return Err(OracleError::BadOption(format!(
            "--initial {} with --budget {}: round 0 needs 2 to budget runs; raise the budget or lower --initial",
            options.initial, options.budget
        )));
    }
    if options.budget > oracle.points.len() {
        return Err(OracleError::BadOption(format!(
            "--budget {}: the oracle has only {} points; give at most that",
            options.budget,
            oracle.points.len()
        )));
    }
    if options.seeds.is_empty() {
        return Err(OracleError::BadOption(
            "--seeds 0: give at least 1 seed".into(),
        ));
    }
    let unit = oracle.unit_points();
    let sched = schedule(options.initial, options.batch, options.budget);
    let nc = options.criteria.len();
    // [round][criterion][seed]
    let mut ex = vec![vec![Vec::new(); nc]; sched.len()];
    let mut ra = vec![vec![Vec::new(); nc]; sched.len()];
    let mut share = vec![Vec::new(); sched.len()];
    let mut ex_periods = vec![Vec::new(); sched.len()];
    let mut ra_periods = vec![Vec::new(); sched.len()];
    for &seed in &options.seeds {
        let answers = Answers::for_seed(oracle, options, seed)?;
        let exploration = explore_once(oracle, options, seed)?;
        for (r, (_, acc, s)) in exploration.rounds.iter().enumerate() {
            for k in 0..nc {
                ex[r][k].push(acc[k]);
            }
            share[r].push(*s);
            ex_periods[r].push(exploration.periods[r]);
        }
        // Random sampling: prefixes of one seeded random order.
        let mut order: Vec<usize> = (0..unit.len()).collect();
        let mut state = splitmix64(seed ^ 0x5EED_0F4A_4D0E);
        for i in (1..order.len()).rev() {
            state = splitmix64(state);
            order.swap(i, (state % (i as u64 + 1)) as usize);
        }
        for (r, &b) in sched.iter().enumerate() {
            let runs = &order[..b];
            let mut run = vec![false; unit.len()];
            runs.iter().for_each(|&i| run[i] = true);
            let sur = fit_on(
                oracle,
                &answers,
                &unit,
                runs,
                &options.criteria,
                options.restarts,
                seed,
                &[],
                options.uncertainty,
            )?;
            for k in 0..nc {
                ra[r][k].push(accuracy(oracle, &unit, &sur[k], &run));
            }
            ra_periods[r].push(answers.mean_periods(runs));
        }
    }
    // The sub-grid is one design: answered as the first seed's runs.
    let grid_answers = Answers::for_seed(oracle, options, options.seeds[0])?;
    let mut rows = Vec::new();
    for (r, &b) in sched.iter().enumerate() {
        let grid = subgrid(oracle, b);
        let mut run = vec![false; unit.len()];
        grid.iter().for_each(|&i| run[i] = true);
        // A dataset that is no grid (a Latin hypercube: every run at its own N, A and θ) has
        // no regular sub-grid of more than a point: that baseline is then undefined (NaN).
        let sur = if grid.len() >= 2 {
            Some(fit_on(
                oracle,
                &grid_answers,
                &unit,
                &grid,
                &options.criteria,
                options.restarts,
                0,
                &[],
                options.uncertainty,
            )?)
        } else {
            None
        };
        let name = |k: usize| options.criteria[k].name().to_string();
        rows.push(CurveRow {
            round: r,
            runs: b,
            explore: (0..nc).map(|k| (name(k), mean_sd(&ex[r][k]))).collect(),
            random: (0..nc).map(|k| (name(k), mean_sd(&ra[r][k]))).collect(),
            subgrid: (0..nc)
                .map(|k| {
                    let value = sur
                        .as_ref()
                        .map_or(f64::NAN, |sur| accuracy(oracle, &unit, &sur[k], &run));
                    (name(k), mean_sd(&[value]))
                })
                .collect(),
            subgrid_runs: grid.len(),
            uncertain_share: mean_sd(&share[r]),
            explore_periods: options.stop.as_ref().map(|_| mean_sd(&ex_periods[r])),
            random_periods: options.stop.as_ref().map(|_| mean_sd(&ra_periods[r])),
        });
    }
    Ok(Curve {
        points: unit.len(),
        criteria: options.criteria.clone(),
        seeds: options.seeds.clone(),
        initial: options.initial,
        batch: options.batch,
        budget: options.budget,
        noise_sd: options
            .criteria
            .iter()
            .map(|&c| (c.name().to_string(), oracle.noise(c)))
            .collect(),
        rows,
        stop: options.stop.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_ends_at_the_budget() {
        assert_eq!(schedule(20, 10, 45), vec![20, 30, 40, 45]);
        assert_eq!(schedule(20, 10, 20), vec![20]);
    }
}
