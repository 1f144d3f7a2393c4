//! One round of a live exploration: fit the surrogates to the finished runs, score a
//! dense candidate set of the box and pick the next batch. Deterministic: the same runs,
//! options and seed give the same proposal (what makes a resumed exploration repeat the
//! rounds of an uninterrupted one).

use serde::{Deserialize, Serialize};

use crate::acquire::{self, Criterion, Surrogate, SurrogateOptions, UNCERTAIN_P};
use crate::design;
use crate::domain::Domain;
use crate::gp::{GpError, Hyper};
use crate::splitmix64;

/// A finished run as the explorer sees it: its point (box units) and the raw criterion
/// values it gave (δmin, φcaged, and their frame-wise estimators where the run has them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// (N, A, θ/π) in the domain's axis order.
    pub point: Vec<f64>,
    /// δmin.
    pub delta_min: f64,
    /// φcaged.
    pub phi_caged: f64,
    /// Frame-wise δmin (absent from runs without it, and from the rounds of earlier versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_min_frame: Option<f64>,
    /// Frame-wise φcaged (absent as `delta_min_frame`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_caged_frame: Option<f64>,
    /// The other criteria of the table the run measured, by column (the dynamic ones:
    /// `immobile_layers`, `transport_ratio`); absent from runs without them.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub other: std::collections::BTreeMap<String, f64>,
    /// The run's own standard error of δmin, where it knows one (a `stop = "decided"` run's
    /// `stop_decision.delta_min_error`); absent from full-protocol runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_min_error: Option<f64>,
    /// Its standard error of φcaged (`stop_decision.phi_caged_error`), likewise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_caged_error: Option<f64>,
}

impl Observation {
    /// The raw value of `criterion` (NaN where the run did not measure it).
    pub fn value(&self, criterion: Criterion) -> f64 {
        match criterion.definition().column {
            "delta_min" => self.delta_min,
            "phi_caged" => self.phi_caged,
            "delta_min_frame" => self.delta_min_frame.unwrap_or(f64::NAN),
            "phi_caged_frame" => self.phi_caged_frame.unwrap_or(f64::NAN),
            column => self.other.get(column).copied().unwrap_or(f64::NAN),
        }
    }

    /// The run's own standard error of `criterion`'s raw value, where it knows one (δmin and
    /// φcaged of a decided run; the stopping rule estimates no other).
    pub fn error(&self, criterion: Criterion) -> Option<f64> {
        match criterion.definition().column {
            "delta_min" => self.delta_min_error,
            "phi_caged" => self.phi_caged_error,
            _ => None,
        }
    }
}

/// How to propose.
#[derive(Clone, Debug)]
pub struct ProposeOptions {
    /// The criteria mapped.
    pub criteria: Vec<Criterion>,
    /// Runs to propose.
    pub batch: usize,
    /// Candidates scored (a Latin hypercube of the box).
    pub candidates: usize,
    /// Seed of the candidates and of the fit's restarts.
    pub seed: u64,
    /// Seed-to-seed noise SD of each criterion's raw value (prior centre), in the order of
    /// `criteria`.
    pub noise_sd: Vec<Option<f64>>,
    /// Random restarts of each fit.
    pub restarts: usize,
    /// P(wrong) above which a point is uncertain. Default: 0.05.
    pub uncertain_p: f64,
    /// Which uncertainty decides P(wrong).
    pub uncertainty: acquire::Uncertainty,
}

/// Fit summary of one criterion's surrogate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitSummary {
    /// The criterion.
    pub criterion: Criterion,
    /// Hyper-parameters.
    pub hyper: Hyper,
    /// Length-scales in box units per free axis.
    pub length_scales: Vec<f64>,
    /// Noise SD (transformed units).
    pub noise_sd: f64,
    /// Share of the candidates whose state under this criterion is uncertain.
    pub uncertain_share: f64,
}

/// A proposed round.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Proposal {
    /// The points to run (box units, N rounded), in pick order.
    pub points: Vec<Vec<f64>>,
    /// Their P(wrong) (largest over the criteria) when picked, before the batch penalty.
    pub p_wrong: Vec<f64>,
    /// Share of the candidates uncertain under any criterion, before this round.
    pub uncertain_share: f64,
    /// Per criterion.
    pub fits: Vec<FitSummary>,
}

/// The candidate set in the unit cube, snapped to the box's integer axes.
pub fn candidate_set(domain: &Domain, count: usize, seed: u64) -> Vec<Vec<f64>> {
    design::candidates(count, domain.dim(), seed)
        .iter()
        .map(|u| domain.to_unit(&domain.from_unit(u)))
        .collect()
}

/// Fits one surrogate per criterion to the observations.
pub fn fit(
    domain: &Domain,
    runs: &[Observation],
    options: &ProposeOptions,
    warm: &[Option<Hyper>],
) -> Result<Vec<Surrogate>, GpError> {
    let x: Vec<Vec<f64>> = runs.iter().map(|o| domain.to_unit(&o.point)).collect();
    options
        .criteria
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let y: Vec<f64> = runs.iter().map(|o| o.value(c)).collect();
            let so = SurrogateOptions {
                noise_sd: options.noise_sd.get(k).copied().flatten(),
                restarts: options.restarts,
                seed: splitmix64(options.seed ^ k as u64),
                uncertainty: options.uncertainty,
                known_error: runs.iter().map(|o| o.error(c)).collect(),
            };
            Surrogate::fit(c, &x, &y, &so, warm.get(k).cloned().flatten())
        })
        .collect()
}

/// Fits, scores the candidates and picks the next batch.
pub fn propose(
    domain: &Domain,
    runs: &[Observation],
    options: &ProposeOptions,
    warm: &[Option<Hyper>],
) -> Result<Proposal, GpError> {
    let surrogates = fit(domain, runs, options, warm)?;
    let cands = candidate_set(domain, options.candidates, options.seed);
    let posts: Vec<_> = surrogates.iter().map(|s| s.predict(&cands)).collect();
    let per: Vec<_> = surrogates
        .iter()
        .zip(&posts)
        .map(|(s, ps)| {
            let d: Vec<_> = ps.iter().map(|p| s.decision_posterior(*p)).collect();
            acquire::states(s.criterion, &d)
        })
        .collect();
    let available = vec![true; cands.len()];
    let picks = acquire::select_batch(&surrogates, &cands, &posts, &available, options.batch);
    let free = domain.free();
    let fits = surrogates
        .iter()
        .zip(&per)
        .map(|(s, p)| FitSummary {
            criterion: s.criterion,
            hyper: s.gp.hyper.clone(),
            length_scales: s
                .gp
                .length_scales()
                .iter()
                .zip(&free)
                .map(|(l, &k)| l * (domain.axes[k].hi - domain.axes[k].lo))
                .collect(),
            noise_sd: s.gp.noise_sd(),
            uncertain_share: acquire::uncertain_share(std::slice::from_ref(p), options.uncertain_p),
        })
        .collect();
    Ok(Proposal {
        points: picks.iter().map(|&j| domain.from_unit(&cands[j])).collect(),
        p_wrong: picks
            .iter()
            .map(|&j| per.iter().map(|s| s[j].1).fold(0.0, f64::max))
            .collect(),
        uncertain_share: acquire::uncertain_share(&per, options.uncertain_p),
        fits,
    })
}

/// The default P(wrong) level of the uncertain band.
pub const DEFAULT_UNCERTAIN_P: f64 = UNCERTAIN_P;
