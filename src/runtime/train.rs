//! Training runs on the grid: a checked config, the loop, and the files of a run directory
//! (SPEC 9): `config.toml` (the config actually used), `metrics.csv`, `summary.json` and the
//! learned Q-table (`qtable.json`).

use std::path::Path;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::grid::Grid;
use super::mdp::{Mdp, Reward, Settings};
use super::qlearn::{self, mean_std, QConfig};
use crate::artifact::Artifact;
use crate::error::{Error, ErrorKind, Result};

/// The reward, as a config names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardName {
    /// Equation 7 (flat) or 11 (hierarchical).
    Paper,
    /// Potential-based shaping (SPEC 7), with the learner's discount.
    Potential,
    /// Potential-based shaping that also counts automaton progress ([`Reward::Progress`]).
    Progress,
}

/// The augmented MDP's settings in a config.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MdpConfig {
    /// Weight w of the dense term.
    pub w: f64,
    /// ρ_max.
    pub rho_max: f64,
    /// Whether the root's trap ends an episode.
    pub end_on_trap: bool,
    /// Episode horizon.
    pub horizon: usize,
    /// The reward.
    pub reward: RewardName,
}

impl Default for MdpConfig {
    fn default() -> Self {
        let s = Settings::default();
        MdpConfig {
            w: s.w,
            rho_max: s.rho_max,
            end_on_trap: s.end_on_trap,
            horizon: s.horizon,
            reward: RewardName::Paper,
        }
    }
}

/// A grid training run's config (`--config run.toml`; every field has the paper's default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridConfig {
    /// The seed of every random draw of the run.
    pub seed: u64,
    /// The grid's side.
    pub size: i64,
    /// Greedy evaluation episodes after training.
    pub eval_episodes: usize,
    /// The augmented MDP.
    pub mdp: MdpConfig,
    /// Q-learning.
    pub q: QConfig,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig {
            seed: 0,
            size: 9,
            eval_episodes: 50,
            mdp: MdpConfig::default(),
            q: QConfig::default(),
        }
    }
}

impl GridConfig {
    /// Reads a TOML config; errors say which field is wrong.
    pub fn from_toml(name: &str, text: &str) -> Result<GridConfig> {
        let config: GridConfig = toml::from_str(text).map_err(|e| {
            Error::new(ErrorKind::Usage, format!("{name}: {}", e.to_string().trim_end()))
        })?;
        config.check()?;
        Ok(config)
    }

    /// Checks every value's range.
    pub fn check(&self) -> Result<()> {
        let bad = |f: &str, why: &str| Err(Error::new(ErrorKind::Usage, format!("{f}: {why}")));
        if !(2..=64).contains(&self.size) {
            return bad("size", "must be in 2..=64");
        }
        if self.eval_episodes == 0 {
            return bad("eval_episodes", "must be positive");
        }
        if !(self.mdp.w >= 0.0 && self.mdp.w.is_finite()) {
            return bad("mdp.w", "must be a non-negative number");
        }
        if !(self.mdp.rho_max > 0.0 && self.mdp.rho_max.is_finite()) {
            return bad("mdp.rho_max", "must be positive");
        }
        if self.mdp.horizon == 0 {
            return bad("mdp.horizon", "must be positive");
        }
        self.q.check()
    }

    fn settings(&self) -> Settings {
        let reward = match self.mdp.reward {
            RewardName::Paper => Reward::Paper,
            RewardName::Potential => Reward::Potential { gamma: self.q.gamma },
            RewardName::Progress => Reward::Progress { gamma: self.q.gamma },
        };
        Settings {
            w: self.mdp.w,
            rho_max: self.mdp.rho_max,
            end_on_trap: self.mdp.end_on_trap,
            horizon: self.mdp.horizon,
            reward,
        }
    }
}

/// The evaluation of a trained policy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The task trained on.
    pub task: String,
    /// Whether the task is hierarchical.
    pub hierarchical: bool,
    /// Evaluation episodes (greedy, from starts drawn with the run's seed).
    pub episodes: usize,
    /// The fraction that succeeded.
    pub success_rate: f64,
    /// Their mean length.
    pub episode_length_mean: f64,
    /// Its standard deviation.
    pub episode_length_std: f64,
    /// The mean of (length − shortest satisfying length from the same start), over the
    /// successful episodes.
    pub optimality_gap_mean: f64,
    /// Policy updates made.
    pub updates: u64,
}

/// Trains on `artifact`'s task `root` and writes the run directory `out`; `progress` sees each
/// metrics row.
pub fn train_grid(
    artifact: &Artifact,
    root: usize,
    config: &GridConfig,
    out: &Path,
    mut progress: impl FnMut(&qlearn::MetricsRow),
) -> Result<Summary> {
    config.check()?;
    let preds = artifact.preds.clone();
    let var = |name: &str| artifact.vars.iter().position(|v| v == name);
    let (vx, vy) = (var("x"), var("y"));
    let grid = Grid::new(config.size, |x, y| {
        preds.iter().all(|p| {
            !p.eval(&|v| {
                if Some(v.index()) == vx {
                    x
                } else if Some(v.index()) == vy {
                    y
                } else {
                    f64::NAN
                }
            })
            .0
        })
    });
    let mut mdp = Mdp::new(grid, artifact, root, config.settings())?;
    let (q, rows) = qlearn::train(&mut mdp, &config.q, config.seed, &mut progress)?;
    let mut rng = StdRng::seed_from_u64(config.seed ^ 0x5eed_e7a1);
    let starts = mdp.env().starts().to_vec();
    let episodes: Vec<qlearn::Episode> = (0..config.eval_episodes)
        .map(|_| {
            let start = starts[rng.gen_range(0..starts.len())];
            qlearn::greedy_episode(&mut mdp, &q, start, &mut rng)
        })
        .collect();
    let lengths: Vec<f64> = episodes.iter().map(|e| e.length as f64).collect();
    let gaps: Vec<f64> = episodes
        .iter()
        .filter(|e| e.success)
        .filter_map(|e| e.optimal.map(|o| e.length as f64 - o as f64))
        .collect();
    let (lm, ls) = mean_std(&lengths);
    let summary = Summary {
        task: artifact.tasks[root].name.clone(),
        hierarchical: mdp.is_hierarchical(),
        episodes: episodes.len(),
        success_rate: episodes.iter().filter(|e| e.success).count() as f64 / episodes.len() as f64,
        episode_length_mean: lm,
        episode_length_std: ls,
        optimality_gap_mean: mean_std(&gaps).0,
        updates: config.q.updates,
    };
    write_run(out, config, &rows, &summary, &q)?;
    Ok(summary)
}

fn write_run(
    out: &Path,
    config: &GridConfig,
    rows: &[qlearn::MetricsRow],
    summary: &Summary,
    q: &qlearn::QTable,
) -> Result<()> {
    let io = |e: std::io::Error| {
        Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", out.display()))
    };
    std::fs::create_dir_all(out).map_err(io)?;
    let mut csv = String::from("updates,env_steps,episodes,episode_length_mean,episode_length_std,success_fraction,mean_return\n");
    for r in rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.updates,
            r.env_steps,
            r.episodes,
            r.episode_length_mean,
            r.episode_length_std,
            r.success_fraction,
            r.mean_return
        ));
    }
    let files = [
        ("config.toml", toml::to_string(config).expect("configs serialize")),
        ("metrics.csv", csv),
        (
            "summary.json",
            format!("{}\n", serde_json::to_string_pretty(summary).expect("summaries serialize")),
        ),
        ("qtable.json", q.to_json()),
    ];
    for (name, text) in files {
        let path = out.join(name);
        let tmp = out.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text).map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(io)?;
    }
    Ok(())
}
