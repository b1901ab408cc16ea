//! Every hand-written gradient of `tlc::nn` and of PPO's losses, checked against central finite
//! differences in f64; the initialisation, Adam and the gradient clip against their formulas.

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use tlc::nn::adam::Adam;
use tlc::nn::categorical::CategoricalPolicy;
use tlc::nn::gaussian::{log_prob_backward, log_probs, GaussianPolicy};
use tlc::nn::mlp::{orthogonal, Mlp, Workspace};
use tlc::nn::policy::Policy;
use tlc::nn::{clip_grad_norm, Params};
use tlc::runtime::learn::ppo::loss::{
    policy_loss, value_loss, Minibatch, PolicyLossSettings, PolicyScratch, ValueScratch,
};

const H: f64 = 1e-6;

fn random(rows: usize, cols: usize, rng: &mut StdRng) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0))
}

/// Perturbs the k-th scalar of `model` by `d`.
fn nudge(model: &mut dyn Params<f64>, k: usize, d: f64) {
    let mut k = k;
    for t in model.tensors_mut() {
        if k < t.len() {
            t[k] += d;
            return;
        }
        k -= t.len();
    }
    panic!("index past the parameters");
}

/// Asserts that `analytic` matches the central differences of `f` over every parameter.
fn check<M: Params<f64> + Clone>(model: &M, analytic: &[f64], f: impl Fn(&M) -> f64) {
    assert_eq!(analytic.len(), model.len());
    for (k, &g) in analytic.iter().enumerate() {
        let (mut plus, mut minus) = (model.clone(), model.clone());
        nudge(&mut plus, k, H);
        nudge(&mut minus, k, -H);
        let numeric = (f(&plus) - f(&minus)) / (2.0 * H);
        let tol = 1e-6 * (1.0 + g.abs().max(numeric.abs()));
        assert!((g - numeric).abs() < tol, "parameter {k}: analytic {g}, numeric {numeric}");
    }
}

/// L = Σ c ⊙ mlp(x).
fn weighted_output(mlp: &Mlp<f64>, x: &DMatrix<f64>, c: &DMatrix<f64>) -> f64 {
    let mut ws = Workspace::new();
    mlp.forward(x, &mut ws).component_mul(c).sum()
}

#[test]
fn mlp_weight_bias_and_input_gradients_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(1);
    // gains above 1 so that the ReLUs of every layer are a mix of on and off
    let mlp = Mlp::<f64>::new(&[4, 7, 6, 5, 3], 1.5, 1.0, &mut rng).unwrap();
    let x = random(4, 9, &mut rng);
    let c = random(3, 9, &mut rng);
    let mut ws = Workspace::new();
    mlp.forward(&x, &mut ws);
    let mut grad = mlp.zeros_like();
    mlp.backward(&x, &mut ws, &c, &mut grad, true);
    check(&mlp, &grad.to_vec_f64(), |m| weighted_output(m, &x, &c));
    let dx = ws.input_grad().clone();
    for i in 0..x.len() {
        let (mut plus, mut minus) = (x.clone(), x.clone());
        plus[i] += H;
        minus[i] -= H;
        let numeric =
            (weighted_output(&mlp, &plus, &c) - weighted_output(&mlp, &minus, &c)) / (2.0 * H);
        assert!((dx[i] - numeric).abs() < 1e-6 * (1.0 + numeric.abs()), "input {i}");
    }
}

#[test]
fn a_batch_is_the_columns_computed_one_by_one() {
    let mut rng = StdRng::seed_from_u64(2);
    let mlp = Mlp::<f64>::new(&[3, 8, 2], 2f64.sqrt(), 1.0, &mut rng).unwrap();
    let x = random(3, 5, &mut rng);
    let mut ws = Workspace::new();
    let all = mlp.forward(&x, &mut ws).clone();
    for j in 0..5 {
        let col = DMatrix::from_column_slice(3, 1, x.column(j).as_slice());
        let one = mlp.forward(&col, &mut ws);
        for i in 0..2 {
            assert!((one[(i, 0)] - all[(i, j)]).abs() < 1e-12);
        }
    }
}

#[test]
fn orthogonal_initialisation_has_orthonormal_rows_or_columns_times_the_gain() {
    let mut rng = StdRng::seed_from_u64(3);
    for (r, c, gain) in [(6, 4, 2f64.sqrt()), (3, 8, 0.01), (5, 5, 1.0)] {
        let w = orthogonal(r, c, gain, &mut rng);
        let gram = if r >= c { w.transpose() * &w } else { &w * w.transpose() };
        let n = r.min(c);
        let want = DMatrix::<f64>::identity(n, n) * (gain * gain);
        assert!((gram - want).abs().max() < 1e-12, "{r}x{c}");
    }
    let mlp = Mlp::<f64>::new(&[4, 6, 2], 1.0, 1.0, &mut rng).unwrap();
    assert!(mlp.layers().iter().all(|l| l.b.iter().all(|&b| b == 0.0)));
    let again = Mlp::<f64>::new(&[4, 6, 2], 1.0, 1.0, &mut StdRng::seed_from_u64(9)).unwrap();
    let twice = Mlp::<f64>::new(&[4, 6, 2], 1.0, 1.0, &mut StdRng::seed_from_u64(9)).unwrap();
    assert_eq!(again, twice, "same seed, same network");
}

#[test]
fn gaussian_log_prob_and_entropy_gradients_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(4);
    let d = 3;
    let means = random(d, 6, &mut rng);
    let actions = random(d, 6, &mut rng) * 2.0;
    let log_std = DVector::from_fn(d, |_, _| rng.gen_range(-1.0..0.5));
    let weights: Vec<f64> = (0..6).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let total = |means: &DMatrix<f64>, log_std: &DVector<f64>| {
        let mut lp = Vec::new();
        log_probs(log_std, means, &actions, &mut lp);
        lp.iter().zip(&weights).map(|(l, w)| l * w).sum::<f64>()
    };
    let mut dmean = DMatrix::zeros(0, 0);
    let mut dlog_std = DVector::zeros(d);
    log_prob_backward(&log_std, &means, &actions, &weights, &mut dmean, &mut dlog_std);
    for i in 0..means.len() {
        let (mut p, mut m) = (means.clone(), means.clone());
        p[i] += H;
        m[i] -= H;
        let numeric = (total(&p, &log_std) - total(&m, &log_std)) / (2.0 * H);
        assert!((dmean[i] - numeric).abs() < 1e-6 * (1.0 + numeric.abs()), "mean {i}");
    }
    for i in 0..d {
        let (mut p, mut m) = (log_std.clone(), log_std.clone());
        p[i] += H;
        m[i] -= H;
        let numeric = (total(&means, &p) - total(&means, &m)) / (2.0 * H);
        assert!((dlog_std[i] - numeric).abs() < 1e-6 * (1.0 + numeric.abs()), "log-std {i}");
    }
    // log π against the density written out; the entropy against its closed form and slope
    let mut lp = Vec::new();
    log_probs(&log_std, &means, &actions, &mut lp);
    let mut direct = 0.0;
    for i in 0..d {
        let s = log_std[i].exp();
        let z = (actions[(i, 0)] - means[(i, 0)]) / s;
        direct += (-0.5 * z * z).exp().ln() - (s * (2.0 * std::f64::consts::PI).sqrt()).ln();
    }
    assert!((lp[0] - direct).abs() < 1e-12);
    let mut policy = GaussianPolicy::<f64>::new(&[2, 3, d], 1.0, 0.0, &mut rng).unwrap();
    policy.log_std = log_std.clone();
    let h = policy.entropy();
    let e = std::f64::consts::E;
    let want: f64 =
        log_std.iter().map(|s| (s.exp() * (2.0 * std::f64::consts::PI * e).sqrt()).ln()).sum();
    assert!((h - want).abs() < 1e-12);
    for i in 0..d {
        let mut p = policy.clone();
        p.log_std[i] += H;
        let mut m = policy.clone();
        m.log_std[i] -= H;
        assert!(((p.entropy() - m.entropy()) / (2.0 * H) - 1.0).abs() < 1e-6);
    }
}

fn ppo_problem(seed: u64) -> (GaussianPolicy<f64>, Mlp<f64>, Minibatch<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut policy = GaussianPolicy::<f64>::new(&[5, 8, 6, 2], 1.0, -0.3, &mut rng).unwrap();
    policy.log_std[1] = 0.2;
    let mut value = Mlp::<f64>::new(&[5, 8, 6, 1], 1.5, 1.0, &mut rng).unwrap();
    // non-zero biases: with zero biases, a sample whose layer-0 units are all off gives
    // pre-activations exactly 0 above it, a ReLU kink where finite differences are one-sided
    for l in policy.mean.layers_mut().iter_mut().chain(value.layers_mut()) {
        l.b.iter_mut().for_each(|b| *b = rng.gen_range(-0.5..0.5));
    }
    let b = 12;
    let obs = random(5, b, &mut rng);
    let mut ws = Workspace::new();
    let means = policy.mean.forward(&obs, &mut ws).clone();
    let actions = DMatrix::from_fn(2, b, |i, j| means[(i, j)] + rng.gen_range(-1.0..1.0));
    let mut lp = Vec::new();
    log_probs(&policy.log_std, &means, &actions, &mut lp);
    // old log-probabilities away from the new ones, so that ratios fall on both sides of the
    // clip range, and none within 1e-3 of its ends
    let old: Vec<f64> = lp.iter().map(|l| l + rng.gen_range(-0.6..0.6)).collect();
    let batch = Minibatch {
        obs,
        actions,
        old_log_probs: old,
        advantages: (0..b).map(|_| rng.gen_range(-2.0..2.0)).collect(),
        returns: (0..b).map(|_| rng.gen_range(-1.0..3.0)).collect(),
    };
    (policy, value, batch)
}

#[test]
fn ppo_total_loss_gradient_matches_finite_differences_for_every_parameter() {
    let settings = PolicyLossSettings { clip: 0.2, ent_coef: 0.14, normalize_advantage: true };
    let vf_coef = 0.1;
    let (policy, value, batch) = ppo_problem(5);
    let mut lp = Vec::new();
    let mut ws = Workspace::new();
    let means = policy.mean.forward(&batch.obs, &mut ws).clone();
    log_probs(&policy.log_std, &means, &batch.actions, &mut lp);
    let ratios: Vec<f64> =
        lp.iter().zip(&batch.old_log_probs).map(|(l, o)| (l - o).exp()).collect();
    assert!(ratios.iter().all(|r| (r - 0.8).abs() > 1e-3 && (r - 1.2).abs() > 1e-3));
    assert!(ratios.iter().any(|&r| r > 1.2) && ratios.iter().any(|&r| r < 0.8));
    let policy = Policy::Gaussian(policy);

    let mut ps = PolicyScratch::default();
    let mut gp = policy.zeros_like();
    let stats = policy_loss(&policy, &batch, &settings, &mut ps, &mut gp);
    assert!(stats.clip_fraction > 0.0 && stats.clip_fraction < 1.0, "{stats:?}");
    let mut vs = ValueScratch::default();
    let mut gv = value.zeros_like();
    value_loss(&value, &batch, vf_coef, &mut vs, &mut gv);

    let loss_pi = |p: &Policy<f64>| {
        let mut g = p.zeros_like();
        policy_loss(p, &batch, &settings, &mut PolicyScratch::default(), &mut g).loss
    };
    let loss_v = |v: &Mlp<f64>| {
        let mut g = v.zeros_like();
        value_loss(v, &batch, vf_coef, &mut ValueScratch::default(), &mut g).1
    };
    check(&policy, &gp.to_vec_f64(), loss_pi);
    check(&value, &gv.to_vec_f64(), loss_v);
    // L = L_π + L_V with no shared parameter (the functions' signatures say so), so the two
    // gradients above are the total loss's, and can be computed on separate threads
}

#[test]
fn ppo_loss_without_normalisation_and_clip_zero_gradient_region() {
    let settings = PolicyLossSettings { clip: 0.2, ent_coef: 0.0, normalize_advantage: false };
    let (gaussian, _, batch) = ppo_problem(6);
    let policy = Policy::Gaussian(gaussian.clone());
    let mut g = policy.zeros_like();
    policy_loss(&policy, &batch, &settings, &mut PolicyScratch::default(), &mut g);
    check(&policy, &g.to_vec_f64(), |p| {
        let mut g = p.zeros_like();
        policy_loss(p, &batch, &settings, &mut PolicyScratch::default(), &mut g).loss
    });
    // with every ratio clipped on the side where the clip is the minimum, nothing moves
    let mut b = batch.clone();
    let mut lp = Vec::new();
    let mut ws = Workspace::new();
    let means = gaussian.mean.forward(&b.obs, &mut ws).clone();
    log_probs(&gaussian.log_std, &means, &b.actions, &mut lp);
    for (j, l) in lp.iter().enumerate() {
        b.old_log_probs[j] = l - 1.0; // r = e > 1.2
        b.advantages[j] = 1.0 + j as f64; // A > 0: the clipped term is the minimum
    }
    policy_loss(&policy, &b, &settings, &mut PolicyScratch::default(), &mut g);
    assert!(g.net().to_vec_f64().iter().all(|&x| x == 0.0));
}

/// A categorical policy over 4 actions, with a minibatch whose ratios fall on both sides of
/// the clip range.
fn categorical_problem(seed: u64) -> (Policy<f64>, Minibatch<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut c = CategoricalPolicy::<f64>::new(&[5, 8, 6, 4], 1.0, &mut rng).unwrap();
    for l in c.logits.layers_mut() {
        l.b.iter_mut().for_each(|b| *b = rng.gen_range(-0.5..0.5));
    }
    let b = 12;
    let obs = random(5, b, &mut rng);
    let actions = DMatrix::from_fn(1, b, |_, _| f64::from(rng.gen_range(0..4u8)));
    let mut ws = Workspace::new();
    let logits = c.logits.forward(&obs, &mut ws).clone();
    let old: Vec<f64> = (0..b)
        .map(|j| {
            let z: Vec<f64> = logits.column(j).iter().copied().collect();
            CategoricalPolicy::log_prob(&z, &[actions[(0, j)]]) + rng.gen_range(-0.6..0.6)
        })
        .collect();
    let batch = Minibatch {
        obs,
        actions,
        old_log_probs: old,
        advantages: (0..b).map(|_| rng.gen_range(-2.0..2.0)).collect(),
        returns: (0..b).map(|_| rng.gen_range(-1.0..3.0)).collect(),
    };
    (Policy::Categorical(c), batch)
}

#[test]
fn categorical_log_prob_and_entropy_follow_their_definitions() {
    let z = [0.3, -1.2, 2.0, 0.0];
    let sum: f64 = z.iter().map(|v: &f64| v.exp()).sum();
    let p: Vec<f64> = z.iter().map(|v| v.exp() / sum).collect();
    for (a, &pa) in p.iter().enumerate() {
        let lp = CategoricalPolicy::log_prob(&z, &[a as f64]);
        assert!((lp - pa.ln()).abs() < 1e-12, "action {a}");
    }
    let h = -p.iter().map(|q| q * q.ln()).sum::<f64>();
    let m = DMatrix::from_column_slice(4, 1, &z);
    assert!((CategoricalPolicy::mean_entropy(&m) - h).abs() < 1e-12);
    // the mode is the most probable action, and samples follow p
    let mut out = [0.0];
    CategoricalPolicy::mode(&z, &mut out);
    assert_eq!(out[0], 2.0);
    let mut rng = StdRng::seed_from_u64(3);
    let mut counts = [0usize; 4];
    let n = 40_000;
    for _ in 0..n {
        CategoricalPolicy::sample(&z, &mut rng, &mut out);
        counts[out[0] as usize] += 1;
    }
    for (k, &c) in counts.iter().enumerate() {
        let f = c as f64 / n as f64;
        // 5 standard errors
        let se = (p[k] * (1.0 - p[k]) / n as f64).sqrt();
        assert!((f - p[k]).abs() < 5.0 * se, "action {k}: {f} against {}", p[k]);
    }
}

#[test]
fn categorical_ppo_loss_gradient_matches_finite_differences() {
    for (seed, settings) in [
        (8, PolicyLossSettings { clip: 0.2, ent_coef: 0.14, normalize_advantage: true }),
        (9, PolicyLossSettings { clip: 0.2, ent_coef: 0.0, normalize_advantage: false }),
        (10, PolicyLossSettings { clip: 0.2, ent_coef: 1.5, normalize_advantage: true }),
    ] {
        let (policy, batch) = categorical_problem(seed);
        let mut g = policy.zeros_like();
        let stats = policy_loss(&policy, &batch, &settings, &mut PolicyScratch::default(), &mut g);
        assert!(stats.clip_fraction > 0.0 && stats.clip_fraction < 1.0, "{stats:?}");
        assert!(stats.entropy > 0.0 && stats.entropy < 4f64.ln() + 1e-12, "{stats:?}");
        check(&policy, &g.to_vec_f64(), |p| {
            let mut g = p.zeros_like();
            policy_loss(p, &batch, &settings, &mut PolicyScratch::default(), &mut g).loss
        });
    }
}

#[test]
fn adam_follows_pytorch_formula_and_the_clip_bounds_the_joint_norm() {
    let mut rng = StdRng::seed_from_u64(7);
    let mut mlp = Mlp::<f32>::new(&[2, 3, 1], 1.0, 1.0, &mut rng).unwrap();
    let start = mlp.to_vec_f64();
    let mut grad = mlp.zeros_like();
    for t in grad.tensors_mut() {
        t.iter_mut().for_each(|x| *x = rng.gen_range(-1.0..1.0));
    }
    let g = grad.to_vec_f64();
    let mut adam = Adam::new(&mlp, 1e-2, 1e-5);
    adam.step(&mut mlp, &grad);
    adam.step(&mut mlp, &grad);
    for (k, (&p0, &gk)) in start.iter().zip(&g).enumerate() {
        // two steps with the same gradient: m and v are bias-corrected back to g and g²
        let step = 1e-2 * gk / (gk.abs() + 1e-5);
        let want = p0 - 2.0 * step;
        assert!((mlp.to_vec_f64()[k] - want).abs() < 1e-6, "parameter {k}");
    }
    let mut grad = Mlp::<f64>::new(&[2, 3, 1], 1.0, 1.0, &mut rng).unwrap();
    let mut other = grad.zeros_like();
    for t in other.tensors_mut() {
        t.iter_mut().for_each(|x| *x = 3.0);
    }
    let before = (grad.square_norm() + other.square_norm()).sqrt();
    let norm = clip_grad_norm(&mut [&mut grad, &mut other], 0.5);
    assert!((norm - before).abs() < 1e-12);
    let after = (grad.square_norm() + other.square_norm()).sqrt();
    assert!((after - 0.5).abs() < 1e-5, "{after}");
    let small = clip_grad_norm(&mut [&mut grad], 10.0);
    assert!((grad.square_norm().sqrt() - small).abs() < 1e-12, "below the bound: unchanged");
}
