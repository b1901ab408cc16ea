//! PPO training runs on the particle world (SPEC 9): a checked config, parallel reproducible
//! rollouts, the two-thread update, checkpoints, resume, and evaluation.
//!
//! # Entry points (for `tlc train --env particle --algo ppo` and `tlc eval`)
//!
//! - [`train_particle`]: trains `artifact`'s task `root` and writes the run directory;
//!   with `resume`, continues from the directory's last checkpoint instead.
//! - [`resume_particle`]: continues a run from its directory alone.
//! - [`evaluate`]: evaluates a run directory's last checkpoint with the deterministic policy.
//! - [`PpoTrainer`]: one iteration at a time (benchmarks, tools).
//!
//! # The run directory
//!
//! - `config.toml`: the config actually used (with its seed);
//! - `fsa.json`: the artifact trained on (so that `evaluate` needs nothing else);
//! - `metrics.csv`: one row per iteration ([`IterationRow`]);
//! - `checkpoint.json`: networks, Adam states, the iteration count and the metrics so far,
//!   written atomically (temporary file, then rename) every `checkpoint_every` iterations and
//!   after the last one;
//! - `summary.json`: [`PpoSummary`], over `eval_episodes` episodes with the mean action;
//! - `learning_curve.png` and `trajectories.png` ([`super::particle_plots`]).
//!
//! # Reproducibility
//!
//! Every random draw derives from the run's seed and a counter: the networks' initialisation
//! from the seed; episode e of iteration i from (seed, i, e); the minibatch shuffles of
//! iteration i from (seed, i); evaluation episode e from (seed, e) in a stream of its own. So a
//! run does not depend on how many threads collect its episodes, and a checkpoint needs no RNG
//! state: the iteration count is enough, and a resumed run writes the same bytes as an
//! uninterrupted one.

use std::path::Path;
use std::sync::{Arc, Barrier, Mutex};

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::mdp::{Mdp, Settings};
use super::particle::{Particle, SUB_NAMES};
use super::ppo::{
    policy_loss, value_loss, Minibatch, PolicyLossSettings, PolicyScratch, PolicyStats,
    ValueScratch,
};
use super::qlearn::{mean_std, MetricsRow};
use super::train::RewardName;
use super::write_atomic;
use crate::artifact::Artifact;
use crate::error::{Error, ErrorKind, Result};
use crate::nn::adam::Adam;
use crate::nn::gaussian::{log_prob, GaussianPolicy};
use crate::nn::mlp::{Mlp, Workspace};
use crate::nn::{fit, Params};
use crate::span::Source;

/// How the automaton states are appended to the environment's observation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AutomatonEncoding {
    /// One number per automaton, its state index (the paper's).
    Integer,
    /// One block per automaton, 1 at its state and 0 elsewhere (SPEC 7's option).
    OneHot,
}

/// The augmented MDP's settings in a PPO config.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoMdpConfig {
    /// Weight w of the dense term (Table 1: 0.2).
    pub w: f64,
    /// ρ_max, the saturation of predicate robustness.
    pub rho_max: f64,
    /// Whether the root's trap ends an episode.
    pub end_on_trap: bool,
    /// The reward: `paper` (equation 7 or 11), `potential` (SPEC 7, with the PPO discount), or
    /// `progress` (potential-based, the potential also counting automaton progress; a
    /// departure, see [`Reward::Progress`]).
    pub reward: RewardName,
}

impl Default for PpoMdpConfig {
    fn default() -> Self {
        let s = Settings::default();
        PpoMdpConfig {
            w: s.w,
            rho_max: s.rho_max,
            end_on_trap: s.end_on_trap,
            reward: RewardName::Paper,
        }
    }
}

/// A PPO run's config (`--config run.toml`). Defaults: the paper's Table 1, and
/// Stable-Baselines3's PPO defaults where the table is silent (each said on its field).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// The seed of every random draw of the run.
    pub seed: u64,
    /// PPO iterations (Table 1: 700). May be raised when a run is resumed.
    pub iterations: usize,
    /// Whole episodes collected per iteration (Table 1: 10); each ends at acceptance, at the
    /// root's trap, or at the horizon.
    pub episodes_per_iteration: usize,
    /// The episode horizon (Table 1: 150).
    pub horizon: usize,
    /// Adam's learning rate for both networks (Table 1: 1e-4), constant (SB3's default).
    pub learning_rate: f64,
    /// Adam's ε (SB3 passes 1e-5 to PyTorch's Adam; β = (0.9, 0.999), PyTorch's defaults).
    pub adam_eps: f64,
    /// Discount γ (Table 1: 0.98).
    pub gamma: f64,
    /// GAE λ (Table 1: 0.98).
    pub gae_lambda: f64,
    /// Minibatch size (Table 1: 64); the last minibatch of an epoch holds the remainder, as in
    /// SB3.
    pub minibatch: usize,
    /// Passes over an iteration's samples (Table 1: 10), each in a fresh shuffled order.
    pub epochs: usize,
    /// PPO's clip range ε (Table 1: 0.2). The value function is not clipped (SB3's default).
    pub clip: f64,
    /// Value-loss coefficient (Table 1: 0.1).
    pub vf_coef: f64,
    /// Entropy coefficient (Table 1: 0.14).
    pub ent_coef: f64,
    /// Global gradient-norm bound over both networks' parameters (SB3: 0.5).
    pub max_grad_norm: f64,
    /// Stop an iteration's epochs at the first minibatch whose approximate KL exceeds 1.5 ×
    /// this, before its step (SB3's `target_kl`; SB3's default: none).
    pub target_kl: Option<f64>,
    /// Normalise advantages per minibatch (SB3: yes; unbiased std, + 1e-8).
    pub normalize_advantage: bool,
    /// At the horizon, bootstrap the last advantage with V(s_T) (the correct treatment of a
    /// time limit, and what SB3 does for a `TimeLimit.truncated` episode); at termination
    /// (acceptance, trap) the value after is 0. `false` treats truncation as termination.
    pub bootstrap_truncated: bool,
    /// Hidden widths of the policy's mean network (SPEC 9: 300, 200, 100, ReLU).
    pub policy_hidden: Vec<usize>,
    /// Hidden widths of the separate value network (SPEC 9: 300, 200, 100, ReLU).
    pub value_hidden: Vec<usize>,
    /// The initial log-std of the Gaussian policy (SB3: 0). Weights are orthogonal with gain
    /// √2 on hidden layers, 0.01 on the policy's output and 1 on the value's (SB3).
    pub log_std_init: f64,
    /// Lower bound on the log-std, applied after each step (not in SB3 or the paper: a
    /// departure to bound exploration; absent by default).
    pub log_std_min: Option<f64>,
    /// Upper bound on the log-std, applied after each step (a departure, as `log_std_min`).
    pub log_std_max: Option<f64>,
    /// How the automaton states enter the observation (the paper: integers).
    pub automaton_encoding: AutomatonEncoding,
    /// Hand the learner the sub-region centres relative to the agent (r_ij − p) instead of
    /// absolute (a departure from the paper, off by default: the same information, but a
    /// network no longer has to learn the differences; see tools/ppo-repro/README.md).
    pub relative_positions: bool,
    /// Append the task's guidance to the observation: ρ of the dense term for the current
    /// automaton states and its gradient with respect to the environment's observation
    /// (`Mdp::guidance`; a departure from the paper, off by default: it hands the learner the
    /// direction that the reward's dense term rewards).
    pub guidance: bool,
    /// Threads for rollouts and evaluation; 0 means `std::thread::available_parallelism`.
    /// Results do not depend on it. The update uses two threads (policy, value) when this
    /// allows more than one.
    pub threads: usize,
    /// Iterations between two checkpoints (one is always written after the last).
    pub checkpoint_every: usize,
    /// Evaluation episodes with the deterministic policy after training.
    pub eval_episodes: usize,
    /// The augmented MDP.
    pub mdp: PpoMdpConfig,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            seed: 0,
            iterations: 700,
            episodes_per_iteration: 10,
            horizon: 150,
            learning_rate: 1e-4,
            adam_eps: 1e-5,
            gamma: 0.98,
            gae_lambda: 0.98,
            minibatch: 64,
            epochs: 10,
            clip: 0.2,
            vf_coef: 0.1,
            ent_coef: 0.14,
            max_grad_norm: 0.5,
            target_kl: None,
            normalize_advantage: true,
            bootstrap_truncated: true,
            policy_hidden: vec![300, 200, 100],
            value_hidden: vec![300, 200, 100],
            log_std_init: 0.0,
            log_std_min: None,
            log_std_max: None,
            automaton_encoding: AutomatonEncoding::Integer,
            relative_positions: false,
            guidance: false,
            threads: 0,
            checkpoint_every: 10,
            eval_episodes: 50,
            mdp: PpoMdpConfig::default(),
        }
    }
}

/// The largest networks a config may ask for (the paper's have 3 layers, 8·10⁴ weights).
const MAX_HIDDEN_LAYERS: usize = 64;
const MAX_HIDDEN_WEIGHTS: usize = 50_000_000;

impl PpoConfig {
    /// Reads a TOML config; errors say which field is wrong.
    pub fn from_toml(name: &str, text: &str) -> Result<PpoConfig> {
        super::read_config(name, text, PpoConfig::check)
    }

    /// The config as TOML (what `config.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("configs serialize")
    }

    /// Checks every value's range.
    pub fn check(&self) -> Result<()> {
        let bad = |f: &str, why: &str| Err(Error::new(ErrorKind::Usage, format!("{f}: {why}")));
        let positive = [
            ("iterations", self.iterations),
            ("episodes_per_iteration", self.episodes_per_iteration),
            ("horizon", self.horizon),
            ("minibatch", self.minibatch),
            ("epochs", self.epochs),
            ("checkpoint_every", self.checkpoint_every),
            ("eval_episodes", self.eval_episodes),
        ];
        for (f, v) in positive {
            if v == 0 {
                return bad(f, "must be positive");
            }
        }
        if self.horizon > 100_000 {
            return bad("horizon", "must be at most 100000");
        }
        if self.episodes_per_iteration > 10_000 || self.eval_episodes > 100_000 {
            return bad(
                "episodes_per_iteration",
                "too many episodes (at most 10000 per iteration, 100000 evaluated)",
            );
        }
        if !(self.learning_rate > 0.0 && self.learning_rate <= 1.0) {
            return bad("learning_rate", "must be in (0, 1]");
        }
        if !(self.adam_eps > 0.0 && self.adam_eps <= 1.0) {
            return bad("adam_eps", "must be in (0, 1]");
        }
        for (f, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(f, "must be in [0, 1]");
            }
        }
        if !(self.clip > 0.0 && self.clip < 1.0) {
            return bad("clip", "must be in (0, 1)");
        }
        for (f, v) in [("vf_coef", self.vf_coef), ("ent_coef", self.ent_coef)] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return bad(f, "must be in [0, 100]");
            }
        }
        if self.target_kl.is_some_and(|t| !(t > 0.0 && t.is_finite())) {
            return bad("target_kl", "must be a positive number");
        }
        if !(self.max_grad_norm > 0.0 && self.max_grad_norm.is_finite()) {
            return bad("max_grad_norm", "must be a positive number");
        }
        for (f, h) in [("policy_hidden", &self.policy_hidden), ("value_hidden", &self.value_hidden)]
        {
            if h.is_empty() || h.iter().any(|&w| w == 0 || w > 4096) {
                return bad(f, "must list at least one width, each in 1..=4096");
            }
            // bounded memory: a network, its gradient and Adam's moments are 4 copies
            let weights: usize = h.windows(2).map(|p| p[0] * p[1]).sum();
            if h.len() > MAX_HIDDEN_LAYERS || weights > MAX_HIDDEN_WEIGHTS {
                return bad(
                    f,
                    &format!(
                        "at most {MAX_HIDDEN_LAYERS} layers and {MAX_HIDDEN_WEIGHTS} weights between them"
                    ),
                );
            }
        }
        if !(self.log_std_init.is_finite() && self.log_std_init.abs() <= 20.0) {
            return bad("log_std_init", "must be in [-20, 20]");
        }
        for (f, v) in [("log_std_min", self.log_std_min), ("log_std_max", self.log_std_max)] {
            if v.is_some_and(|v| !(v.is_finite() && v.abs() <= 20.0)) {
                return bad(f, "must be in [-20, 20]");
            }
        }
        if let (Some(lo), Some(hi)) = (self.log_std_min, self.log_std_max) {
            if lo > hi {
                return bad("log_std_min", "must not exceed log_std_max");
            }
        }
        if self.threads > 1024 {
            return bad("threads", "must be at most 1024 (0: all cores)");
        }
        if !(self.mdp.w >= 0.0 && self.mdp.w.is_finite()) {
            return bad("mdp.w", "must be a non-negative number");
        }
        if !(self.mdp.rho_max > 0.0 && self.mdp.rho_max.is_finite()) {
            return bad("mdp.rho_max", "must be positive");
        }
        Ok(())
    }

    fn settings(&self) -> Settings {
        let reward = self.mdp.reward.with_discount(self.gamma);
        Settings {
            w: self.mdp.w,
            rho_max: self.mdp.rho_max,
            end_on_trap: self.mdp.end_on_trap,
            horizon: self.horizon,
            reward,
        }
    }

    fn thread_count(&self) -> usize {
        if self.threads > 0 {
            self.threads
        } else {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        }
    }

    /// The same config with the fields that may change on resume (iterations) set as in
    /// `other`: two runs are the same run when these agree.
    fn same_run(&self, other: &PpoConfig) -> bool {
        let mut a = self.clone();
        a.iterations = other.iterations;
        a.threads = other.threads;
        a == *other
    }
}

/// One row of `metrics.csv`: the episodes of one iteration, and the update that followed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IterationRow {
    /// The episodes of the iteration, in the columns grid runs have too (`updates` counts
    /// iterations: one policy update each, the paper's x axis).
    #[serde(flatten)]
    pub episodes: MetricsRow,
    /// Gradient steps so far (minibatches, the one that stopped an update on `target_kl`
    /// included).
    pub gradient_steps: u64,
    /// The mean over the update's minibatches of the clipped surrogate loss.
    pub policy_loss: f64,
    /// The mean of mean((R − V)²).
    pub value_loss: f64,
    /// The policy's entropy after the update.
    pub entropy: f64,
    /// The mean of SB3's approximate KL.
    pub approx_kl: f64,
    /// The mean clip fraction.
    pub clip_fraction: f64,
    /// The mean standard deviation exp(log-std) after the update.
    pub action_std: f64,
}

const CSV_COLUMNS: &str =
    "gradient_steps,policy_loss,value_loss,entropy,approx_kl,clip_fraction,action_std";

impl IterationRow {
    fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{}\n",
            self.episodes.csv(),
            self.gradient_steps,
            self.policy_loss,
            self.value_loss,
            self.entropy,
            self.approx_kl,
            self.clip_fraction,
            self.action_std
        )
    }
}

/// The evaluation of a trained policy (`summary.json`, `tlc eval`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PpoSummary {
    /// The task trained on.
    pub task: String,
    /// Whether the task is hierarchical.
    pub hierarchical: bool,
    /// Evaluation episodes (deterministic policy: the mean action).
    pub episodes: usize,
    /// The fraction that succeeded.
    pub success_rate: f64,
    /// Their mean length.
    pub episode_length_mean: f64,
    /// Its standard deviation.
    pub episode_length_std: f64,
    /// Training iterations behind the evaluated policy.
    pub iterations: usize,
    /// Environment steps behind it.
    pub env_steps: u64,
}

/// A seed from the run's seed and counters (SplitMix64's finaliser over a running mix).
fn derive(seed: u64, a: u64, b: u64) -> u64 {
    let mut z = seed;
    for x in [a, b] {
        z = z
            .wrapping_add(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(x.wrapping_mul(0xd6e8_feb8_6659_fd93));
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
    }
    z
}

const STREAM_SHUFFLE: u64 = u64::MAX;
const STREAM_EVAL: u64 = u64::MAX - 1;
const STREAM_INIT: u64 = u64::MAX - 2;

/// The policy and value networks.
#[derive(Clone, Debug, PartialEq)]
pub struct Networks {
    /// The Gaussian policy.
    pub policy: GaussianPolicy<f32>,
    /// The value network.
    pub value: Mlp<f32>,
}

/// One episode's samples.
#[derive(Clone, Debug, Default)]
struct EpisodeData {
    obs: Vec<f32>,
    actions: Vec<f32>,
    log_probs: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f64>,
    /// V after the last step when it is bootstrapped, else 0.
    last_value: f32,
    success: bool,
    ret: f64,
    length: usize,
    finite: bool,
    /// The positions and automaton states visited, start included (when the worker records).
    positions: Vec<[f64; 2]>,
    automata: Vec<Vec<u32>>,
}

/// An episode step by step, with its layout (plots of the paper's Figure 5, diagnostics).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trajectory {
    /// The agent's positions, the start first.
    pub positions: Vec<[f64; 2]>,
    /// The automaton states after each position (children first, the root last).
    pub automaton_states: Vec<Vec<u32>>,
    /// The region centres.
    pub regions: [[f64; 2]; 3],
    /// The sub-region centres (r11, r12, r13, r21, r22, r31, r32).
    pub sub_regions: [[f64; 2]; 7],
    /// Whether the task was satisfied.
    pub success: bool,
}

/// A rollout worker: its own MDP and network buffers.
struct Worker {
    mdp: Mdp<Particle>,
    pws: Workspace<f32>,
    vws: Workspace<f32>,
    obs64: Vec<f64>,
    x: DMatrix<f32>,
    record: bool,
}

impl Worker {
    fn record(&self, data: &mut EpisodeData) {
        if self.record {
            data.positions.push(self.mdp.env().position());
            data.automata.push(self.mdp.automaton_states().to_vec());
        }
    }

    fn observe(&mut self, one_hot: bool, relative: bool, guidance: bool) {
        self.mdp.observe(&mut self.obs64, one_hot);
        if guidance {
            self.mdp.guidance(&mut self.obs64);
        }
        if relative {
            // px, py, vx, vy, then the sub-region centres' (x, y) pairs (SPEC 8.2)
            let (px, py) = (self.obs64[0], self.obs64[1]);
            for pair in self.obs64[4..4 + 2 * SUB_NAMES.len()].chunks_exact_mut(2) {
                pair[0] -= px;
                pair[1] -= py;
            }
        }
        fit(&mut self.x, self.obs64.len(), 1);
        for (x, &o) in self.x.as_mut_slice().iter_mut().zip(&self.obs64) {
            *x = o as f32;
        }
    }

    fn value(&mut self, nets: &Networks) -> f32 {
        nets.value.forward(&self.x, &mut self.vws)[(0, 0)]
    }

    /// One episode from the seed `seed`; `deterministic` takes the mean action and skips the
    /// value network.
    fn episode(
        &mut self,
        nets: &Networks,
        config: &PpoConfig,
        seed: u64,
        deterministic: bool,
    ) -> EpisodeData {
        let one_hot = config.automaton_encoding == AutomatonEncoding::OneHot;
        let mut rng = StdRng::seed_from_u64(seed);
        let mut data = EpisodeData { finite: true, ..EpisodeData::default() };
        let start = self.mdp.reset(&mut rng);
        self.record(&mut data);
        if start.terminated {
            data.success = self.mdp.root_accepts();
            return data;
        }
        let d = nets.policy.action_size();
        let mut action = vec![0f32; d];
        loop {
            self.observe(one_hot, config.relative_positions, config.guidance);
            let mean = nets.policy.mean.forward(&self.x, &mut self.pws);
            if deterministic {
                action.copy_from_slice(mean.as_slice());
            } else {
                nets.policy.sample(mean.as_slice(), &mut rng, &mut action);
                let lp = log_prob(&nets.policy.log_std, mean.as_slice(), &action);
                data.finite &= lp.is_finite();
                data.log_probs.push(lp);
                data.obs.extend_from_slice(self.x.as_slice());
                data.actions.extend_from_slice(&action);
                let v = self.value(nets);
                data.values.push(v);
            }
            let a = [f64::from(action[0]), f64::from(action[1])];
            let t = self.mdp.step(&a, &mut rng);
            self.record(&mut data);
            data.rewards.push(t.reward);
            data.ret += t.reward;
            data.length += 1;
            if t.end.terminated || t.end.truncated {
                data.success = t.success;
                if t.end.truncated
                    && !t.end.terminated
                    && config.bootstrap_truncated
                    && !deterministic
                {
                    self.observe(one_hot, config.relative_positions, config.guidance);
                    data.last_value = self.value(nets);
                }
                break;
            }
        }
        data.finite &= data.ret.is_finite() && data.last_value.is_finite();
        data
    }
}

/// A PPO learner on the particle world, one iteration at a time.
pub struct PpoTrainer {
    config: PpoConfig,
    task: String,
    hierarchical: bool,
    nets: Networks,
    adam_policy: Adam,
    adam_value: Adam,
    workers: Vec<Worker>,
    iteration: usize,
    env_steps: u64,
    gradient_steps: u64,
    rows: Vec<IterationRow>,
    csv: Vec<String>,
    obs_size: usize,
}

/// What one update measured.
#[derive(Clone, Copy, Debug, Default)]
struct UpdateStats {
    policy: PolicyStats,
    value_loss: f64,
    minibatches: u64,
    finite: bool,
}

/// The threshold of the particle world: the artifact's constant `th`, 0.1 when it has none.
fn threshold(artifact: &Artifact) -> f64 {
    artifact.consts.iter().find(|(n, _)| n == "th").map_or(0.1, |&(_, v)| v)
}

impl PpoTrainer {
    /// A fresh learner for `artifact`'s task `root` (by index), networks initialised from the
    /// config's seed.
    pub fn new(config: &PpoConfig, artifact: &Artifact, root: usize) -> Result<PpoTrainer> {
        config.check()?;
        if root >= artifact.tasks.len() {
            return Err(Error::new(ErrorKind::Usage, format!("no task {root} in the artifact")));
        }
        let th = threshold(artifact);
        let threads = config
            .thread_count()
            .min(config.episodes_per_iteration.max(config.eval_episodes))
            .max(1);
        // clones of one MDP share its dense guards: each is computed once for all the workers
        let mdp = Mdp::new(Particle::new(th)?, artifact, root, config.settings())?;
        let mut workers: Vec<Worker> = (0..threads)
            .map(|_| Worker {
                mdp: mdp.clone(),
                pws: Workspace::new(),
                vws: Workspace::new(),
                obs64: Vec::new(),
                x: DMatrix::zeros(0, 0),
                record: false,
            })
            .collect();
        let mut probe = Vec::new();
        workers[0].mdp.observe(&mut probe, config.automaton_encoding == AutomatonEncoding::OneHot);
        if config.guidance {
            workers[0].mdp.guidance(&mut probe);
        }
        let obs_size = probe.len();
        let mut rng = StdRng::seed_from_u64(derive(config.seed, STREAM_INIT, 0));
        let sizes = |hidden: &[usize], out: usize| {
            let mut s = vec![obs_size];
            s.extend_from_slice(hidden);
            s.push(out);
            s
        };
        let policy = GaussianPolicy::new(
            &sizes(&config.policy_hidden, 2),
            0.01,
            config.log_std_init,
            &mut rng,
        )?;
        let value =
            Mlp::new(&sizes(&config.value_hidden, 1), std::f64::consts::SQRT_2, 1.0, &mut rng)?;
        let adam_policy = Adam::new(&policy, config.learning_rate, config.adam_eps);
        let adam_value = Adam::new(&value, config.learning_rate, config.adam_eps);
        Ok(PpoTrainer {
            config: config.clone(),
            task: artifact.tasks[root].name.clone(),
            hierarchical: workers[0].mdp.is_hierarchical(),
            nets: Networks { policy, value },
            adam_policy,
            adam_value,
            workers,
            iteration: 0,
            env_steps: 0,
            gradient_steps: 0,
            rows: Vec::new(),
            csv: Vec::new(),
            obs_size,
        })
    }

    /// The networks.
    pub fn networks(&self) -> &Networks {
        &self.nets
    }

    /// Iterations done.
    pub fn iterations_done(&self) -> usize {
        self.iteration
    }

    /// The metrics rows so far.
    pub fn rows(&self) -> &[IterationRow] {
        &self.rows
    }

    /// The particle world's threshold th (the sub-regions' radius).
    pub fn threshold(&self) -> f64 {
        self.workers[0].mdp.env().th()
    }

    /// The observation width the networks read.
    pub fn observation_size(&self) -> usize {
        self.obs_size
    }

    /// Multiply-adds of one iteration's update, per sample and epoch: forward and the two
    /// backward products of both networks (the first layer's input gradient is not computed).
    pub fn update_macs_per_sample(&self) -> usize {
        let net = |m: &Mlp<f32>| {
            let first = m.layers()[0].w.len();
            3 * m.macs_per_sample() - first
        };
        net(&self.nets.policy.mean) + net(&self.nets.value)
    }

    /// Runs `seeds.len()` episodes on the workers, in parallel; results in seed order.
    fn episodes(&mut self, seeds: &[u64], deterministic: bool) -> Vec<EpisodeData> {
        let n = self.workers.len().min(seeds.len()).max(1);
        let nets = &self.nets;
        let config = &self.config;
        let mut out: Vec<EpisodeData> = vec![EpisodeData::default(); seeds.len()];
        if n == 1 {
            for (slot, &s) in out.iter_mut().zip(seeds) {
                *slot = self.workers[0].episode(nets, config, s, deterministic);
            }
            return out;
        }
        std::thread::scope(|scope| {
            let handles: Vec<_> = self.workers[..n]
                .iter_mut()
                .enumerate()
                .map(|(t, w)| {
                    scope.spawn(move || {
                        (t..seeds.len())
                            .step_by(n)
                            .map(|e| (e, w.episode(nets, config, seeds[e], deterministic)))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for h in handles {
                for (e, d) in h.join().expect("a rollout thread does not panic") {
                    out[e] = d;
                }
            }
        });
        out
    }

    /// Collects one iteration's episodes without learning from them (benchmarks: an
    /// iteration's cost less this is the update's); returns the number of steps.
    pub fn rollout_only(&mut self) -> usize {
        let i = self.iteration as u64;
        let seeds: Vec<u64> = (0..self.config.episodes_per_iteration as u64)
            .map(|e| derive(self.config.seed, i, e))
            .collect();
        self.episodes(&seeds, false).iter().map(|e| e.length).sum()
    }

    /// Multiply-adds of one rollout step (the policy's and the value's forward passes).
    pub fn rollout_macs_per_step(&self) -> usize {
        self.nets.policy.mean.macs_per_sample() + self.nets.value.macs_per_sample()
    }

    /// One iteration: collect the episodes, update both networks. Returns the metrics row;
    /// a loss, parameter or sample that is not finite is an error, and leaves the learner as
    /// it was after the previous iteration.
    pub fn iteration(&mut self) -> Result<IterationRow> {
        let i = self.iteration as u64;
        let seeds: Vec<u64> = (0..self.config.episodes_per_iteration as u64)
            .map(|e| derive(self.config.seed, i, e))
            .collect();
        let episodes = self.episodes(&seeds, false);
        if episodes.iter().any(|e| !e.finite) {
            return Err(self.not_finite("a sampled action, its log-probability or a return"));
        }
        let lengths: Vec<f64> = episodes.iter().map(|e| e.length as f64).collect();
        let (lm, ls) = mean_std(&lengths);
        let steps: usize = episodes.iter().map(|e| e.length).sum();
        let returns: Vec<f64> = episodes.iter().map(|e| e.ret).collect();
        let successes = episodes.iter().filter(|e| e.success).count();
        let before = (self.nets.clone(), self.adam_policy.clone(), self.adam_value.clone());
        let stats = if steps > 0 {
            self.update(&episodes)
        } else {
            UpdateStats { finite: true, ..Default::default() }
        };
        let finite = stats.finite && self.nets.policy.all_finite() && self.nets.value.all_finite();
        if !finite {
            (self.nets, self.adam_policy, self.adam_value) = before;
            return Err(self.not_finite("a loss or a parameter"));
        }
        self.iteration += 1;
        self.env_steps += steps as u64;
        self.gradient_steps += stats.minibatches;
        let mb = stats.minibatches.max(1) as f64;
        let stds: Vec<f64> = self.nets.policy.log_std.iter().map(|s| f64::from(*s).exp()).collect();
        let row = IterationRow {
            episodes: MetricsRow {
                updates: self.iteration as u64,
                env_steps: self.env_steps,
                episodes: episodes.len(),
                episode_length_mean: lm,
                episode_length_std: ls,
                success_fraction: successes as f64 / episodes.len() as f64,
                mean_return: mean_std(&returns).0,
            },
            gradient_steps: self.gradient_steps,
            policy_loss: stats.policy.surrogate / mb,
            value_loss: stats.value_loss / mb,
            entropy: f64::from(self.nets.policy.entropy()),
            approx_kl: stats.policy.approx_kl / mb,
            clip_fraction: stats.policy.clip_fraction / mb,
            action_std: mean_std(&stds).0,
        };
        self.csv.push(row.csv());
        self.rows.push(row.clone());
        Ok(row)
    }

    fn not_finite(&self, what: &str) -> Error {
        Error::new(
            ErrorKind::Diverged,
            format!("training diverged at iteration {}: {what} is not finite", self.iteration + 1),
        )
        .with_help("the last good checkpoint is kept; lower learning_rate or ent_coef, or bound the log-std (log_std_max)")
    }

    /// GAE over each episode, then `epochs` passes of shuffled minibatches.
    fn update(&mut self, episodes: &[EpisodeData]) -> UpdateStats {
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

    /// Evaluates the current policy (the mean action) on `episodes` episodes drawn from the
    /// run's evaluation stream.
    pub fn evaluate(&mut self, episodes: usize) -> PpoSummary {
        let seeds: Vec<u64> =
            (0..episodes as u64).map(|e| derive(self.config.seed, STREAM_EVAL, e)).collect();
        let results = self.episodes(&seeds, true);
        let lengths: Vec<f64> = results.iter().map(|e| e.length as f64).collect();
        let (lm, ls) = mean_std(&lengths);
        PpoSummary {
            task: self.task.clone(),
            hierarchical: self.hierarchical,
            episodes,
            success_rate: results.iter().filter(|e| e.success).count() as f64
                / episodes.max(1) as f64,
            episode_length_mean: lm,
            episode_length_std: ls,
            iterations: self.iteration,
            env_steps: self.env_steps,
        }
    }

    /// Evaluation episode `episode` (of the stream [`PpoTrainer::evaluate`] draws from) with
    /// the deterministic policy, step by step.
    pub fn trajectory(&mut self, episode: usize) -> Trajectory {
        let seed = derive(self.config.seed, STREAM_EVAL, episode as u64);
        let w = &mut self.workers[0];
        w.record = true;
        let data = w.episode(&self.nets, &self.config, seed, true);
        w.record = false;
        let env = w.mdp.env();
        Trajectory {
            positions: data.positions,
            automaton_states: data.automata,
            regions: *env.regions(),
            sub_regions: *env.sub_regions(),
            success: data.success,
        }
    }

    /// The learner's state as checkpoint JSON (exact: tensors as f32 bit patterns).
    pub fn checkpoint_json(&self) -> String {
        let c = Checkpoint {
            format: CHECKPOINT_FORMAT.into(),
            version: CHECKPOINT_VERSION,
            task: self.task.clone(),
            iteration: self.iteration,
            env_steps: self.env_steps,
            gradient_steps: self.gradient_steps,
            policy: bits(&self.nets.policy),
            value: bits(&self.nets.value),
            adam_policy: AdamBits::of(&self.adam_policy),
            adam_value: AdamBits::of(&self.adam_value),
            metrics: self.csv.clone(),
        };
        serde_json::to_string(&c).expect("checkpoints serialize")
    }

    /// Restores the state of [`PpoTrainer::checkpoint_json`] (same config and artifact).
    pub fn restore(&mut self, name: &str, json: &str) -> Result<()> {
        let bad = |why: String| Error::new(ErrorKind::Usage, format!("{name}: {why}"));
        let c: Checkpoint =
            serde_json::from_str(json).map_err(|e| bad(format!("not a checkpoint: {e}")))?;
        if c.format != CHECKPOINT_FORMAT || c.version != CHECKPOINT_VERSION {
            return Err(bad(format!("unknown format `{}` version {}", c.format, c.version)));
        }
        if c.task != self.task {
            return Err(bad(format!("trained on task `{}`, not `{}`", c.task, self.task)));
        }
        if c.metrics.len() != c.iteration {
            return Err(bad("metrics and iteration count disagree".into()));
        }
        let mut nets = self.nets.clone();
        unbits(&mut nets.policy, &c.policy).map_err(|w| bad(format!("policy: {w}")))?;
        unbits(&mut nets.value, &c.value).map_err(|w| bad(format!("value: {w}")))?;
        let ap = c
            .adam_policy
            .restore(&self.adam_policy)
            .map_err(|w| bad(format!("adam_policy: {w}")))?;
        let av =
            c.adam_value.restore(&self.adam_value).map_err(|w| bad(format!("adam_value: {w}")))?;
        self.nets = nets;
        self.adam_policy = ap;
        self.adam_value = av;
        self.iteration = c.iteration;
        self.env_steps = c.env_steps;
        self.gradient_steps = c.gradient_steps;
        self.csv = c.metrics;
        self.rows.clear();
        Ok(())
    }

    /// `metrics.csv` as it stands.
    pub fn metrics_csv(&self) -> String {
        let mut s = format!("{},{CSV_COLUMNS}\n", MetricsRow::CSV_HEADER);
        self.csv.iter().for_each(|l| s.push_str(l));
        s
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
    grad: GaussianPolicy<f32>,
    stats: PolicyStats,
    finite: bool,
}

impl PolicyHalf {
    fn new(policy: &GaussianPolicy<f32>) -> PolicyHalf {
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
        policy: &GaussianPolicy<f32>,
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
        (self.grad.square_norm(), s.approx_kl)
    }

    fn apply(
        &mut self,
        policy: &mut GaussianPolicy<f32>,
        adam: &mut Adam,
        k: Option<f32>,
        lo: Option<f32>,
        hi: Option<f32>,
    ) {
        if let Some(k) = k {
            self.grad.scale(k);
        }
        adam.step(policy, &self.grad);
        for s in policy.log_std.iter_mut() {
            if let Some(lo) = lo {
                *s = s.max(lo);
            }
            if let Some(hi) = hi {
                *s = s.min(hi);
            }
        }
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

const CHECKPOINT_FORMAT: &str = "tlc-ppo-checkpoint";
const CHECKPOINT_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct AdamBits {
    t: u64,
    m: Vec<Vec<u32>>,
    v: Vec<Vec<u32>>,
}

impl AdamBits {
    fn of(a: &Adam) -> AdamBits {
        let b =
            |x: &Vec<Vec<f32>>| x.iter().map(|t| t.iter().map(|f| f.to_bits()).collect()).collect();
        AdamBits { t: a.t, m: b(&a.m), v: b(&a.v) }
    }

    fn restore(&self, like: &Adam) -> std::result::Result<Adam, String> {
        let shape = |x: &Vec<Vec<u32>>, y: &Vec<Vec<f32>>| {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.len() == b.len())
        };
        if !shape(&self.m, &like.m) || !shape(&self.v, &like.v) {
            return Err("moments do not fit the networks of the config".into());
        }
        let f = |x: &Vec<Vec<u32>>| {
            x.iter().map(|t| t.iter().map(|&b| f32::from_bits(b)).collect()).collect()
        };
        Ok(Adam { t: self.t, m: f(&self.m), v: f(&self.v), ..like.clone() })
    }
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    version: u32,
    task: String,
    iteration: usize,
    env_steps: u64,
    gradient_steps: u64,
    policy: Vec<Vec<u32>>,
    value: Vec<Vec<u32>>,
    adam_policy: AdamBits,
    adam_value: AdamBits,
    /// The lines of metrics.csv so far, as written.
    metrics: Vec<String>,
}

fn bits(p: &dyn Params<f32>) -> Vec<Vec<u32>> {
    p.tensors().iter().map(|t| t.iter().map(|f| f.to_bits()).collect()).collect()
}

fn unbits(p: &mut dyn Params<f32>, b: &[Vec<u32>]) -> std::result::Result<(), String> {
    let mut tensors = p.tensors_mut();
    if tensors.len() != b.len() || tensors.iter().zip(b).any(|(t, b)| t.len() != b.len()) {
        return Err("tensors do not fit the networks of the config".into());
    }
    for (t, b) in tensors.iter_mut().zip(b) {
        for (x, &bits) in t.iter_mut().zip(b) {
            *x = f32::from_bits(bits);
        }
    }
    Ok(())
}

fn io_error(path: &Path, e: std::io::Error) -> Error {
    Error::new(ErrorKind::Io, format!("cannot write `{}`: {e}", path.display()))
}

/// `dir/name` as messages show it.
fn shown(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

fn read(dir: &Path, name: &str) -> Result<String> {
    let path = dir.join(name);
    std::fs::read_to_string(&path).map_err(|e| {
        Error::new(ErrorKind::Io, format!("cannot read `{}`: {e}", path.display()))
            .with_help("is it the directory of a `tlc train --env particle --algo ppo` run?")
    })
}

/// Trains `artifact`'s task `root` (by index, e.g. `artifact.select_task(name)?.index()`) with
/// PPO on the particle world, writing the run directory `out` (see the module documentation).
/// `progress` sees each iteration's row.
///
/// With `resume`, the run continues from `out/checkpoint.json` (if there is none, it starts
/// afresh): `config` must be the saved run's except for `iterations`, which may be raised, and
/// `threads`; the finished directory is then byte for byte the uninterrupted run's.
///
/// A loss, parameter or sample that is not finite stops the run with an error; the last good
/// checkpoint stays in place.
pub fn train_particle(
    config: &PpoConfig,
    artifact: &Artifact,
    root: usize,
    out: &Path,
    resume: bool,
    progress: &mut dyn FnMut(&IterationRow),
) -> Result<PpoSummary> {
    let mut trainer = PpoTrainer::new(config, artifact, root)?;
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    let checkpoint = out.join("checkpoint.json");
    if resume && checkpoint.exists() {
        let saved = PpoConfig::from_toml(&shown(out, "config.toml"), &read(out, "config.toml")?)?;
        if !saved.same_run(config) {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("`{}` holds a run with another config", out.display()),
            )
            .with_help("only `iterations` (and `threads`) may change on resume; run without --config to reuse the saved one"));
        }
        trainer.restore(&shown(out, "checkpoint.json"), &read(out, "checkpoint.json")?)?;
        if trainer.iterations_done() > config.iterations {
            return Err(Error::new(
                ErrorKind::Usage,
                format!(
                    "the checkpoint is at iteration {}, past iterations = {}",
                    trainer.iterations_done(),
                    config.iterations
                ),
            ));
        }
    }
    write_atomic(out, "config.toml", &config.to_toml())?;
    write_atomic(out, "fsa.json", &artifact.to_json())?;
    write_atomic(out, "task.txt", &format!("{}\n", artifact.tasks[root].name))?;
    while trainer.iterations_done() < config.iterations {
        let row = trainer.iteration()?;
        progress(&row);
        let done = trainer.iterations_done();
        if done % config.checkpoint_every == 0 || done == config.iterations {
            write_atomic(out, "metrics.csv", &trainer.metrics_csv())?;
            write_atomic(out, "checkpoint.json", &trainer.checkpoint_json())?;
        }
    }
    write_atomic(out, "metrics.csv", &trainer.metrics_csv())?;
    write_atomic(out, "checkpoint.json", &trainer.checkpoint_json())?;
    let summary = trainer.evaluate(config.eval_episodes);
    let json = serde_json::to_string_pretty(&summary).expect("summaries serialize");
    write_atomic(out, "summary.json", &format!("{json}\n"))?;
    super::particle_plots::write(out)?;
    Ok(summary)
}

/// Loads a run directory: its config, artifact and task index.
pub fn load_run(dir: &Path) -> Result<(PpoConfig, Artifact, usize)> {
    let config = PpoConfig::from_toml(&shown(dir, "config.toml"), &read(dir, "config.toml")?)?;
    let fsa = read(dir, "fsa.json")?;
    let artifact =
        Artifact::from_json(&Source::new(dir.join("fsa.json").display().to_string(), fsa))?;
    let task = read(dir, "task.txt")?;
    let root = artifact.select_task(Some(task.trim_end()))?.index();
    Ok((config, artifact, root))
}

/// Continues the run in `dir` from its last checkpoint with its saved config, up to
/// `iterations` when given (else the saved count).
pub fn resume_particle(
    dir: &Path,
    iterations: Option<usize>,
    progress: &mut dyn FnMut(&IterationRow),
) -> Result<PpoSummary> {
    let (mut config, artifact, root) = load_run(dir)?;
    if let Some(n) = iterations {
        config.iterations = n;
    }
    train_particle(&config, &artifact, root, dir, true, progress)
}

/// Opens the run in `dir` at its last checkpoint (for evaluation, trajectories, plots).
pub fn open_run(dir: &Path) -> Result<PpoTrainer> {
    let (config, artifact, root) = load_run(dir)?;
    let mut trainer = PpoTrainer::new(&config, &artifact, root)?;
    trainer.restore(&shown(dir, "checkpoint.json"), &read(dir, "checkpoint.json")?)?;
    Ok(trainer)
}

/// Evaluates the last checkpoint of the run in `dir` over `episodes` episodes with the
/// deterministic policy (the mean action), from the run's evaluation stream (the first
/// `eval_episodes` are `summary.json`'s).
pub fn evaluate(dir: &Path, episodes: usize) -> Result<PpoSummary> {
    if episodes == 0 || episodes > 100_000 {
        return Err(Error::new(ErrorKind::Usage, "--episodes must be in 1..=100000"));
    }
    Ok(open_run(dir)?.evaluate(episodes))
}
