//! One iteration's update: GAE over each episode, then `epochs` passes of shuffled
//! minibatches; the policy's and the value's gradients on two threads that meet at the joint
//! gradient-norm clip (SB3 clips the norm over both networks).

use std::sync::{Arc, Barrier, Mutex};

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::SeedableRng;

use super::loss::{
    policy_loss, value_loss, Minibatch, PolicyLossSettings, PolicyScratch, PolicyStats,
    ValueScratch,
};
use super::rollout::EpisodeData;
use super::{derive, PpoTrainer, STREAM_SHUFFLE};
use crate::nn::adam::Adam;
use crate::nn::fit;
use crate::nn::mlp::Mlp;
use crate::nn::policy::Policy;
use crate::nn::Params;
use crate::runtime::env::Env;

/// What one update measured.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct UpdateStats {
    pub(super) policy: PolicyStats,
    pub(super) value_loss: f64,
    pub(super) minibatches: u64,
    pub(super) finite: bool,
}

impl<E: Env> PpoTrainer<E> {
    /// GAE over each episode, then `epochs` passes of shuffled minibatches.
    pub(super) fn update(&mut self, episodes: &[EpisodeData]) -> UpdateStats {
        let cfg = &self.config;
        let n: usize = episodes.iter().map(|e| e.length).sum();
        let (obs_size, d) = (self.obs_size, self.nets.policy.action_size());
        let mut obs = DMatrix::<f32>::zeros(obs_size, n);
        let mut actions = DMatrix::<f32>::zeros(d, n);
        let mut old_lp = Vec::with_capacity(n);
        let mut adv = vec![0f32; n];
        let mut ret = vec![0f32; n];
        let mut at = 0;
        for e in episodes {
            let t_len = e.length;
            obs.as_mut_slice()[at * obs_size..(at + t_len) * obs_size].copy_from_slice(&e.obs);
            actions.as_mut_slice()[at * d..(at + t_len) * d].copy_from_slice(&e.actions);
            old_lp.extend_from_slice(&e.log_probs);
            let (g, l) = (cfg.gamma, cfg.gae_lambda);
            let mut next_adv = 0.0f64;
            for t in (0..t_len).rev() {
                let next_value = if t + 1 == t_len {
                    f64::from(e.last_value)
                } else {
                    f64::from(e.values[t + 1])
                };
                let v = f64::from(e.values[t]);
                let delta = e.rewards[t] + g * next_value - v;
                let carry = if t + 1 == t_len { 0.0 } else { g * l * next_adv };
                next_adv = delta + carry;
                adv[at + t] = next_adv as f32;
                ret[at + t] = (next_adv + v) as f32;
            }
            at += t_len;
        }
        let mut rng =
            StdRng::seed_from_u64(derive(cfg.seed, STREAM_SHUFFLE, self.iteration as u64));
        let mut order: Vec<usize> = (0..n).collect();
        let mut batches: Vec<Vec<usize>> = Vec::new();
        for _ in 0..cfg.epochs {
            order.shuffle(&mut rng);
            batches.extend(order.chunks(cfg.minibatch).map(<[usize]>::to_vec));
        }
        let data = Samples { obs, actions, old_lp, adv, ret };
        let settings = PolicyLossSettings {
            clip: cfg.clip,
            ent_coef: cfg.ent_coef,
            normalize_advantage: cfg.normalize_advantage,
        };
        let (lo, hi) = (cfg.log_std_min.map(|v| v as f32), cfg.log_std_max.map(|v| v as f32));
        let max_norm = cfg.max_grad_norm;
        let vf_coef = cfg.vf_coef;
        let two = cfg.thread_count() > 1;
        let nets = &mut self.nets;
        let (adam_p, adam_v) = (&mut self.adam_policy, &mut self.adam_value);
        // [policy's squared norm, value's, whether the policy's KL says stop]
        let norms = Arc::new(Mutex::new([0f64; 3]));
        let stop_kl = cfg.target_kl.map(|t| 1.5 * t);
        let mut processed = 0u64;
        let barrier = Arc::new(Barrier::new(2));
        let mut policy_half = PolicyHalf::new(&nets.policy);
        let mut value_half = ValueHalf::new(&nets.value);
        let coef = |sq: [f64; 3]| {
            let norm = (sq[0] + sq[1]).sqrt();
            let k = max_norm / (norm + 1e-6);
            (k < 1.0).then_some(k as f32)
        };
        if two {
            let (policy, value) = (&mut nets.policy, &mut nets.value);
            let (data, batches, settings) = (&data, &batches, &settings);
            let (n1, b1) = (norms.clone(), barrier.clone());
            std::thread::scope(|s| {
                let policy_half = &mut policy_half;
                let h = s.spawn(move || {
                    for b in batches {
                        let (sq, kl) = policy_half.gradient(policy, data, b, settings);
                        {
                            let mut n = n1.lock().expect("not poisoned");
                            n[0] = sq;
                            n[2] = f64::from(u8::from(stop_kl.is_some_and(|s| kl > s)));
                        }
                        b1.wait();
                        let both = *n1.lock().expect("not poisoned");
                        if both[2] != 0.0 {
                            break;
                        }
                        policy_half.apply(policy, adam_p, coef(both), lo, hi);
                        b1.wait();
                    }
                });
                for b in batches {
                    processed += 1;
                    let sq = value_half.gradient(value, data, b, vf_coef);
                    norms.lock().expect("not poisoned")[1] = sq;
                    barrier.wait();
                    let both = *norms.lock().expect("not poisoned");
                    if both[2] != 0.0 {
                        break;
                    }
                    value_half.apply(value, adam_v, coef(both));
                    barrier.wait();
                }
                h.join().expect("the policy thread does not panic");
            });
        } else {
            for b in &batches {
                processed += 1;
                let (sp, kl) = policy_half.gradient(&nets.policy, &data, b, &settings);
                let sv = value_half.gradient(&nets.value, &data, b, vf_coef);
                if stop_kl.is_some_and(|s| kl > s) {
                    break;
                }
                let k = coef([sp, sv, 0.0]);
                policy_half.apply(&mut nets.policy, adam_p, k, lo, hi);
                value_half.apply(&mut nets.value, adam_v, k);
            }
        }
        UpdateStats {
            policy: policy_half.stats,
            value_loss: value_half.loss,
            minibatches: processed,
            finite: policy_half.finite && value_half.finite,
        }
    }
}

/// An iteration's samples, one per column.
struct Samples {
    obs: DMatrix<f32>,
    actions: DMatrix<f32>,
    old_lp: Vec<f32>,
    adv: Vec<f32>,
    ret: Vec<f32>,
}

fn gather(src: &DMatrix<f32>, idx: &[usize], dst: &mut DMatrix<f32>) {
    let r = src.nrows();
    fit(dst, r, idx.len());
    for (j, &i) in idx.iter().enumerate() {
        dst.as_mut_slice()[j * r..(j + 1) * r].copy_from_slice(&src.as_slice()[i * r..(i + 1) * r]);
    }
}

/// The policy's share of the update: its minibatch, scratch and gradient.
struct PolicyHalf {
    batch: Minibatch<f32>,
    scratch: PolicyScratch<f32>,
    grad: Policy<f32>,
    stats: PolicyStats,
    finite: bool,
}

impl PolicyHalf {
    fn new(policy: &Policy<f32>) -> PolicyHalf {
        PolicyHalf {
            batch: Minibatch::default(),
            scratch: PolicyScratch::default(),
            grad: policy.zeros_like(),
            stats: PolicyStats::default(),
            finite: true,
        }
    }

    /// Computes the gradient on minibatch `idx`; returns its squared norm and the approximate
    /// KL.
    fn gradient(
        &mut self,
        policy: &Policy<f32>,
        data: &Samples,
        idx: &[usize],
        settings: &PolicyLossSettings,
    ) -> (f64, f64) {
        gather(&data.obs, idx, &mut self.batch.obs);
        gather(&data.actions, idx, &mut self.batch.actions);
        self.batch.old_log_probs.clear();
        self.batch.old_log_probs.extend(idx.iter().map(|&i| data.old_lp[i]));
        self.batch.advantages.clear();
        self.batch.advantages.extend(idx.iter().map(|&i| data.adv[i]));
        self.batch.returns.clear();
        self.batch.returns.extend(idx.iter().map(|&i| data.ret[i]));
        let s = policy_loss(policy, &self.batch, settings, &mut self.scratch, &mut self.grad);
        self.finite &= s.loss.is_finite();
        self.stats.surrogate += s.surrogate;
        self.stats.approx_kl += s.approx_kl;
        self.stats.clip_fraction += s.clip_fraction;
        self.stats.entropy += s.entropy;
        (self.grad.square_norm(), s.approx_kl)
    }

    fn apply(
        &mut self,
        policy: &mut Policy<f32>,
        adam: &mut Adam,
        k: Option<f32>,
        lo: Option<f32>,
        hi: Option<f32>,
    ) {
        if let Some(k) = k {
            self.grad.scale(k);
        }
        adam.step(policy, &self.grad);
        policy.clamp_log_std(lo, hi);
    }
}

/// The value network's share of the update.
struct ValueHalf {
    batch: Minibatch<f32>,
    scratch: ValueScratch<f32>,
    grad: Mlp<f32>,
    loss: f64,
    finite: bool,
}

impl ValueHalf {
    fn new(value: &Mlp<f32>) -> ValueHalf {
        ValueHalf {
            batch: Minibatch::default(),
            scratch: ValueScratch::default(),
            grad: value.zeros_like(),
            loss: 0.0,
            finite: true,
        }
    }

    fn gradient(&mut self, value: &Mlp<f32>, data: &Samples, idx: &[usize], vf_coef: f64) -> f64 {
        gather(&data.obs, idx, &mut self.batch.obs);
        self.batch.returns.clear();
        self.batch.returns.extend(idx.iter().map(|&i| data.ret[i]));
        let (mse, _) = value_loss(value, &self.batch, vf_coef, &mut self.scratch, &mut self.grad);
        self.finite &= mse.is_finite();
        self.loss += mse;
        self.grad.square_norm()
    }

    fn apply(&mut self, value: &mut Mlp<f32>, adam: &mut Adam, k: Option<f32>) {
        if let Some(k) = k {
            self.grad.scale(k);
        }
        adam.step(value, &self.grad);
    }
}
