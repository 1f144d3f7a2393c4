//! Hand-written multilayer perceptrons (ReLU hidden layers, one output unit) trained by Adam.
//!
//! Written by hand rather than with a tensor framework: the nets have about 1.1k and 2.4k
//! parameters, where a framework's dispatch costs more than the arithmetic and its build adds
//! minutes. Initialisation follows scikit-learn (Glorot uniform, bound
//! √(6/(fan_in + fan_out)), √(2/…) for a logistic output, biases drawn from the same range),
//! seeded. Adam as in Kingma & Ba (2015) with β1 = 0.9, β2 = 0.999, ε = 1e-8. No L2 penalty.
//! Training keeps the parameters of the epoch with the lowest validation loss (the last epoch
//! when there is no validation set).

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// Adam's first-moment decay β1.
pub const ADAM_BETA1: f64 = 0.9;
/// Adam's second-moment decay β2.
pub const ADAM_BETA2: f64 = 0.999;
/// Adam's ε.
pub const ADAM_EPS: f64 = 1e-8;

/// The training loss on the single output `o`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Loss {
    /// ½ (o − t)², a linear output (regression).
    Mse,
    /// Binary cross-entropy on the logit o: max(o, 0) − o t + ln(1 + e^−|o|) (classification).
    BceLogits,
}

impl Loss {
    /// Loss and dLoss/do of one sample.
    pub fn eval(self, o: f64, t: f64) -> (f64, f64) {
        match self {
            Loss::Mse => (0.5 * (o - t).powi(2), o - t),
            Loss::BceLogits => {
                let l = o.max(0.0) - o * t + (-o.abs()).exp().ln_1p();
                (l, sigmoid(o) - t)
            }
        }
    }
}

/// Dot product with four independent accumulators (lets the compiler use SIMD lanes; the
/// summation order is fixed, so results stay deterministic).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The logistic function.
pub fn sigmoid(o: f64) -> f64 {
    if o >= 0.0 {
        1.0 / (1.0 + (-o).exp())
    } else {
        let e = o.exp();
        e / (1.0 + e)
    }
}

/// A fully connected net 3 → hidden… → 1, parameters stored flat layer by layer (W row-major
/// out × in, then b).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Layer widths, input (3) to output (1).
    pub sizes: Vec<usize>,
    /// All weights and biases.
    pub params: Vec<f64>,
}

/// How to train a net.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Hidden layer widths, e.g. [16, 32, 16].
    pub hidden: Vec<usize>,
    /// The loss.
    pub loss: Loss,
    /// Adam learning rate.
    pub lr: f64,
    /// Minibatch size (capped at the training-set size).
    pub batch: usize,
    /// Number of epochs.
    pub epochs: usize,
    /// Seed of the initialisation and of the per-epoch shuffles.
    pub seed: u64,
}

/// What training did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainLog {
    /// The epoch whose parameters were kept (1-based).
    pub best_epoch: usize,
    /// Epochs run.
    pub epochs: usize,
    /// Validation loss at the kept epoch (NaN without a validation set).
    pub best_val_loss: f64,
    /// Training loss (mean over the epoch's minibatches) at the kept epoch.
    pub train_loss: f64,
}

struct Scratch {
    acts: Vec<Vec<f64>>,
    deltas: Vec<Vec<f64>>,
}

impl Mlp {
    /// A seeded, scikit-learn-style initialised net.
    pub fn init(hidden: &[usize], loss: Loss, seed: u64) -> Mlp {
        let mut sizes = vec![3];
        sizes.extend_from_slice(hidden);
        sizes.push(1);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut params = Vec::new();
        let n_layers = sizes.len() - 1;
        for l in 0..n_layers {
            let (fan_in, fan_out) = (sizes[l], sizes[l + 1]);
            let factor = if l + 1 == n_layers && loss == Loss::BceLogits {
                2.0
            } else {
                6.0
            };
            let bound = (factor / (fan_in + fan_out) as f64).sqrt();
            for _ in 0..(fan_in * fan_out + fan_out) {
                params.push(bound * (2.0 * rng.random::<f64>() - 1.0));
            }
        }
        Mlp { sizes, params }
    }

    fn scratch(&self) -> Scratch {
        Scratch {
            acts: self.sizes.iter().map(|&s| vec![0.0; s]).collect(),
            deltas: self.sizes.iter().map(|&s| vec![0.0; s]).collect(),
        }
    }

    fn forward_into(&self, z: &[f64; 3], s: &mut Scratch) -> f64 {
        s.acts[0].copy_from_slice(z);
        let mut off = 0;
        let n_layers = self.sizes.len() - 1;
        for l in 0..n_layers {
            let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
            let (w, rest) = self.params[off..].split_at(ni * no);
            let b = &rest[..no];
            let (prev, next) = s.acts.split_at_mut(l + 1);
            let a_in = &prev[l];
            let a_out = &mut next[0];
            let last = l + 1 == n_layers;
            for ((out, row), bj) in a_out.iter_mut().zip(w.chunks_exact(ni)).zip(b) {
                let h = bj + dot(row, a_in);
                *out = if last { h } else { h.max(0.0) };
            }
            off += ni * no + no;
        }
        s.acts[n_layers][0]
    }

    /// The output (linear value or logit) for one standardised input.
    pub fn forward(&self, z: &[f64; 3]) -> f64 {
        let mut s = self.scratch();
        self.forward_into(z, &mut s)
    }

    /// Mean loss over a batch and its gradient (accumulated into `grad`, which is zeroed first).
    pub fn loss_grad(&self, z: &[[f64; 3]], t: &[f64], loss: Loss, grad: &mut [f64]) -> f64 {
        let mut s = self.scratch();
        self.loss_grad_with(z, t, loss, grad, &mut s)
    }

    fn loss_grad_with(
        &self,
        z: &[[f64; 3]],
        t: &[f64],
        loss: Loss,
        grad: &mut [f64],
        s: &mut Scratch,
    ) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let n_layers = self.sizes.len() - 1;
        let inv_n = 1.0 / z.len() as f64;
        // Offsets of each layer's W block.
        let mut offs = Vec::with_capacity(n_layers);
        let mut off = 0;
        for l in 0..n_layers {
            offs.push(off);
            off += self.sizes[l] * self.sizes[l + 1] + self.sizes[l + 1];
        }
        let mut total = 0.0;
        for (zi, &ti) in z.iter().zip(t) {
            let o = self.forward_into(zi, s);
            let (l_val, d_o) = loss.eval(o, ti);
            total += l_val;
            s.deltas[n_layers][0] = d_o * inv_n;
            for l in (0..n_layers).rev() {
                let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
                let off = offs[l];
                let (lo, hi) = s.deltas.split_at_mut(l + 1);
                let delta_out = &hi[0];
                let a_in = &s.acts[l];
                let (gw, gb) = grad[off..off + ni * no + no].split_at_mut(ni * no);
                for ((d, g), row) in delta_out
                    .iter()
                    .zip(gb.iter_mut())
                    .zip(gw.chunks_exact_mut(ni))
                {
                    if *d == 0.0 {
                        continue;
                    }
                    *g += d;
                    for (gw_i, a) in row.iter_mut().zip(a_in.iter()) {
                        *gw_i += d * a;
                    }
                }
                if l > 0 {
                    let w = &self.params[off..off + ni * no];
                    let delta_in = &mut lo[l];
                    delta_in.iter_mut().for_each(|v| *v = 0.0);
                    for (d, row) in delta_out.iter().zip(w.chunks_exact(ni)) {
                        if *d == 0.0 {
                            continue;
                        }
                        for (di, wi) in delta_in.iter_mut().zip(row) {
                            *di += wi * d;
                        }
                    }
                    for (di, a) in delta_in.iter_mut().zip(a_in.iter()) {
                        if *a <= 0.0 {
                            *di = 0.0;
                        }
                    }
                }
            }
        }
        total * inv_n
    }

    /// Mean loss over a set.
    pub fn mean_loss(&self, z: &[[f64; 3]], t: &[f64], loss: Loss) -> f64 {
        let mut s = self.scratch();
        let sum: f64 = z
            .iter()
            .zip(t)
            .map(|(zi, &ti)| loss.eval(self.forward_into(zi, &mut s), ti).0)
            .sum();
        sum / z.len().max(1) as f64
    }

    /// Trains a fresh net with Adam on minibatches (reshuffled every epoch) and keeps the epoch
    /// with the lowest validation loss.
    pub fn train(
        cfg: &TrainConfig,
        z: &[[f64; 3]],
        t: &[f64],
        z_val: &[[f64; 3]],
        t_val: &[f64],
    ) -> (Mlp, TrainLog) {
        let mut net = Mlp::init(&cfg.hidden, cfg.loss, cfg.seed);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(cfg.seed.wrapping_add(1));
        let np = net.params.len();
        let (mut m, mut v, mut grad) = (vec![0.0; np], vec![0.0; np], vec![0.0; np]);
        let mut order: Vec<usize> = (0..z.len()).collect();
        let batch = cfg.batch.clamp(1, z.len().max(1));
        let mut bz: Vec<[f64; 3]> = Vec::with_capacity(batch);
        let mut bt: Vec<f64> = Vec::with_capacity(batch);
        let mut s = net.scratch();
        let mut step = 0i32;
        let mut best = (net.clone(), f64::INFINITY, 0usize, f64::NAN);
        for epoch in 1..=cfg.epochs {
            order.shuffle(&mut rng);
            let mut epoch_loss = 0.0;
            let mut n_batches = 0;
            for chunk in order.chunks(batch) {
                bz.clear();
                bt.clear();
                bz.extend(chunk.iter().map(|&i| z[i]));
                bt.extend(chunk.iter().map(|&i| t[i]));
                epoch_loss += net.loss_grad_with(&bz, &bt, cfg.loss, &mut grad, &mut s);
                n_batches += 1;
                step += 1;
                let lr_t =
                    cfg.lr * (1.0 - ADAM_BETA2.powi(step)).sqrt() / (1.0 - ADAM_BETA1.powi(step));
                for (((p, mk), vk), g) in net.params.iter_mut().zip(&mut m).zip(&mut v).zip(&grad) {
                    *mk = ADAM_BETA1 * *mk + (1.0 - ADAM_BETA1) * g;
                    *vk = ADAM_BETA2 * *vk + (1.0 - ADAM_BETA2) * g * g;
                    *p -= lr_t * *mk / (vk.sqrt() + ADAM_EPS);
                }
            }
            let train_loss = epoch_loss / n_batches.max(1) as f64;
            if z_val.is_empty() {
                best = (net.clone(), f64::NAN, epoch, train_loss);
            } else {
                let vl = net.mean_loss(z_val, t_val, cfg.loss);
                if vl < best.1 {
                    best = (net.clone(), vl, epoch, train_loss);
                }
            }
        }
        let log = TrainLog {
            best_epoch: best.2,
            epochs: cfg.epochs,
            best_val_loss: best.1,
            train_loss: best.3,
        };
        (best.0, log)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn batch() -> (Vec<[f64; 3]>, Vec<f64>) {
        let z: Vec<[f64; 3]> = (0..7)
            .map(|i| {
                let t = i as f64;
                [(t * 0.7).sin(), (t * 1.3).cos(), 0.2 * t - 0.5]
            })
            .collect();
        let t = z.iter().map(|r| r[0] * r[1] - 0.3 * r[2]).collect();
        (z, t)
    }

    fn check_gradient(hidden: &[usize], loss: Loss, targets: impl Fn(f64) -> f64) {
        let (z, t) = batch();
        let t: Vec<f64> = t.into_iter().map(targets).collect();
        let net = Mlp::init(hidden, loss, 3);
        let mut g = vec![0.0; net.params.len()];
        net.loss_grad(&z, &t, loss, &mut g);
        let h = 1e-6;
        let mut worst_abs: f64 = 0.0;
        for k in 0..net.params.len() {
            let mut p = net.clone();
            p.params[k] += h;
            let lp = p.mean_loss(&z, &t, loss);
            p.params[k] -= 2.0 * h;
            let lm = p.mean_loss(&z, &t, loss);
            let fd = (lp - lm) / (2.0 * h);
            worst_abs = worst_abs.max((fd - g[k]).abs());
        }
        let g_max = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // Central differences with h = 1e-6 carry ~1e-10 absolute round-off (ε·L/h); measured
        // against the largest gradient component, a wrong backward pass shows up as O(1).
        assert!(
            worst_abs < 1e-6 * g_max,
            "worst gradient error {worst_abs} against max |g| {g_max}"
        );
    }

    #[test]
    fn regressor_gradient_matches_finite_differences() {
        check_gradient(&[16, 32, 16], Loss::Mse, |t| t);
    }

    #[test]
    fn classifier_gradient_matches_finite_differences() {
        check_gradient(
            &[64, 32],
            Loss::BceLogits,
            |t| if t > 0.0 { 1.0 } else { 0.0 },
        );
    }

    #[test]
    fn training_is_deterministic_and_lowers_the_loss() {
        let (z, t) = batch();
        let cfg = TrainConfig {
            hidden: vec![8, 8],
            loss: Loss::Mse,
            lr: 1e-2,
            batch: 2,
            epochs: 200,
            seed: 5,
        };
        let (a, la) = Mlp::train(&cfg, &z, &t, &z, &t);
        let (b, _) = Mlp::train(&cfg, &z, &t, &z, &t);
        assert_eq!(a, b);
        let initial = Mlp::init(&cfg.hidden, cfg.loss, cfg.seed).mean_loss(&z, &t, Loss::Mse);
        assert!(la.best_val_loss < 0.2 * initial);
    }
}
