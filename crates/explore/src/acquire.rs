//! The criteria as level sets, the surrogate of each, and the straddle acquisition.
//!
//! A state is the side of a threshold the criterion's value lies on (SPEC §2):
//! KS: cluster when δmin < 0; caging: cluster when φcaged > 0.05. With a GP posterior
//! N(μ, σ²) of the (transformed) value at a point, the probability that the predicted
//! state is wrong is `P(wrong) = Φ(−|μ − t| / σ)` (the level-set view of Bryan et al.,
//! NIPS 2005, "straddle"; Gotovos et al., IJCAI 2013, LSE). A round runs the candidates
//! where it is largest, a batch at a time: after each pick every other candidate's score
//! is multiplied by `1 − ρ(x, x_pick)`, ρ the fitted kernel's correlation, so that one
//! batch holds no near-copies (a point correlated with a chosen one would teach little
//! more; the scale of "near" is the length-scale the data chose).

use serde::{Deserialize, Serialize};

use crate::gp::{FitOptions, Gp, GpError, Hyper, Posterior};

/// The caging threshold φc of SPEC §2 (cluster when φcaged > φc).
pub const CAGING_THRESHOLD: f64 = 0.05;
/// P(wrong) above which a point counts as uncertain (the band of the map). Default 5 %.
pub const UNCERTAIN_P: f64 = 0.05;

/// Which criterion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// Kolmogorov–Smirnov δmin: cluster when δmin < 0.
    Ks,
    /// Voronoi caging φcaged: cluster when φcaged > 0.05.
    Caging,
}

impl Criterion {
    /// Its name as the CLI and the spec write it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ks => "ks",
            Self::Caging => "caging",
        }
    }

    /// Parses `ks` or `caging`.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "ks" => Some(Self::Ks),
            "caging" => Some(Self::Caging),
            _ => None,
        }
    }

    /// The value the surrogate models: the criterion's value itself. A warped caging
    /// target, log(φcaged + ε) for ε = 0.003, 0.01, 0.03 and 0.1, mapped worse than the
    /// raw φcaged at 100 runs on the shipped dataset (selection seeds 100–103,
    /// docs/explore.md), so none is applied; this is the one place to add one.
    pub fn transform(self, value: f64) -> f64 {
        value
    }

    /// The threshold in transformed units.
    pub fn threshold(self) -> f64 {
        self.transform(match self {
            Self::Ks => 0.0,
            Self::Caging => CAGING_THRESHOLD,
        })
    }

    /// Whether a transformed value is a cluster.
    pub fn is_cluster(self, transformed: f64) -> bool {
        match self {
            Self::Ks => transformed < self.threshold(),
            Self::Caging => transformed > self.threshold(),
        }
    }
}

/// Standard normal CDF Φ(x), from erfc (Numerical Recipes 2nd ed. §6.2, Chebyshev fit,
/// fractional error < 1.2e-7).
pub fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// P(wrong) = Φ(−|μ − t| / σ) of one posterior; 0 where σ = 0 and μ ≠ t.
pub fn p_wrong(post: Posterior, threshold: f64) -> f64 {
    let gap = (post.mean - threshold).abs();
    if post.sd > 0.0 {
        normal_cdf(-gap / post.sd)
    } else if gap > 0.0 {
        0.0
    } else {
        0.5
    }
}

/// Which uncertainty decides P(wrong).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Uncertainty {
    /// The state of the latent mean value alone: σ = σf(x). Default: on the shipped
    /// dataset it maps better than `run` at every budget (docs/explore.md).
    #[default]
    Latent,
    /// The state of a new run at the point: the latent SD and the fitted seed-to-seed
    /// noise together, σ² = σf(x)² + σn².
    Run,
}

impl Uncertainty {
    /// Parses `run` or `latent`.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "run" => Some(Self::Run),
            "latent" => Some(Self::Latent),
            _ => None,
        }
    }
}

/// One criterion's fitted surrogate.
#[derive(Clone, Debug)]
pub struct Surrogate {
    /// The criterion.
    pub criterion: Criterion,
    /// The GP of its transformed value.
    pub gp: Gp,
    /// Which uncertainty its P(wrong) uses.
    pub uncertainty: Uncertainty,
}

/// How a surrogate is fitted.
#[derive(Clone, Debug)]
pub struct SurrogateOptions {
    /// Noise SD of the raw criterion value (seed to seed), the centre of the noise prior.
    pub noise_sd: Option<f64>,
    /// Random restarts of the hyper-parameter fit.
    pub restarts: usize,
    /// Seed of the restarts.
    pub seed: u64,
    /// Which uncertainty decides P(wrong).
    pub uncertainty: Uncertainty,
}

impl Surrogate {
    /// Fits the surrogate of `criterion` to raw values at unit-cube points.
    pub fn fit(
        criterion: Criterion,
        x: &[Vec<f64>],
        raw: &[f64],
        options: &SurrogateOptions,
        warm: Option<Hyper>,
    ) -> Result<Self, GpError> {
        let y: Vec<f64> = raw.iter().map(|&v| criterion.transform(v)).collect();
        let fit = FitOptions {
            noise_sd: options.noise_sd,
            restarts: options.restarts,
            seed: options.seed,
            warm,
            ..FitOptions::default()
        };
        Ok(Self {
            criterion,
            gp: Gp::fit(x, &y, &fit)?,
            uncertainty: options.uncertainty,
        })
    }

    /// Posterior of the latent value (transformed units) at each point.
    pub fn predict(&self, points: &[Vec<f64>]) -> Vec<Posterior> {
        self.gp.predict(points)
    }

    /// The posterior whose SD decides P(wrong): the latent one, or with the noise added.
    pub fn decision_posterior(&self, post: Posterior) -> Posterior {
        match self.uncertainty {
            Uncertainty::Latent => post,
            Uncertainty::Run => Posterior {
                mean: post.mean,
                sd: post.sd.hypot(self.gp.noise_sd()),
            },
        }
    }

    /// Predicted state (true = cluster) and P(wrong) at each point.
    pub fn states(&self, points: &[Vec<f64>]) -> Vec<(bool, f64)> {
        let posts: Vec<Posterior> = self
            .predict(points)
            .into_iter()
            .map(|p| self.decision_posterior(p))
            .collect();
        states(self.criterion, &posts)
    }
}

/// The predicted state (true = cluster) and P(wrong) of each posterior.
pub fn states(criterion: Criterion, posts: &[Posterior]) -> Vec<(bool, f64)> {
    let t = criterion.threshold();
    posts
        .iter()
        .map(|p| (criterion.is_cluster(p.mean), p_wrong(*p, t)))
        .collect()
}

/// Share of the points where any criterion's P(wrong) exceeds `level`.
pub fn uncertain_share(per_criterion: &[Vec<(bool, f64)>], level: f64) -> f64 {
    let m = per_criterion.first().map_or(0, Vec::len);
    if m == 0 {
        return 0.0;
    }
    let count = (0..m)
        .filter(|&j| per_criterion.iter().any(|s| s[j].1 > level))
        .count();
    count as f64 / m as f64
}

/// Picks `batch` candidates greedily by straddle score, with the correlation penalty
/// of the module doc. `available[j] == false` excludes candidate j (already run, in the
/// retrospective mode). Returns candidate indices in pick order.
pub fn select_batch(
    surrogates: &[Surrogate],
    candidates: &[Vec<f64>],
    per_criterion: &[Vec<(bool, f64)>],
    available: &[bool],
    batch: usize,
) -> Vec<usize> {
    let m = candidates.len();
    // score[k][j]: criterion k's penalised P(wrong) at candidate j.
    let mut score: Vec<Vec<f64>> = per_criterion
        .iter()
        .map(|s| s.iter().map(|&(_, p)| p).collect())
        .collect();
    let mut taken = vec![false; m];
    let mut picks = Vec::with_capacity(batch);
    for _ in 0..batch {
        let mut best: Option<(usize, f64)> = None;
        for j in 0..m {
            if !available[j] || taken[j] {
                continue;
            }
            let s = score.iter().map(|s| s[j]).fold(0.0, f64::max);
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((j, s));
            }
        }
        let Some((pick, _)) = best else { break };
        taken[pick] = true;
        picks.push(pick);
        for (k, sur) in surrogates.iter().enumerate() {
            for j in 0..m {
                if available[j] && !taken[j] && score[k][j] > 0.0 {
                    score[k][j] *= 1.0 - sur.gp.correlation(&candidates[j], &candidates[pick]);
                }
            }
        }
    }
    picks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_matches_tabulated_values() {
        // Abramowitz & Stegun table 26.1: Φ(1) = 0.8413447461, Φ(1.96) = 0.9750021048.
        assert!((normal_cdf(1.0) - 0.841_344_746_1).abs() < 2e-7);
        assert!((normal_cdf(-1.96) - (1.0 - 0.975_002_104_8)).abs() < 2e-7);
        assert!((normal_cdf(0.0) - 0.5).abs() < 2e-7);
    }

    #[test]
    fn states_follow_the_spec_thresholds() {
        assert!(Criterion::Ks.is_cluster(Criterion::Ks.transform(-0.01)));
        assert!(!Criterion::Ks.is_cluster(Criterion::Ks.transform(0.01)));
        assert!(Criterion::Caging.is_cluster(Criterion::Caging.transform(0.06)));
        assert!(!Criterion::Caging.is_cluster(Criterion::Caging.transform(0.04)));
        assert!(!Criterion::Caging.is_cluster(Criterion::Caging.transform(0.0)));
    }
}
