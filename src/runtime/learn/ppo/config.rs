//! A PPO run's config: the paper's Table 1 by default, Stable-Baselines3's PPO defaults where
//! the table is silent (each said on its field), every value checked before training.

use serde::{Deserialize, Serialize};

use crate::error::{Error, ErrorKind, Result};
use crate::runtime::mdp::{MdpConfig, Settings, MAX_HORIZON};

/// How the automaton states are appended to the environment's observation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AutomatonEncoding {
    /// One number per automaton, its state index (the paper's).
    Integer,
    /// One block per automaton, 1 at its state and 0 elsewhere (SPEC 7's option).
    OneHot,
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
    /// The episode horizon, where configs before the one `[mdp]` table set it (read, and moved
    /// to `mdp.horizon`); new configs set `[mdp] horizon` (unset: the world's, 150 for the
    /// particle world as in Table 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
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
    /// Particle world: hand the learner the sub-region centres relative to the agent
    /// (r_ij − p) instead of absolute (a departure from the paper, off by default:
    /// [`crate::runtime::env::particle::Particle::relative_positions`]).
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
    pub mdp: MdpConfig,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            seed: 0,
            iterations: 700,
            episodes_per_iteration: 10,
            horizon: None,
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
            mdp: MdpConfig::default(),
        }
    }
}

/// The largest networks a config may ask for (the paper's have 3 layers, 8·10⁴ weights).
const MAX_HIDDEN_LAYERS: usize = 64;
const MAX_HIDDEN_WEIGHTS: usize = 50_000_000;

impl PpoConfig {
    /// Reads a TOML config; errors say which field is wrong. What it leaves out is
    /// [`PpoConfig::default`]'s (the paper's Table 1).
    pub fn from_toml(name: &str, text: &str) -> Result<PpoConfig> {
        PpoConfig::from_toml_over(name, text, &PpoConfig::default())
    }

    /// Reads a TOML config whose left-out fields, in any table, are `defaults`' (a world's
    /// defaults, `run::ppo::World::ppo_defaults`).
    pub fn from_toml_over(name: &str, text: &str, defaults: &PpoConfig) -> Result<PpoConfig> {
        let mut config = crate::config::read_config_over(name, text, defaults, PpoConfig::check)?;
        if let Some(h) = config.horizon.take() {
            config.mdp.horizon = Some(h);
        }
        Ok(config)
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
        if let Some(h) = self.horizon {
            if h == 0 || h > MAX_HORIZON {
                return bad("horizon", &format!("must be in 1..={MAX_HORIZON}"));
            }
            if self.mdp.horizon.is_some_and(|m| m != h) {
                return bad("horizon", "is set twice, here and as mdp.horizon: keep mdp.horizon");
            }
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
        self.mdp.check()
    }

    /// The augmented MDP's settings, with `default_horizon` (the world's) unless the config
    /// sets one.
    pub fn settings(&self, default_horizon: usize) -> Settings {
        let mut mdp = self.mdp;
        if let Some(h) = self.horizon {
            mdp.horizon.get_or_insert(h);
        }
        mdp.settings(self.gamma, default_horizon)
    }

    pub(super) fn thread_count(&self) -> usize {
        if self.threads > 0 {
            self.threads
        } else {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        }
    }

    /// The same config with the fields that may change on resume (iterations) set as in
    /// `other`: two runs are the same run when these agree.
    pub fn same_run(&self, other: &PpoConfig) -> bool {
        let mut a = self.clone();
        a.iterations = other.iterations;
        a.threads = other.threads;
        a == *other
    }
}
