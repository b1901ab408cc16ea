//! PPO-clip with GAE (Schulman et al.; SPEC 9) over the augmented MDP of any environment: a
//! Gaussian policy for box actions, a categorical one for discrete actions, and a separate
//! value network. What the algorithm shares with every learner (metrics rows) is in
//! [`super`]; run directories, resume and plots are the run layer's
//! ([`crate::runtime::run::ppo`]).
//!
//! - [`config`]: the hyperparameters, checked;
//! - [`rollout`]: parallel, reproducible episodes;
//! - [`update`]: GAE and the epochs of minibatches, the policy and value halves on two threads;
//! - [`loss`]: the clipped surrogate and value losses and their gradients;
//! - [`checkpoint`]: the learner's exact state as JSON.
//!
//! # Reproducibility
//!
//! Every random draw derives from the run's seed and a counter: the networks' initialisation
//! from the seed; episode e of iteration i from (seed, i, e); the minibatch shuffles of
//! iteration i from (seed, i); evaluation episode e from (seed, e) in a stream of its own. So a
//! run does not depend on how many threads collect its episodes, and a checkpoint needs no RNG
//! state: the iteration count is enough, and a resumed run writes the same bytes as an
//! uninterrupted one.

mod checkpoint;
pub mod config;
pub mod loss;
mod rollout;
mod update;

use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::Serialize;

pub use self::config::{AutomatonEncoding, PpoConfig};
pub use self::rollout::PolicyAction;
use self::rollout::{EpisodeData, Worker};
use self::update::UpdateStats;
use super::{mean_std, MetricsRow};
use crate::error::{Error, ErrorKind, Result};
use crate::nn::adam::Adam;
use crate::nn::categorical::CategoricalPolicy;
use crate::nn::gaussian::GaussianPolicy;
use crate::nn::mlp::Mlp;
use crate::nn::policy::Policy;
use crate::nn::Params;
use crate::runtime::env::{ActionSpace, Env};
use crate::runtime::mdp::Mdp;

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
    /// Evaluation episodes (deterministic policy: the mean action, or the most probable).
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
pub(crate) fn derive(seed: u64, a: u64, b: u64) -> u64 {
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
    /// The policy: Gaussian for box actions, categorical for discrete ones.
    pub policy: Policy<f32>,
    /// The value network.
    pub value: Mlp<f32>,
}

/// An episode of the deterministic policy step by step (plots, diagnostics).
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRecord {
    /// The environment's observation at each step, the start first.
    pub observations: Vec<Vec<f64>>,
    /// The automaton states after each observation (children first, the root last).
    pub automaton_states: Vec<Vec<u32>>,
    /// Whether the task was satisfied.
    pub success: bool,
}

/// A PPO learner over the augmented MDP of an environment `E`, one iteration at a time.
pub struct PpoTrainer<E: Env> {
    config: PpoConfig,
    task: String,
    hierarchical: bool,
    nets: Networks,
    adam_policy: Adam,
    adam_value: Adam,
    workers: Vec<Worker<E>>,
    iteration: usize,
    env_steps: u64,
    gradient_steps: u64,
    rows: Vec<IterationRow>,
    csv: Vec<String>,
    obs_size: usize,
}

impl<E> PpoTrainer<E>
where
    E: Env + Clone + Send,
    E::Action: PolicyAction,
{
    /// A fresh learner on `mdp` (built with [`PpoConfig::settings`]) for the task named
    /// `task`, networks initialised from the config's seed: a Gaussian policy over a box
    /// action space, a categorical one over a discrete one.
    pub fn new(config: &PpoConfig, mdp: Mdp<E>, task: &str) -> Result<PpoTrainer<E>> {
        config.check()?;
        let space = mdp.env().action_space();
        E::Action::check(&space)?;
        let threads = config
            .thread_count()
            .min(config.episodes_per_iteration.max(config.eval_episodes))
            .max(1);
        // clones of one MDP share its dense guards: each is computed once for all the workers
        let mut workers: Vec<Worker<E>> = (0..threads).map(|_| Worker::new(mdp.clone())).collect();
        let obs_size = workers[0].observation_size(config);
        let mut rng = StdRng::seed_from_u64(derive(config.seed, STREAM_INIT, 0));
        let sizes = |hidden: &[usize], out: usize| {
            let mut s = vec![obs_size];
            s.extend_from_slice(hidden);
            s.push(out);
            s
        };
        let policy = match space {
            ActionSpace::Box { low, .. } => Policy::Gaussian(GaussianPolicy::new(
                &sizes(&config.policy_hidden, low.len()),
                0.01,
                config.log_std_init,
                &mut rng,
            )?),
            ActionSpace::Discrete(n) => Policy::Categorical(CategoricalPolicy::new(
                &sizes(&config.policy_hidden, n),
                0.01,
                &mut rng,
            )?),
        };
        let value =
            Mlp::new(&sizes(&config.value_hidden, 1), std::f64::consts::SQRT_2, 1.0, &mut rng)?;
        let adam_policy = Adam::new(&policy, config.learning_rate, config.adam_eps);
        let adam_value = Adam::new(&value, config.learning_rate, config.adam_eps);
        Ok(PpoTrainer {
            config: config.clone(),
            task: task.to_string(),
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

    /// The environment of the first worker, as the last episode it ran left it (after
    /// [`PpoTrainer::record`], that episode's).
    pub fn env(&self) -> &E {
        self.workers[0].mdp.env()
    }

    /// The task trained on.
    pub fn task(&self) -> &str {
        &self.task
    }

    /// Whether the task is hierarchical.
    pub fn is_hierarchical(&self) -> bool {
        self.hierarchical
    }

    /// The config.
    pub fn config(&self) -> &PpoConfig {
        &self.config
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
        net(self.nets.policy.net()) + net(&self.nets.value)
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
        self.nets.policy.net().macs_per_sample() + self.nets.value.macs_per_sample()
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
        let entropy = match self.nets.policy.state_entropy() {
            Some(h) => f64::from(h),
            None => stats.policy.entropy / mb,
        };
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
            entropy,
            approx_kl: stats.policy.approx_kl / mb,
            clip_fraction: stats.policy.clip_fraction / mb,
            action_std: self.nets.policy.mean_std(),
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
    /// the deterministic policy, step by step; [`PpoTrainer::env`] is then its environment.
    pub fn record(&mut self, episode: usize) -> EpisodeRecord {
        let seed = derive(self.config.seed, STREAM_EVAL, episode as u64);
        let w = &mut self.workers[0];
        w.record = true;
        let data = w.episode(&self.nets, &self.config, seed, true);
        w.record = false;
        EpisodeRecord {
            observations: data.observations,
            automaton_states: data.automata,
            success: data.success,
        }
    }

    /// `metrics.csv` as it stands.
    pub fn metrics_csv(&self) -> String {
        let mut s = format!("{},{CSV_COLUMNS}\n", MetricsRow::CSV_HEADER);
        self.csv.iter().for_each(|l| s.push_str(l));
        s
    }
}
