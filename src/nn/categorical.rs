//! A categorical policy over `n` discrete actions: the logits are an [`Mlp`] of the
//! observation (Stable-Baselines3's policy for `Discrete` spaces).
//!
//! With p = softmax(z) for the logits z of one state and the action a:
//!
//! - log π(a) = z_a − log Σ_k exp z_k, so ∂/∂z_k = 1[k = a] − p_k;
//! - the entropy H = −Σ_k p_k log p_k, so ∂H/∂z_k = −p_k (log p_k + H).
//!
//! An action is held as one number (its index) so that it fits the same sample matrices as a
//! Gaussian policy's; everything is computed in `f64` and rounded to the scalar type.

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::mlp::Mlp;
use super::{Params, Scalar};
use crate::error::Result;

/// A categorical policy (also used, with the same shapes, to hold its gradients).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct CategoricalPolicy<T: Scalar> {
    /// The network of the logits, one output per action.
    pub logits: Mlp<T>,
}

/// log-softmax of one column of logits, into `out`.
fn log_softmax<T: Scalar>(z: &[T], out: &mut Vec<f64>) {
    let max = z.iter().map(|v| v.to_f64()).fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = z.iter().map(|v| (v.to_f64() - max).exp()).sum();
    let log_sum = max + sum.ln();
    out.clear();
    out.extend(z.iter().map(|v| v.to_f64() - log_sum));
}

/// The entropy of a distribution given by its log-probabilities.
fn entropy_of(log_p: &[f64]) -> f64 {
    -log_p.iter().map(|&l| if l == f64::NEG_INFINITY { 0.0 } else { l.exp() * l }).sum::<f64>()
}

impl<T: Scalar> CategoricalPolicy<T> {
    /// A policy whose logit network has widths `sizes` (orthogonal initialisation, gains √2 and
    /// `output_gain`; SB3 uses 0.01 for the policy's output).
    pub fn new(sizes: &[usize], output_gain: f64, rng: &mut StdRng) -> Result<Self> {
        Ok(CategoricalPolicy {
            logits: Mlp::new(sizes, std::f64::consts::SQRT_2, output_gain, rng)?,
        })
    }

    /// Zeros of the same shapes (a gradient accumulator).
    pub fn zeros_like(&self) -> Self {
        CategoricalPolicy { logits: self.logits.zeros_like() }
    }

    /// The number of actions.
    pub fn actions(&self) -> usize {
        self.logits.output_size()
    }

    /// Draws an action from the logits `z` (one column) into `out[0]`, by inversion of the
    /// cumulative distribution.
    pub fn sample(z: &[T], rng: &mut StdRng, out: &mut [T]) {
        let mut log_p = Vec::with_capacity(z.len());
        log_softmax(z, &mut log_p);
        let u: f64 = rng.gen();
        let mut acc = 0.0;
        let mut chosen = z.len() - 1;
        for (k, l) in log_p.iter().enumerate() {
            acc += l.exp();
            if u < acc {
                chosen = k;
                break;
            }
        }
        out[0] = T::of(chosen as f64);
    }

    /// The most probable action (the first of equals) into `out[0]`.
    pub fn mode(z: &[T], out: &mut [T]) {
        let best = (0..z.len()).fold(0, |b, k| if z[k] > z[b] { k } else { b });
        out[0] = T::of(best as f64);
    }

    /// log π(a | z) for one action and its logits.
    pub fn log_prob(z: &[T], action: &[T]) -> T {
        let mut log_p = Vec::with_capacity(z.len());
        log_softmax(z, &mut log_p);
        T::of(log_p[action_index(action[0], z.len())])
    }

    /// The mean entropy over the columns of `logits`.
    pub fn mean_entropy(logits: &DMatrix<T>) -> f64 {
        let n = logits.nrows();
        let mut log_p = Vec::with_capacity(n);
        let cols = logits.ncols().max(1) as f64;
        logits
            .as_slice()
            .chunks_exact(n)
            .map(|z| {
                log_softmax(z, &mut log_p);
                entropy_of(&log_p)
            })
            .sum::<f64>()
            / cols
    }

    /// The chain rule through log π and the entropy term of PPO's policy loss: given
    /// `weights[j]` = ∂L/∂(log π of column j) and the entropy coefficient (the loss holds
    /// −c_ent · mean_j H_j), writes ∂L/∂z into `dlogits` (actions × batch, overwritten).
    pub fn backward(
        logits: &DMatrix<T>,
        actions: &DMatrix<T>,
        weights: &[T],
        ent_coef: f64,
        dlogits: &mut DMatrix<T>,
    ) {
        let (n, b) = (logits.nrows(), logits.ncols());
        super::fit(dlogits, n, b);
        let mut log_p = Vec::with_capacity(n);
        for j in 0..b {
            log_softmax(&logits.as_slice()[j * n..(j + 1) * n], &mut log_p);
            let h = entropy_of(&log_p);
            let a = action_index(actions[(0, j)], n);
            let w = weights[j].to_f64();
            for (k, &l) in log_p.iter().enumerate() {
                let p = l.exp();
                let chosen = if k == a { 1.0 } else { 0.0 };
                let entropy = if p > 0.0 { ent_coef / b as f64 * p * (l + h) } else { 0.0 };
                dlogits[(k, j)] = T::of(w * (chosen - p) + entropy);
            }
        }
    }
}

/// The action index an action number holds (rounded, kept in range).
pub fn action_index<T: Scalar>(a: T, n: usize) -> usize {
    (a.to_f64().round().max(0.0) as usize).min(n - 1)
}

impl<T: Scalar> Params<T> for CategoricalPolicy<T> {
    fn tensors(&self) -> Vec<&[T]> {
        self.logits.tensors()
    }

    fn tensors_mut(&mut self) -> Vec<&mut [T]> {
        self.logits.tensors_mut()
    }
}
