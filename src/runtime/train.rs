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
use crate::plot;

/// The reward, as a config names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardName {
    /// Equation 7 (flat) or 11 (hierarchical).
    Paper,
    /// Potential-based shaping (SPEC 7), with the learner's discount.
    Potential,
    /// Potential-based shaping over a reward paid only at acceptance.
    Acceptance,
    /// Potential-based shaping that also counts automaton progress ([`Reward::Progress`]).
    Progress,
}

impl RewardName {
    /// The reward it names, the shaped ones with the learner's discount `gamma`.
    pub fn with_discount(self, gamma: f64) -> Reward {
        match self {
            RewardName::Paper => Reward::Paper,
            RewardName::Potential => Reward::Potential { gamma },
            RewardName::Acceptance => Reward::Acceptance { gamma },
            RewardName::Progress => Reward::Progress { gamma },
        }
    }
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

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig {
            seed: 0,
            size: 9,
            eval_episodes: 50,
            mdp: MdpConfig::default(),
            q: QConfig::default(),
            plot: PlotConfig::default(),
        }
    }
}

impl GridConfig {
    /// Reads a TOML config; errors say which field is wrong.
    pub fn from_toml(name: &str, text: &str) -> Result<GridConfig> {
        super::read_config(name, text, GridConfig::check)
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
        if self.mdp.horizon > MAX_HORIZON {
            let why = format!("must be at most {MAX_HORIZON}, the longest episode tlc runs");
            return bad("mdp.horizon", &why);
        }
        self.q.check()
    }

    fn settings(&self) -> Settings {
        let reward = self.mdp.reward.with_discount(self.q.gamma);
        Settings {
            w: self.mdp.w,
            rho_max: self.mdp.rho_max,
            end_on_trap: self.mdp.end_on_trap,
            horizon: self.mdp.horizon,
            reward,
        }
    }
}

/// The longest grid episode a config may ask for (`mdp.horizon`), as for PPO.
pub const MAX_HORIZON: usize = 100_000;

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
    pub evaluation: Vec<qlearn::Episode>,
}

/// The cells of a `size`×`size` grid where each of the artifact's predicates holds, the spec's
/// vars `x` and `y` bound to the cell (other vars read NaN, so predicates over them fail).
pub fn grid_regions(artifact: &Artifact, size: i64) -> Vec<plot::Region> {
    let var = |name: &str| artifact.vars.iter().position(|v| v == name);
    let (vx, vy) = (var("x"), var("y"));
    artifact
        .preds
        .iter()
        .map(|p| {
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
            plot::Region { name: pred_name(artifact, p), cells }
        })
        .collect()
}

fn pred_name(artifact: &Artifact, p: &crate::logic::Predicate) -> String {
    p.name.clone().unwrap_or_else(|| p.text(&|v| artifact.vars[v.index()].clone()))
}

/// Trains on `artifact`'s task `root` and writes the run directory `out`, and, with `trace`,
/// every training step's reward as JSON lines to that file; `progress` sees each metrics row.
pub fn train_grid(
    artifact: &Artifact,
    root: usize,
    config: &GridConfig,
    out: &Path,
    trace: Option<&Path>,
    mut progress: impl FnMut(&qlearn::MetricsRow),
) -> Result<Summary> {
    config.check()?;
    let regions = grid_regions(artifact, config.size);
    check_starts(&regions, config.size)?;
    let grid = Grid::new(config.size, |x, y| {
        let c = (y as i64 * config.size + x as i64) as usize;
        regions.iter().all(|r| !r.cells[c])
    });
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
    let pred_names: Vec<String> = artifact.preds.iter().map(|p| pred_name(artifact, p)).collect();
    let (q, rows) = qlearn::train(
        &mut mdp,
        &config.q,
        config.seed,
        |step| {
            if let Some(t) = tracer.as_mut() {
                t.record(step, &pred_names);
            }
        },
        &mut progress,
    )?;
    if let Some(t) = tracer {
        t.finish()?;
    }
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
            title: names
                .iter()
                .zip(tuple)
                .map(|(n, q)| format!("{n}={q}"))
                .collect::<Vec<_>>()
                .join(" "),
            actions: (0..config.size * config.size)
                .map(|c| q.greedy(q.index((c % config.size, c / config.size), tuple)))
                .collect(),
        })
        .collect();
    plot::arrow_maps(&out.join("arrow_maps.png"), size, &regions, &panels)?;
    Ok(summary)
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

/// A learning curve from metrics rows.
pub fn curve(label: &str, rows: &[qlearn::MetricsRow]) -> plot::Curve {
    plot::Curve {
        label: label.to_string(),
        points: rows
            .iter()
            .map(|r| (r.updates as f64, r.episode_length_mean, r.episode_length_std))
            .collect(),
    }
}

/// Writes the reward trace (`--trace-rewards`): one JSON object a step, to a temporary file
/// renamed into place when training ends (a link is followed; a device or FIFO is written
/// directly; the temporary file is removed on any error).
struct Tracer {
    path: std::path::PathBuf,
    /// The temporary file, `None` when writing straight into a special file.
    tmp: Option<std::path::PathBuf>,
    out: std::io::BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
}

impl Tracer {
    fn create(path: &Path) -> Result<Tracer> {
        let fail = |e: std::io::Error| {
            Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", path.display()))
        };
        let special = crate::output::is_special(path);
        let target = if special { path.to_path_buf() } else { crate::output::resolve(path) };
        let (file, tmp) = if special {
            (std::fs::OpenOptions::new().write(true).open(&target).map_err(fail)?, None)
        } else {
            let name = target.file_name().and_then(|n| n.to_str()).unwrap_or("trace");
            let tmp = target.with_file_name(format!(".{name}.tmp{}", std::process::id()));
            (std::fs::File::create(&tmp).map_err(fail)?, Some(tmp))
        };
        let out = std::io::BufWriter::new(file);
        Ok(Tracer { path: target, tmp, out, error: None })
    }

    fn record(&mut self, step: &qlearn::StepView, pred_names: &[String]) {
        use std::io::Write;
        if self.error.is_some() {
            return;
        }
        let t = step.transition;
        let literal = t.witness.map(|(p, positive)| {
            format!("{}{}", if positive { "" } else { "!" }, pred_names[p.index()])
        });
        let line = serde_json::json!({
            "episode": step.episode,
            "step": step.step,
            "action": step.action,
            "cell": [step.cell.0, step.cell.1],
            "states_before": step.before,
            "states": step.after,
            "root_edge": [t.root_edge.0, t.root_edge.1],
            "sparse": t.sparse,
            "dense": t.dense,
            "reward": t.reward,
            "literal": literal,
            "terminated": t.end.terminated,
            "truncated": t.end.truncated,
        });
        if let Err(e) = writeln!(self.out, "{line}") {
            self.error = Some(e);
        }
    }

    fn finish(mut self) -> Result<()> {
        use std::io::Write;
        let path = self.path.clone();
        let io = |e: std::io::Error| {
            Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", path.display()))
        };
        let result = match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        }
        .and_then(|()| match &self.tmp {
            Some(tmp) => std::fs::rename(tmp, &self.path),
            None => Ok(()),
        });
        if result.is_err() {
            if let Some(tmp) = &self.tmp {
                let _ = std::fs::remove_file(tmp);
            }
        }
        result.map_err(io)
    }
}

impl Drop for Tracer {
    /// A run that fails before `finish` leaves no temporary file (after a rename there is none).
    fn drop(&mut self) {
        if let Some(tmp) = &self.tmp {
            let _ = std::fs::remove_file(tmp);
        }
    }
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
    let mut csv = format!("{}\n", qlearn::MetricsRow::CSV_HEADER);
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
        ("qtable.json", q.to_json()),
    ];
    for (name, text) in files {
        super::write_atomic(out, name, &text)?;
    }
    Ok(())
}

/// The learning curve of a run directory (its `metrics.csv`), labelled with the directory's
/// name and, from `summary.json` when there is one, the task and whether it is hierarchical.
pub fn read_curve(dir: &Path) -> Result<plot::Curve> {
    let path = dir.join("metrics.csv");
    let bad = |line: usize, why: String| {
        Error::new(ErrorKind::Usage, format!("{}:{line}: {why}", path.display()))
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::new(ErrorKind::Io, format!("cannot read `{}`: {e}", path.display()))
            .with_help("a run directory holds the metrics.csv that `tlc train` wrote")
    })?;
    let mut lines = text.trim_start_matches('\u{feff}').lines();
    let header: Vec<&str> =
        lines.next().unwrap_or("").split(',').map(|h| h.trim().trim_matches('"')).collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| bad(1, format!("no column `{name}`")))
    };
    let (u, m, s) =
        (column("updates")?, column("episode_length_mean")?, column("episode_length_std")?);
    let mut points = Vec::new();
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |c: usize| {
            cells.get(c).and_then(|v| v.trim().parse::<f64>().ok()).ok_or_else(|| {
                bad(i + 2, format!("`{}` is not a number", cells.get(c).unwrap_or(&"")))
            })
        };
        points.push((num(u)?, num(m)?, num(s)?));
    }
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let label = match run_kind(dir) {
        Some(kind) => format!("{name}: {kind}"),
        None => name,
    };
    Ok(plot::Curve { label, points })
}

/// Which learner wrote a run directory: its metrics' `updates` count Q-learning updates or
/// PPO iterations, which do not share an axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunKind {
    /// A grid run (Q-learning): `updates` are Q-learning updates.
    Grid,
    /// A particle run (PPO): `updates` are iterations.
    Ppo,
}

impl RunKind {
    /// The learner of the run in `dir`: PPO runs hold `checkpoint.json`, grid runs
    /// `qtable.json`; `None` for neither.
    pub fn of(dir: &Path) -> Option<RunKind> {
        if dir.join("checkpoint.json").exists() {
            Some(RunKind::Ppo)
        } else if dir.join("qtable.json").exists() {
            Some(RunKind::Grid)
        } else {
            None
        }
    }

    /// The name of the learning curve's x axis.
    pub fn x_axis(self) -> &'static str {
        match self {
            RunKind::Grid => "policy updates (Q-learning)",
            RunKind::Ppo => "PPO iterations",
        }
    }
}

/// What a run directory's `summary.json` says was trained: `main (hierarchical)`.
pub fn run_kind(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let task = v.get("task")?.as_str()?;
    let kind = if v.get("hierarchical")?.as_bool()? { "hierarchical" } else { "flat" };
    Some(format!("{task} ({kind})"))
}
