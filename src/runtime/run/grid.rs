//! Q-learning runs on the grid (SPEC 9): a checked config, training, greedy evaluation against
//! the shortest satisfying episodes, and the files of the run directory: `config.toml` (the
//! config actually used), `metrics.csv`, `summary.json`, the learned Q-table (`qtable.json`),
//! and the plots (learning curve, trajectories, sub-policy arrow maps).

use std::path::Path;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::metrics::curve;
use super::trace::Tracer;
use crate::artifact::Artifact;
use crate::error::{Error, ErrorKind, Result};
use crate::plot;
use crate::runtime::env::grid::Grid;
use crate::runtime::learn::qlearn::{self, QConfig};
use crate::runtime::learn::{mean_std, MetricsRow};
use crate::runtime::mdp::{Mdp, MdpConfig, RewardName, Settings};

/// The grid's horizon when `[mdp] horizon` is not set (SPEC 8.1).
pub const GRID_HORIZON: usize = 100;

/// A grid training run's config (`--config run.toml`; every field has a default, see
/// [`GridConfig::default`]).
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
    /// Plots.
    pub plot: PlotConfig,
}

/// What the run's plots show.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlotConfig {
    /// How many evaluation episodes `trajectories.png` draws.
    pub trajectories: usize,
    /// The automaton-state tuples (children first, the root last, as `tlc dot` lists the
    /// tasks) whose sub-policies `arrow_maps.png` draws; empty: the tuples the evaluation
    /// episodes pass through, at most 6.
    pub arrow_states: Vec<Vec<u32>>,
}

impl Default for PlotConfig {
    fn default() -> Self {
        PlotConfig { trajectories: 4, arrow_states: Vec::new() }
    }
}

/// The defaults of `tlc train --env grid`: what the grid study found to reach 100% success at
/// the optimal episode length on every task of `studies/grid.toml` and on two tasks held out of
/// it (`docs/study-grid`), every seed: a reward of 1 paid once, at acceptance (`acceptance`,
/// w = 0), Q started optimistic (1.0, the largest return) and learned with rate 1 (the grid is
/// deterministic), 3·10⁵ updates. A departure from the paper (SPEC 9), whose settings
/// [`GridConfig::paper`] and `configs/paper-grid.toml` keep.
impl Default for GridConfig {
    fn default() -> Self {
        let paper = GridConfig::paper();
        GridConfig {
            mdp: MdpConfig { reward: RewardName::Acceptance, w: 0.0, ..paper.mdp },
            q: QConfig { learning_rate: 1.0, initial: 1.0, updates: 300_000, ..paper.q },
            ..paper
        }
    }
}

impl GridConfig {
    /// The paper's settings (SPEC 9, section 6.1.1): equations 7 and 11 with w = 0.2, learning
    /// rate 0.03, Q from 0, 1.5·10⁵ updates; `configs/paper-grid.toml`. Under them neither
    /// variant's greedy policy finishes the paper's task.
    pub fn paper() -> GridConfig {
        GridConfig {
            seed: 0,
            size: 9,
            eval_episodes: 50,
            mdp: MdpConfig::default(),
            q: QConfig::default(),
            plot: PlotConfig::default(),
        }
    }

    /// Reads a TOML config; errors say which field is wrong. What the file leaves out, in any
    /// table, is [`GridConfig::default`]'s.
    pub fn from_toml(name: &str, text: &str) -> Result<GridConfig> {
        crate::config::read_config_over(name, text, &GridConfig::default(), GridConfig::check)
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
        self.mdp.check()?;
        self.q.check()
    }

    fn settings(&self) -> Settings {
        self.mdp.settings(self.q.gamma, GRID_HORIZON)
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
    /// Every evaluation episode: start, success, length and the shortest length.
    pub evaluation: Vec<Episode>,
}

/// The outcome of one greedy episode on the grid ([`qlearn::Episode`] in cells).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Episode {
    /// The start cell.
    pub start: (i64, i64),
    /// Whether the root accepted.
    pub success: bool,
    /// Steps taken.
    pub length: usize,
    /// The shortest satisfying episode from the same start, if there is one.
    pub optimal: Option<usize>,
    /// The cells visited and the automaton states there ([`qlearn::Episode::path`]).
    #[serde(skip)]
    pub path: Vec<((i64, i64), Vec<u32>)>,
}

impl Episode {
    fn of(e: qlearn::Episode, size: i64) -> Episode {
        let cell = |i: usize| ((i as i64) % size, (i as i64) / size);
        Episode {
            start: cell(e.start),
            success: e.success,
            length: e.length,
            optimal: e.optimal,
            path: e.path.into_iter().map(|(i, states)| (cell(i), states)).collect(),
        }
    }
}

/// The cells of a `size`×`size` grid where each of the artifact's predicates holds, the spec's
/// vars `x` and `y` bound to the cell (other vars read NaN, so predicates over them fail).
pub fn grid_regions(artifact: &Artifact, size: i64) -> Vec<plot::Region> {
    let var = |name: &str| artifact.vars.iter().position(|v| v == name);
    let (vx, vy) = (var("x"), var("y"));
    artifact
        .preds
        .iter()
        .zip(artifact.pred_names())
        .map(|(p, name)| {
            let cells = (0..size * size)
                .map(|c| {
                    let (x, y) = ((c % size) as f64, (c / size) as f64);
                    let value = |v: crate::logic::VarId| match Some(v.index()) {
                        i if i == vx => x,
                        i if i == vy => y,
                        _ => f64::NAN,
                    };
                    p.eval(&value).0
                })
                .collect();
            plot::Region { name, cells }
        })
        .collect()
}

/// Trains on `artifact`'s task `root` and writes the run directory `out`, and, with `trace`,
/// The title of an arrow-map panel: the automaton states of the tuple by task, `phi1 in q1,
/// phi2 in q0` (states, not truth values: issue 26 row 11 found `phi1=1 phi2=0` read so).
fn arrow_title(names: &[String], tuple: &[u32]) -> String {
    names.iter().zip(tuple).map(|(n, q)| format!("{n} in q{q}")).collect::<Vec<_>>().join(", ")
}

/// every training step's reward as JSON lines to that file; `progress` sees each metrics row.
pub fn train_grid(
    artifact: &Artifact,
    root: usize,
    config: &GridConfig,
    out: &Path,
    trace: Option<&Path>,
    mut progress: impl FnMut(&MetricsRow),
) -> Result<Summary> {
    config.check()?;
    let mut config = config.clone();
    config.mdp.horizon.get_or_insert(GRID_HORIZON);
    let config = &config;
    let (grid, regions) = grid_world(artifact, config.size)?;
    let mut mdp = Mdp::new(grid, artifact, root, config.settings())?;
    let names: Vec<String> =
        mdp.task_ids().iter().map(|&t| artifact.tasks[t].name.clone()).collect();
    let sizes = mdp.automaton_sizes();
    for tuple in &config.plot.arrow_states {
        if tuple.len() != sizes.len() || tuple.iter().zip(&sizes).any(|(&q, &n)| q as usize >= n) {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("plot.arrow_states: {tuple:?} is not a tuple of automaton states"),
            )
            .with_help(format!("the automata are {} with {sizes:?} states", names.join(", "))));
        }
    }
    let mut tracer = trace.map(Tracer::create).transpose()?;
    let pred_names = artifact.pred_names();
    let (q, rows) = qlearn::train(
        &mut mdp,
        &config.q,
        config.seed,
        |step| {
            if let Some(t) = tracer.as_mut() {
                let size = config.size;
                let cell = ((step.state as i64) % size, (step.state as i64) / size);
                t.record(step, cell, &pred_names);
            }
        },
        &mut progress,
    )?;
    if let Some(t) = tracer {
        t.finish()?;
    }
    let mut rng = StdRng::seed_from_u64(config.seed ^ 0x5eed_e7a1);
    let starts = mdp.env().starts().to_vec();
    let episodes: Vec<Episode> = (0..config.eval_episodes)
        .map(|_| {
            let (x, y) = starts[rng.gen_range(0..starts.len())];
            let start = (y * config.size + x) as usize;
            Episode::of(qlearn::greedy_episode(&mut mdp, &q, start, &mut rng), config.size)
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
        evaluation: episodes,
    };
    write_run(out, config, &rows, &summary, &q)?;
    let label = format!(
        "{} ({}), seed {}",
        summary.task,
        if summary.hierarchical { "hierarchical" } else { "flat" },
        config.seed
    );
    plot::learning_curves(&out.join("learning_curve.png"), &label, &[curve(&label, &rows)])?;
    let paths: Vec<Vec<(i64, i64)>> = summary
        .evaluation
        .iter()
        .take(config.plot.trajectories)
        .map(|e| e.path.iter().map(|p| p.0).collect())
        .collect();
    let size = config.size as usize;
    plot::grid_trajectories(&out.join("trajectories.png"), &label, size, &regions, &paths)?;
    let mut tuples = config.plot.arrow_states.clone();
    if tuples.is_empty() {
        for e in &summary.evaluation {
            for (_, states) in &e.path {
                let accepting = mdp.is_accepting_tuple(states);
                if !accepting && !tuples.contains(states) && tuples.len() < MAX_ARROW_PANELS {
                    tuples.push(states.clone());
                }
            }
        }
    }
    let panels: Vec<plot::ArrowPanel> = tuples
        .iter()
        .map(|tuple| plot::ArrowPanel {
            title: arrow_title(&names, tuple),
            actions: (0..config.size * config.size)
                .map(|c| q.greedy(q.index(c as usize, tuple)))
                .collect(),
        })
        .collect();
    plot::arrow_maps(&out.join("arrow_maps.png"), size, &regions, &panels)?;
    Ok(summary)
}

/// The `size`×`size` grid of `artifact`'s predicates, and where each holds: episodes start in
/// a cell where none does (SPEC 8.1), an error when there is no such cell.
pub fn grid_world(artifact: &Artifact, size: i64) -> Result<(Grid, Vec<plot::Region>)> {
    let regions = grid_regions(artifact, size);
    check_starts(&regions, size)?;
    let grid = Grid::new(size, |x, y| {
        let c = (y as i64 * size + x as i64) as usize;
        regions.iter().all(|r| !r.cells[c])
    });
    Ok((grid, regions))
}

/// Episodes start in a cell where no predicate holds (SPEC 8.1): an error naming the
/// predicates when there is none.
fn check_starts(regions: &[plot::Region], size: i64) -> Result<()> {
    let cells = (size * size) as usize;
    if (0..cells).any(|c| regions.iter().all(|r| !r.cells[c])) {
        return Ok(());
    }
    let everywhere: Vec<String> = regions
        .iter()
        .filter(|r| r.cells.iter().all(|&c| c))
        .map(|r| format!("`{}`", r.name))
        .collect();
    let why = if everywhere.is_empty() {
        "the predicates together hold on every cell".to_string()
    } else {
        format!("{} holds on every cell", everywhere.join(", "))
    };
    Err(Error::new(
        ErrorKind::Usage,
        format!("the {size}×{size} grid has no start cell: an episode starts in a cell where no predicate holds, and {why}"),
    )
    .with_help("give every predicate a region that leaves some cell free (a predicate true everywhere, like `x >= 0`, can be dropped: write `true` in the task instead)"))
}

/// The most arrow-map panels drawn when the config names none.
const MAX_ARROW_PANELS: usize = 6;

fn write_run(
    out: &Path,
    config: &GridConfig,
    rows: &[MetricsRow],
    summary: &Summary,
    q: &qlearn::QTable,
) -> Result<()> {
    let io = |e: std::io::Error| {
        Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", out.display()))
    };
    std::fs::create_dir_all(out).map_err(io)?;
    let mut csv = format!("{}\n", MetricsRow::CSV_HEADER);
    for r in rows {
        csv.push_str(&r.csv());
        csv.push('\n');
    }
    let files = [
        ("config.toml", toml::to_string(config).expect("configs serialize")),
        ("metrics.csv", csv),
        (
            "summary.json",
            format!("{}\n", serde_json::to_string_pretty(summary).expect("summaries serialize")),
        ),
        ("qtable.json", q.to_json(&[("size", serde_json::json!(config.size))])),
    ];
    for (name, text) in files {
        super::write_atomic(out, name, &text)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrow_titles_name_automaton_states() {
        let names = ["phi1".to_string(), "phi2".to_string(), "main".to_string()];
        assert_eq!(arrow_title(&names, &[1, 0, 2]), "phi1 in q1, phi2 in q0, main in q2");
    }
}
