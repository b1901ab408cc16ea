//! PPO-clip's losses and their gradients (Schulman et al. 2017), as Stable-Baselines3 computes
//! them, on a policy network and a separate value network.
//!
//! Over a minibatch of B samples with old log-probabilities ℓ_j, advantages A_j (normalised per
//! minibatch when asked: (A − mean)/(std + 1e-8), the unbiased std, skipped for B = 1) and
//! returns R_j, with r_j = exp(log π(a_j) − ℓ_j):
//!
//! - policy: L_π = −(1/B) Σ_j min(r_j A_j, clip(r_j, 1 − ε, 1 + ε) A_j) − c_ent · H(π);
//! - value:  L_V = c_vf · (1/B) Σ_j (R_j − V(o_j))² (no value clipping, as SB3's default).
//!
//! H is the Gaussian's entropy (the same in every state), or the mean over the minibatch of
//! the categorical's. The total loss is L_π + L_V. The two terms share no parameter (the networks are separate and
//! the log-std belongs to the policy), so their gradients can be computed on two threads;
//! only the gradient-norm clip looks at both (SB3 clips the joint norm of all parameters).

use nalgebra::DMatrix;

use crate::nn::categorical::CategoricalPolicy;
use crate::nn::gaussian::{log_prob_backward, log_probs};
use crate::nn::mlp::{Mlp, Workspace};
use crate::nn::policy::Policy;
use crate::nn::{fit, Scalar};

/// One minibatch: observations and actions one sample per column.
#[derive(Clone, Debug, Default)]
pub struct Minibatch<T: Scalar> {
    /// Observations, observation size × B.
    pub obs: DMatrix<T>,
    /// The actions taken (before any clipping by the environment), action size × B.
    pub actions: DMatrix<T>,
    /// log π_old(a_j | o_j) when the action was drawn.
    pub old_log_probs: Vec<T>,
    /// GAE advantages (not normalised).
    pub advantages: Vec<T>,
    /// Returns R_j = A_j + V_old(o_j), the value target.
    pub returns: Vec<T>,
}

impl<T: Scalar> Minibatch<T> {
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.returns.len()
    }

    /// Whether it holds no sample.
    pub fn is_empty(&self) -> bool {
        self.returns.is_empty()
    }
}

/// The coefficients of the policy loss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolicyLossSettings {
    /// ε, the clip range.
    pub clip: f64,
    /// c_ent, the entropy coefficient.
    pub ent_coef: f64,
    /// Whether advantages are normalised per minibatch.
    pub normalize_advantage: bool,
}

/// What a policy-loss evaluation measured.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PolicyStats {
    /// The clipped surrogate term, −(1/B) Σ min(...).
    pub surrogate: f64,
    /// The entropy H(π).
    pub entropy: f64,
    /// L_π = surrogate − c_ent·H.
    pub loss: f64,
    /// The fraction of samples with |r − 1| > ε.
    pub clip_fraction: f64,
    /// mean((r − 1) − ln r), SB3's estimate of KL(old ‖ new).
    pub approx_kl: f64,
}

/// Buffers of the policy loss, reused between minibatches.
#[derive(Clone, Debug, Default)]
pub struct PolicyScratch<T: Scalar> {
    ws: Workspace<T>,
    log_probs: Vec<T>,
    advantages: Vec<T>,
    weights: Vec<T>,
    dmean: DMatrix<T>,
}

/// Buffers of the value loss, reused between minibatches.
#[derive(Clone, Debug, Default)]
pub struct ValueScratch<T: Scalar> {
    ws: Workspace<T>,
    dout: DMatrix<T>,
}

/// L_π on `batch` and its gradient with respect to every parameter of `policy`, written into
/// `grad` (overwritten).
///
/// # Panics
/// If `grad` is not of the same kind as `policy`.
pub fn policy_loss<T: Scalar>(
    policy: &Policy<T>,
    batch: &Minibatch<T>,
    settings: &PolicyLossSettings,
    scratch: &mut PolicyScratch<T>,
    grad: &mut Policy<T>,
) -> PolicyStats {
    let b = batch.len();
    let means = policy.net().forward(&batch.obs, &mut scratch.ws).clone_owned();
    match policy {
        Policy::Gaussian(g) => {
            log_probs(&g.log_std, &means, &batch.actions, &mut scratch.log_probs)
        }
        Policy::Categorical(_) => {
            let n = means.nrows();
            scratch.log_probs.clear();
            scratch.log_probs.extend(
                means
                    .as_slice()
                    .chunks_exact(n)
                    .zip(batch.actions.as_slice())
                    .map(|(z, a)| CategoricalPolicy::log_prob(z, std::slice::from_ref(a))),
            );
        }
    }
    scratch.advantages.clear();
    scratch.advantages.extend(batch.advantages.iter().map(|a| a.to_f64()).map(T::of));
    if settings.normalize_advantage && b > 1 {
        let a: Vec<f64> = batch.advantages.iter().map(|a| a.to_f64()).collect();
        let mean = a.iter().sum::<f64>() / b as f64;
        let var = a.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (b - 1) as f64;
        let std = var.sqrt();
        for (s, x) in scratch.advantages.iter_mut().zip(&a) {
            *s = T::of((x - mean) / (std + 1e-8));
        }
    }
    let (lo, hi) = (1.0 - settings.clip, 1.0 + settings.clip);
    let (mut surrogate, mut clipped, mut kl) = (0.0, 0usize, 0.0);
    scratch.weights.clear();
    for j in 0..b {
        let log_ratio = (scratch.log_probs[j] - batch.old_log_probs[j]).to_f64();
        let r = log_ratio.exp();
        let a = scratch.advantages[j].to_f64();
        let rc = r.clamp(lo, hi);
        let (unclipped, clip_term) = (r * a, rc * a);
        surrogate -= unclipped.min(clip_term);
        clipped += usize::from((r - 1.0).abs() > settings.clip);
        kl += (r - 1.0) - log_ratio;
        // d min(rA, clip(r)A)/d log π = rA where the unclipped term is the smaller one or the
        // ratio is inside the clip range (both terms agree there), 0 where the clip holds.
        let active = unclipped < clip_term || (lo..=hi).contains(&r);
        let w = if active { -a * r / b as f64 } else { 0.0 };
        scratch.weights.push(T::of(w));
    }
    let entropy = match (policy, &mut *grad) {
        (Policy::Gaussian(p), Policy::Gaussian(g)) => {
            g.log_std.fill(T::zero());
            log_prob_backward(
                &p.log_std,
                &means,
                &batch.actions,
                &scratch.weights,
                &mut scratch.dmean,
                &mut g.log_std,
            );
            // the entropy term: −c_ent·H, dH/ds_i = 1
            for g in g.log_std.iter_mut() {
                *g -= T::of(settings.ent_coef);
            }
            p.entropy().to_f64()
        }
        (Policy::Categorical(_), Policy::Categorical(_)) => {
            CategoricalPolicy::backward(
                &means,
                &batch.actions,
                &scratch.weights,
                settings.ent_coef,
                &mut scratch.dmean,
            );
            CategoricalPolicy::mean_entropy(&means)
        }
        _ => panic!("a policy's gradient is a policy of the same kind"),
    };
    policy.net().backward(&batch.obs, &mut scratch.ws, &scratch.dmean, grad.net_mut(), false);
    let surrogate = surrogate / b as f64;
    PolicyStats {
        surrogate,
        entropy,
        loss: surrogate - settings.ent_coef * entropy,
        clip_fraction: clipped as f64 / b as f64,
        approx_kl: kl / b as f64,
    }
}

/// L_V = c_vf · mean((R − V)²) on `batch` and its gradient with respect to `value`'s
/// parameters, written into `grad` (overwritten). Returns (mean((R − V)²), L_V).
pub fn value_loss<T: Scalar>(
    value: &Mlp<T>,
    batch: &Minibatch<T>,
    vf_coef: f64,
    scratch: &mut ValueScratch<T>,
    grad: &mut Mlp<T>,
) -> (f64, f64) {
    let b = batch.len();
    let v = value.forward(&batch.obs, &mut scratch.ws);
    fit(&mut scratch.dout, 1, b);
    let mut mse = 0.0;
    for j in 0..b {
        let d = v[(0, j)].to_f64() - batch.returns[j].to_f64();
        mse += d * d;
        scratch.dout[(0, j)] = T::of(vf_coef * 2.0 * d / b as f64);
    }
    value.backward(&batch.obs, &mut scratch.ws, &scratch.dout, grad, false);
    let mse = mse / b as f64;
    (mse, vf_coef * mse)
}
