//! A diagonal Gaussian policy: the mean is an [`Mlp`] of the observation, the log standard
//! deviation a learned vector that does not depend on the state (Stable-Baselines3's default
//! for continuous actions, initialised to 0).
//!
//! For an action a of dimension d, with σ_i = exp(s_i):
//!
//! - log π(a) = Σ_i −½((a_i − μ_i)/σ_i)² − s_i − ½ln 2π, so ∂/∂μ_i = (a_i − μ_i)/σ_i² and
//!   ∂/∂s_i = ((a_i − μ_i)/σ_i)² − 1;
//! - the entropy H = Σ_i ½ + ½ln 2π + s_i, so ∂H/∂s_i = 1.

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use super::mlp::Mlp;
use super::{standard_normal, Params, Scalar};
use crate::error::Result;

const HALF_LN_TAU: f64 = 0.918_938_533_204_672_7;

/// A diagonal Gaussian policy (also used, with the same shapes, to hold its gradients).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct GaussianPolicy<T: Scalar> {
    /// The network of the mean.
    pub mean: Mlp<T>,
    /// The log standard deviation, one per action component.
    pub log_std: DVector<T>,
}

impl<T: Scalar> GaussianPolicy<T> {
    /// A policy whose mean network has widths `sizes` (orthogonal initialisation, gains √2 and
    /// `output_gain`) and log-std `log_std_init` everywhere.
    pub fn new(
        sizes: &[usize],
        output_gain: f64,
        log_std_init: f64,
        rng: &mut StdRng,
    ) -> Result<Self> {
        let mean = Mlp::new(sizes, std::f64::consts::SQRT_2, output_gain, rng)?;
        let d = mean.output_size();
        Ok(GaussianPolicy { mean, log_std: DVector::from_element(d, T::of(log_std_init)) })
    }

    /// Zeros of the same shapes (a gradient accumulator).
    pub fn zeros_like(&self) -> Self {
        GaussianPolicy { mean: self.mean.zeros_like(), log_std: DVector::zeros(self.log_std.len()) }
    }

    /// The action dimension.
    pub fn action_size(&self) -> usize {
        self.log_std.len()
    }

    /// The same policy in another scalar type.
    pub fn cast<U: Scalar>(&self) -> GaussianPolicy<U> {
        GaussianPolicy { mean: self.mean.cast(), log_std: self.log_std.map(|x| U::of(x.to_f64())) }
    }

    /// The entropy of the distribution (the same in every state).
    pub fn entropy(&self) -> T {
        let mut h = T::zero();
        for &s in self.log_std.iter() {
            h += T::of(0.5 + HALF_LN_TAU) + s;
        }
        h
    }

    /// Draws an action around `mean` (one column) into `out`: μ + σ·ε, ε standard normal.
    pub fn sample(&self, mean: &[T], rng: &mut StdRng, out: &mut [T]) {
        for ((o, &m), &s) in out.iter_mut().zip(mean).zip(self.log_std.iter()) {
            *o = m + s.exp() * T::of(standard_normal(rng));
        }
    }
}

/// log π(a | μ) for one action and its mean.
pub fn log_prob<T: Scalar>(log_std: &DVector<T>, mean: &[T], action: &[T]) -> T {
    let mut lp = T::zero();
    for ((&m, &a), &s) in mean.iter().zip(action).zip(log_std.iter()) {
        let z = (a - m) / s.exp();
        lp -= T::of(0.5) * z * z + s + T::of(HALF_LN_TAU);
    }
    lp
}

/// log π of every column of `actions` under the means `means` (action × batch), into `out`.
pub fn log_probs<T: Scalar>(
    log_std: &DVector<T>,
    means: &DMatrix<T>,
    actions: &DMatrix<T>,
    out: &mut Vec<T>,
) {
    let d = log_std.len();
    out.clear();
    out.extend(
        means
            .as_slice()
            .chunks_exact(d)
            .zip(actions.as_slice().chunks_exact(d))
            .map(|(m, a)| log_prob(log_std, m, a)),
    );
}

/// The chain rule through log π: given `weights[j]` = dL/d(log π of column j), writes
/// dL/dμ into `dmean` (action × batch, overwritten) and adds dL/ds into `dlog_std`.
pub fn log_prob_backward<T: Scalar>(
    log_std: &DVector<T>,
    means: &DMatrix<T>,
    actions: &DMatrix<T>,
    weights: &[T],
    dmean: &mut DMatrix<T>,
    dlog_std: &mut DVector<T>,
) {
    let d = log_std.len();
    super::fit(dmean, means.nrows(), means.ncols());
    let inv_var: Vec<T> = log_std.iter().map(|&s| (-(s + s)).exp()).collect();
    for (j, &w) in weights.iter().enumerate() {
        for i in 0..d {
            let diff = actions[(i, j)] - means[(i, j)];
            dmean[(i, j)] = w * diff * inv_var[i];
            dlog_std[i] += w * (diff * diff * inv_var[i] - T::one());
        }
    }
}

impl<T: Scalar> Params<T> for GaussianPolicy<T> {
    fn tensors(&self) -> Vec<&[T]> {
        let mut t = self.mean.tensors();
        t.push(self.log_std.as_slice());
        t
    }

    fn tensors_mut(&mut self) -> Vec<&mut [T]> {
        let mut t = self.mean.tensors_mut();
        t.push(self.log_std.as_mut_slice());
        t
    }
}
