//! Learners over the augmented MDP of any environment: tabular Q-learning over a finite one
//! ([`qlearn`]) and PPO with GAE over any ([`ppo`]; a Gaussian policy for box actions, a
//! categorical one for discrete actions). What every learner reports is written once here: a
//! [`MetricsRow`] per window of training, with environment steps as the common axis.

pub mod ppo;
pub mod qlearn;

use serde::Serialize;

/// One row of metrics: the episodes that ended in the last `log_every` updates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricsRow {
    /// Policy updates so far (Q-learning: updates; PPO: iterations).
    pub updates: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Episodes that ended in this window.
    pub episodes: usize,
    /// Their mean length.
    pub episode_length_mean: f64,
    /// Its standard deviation.
    pub episode_length_std: f64,
    /// The fraction that succeeded.
    pub success_fraction: f64,
    /// Their mean return.
    pub mean_return: f64,
}

impl MetricsRow {
    /// The CSV header of these columns (no newline).
    pub const CSV_HEADER: &'static str =
        "updates,env_steps,episodes,episode_length_mean,episode_length_std,success_fraction,mean_return";

    /// The row's CSV cells (no newline).
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{}",
            self.updates,
            self.env_steps,
            self.episodes,
            self.episode_length_mean,
            self.episode_length_std,
            self.success_fraction,
            self.mean_return
        )
    }
}

/// Mean and population standard deviation.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}
