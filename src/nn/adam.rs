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

    /// One step on `model` along `grads` (same shapes).
    pub fn step(&mut self, model: &mut dyn Params<f32>, grads: &dyn Params<f32>) {
        self.t += 1;
        let t = self.t as i32;
        let k = Constants {
            b1: self.beta1 as f32,
            b2: self.beta2 as f32,
            step: (self.lr / (1.0 - self.beta1.powi(t))) as f32,
            bias2: (1.0 - self.beta2.powi(t)).sqrt() as f32,
            eps: self.eps as f32,
        };
        for (((p, g), m), v) in
            model.tensors_mut().into_iter().zip(grads.tensors()).zip(&mut self.m).zip(&mut self.v)
        {
            update(p, g, m, v, &k);
        }
    }
}

struct Constants {
    b1: f32,
    b2: f32,
    step: f32,
    bias2: f32,
    eps: f32,
}

#[inline(always)]
fn kernel(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], k: &Constants) {
    for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
        *m = k.b1 * *m + (1.0 - k.b1) * g;
        *v = k.b2 * *v + (1.0 - k.b2) * g * g;
        *p -= k.step * *m / (v.sqrt() / k.bias2 + k.eps);
    }
}

/// The same loop compiled for AVX2 (Rust never contracts a·b + c into an FMA, so both
/// versions give the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn kernel_avx2(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], k: &Constants) {
    kernel(p, g, m, v, k)
}

fn update(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], k: &Constants) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2.
        return unsafe { kernel_avx2(p, g, m, v, k) };
    }
    kernel(p, g, m, v, k)
}
