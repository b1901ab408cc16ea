//! A policy for either kind of action space: a [`GaussianPolicy`] for box actions, a
//! [`CategoricalPolicy`] for discrete ones. An action is a column of numbers in both cases
//! (the components, or the one index), so samples of either fit the same matrices.

use rand::rngs::StdRng;

use super::categorical::CategoricalPolicy;
use super::gaussian::{self, GaussianPolicy};
use super::mlp::Mlp;
use super::{Params, Scalar};

/// A Gaussian or a categorical policy (also used, with the same shapes, for its gradients).
#[derive(Clone, Debug, PartialEq)]
pub enum Policy<T: Scalar> {
    /// Box actions: a diagonal Gaussian around the network's output.
    Gaussian(GaussianPolicy<T>),
    /// Discrete actions: a softmax over the network's output.
    Categorical(CategoricalPolicy<T>),
}

impl<T: Scalar> Policy<T> {
    /// The network of the distribution's parameters (the mean, or the logits).
    pub fn net(&self) -> &Mlp<T> {
        match self {
            Policy::Gaussian(g) => &g.mean,
            Policy::Categorical(c) => &c.logits,
        }
    }

    /// The same network, mutably.
    pub fn net_mut(&mut self) -> &mut Mlp<T> {
        match self {
            Policy::Gaussian(g) => &mut g.mean,
            Policy::Categorical(c) => &mut c.logits,
        }
    }

    /// Zeros of the same shapes (a gradient accumulator).
    pub fn zeros_like(&self) -> Self {
        match self {
            Policy::Gaussian(g) => Policy::Gaussian(g.zeros_like()),
            Policy::Categorical(c) => Policy::Categorical(c.zeros_like()),
        }
    }

    /// The numbers an action is held in: the action's dimension, or 1 (the index).
    pub fn action_size(&self) -> usize {
        match self {
            Policy::Gaussian(g) => g.action_size(),
            Policy::Categorical(_) => 1,
        }
    }

    /// Draws an action given the network's output for one state.
    pub fn sample(&self, output: &[T], rng: &mut StdRng, action: &mut [T]) {
        match self {
            Policy::Gaussian(g) => g.sample(output, rng, action),
            Policy::Categorical(_) => CategoricalPolicy::sample(output, rng, action),
        }
    }

    /// The deterministic action: the mean, or the most probable action.
    pub fn mode(&self, output: &[T], action: &mut [T]) {
        match self {
            Policy::Gaussian(_) => action.copy_from_slice(output),
            Policy::Categorical(_) => CategoricalPolicy::mode(output, action),
        }
    }

    /// log π(action) given the network's output for its state.
    pub fn log_prob(&self, output: &[T], action: &[T]) -> T {
        match self {
            Policy::Gaussian(g) => gaussian::log_prob(&g.log_std, output, action),
            Policy::Categorical(_) => CategoricalPolicy::log_prob(output, action),
        }
    }

    /// The entropy when it is the same in every state (a Gaussian's), else `None`.
    pub fn state_entropy(&self) -> Option<T> {
        match self {
            Policy::Gaussian(g) => Some(g.entropy()),
            Policy::Categorical(_) => None,
        }
    }

    /// The mean of the standard deviations of a Gaussian policy (NaN for a categorical one).
    pub fn mean_std(&self) -> f64 {
        match self {
            Policy::Gaussian(g) => {
                let n = g.log_std.len() as f64;
                g.log_std.iter().map(|s| s.to_f64().exp()).sum::<f64>() / n
            }
            Policy::Categorical(_) => f64::NAN,
        }
    }

    /// Bounds a Gaussian policy's log-std to `[lo, hi]` (either bound optional; nothing for a
    /// categorical policy).
    pub fn clamp_log_std(&mut self, lo: Option<T>, hi: Option<T>) {
        if let Policy::Gaussian(g) = self {
            for s in g.log_std.iter_mut() {
                if let Some(lo) = lo {
                    *s = s.max(lo);
                }
                if let Some(hi) = hi {
                    *s = s.min(hi);
                }
            }
        }
    }
}

impl<T: Scalar> Params<T> for Policy<T> {
    fn tensors(&self) -> Vec<&[T]> {
        match self {
            Policy::Gaussian(g) => g.tensors(),
            Policy::Categorical(c) => c.tensors(),
        }
    }

    fn tensors_mut(&mut self) -> Vec<&mut [T]> {
        match self {
            Policy::Gaussian(g) => g.tensors_mut(),
            Policy::Categorical(c) => c.tensors_mut(),
        }
    }
}
