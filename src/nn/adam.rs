//! Adam (Kingma and Ba), as PyTorch implements it, which Stable-Baselines3's PPO uses with
//! ε = 1e-5: m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g², and
//! θ ← θ − (lr/(1−β₁ᵗ))·m / (√v/√(1−β₂ᵗ) + ε).

use serde::{Deserialize, Serialize};

use super::{Params, Scalar};

/// Adam's state for one model (the moments of each tensor and the step count).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// The learning rate.
    pub lr: f64,
    /// β₁.
    pub beta1: f64,
    /// β₂.
    pub beta2: f64,
    /// ε.
    pub eps: f64,
    /// Steps taken.
    pub t: u64,
    /// First moments, one vector per tensor.
    pub m: Vec<Vec<f32>>,
    /// Second moments.
    pub v: Vec<Vec<f32>>,
}

impl Adam {
    /// Adam for `model`, with moments at 0 and β = (0.9, 0.999).
    pub fn new<T: Scalar>(model: &dyn Params<T>, lr: f64, eps: f64) -> Adam {
        let zeros: Vec<Vec<f32>> = model.tensors().iter().map(|t| vec![0.0; t.len()]).collect();
        Adam { lr, beta1: 0.9, beta2: 0.999, eps, t: 0, m: zeros.clone(), v: zeros }
    }

    /// One step on `model` along `grads` (same shapes). Moments are kept in `f32` whatever
    /// the model's scalar, so that checkpoints hold them exactly.
    pub fn step<T: Scalar>(&mut self, model: &mut dyn Params<T>, grads: &dyn Params<T>) {
        self.t += 1;
        let t = self.t as i32;
        let step = self.lr / (1.0 - self.beta1.powi(t));
        let bias2 = (1.0 - self.beta2.powi(t)).sqrt();
        let (b1, b2) = (self.beta1 as f32, self.beta2 as f32);
        let (step, bias2, eps) = (step as f32, bias2 as f32, self.eps as f32);
        for (((p, g), m), v) in
            model.tensors_mut().into_iter().zip(grads.tensors()).zip(&mut self.m).zip(&mut self.v)
        {
            for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                let g = g.to_f64() as f32;
                *m = b1 * *m + (1.0 - b1) * g;
                *v = b2 * *v + (1.0 - b2) * g * g;
                let delta = step * *m / (v.sqrt() / bias2 + eps);
                *p -= T::of(f64::from(delta));
            }
        }
    }
}
