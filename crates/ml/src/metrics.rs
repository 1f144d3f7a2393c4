//! Metrics: RMSE, MAE, R² for regression; accuracy, precision, recall, F1, the confusion matrix
//! (cluster = positive) and the ROC curve with its AUC for classification. Same definitions as
//! scikit-learn (`r2_score`, `precision_score(zero_division=0)`, `roc_auc_score`).

use serde::{Deserialize, Serialize};

/// Regression metrics of predictions against truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegressionMetrics {
    /// Root mean squared error (target unit).
    pub rmse: f64,
    /// Mean absolute error (target unit).
    pub mae: f64,
    /// Coefficient of determination 1 − SS_res/SS_tot; NaN with fewer than 2 rows, and
    /// 0 / −∞ conventions of scikit-learn when SS_tot = 0 (1 if perfect, else 0).
    pub r2: f64,
}

impl RegressionMetrics {
    /// Computes the metrics; NaN for empty input.
    pub fn compute(truth: &[f64], pred: &[f64]) -> RegressionMetrics {
        let n = truth.len();
        if n == 0 {
            return RegressionMetrics {
                rmse: f64::NAN,
                mae: f64::NAN,
                r2: f64::NAN,
            };
        }
        let nf = n as f64;
        let ss_res: f64 = truth.iter().zip(pred).map(|(t, p)| (t - p).powi(2)).sum();
        let mae = truth
            .iter()
            .zip(pred)
            .map(|(t, p)| (t - p).abs())
            .sum::<f64>()
            / nf;
        let mean = truth.iter().sum::<f64>() / nf;
        let ss_tot: f64 = truth.iter().map(|t| (t - mean).powi(2)).sum();
        let r2 = if n < 2 {
            f64::NAN
        } else if ss_tot == 0.0 {
            if ss_res == 0.0 { 1.0 } else { 0.0 }
        } else {
            1.0 - ss_res / ss_tot
        };
        RegressionMetrics {
            rmse: (ss_res / nf).sqrt(),
            mae,
            r2,
        }
    }
}

/// Confusion matrix with cluster (label `true`) as the positive class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Confusion {
    /// Clusters predicted as clusters.
    pub tp: usize,
    /// Gases predicted as clusters.
    pub fp: usize,
    /// Gases predicted as gases.
    pub tn: usize,
    /// Clusters predicted as gases.
    pub fn_: usize,
}

impl Confusion {
    /// Counts the four cells.
    pub fn compute(truth: &[bool], pred: &[bool]) -> Confusion {
        let mut c = Confusion::default();
        for (&t, &p) in truth.iter().zip(pred) {
            match (t, p) {
                (true, true) => c.tp += 1,
                (false, true) => c.fp += 1,
                (false, false) => c.tn += 1,
                (true, false) => c.fn_ += 1,
            }
        }
        c
    }
}

/// One point of a ROC curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RocPoint {
    /// False-positive rate FP/(FP+TN).
    pub fpr: f64,
    /// True-positive rate TP/(TP+FN).
    pub tpr: f64,
    /// Score threshold: predict cluster when score ≥ threshold (+∞ for the first point).
    pub threshold: f64,
}

/// Classification metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassificationMetrics {
    /// (TP + TN) / n.
    pub accuracy: f64,
    /// TP / (TP + FP), 0 when nothing is predicted positive.
    pub precision: f64,
    /// TP / (TP + FN), 0 when there is no positive.
    pub recall: f64,
    /// 2 P R / (P + R), 0 when P + R = 0.
    pub f1: f64,
    /// Area under the ROC curve (trapezoids, ties handled as one threshold); NaN with one class.
    pub auc: f64,
    /// The confusion matrix.
    pub confusion: Confusion,
    /// The ROC curve, from (0, 0) to (1, 1); empty with one class.
    pub roc: Vec<RocPoint>,
}

fn ratio(num: usize, den: usize) -> f64 {
    if den == 0 {
        0.0
    } else {
        num as f64 / den as f64
    }
}

impl ClassificationMetrics {
    /// Computes the metrics from the true labels, the predicted labels and a score that ranks
    /// "cluster" higher (a probability or a decision value).
    pub fn compute(truth: &[bool], pred: &[bool], score: &[f64]) -> ClassificationMetrics {
        let c = Confusion::compute(truth, pred);
        let precision = ratio(c.tp, c.tp + c.fp);
        let recall = ratio(c.tp, c.tp + c.fn_);
        let f1 = if precision + recall > 0.0 {
            2.0 * precision * recall / (precision + recall)
        } else {
            0.0
        };
        let roc = roc_curve(truth, score);
        ClassificationMetrics {
            accuracy: ratio(c.tp + c.tn, truth.len()),
            precision,
            recall,
            f1,
            auc: auc(&roc),
            confusion: c,
            roc,
        }
    }
}

/// The ROC curve of `score` against `truth`: one point per distinct score (descending), starting
/// at (0, 0). Empty when either class is absent.
pub fn roc_curve(truth: &[bool], score: &[f64]) -> Vec<RocPoint> {
    let pos = truth.iter().filter(|&&t| t).count();
    let neg = truth.len() - pos;
    if pos == 0 || neg == 0 {
        return Vec::new();
    }
    let mut order: Vec<usize> = (0..truth.len()).collect();
    order.sort_by(|&a, &b| score[b].total_cmp(&score[a]));
    let mut pts = vec![RocPoint {
        fpr: 0.0,
        tpr: 0.0,
        threshold: f64::INFINITY,
    }];
    let (mut tp, mut fp) = (0usize, 0usize);
    let mut i = 0;
    while i < order.len() {
        let s = score[order[i]];
        while i < order.len() && score[order[i]] == s {
            if truth[order[i]] {
                tp += 1;
            } else {
                fp += 1;
            }
            i += 1;
        }
        pts.push(RocPoint {
            fpr: fp as f64 / neg as f64,
            tpr: tp as f64 / pos as f64,
            threshold: s,
        });
    }
    pts
}

/// Area under a ROC curve by the trapezoidal rule; NaN for an empty curve.
pub fn auc(roc: &[RocPoint]) -> f64 {
    if roc.is_empty() {
        return f64::NAN;
    }
    roc.windows(2)
        .map(|w| (w[1].fpr - w[0].fpr) * (w[1].tpr + w[0].tpr) / 2.0)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auc_of_perfect_ranking_is_one_and_of_reversed_ranking_is_zero() {
        let truth = [false, false, true, true];
        let score = [0.1, 0.2, 0.8, 0.9];
        assert_eq!(auc(&roc_curve(&truth, &score)), 1.0);
        let reversed: Vec<f64> = score.iter().map(|s| -s).collect();
        assert_eq!(auc(&roc_curve(&truth, &reversed)), 0.0);
    }

    #[test]
    fn auc_of_constant_score_is_one_half() {
        let truth = [false, true, false, true, true];
        assert_eq!(auc(&roc_curve(&truth, &[0.3; 5])), 0.5);
    }

    #[test]
    fn auc_matches_hand_count_of_ordered_pairs() {
        // Pairs (pos, neg) ranked correctly: scores pos {0.9, 0.4}, neg {0.5, 0.1}:
        // (0.9>0.5), (0.9>0.1), (0.4<0.5), (0.4>0.1) -> 3 of 4.
        let truth = [true, true, false, false];
        let score = [0.9, 0.4, 0.5, 0.1];
        assert!((auc(&roc_curve(&truth, &score)) - 0.75).abs() < 1e-15);
    }

    #[test]
    fn r2_of_the_mean_predictor_is_zero_and_of_a_perfect_one_is_one() {
        let y = [1.0, 2.0, 4.0, 7.0];
        let mean = [3.5; 4];
        assert_eq!(RegressionMetrics::compute(&y, &mean).r2, 0.0);
        assert_eq!(RegressionMetrics::compute(&y, &y).r2, 1.0);
    }

    #[test]
    fn rmse_and_mae_match_hand_values() {
        let m = RegressionMetrics::compute(&[0.0, 0.0], &[3.0, -4.0]);
        assert!((m.rmse - (12.5f64).sqrt()).abs() < 1e-15);
        assert_eq!(m.mae, 3.5);
    }

    #[test]
    fn confusion_treats_cluster_as_positive() {
        let truth = [true, true, false, false, true];
        let pred = [true, false, true, false, true];
        let m = ClassificationMetrics::compute(&truth, &pred, &[1.0, 0.0, 1.0, 0.0, 1.0]);
        assert_eq!(
            m.confusion,
            Confusion {
                tp: 2,
                fp: 1,
                tn: 1,
                fn_: 1
            }
        );
        assert_eq!(m.accuracy, 0.6);
        assert!((m.precision - 2.0 / 3.0).abs() < 1e-15);
        assert!((m.recall - 2.0 / 3.0).abs() < 1e-15);
        assert!((m.f1 - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn precision_is_zero_when_nothing_is_predicted_positive() {
        let m = ClassificationMetrics::compute(&[true, false], &[false, false], &[0.0, 0.0]);
        assert_eq!((m.precision, m.recall, m.f1), (0.0, 0.0, 0.0));
    }
}
