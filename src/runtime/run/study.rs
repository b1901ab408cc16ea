//! Studies (`tlc study SUITE --out DIR`, SPEC 16): every task of a suite × variant (hierarchical,
//! flat) × settings (a learner and its run config, which names the reward) × seed, trained as
//! `tlc train` would, in parallel, resumably (a run whose `summary.json` exists is read, not
//! run again), and summarised over seeds: success rate with a 95% interval, environment steps
//! to 90% training success, and the gap to the shortest satisfying episode where it is known.
//!
//! The suite is TOML; paths are relative to the suite file:
//!
//! ```toml
//! seeds = [0, 1, 2]
//! [[tasks]]
//! name = "paper"
//! spec = "../fixtures/specs/grid.tl"
//! variants = ["hierarchical", "flat"]   # the default
//! world = "grid"                         # or "particle" (PPO settings only)
//! [[settings]]
//! name = "shortest"
//! learner = "q"                          # or "ppo"
//! config = "../configs/grid-shortest.toml"
//! ```
//!
//! Q-learning settings run on the grid's tasks only (the particle world has no finite state
//! set): a suite may mix both worlds, and a particle task gets its PPO settings' rows.
//!
//! The study writes `results.json`, `results.md` (one row per task × variant × settings) and a
//! figure per task (`TASK.png`: episode length and training success against environment steps,
//! the seeds pooled), and keeps every run under `runs/`.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::grid::{train_grid, GridConfig};
use super::metrics::read_curve;
use super::ppo::{resolve_horizon, train_ppo, World};
use super::write_atomic;
use crate::artifact::Artifact;
use crate::error::{Error, ErrorKind, Result};
use crate::plot;
use crate::runtime::learn::ppo::PpoConfig;
use crate::span::Source;

/// A suite, as its TOML file gives it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// The seeds every task × variant × settings is trained with.
    pub seeds: Vec<u64>,
    /// The tasks.
    pub tasks: Vec<TaskEntry>,
    /// The learners and their configs.
    pub settings: Vec<SettingsEntry>,
}

/// A task of a suite.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TaskEntry {
    /// Its name in the results.
    pub name: String,
    /// The spec file (its root task is trained).
    pub spec: String,
    /// `hierarchical` (the spec's tasks as they are) and/or `flat` (the flat composition).
    #[serde(default = "both_variants")]
    pub variants: Vec<Variant>,
    /// The world it is trained in: `grid` (the default) or `particle`.
    #[serde(default = "grid_world")]
    pub world: World,
}

fn grid_world() -> World {
    World::Grid
}

fn both_variants() -> Vec<Variant> {
    vec![Variant::Hierarchical, Variant::Flat]
}

/// How a task's automata are built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The spec as written (a hierarchy when its root names tasks).
    Hierarchical,
    /// The flat composition (`--flat`).
    Flat,
}

impl Variant {
    fn name(self) -> &'static str {
        match self {
            Variant::Hierarchical => "hierarchical",
            Variant::Flat => "flat",
        }
    }
}

/// A learner and its run config.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsEntry {
    /// Its name in the results.
    pub name: String,
    /// `q` or `ppo`.
    pub learner: Learner,
    /// A run config for that learner (`tlc train --config`); none: the defaults.
    pub config: Option<String>,
}

impl SettingsEntry {
    /// Whether these settings train `task`: Q-learning needs the grid's finite state set.
    fn runs_on(&self, task: &TaskEntry) -> bool {
        self.learner == Learner::Ppo || task.world == World::Grid
    }
}

/// The learners a study trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Learner {
    /// Tabular Q-learning.
    Q,
    /// PPO (a categorical policy on the grid).
    Ppo,
}

/// One run's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunResult {
    /// The seed.
    pub seed: u64,
    /// Greedy (deterministic) evaluation success rate.
    pub success_rate: f64,
    /// The mean gap to the shortest satisfying length over successful episodes (Q-learning
    /// runs; `None` when unknown).
    pub optimality_gap: Option<f64>,
    /// Environment steps until the training episodes of a metrics window first succeeded at
    /// least 90% of the time (`None`: never).
    pub steps_to_90: Option<f64>,
    /// Environment steps of the whole run.
    pub env_steps: f64,
}

/// The results of one task × variant × settings over the seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The task.
    pub task: String,
    /// `hierarchical` or `flat`.
    pub variant: String,
    /// The settings.
    pub settings: String,
    /// The learner.
    pub learner: Learner,
    /// Mean success rate over the seeds.
    pub success_mean: f64,
    /// Its 95% interval (Student's t over the seeds, clipped to [0, 1]).
    pub success_interval: (f64, f64),
    /// The median over the seeds of the steps to 90% training success (`None` when some seed
    /// never got there).
    pub steps_to_90_median: Option<f64>,
    /// The mean optimality gap over the seeds that have one.
    pub optimality_gap_mean: Option<f64>,
    /// Every seed's run.
    pub runs: Vec<RunResult>,
}

impl Suite {
    /// Reads a suite file; errors are located in it.
    pub fn from_toml(name: &str, text: &str) -> Result<Suite> {
        crate::config::read_config(name, text, Suite::check)
    }

    fn check(&self) -> Result<()> {
        let bad = |f: &str, why: &str| Err(Error::new(ErrorKind::Usage, format!("{f}: {why}")));
        if self.seeds.is_empty() {
            return bad("seeds", "list at least one seed");
        }
        if self.tasks.is_empty() || self.settings.is_empty() {
            return bad("tasks", "a suite needs at least one task and one settings entry");
        }
        let mut names: Vec<&str> = self.tasks.iter().map(|t| t.name.as_str()).collect();
        names.sort_unstable();
        if names.windows(2).any(|w| w[0] == w[1]) {
            return bad("tasks", "two tasks have the same name");
        }
        let mut names: Vec<&str> = self.settings.iter().map(|s| s.name.as_str()).collect();
        names.sort_unstable();
        if names.windows(2).any(|w| w[0] == w[1]) {
            return bad("settings", "two settings have the same name");
        }
        let plain = |n: &str| {
            !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        };
        if let Some(n) = self
            .tasks
            .iter()
            .map(|t| &t.name)
            .chain(self.settings.iter().map(|s| &s.name))
            .find(|n| !plain(n))
        {
            return bad(
                "tasks",
                &format!("the name `{n}` is not letters, digits, `-` and `_` (it names files)"),
            );
        }
        Ok(())
    }
}

/// One run of a study.
struct Job<'a> {
    task: &'a TaskEntry,
    variant: Variant,
    settings: &'a SettingsEntry,
    seed: u64,
    artifact: &'a Artifact,
    grid: Option<&'a GridConfig>,
    ppo: Option<&'a PpoConfig>,
}

impl Job<'_> {
    fn dir(&self, out: &Path) -> PathBuf {
        out.join("runs").join(format!(
            "{}-{}-{}-seed{}",
            self.task.name,
            self.variant.name(),
            self.settings.name,
            self.seed
        ))
    }

    /// The Q-learning config this job trains with: the settings' with the job's seed.
    fn grid_config(&self) -> GridConfig {
        GridConfig { seed: self.seed, ..self.grid.expect("read for q").clone() }
    }

    /// The PPO config this job trains with: the settings' with the job's seed, on one thread
    /// (the study runs in parallel already; results do not depend on threads).
    fn ppo_config(&self) -> PpoConfig {
        PpoConfig { seed: self.seed, threads: 1, ..self.ppo.expect("read for ppo").clone() }
    }

    /// Whether the run in `dir` was trained with the config this job would use (a suite or
    /// defaults edited since are trained anew, not read back stale). A run saves the horizon
    /// it used, where the config may leave it to the world.
    fn trained_as_now(&self, dir: &Path) -> bool {
        let Ok(text) = std::fs::read_to_string(dir.join("config.toml")) else { return false };
        let name = dir.join("config.toml").display().to_string();
        let world = self.task.world;
        match self.settings.learner {
            Learner::Q => {
                let Ok(mut saved) = GridConfig::from_toml(&name, &text) else { return false };
                let mut now = self.grid_config();
                now.mdp.horizon = now.mdp.horizon.or(Some(world.horizon()));
                saved.mdp.horizon = saved.mdp.horizon.or(Some(world.horizon()));
                saved == now
            }
            Learner::Ppo => {
                let Ok(saved) = PpoConfig::from_toml(&name, &text) else { return false };
                let mut now = self.ppo_config();
                resolve_horizon(&mut now, world);
                saved == now
            }
        }
    }

    /// Trains (unless the run is already there, trained as now) and reads the run back.
    fn run(&self, out: &Path) -> Result<RunResult> {
        let dir = self.dir(out);
        let root = self.artifact.root.index();
        if !dir.join("summary.json").exists() || !self.trained_as_now(&dir) {
            let _ = std::fs::remove_dir_all(&dir);
            match self.settings.learner {
                Learner::Q => {
                    train_grid(self.artifact, root, &self.grid_config(), &dir, None, |_| {})?;
                }
                Learner::Ppo => {
                    let (world, config) = (self.task.world, self.ppo_config());
                    train_ppo(world, &config, self.artifact, root, &dir, false, &mut |_| {})?;
                }
            }
        }
        let text = std::fs::read_to_string(dir.join("summary.json")).map_err(|e| {
            Error::new(
                ErrorKind::Io,
                format!("cannot read `{}`: {e}", dir.join("summary.json").display()),
            )
        })?;
        let summary: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            Error::new(ErrorKind::Usage, format!("`{}`: {e}", dir.join("summary.json").display()))
        })?;
        let curve = read_curve(&dir)?;
        let steps_to_90 = curve.points.iter().find(|p| p.success >= 0.9).map(|p| p.env_steps);
        Ok(RunResult {
            seed: self.seed,
            success_rate: summary["success_rate"].as_f64().unwrap_or(f64::NAN),
            optimality_gap: summary.get("optimality_gap_mean").and_then(|g| g.as_f64()),
            steps_to_90,
            env_steps: curve.points.last().map_or(0.0, |p| p.env_steps),
        })
    }
}

/// The two-sided 95% quantile of Student's t with `df` degrees of freedom.
fn t95(df: usize) -> f64 {
    const T: [f64; 10] = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228];
    match df {
        0 => f64::NAN,
        1..=10 => T[df - 1],
        11..=20 => 2.1,
        21..=30 => 2.05,
        _ => 1.96,
    }
}

/// The mean of `values` and its 95% interval (Student's t), clipped to `[0, 1]`; a single value
/// is its own interval.
pub fn mean_interval(values: &[f64]) -> (f64, (f64, f64)) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, (mean, mean));
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let half = t95(values.len() - 1) * (var / n).sqrt();
    (mean, ((mean - half).max(0.0), (mean + half).min(1.0)))
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

/// Runs the suite in `suite_path` into `out` on `threads` threads (0: every core); `progress`
/// sees (runs done, runs in all) after each run. Returns the rows written to `results.json`.
pub fn run_study(
    suite_path: &Path,
    out: &Path,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Row>> {
    let read = |p: &Path| {
        std::fs::read_to_string(p)
            .map_err(|e| Error::new(ErrorKind::Io, format!("cannot read `{}`: {e}", p.display())))
    };
    let suite = Suite::from_toml(&suite_path.display().to_string(), &read(suite_path)?)?;
    let base = suite_path.parent().unwrap_or(Path::new("."));
    let mut artifacts = Vec::new();
    for task in &suite.tasks {
        let path = base.join(&task.spec);
        let source = Source::new(path.display().to_string(), read(&path)?);
        let spec = crate::load_spec(&source, &[])?;
        let root = spec.root()?;
        for &variant in &task.variants {
            let art = Artifact::compile(
                &spec,
                &[],
                root,
                variant == Variant::Flat,
                crate::automaton::DEFAULT_MAX_STATES,
            )?;
            artifacts.push(((task.name.clone(), variant), art));
        }
    }
    let mut configs = Vec::new();
    for s in &suite.settings {
        let text = match &s.config {
            Some(c) => Some((base.join(c).display().to_string(), read(&base.join(c))?)),
            None => None,
        };
        // PPO's config by world: what a file leaves out is the world's default
        let ppo_in = |world: World| -> Result<PpoConfig> {
            match &text {
                Some((n, t)) => PpoConfig::from_toml_over(n, t, &world.ppo_defaults()),
                None => Ok(world.ppo_defaults()),
            }
        };
        let (grid, ppo) = match (s.learner, &text) {
            (Learner::Q, Some((n, t))) => (Some(GridConfig::from_toml(n, t)?), None),
            (Learner::Q, None) => (Some(GridConfig::default()), None),
            (Learner::Ppo, _) => (None, Some([ppo_in(World::Grid)?, ppo_in(World::Particle)?])),
        };
        configs.push((grid, ppo));
    }
    let mut jobs = Vec::new();
    for task in &suite.tasks {
        for &variant in &task.variants {
            let artifact = &artifacts
                .iter()
                .find(|(k, _)| *k == (task.name.clone(), variant))
                .expect("compiled")
                .1;
            for (s, (grid, ppo)) in suite.settings.iter().zip(&configs) {
                if !s.runs_on(task) {
                    continue;
                }
                for &seed in &suite.seeds {
                    jobs.push(Job {
                        task,
                        variant,
                        settings: s,
                        seed,
                        artifact,
                        grid: grid.as_ref(),
                        ppo: ppo.as_ref().map(|[g, p]| match task.world {
                            World::Grid => g,
                            World::Particle => p,
                        }),
                    });
                }
            }
        }
    }
    std::fs::create_dir_all(out.join("runs")).map_err(|e| {
        Error::new(ErrorKind::Io, format!("cannot create `{}`: {e}", out.display()))
    })?;
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    };
    let next = Mutex::new(0usize);
    let done = Mutex::new(0usize);
    let results: Vec<Mutex<Option<Result<RunResult>>>> =
        jobs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.min(jobs.len()).max(1) {
            scope.spawn(|| loop {
                let i = {
                    let mut n = next.lock().expect("not poisoned");
                    let i = *n;
                    *n += 1;
                    i
                };
                let Some(job) = jobs.get(i) else { break };
                let r = job.run(out);
                *results[i].lock().expect("not poisoned") = Some(r);
                let mut d = done.lock().expect("not poisoned");
                *d += 1;
                progress(*d, jobs.len());
            });
        }
    });
    let mut runs = Vec::with_capacity(jobs.len());
    for r in results {
        runs.push(r.into_inner().expect("not poisoned").expect("every job ran")?);
    }
    let mut rows = Vec::new();
    let per = suite.seeds.len();
    for (chunk, group) in runs.chunks(per).zip(jobs.chunks(per)) {
        let j = &group[0];
        let successes: Vec<f64> = chunk.iter().map(|r| r.success_rate).collect();
        let (mean, interval) = mean_interval(&successes);
        let mut steps: Vec<f64> = chunk.iter().filter_map(|r| r.steps_to_90).collect();
        let steps_to_90_median = (steps.len() == chunk.len()).then(|| median(&mut steps));
        let gaps: Vec<f64> = chunk.iter().filter_map(|r| r.optimality_gap).collect();
        rows.push(Row {
            task: j.task.name.clone(),
            variant: j.variant.name().to_string(),
            settings: j.settings.name.clone(),
            learner: j.settings.learner,
            success_mean: mean,
            success_interval: interval,
            steps_to_90_median,
            optimality_gap_mean: (!gaps.is_empty())
                .then(|| gaps.iter().sum::<f64>() / gaps.len() as f64),
            runs: chunk.to_vec(),
        });
    }
    let json = serde_json::to_string_pretty(&rows).expect("rows serialize");
    write_atomic(out, "results.json", &format!("{json}\n"))?;
    write_atomic(out, "results.md", &markdown(&rows, suite_path, out))?;
    for task in &suite.tasks {
        let mut curves = Vec::new();
        for &variant in &task.variants {
            for s in suite.settings.iter().filter(|s| s.runs_on(task)) {
                let seeds: Vec<plot::Curve> = jobs
                    .iter()
                    .filter(|j| {
                        j.task.name == task.name
                            && j.variant == variant
                            && j.settings.name == s.name
                    })
                    .map(|j| read_curve(&j.dir(out)))
                    .collect::<Result<_>>()?;
                let label = format!("{} {} ({} seeds)", s.name, variant.name(), seeds.len());
                curves.push(plot::pool(&label, &seeds));
            }
        }
        let title =
            format!("{}: seeds pooled (episode length ± std over their episodes)", task.name);
        plot::learning_curves(&out.join(format!("{}.png", task.name)), &title, &curves)?;
    }
    Ok(rows)
}

fn markdown(rows: &[Row], suite: &Path, out: &Path) -> String {
    let mut s = format!(
        "Reproduce: `tlc study {} --out {}` (every run under `runs/`; a figure per task).\n\n",
        suite.display(),
        out.display()
    );
    s.push_str("Success is the greedy (deterministic) policy's over its evaluation episodes, mean over seeds with a 95% interval (Student's t); steps to 90% count environment steps until a metrics window's training episodes first succeed 90% of the time (median over seeds; – when a seed never does); the gap is the mean excess over the shortest satisfying episode from the same start (Q-learning runs).\n\n");
    s.push_str("| task | variant | settings | learner | success (95% interval) | per seed | steps to 90% | gap |\n|---|---|---|---|---|---|---|---|\n");
    let opt =
        |v: Option<f64>, digits: usize| v.map_or("–".to_string(), |x| format!("{x:.digits$}"));
    for r in rows {
        let seeds: Vec<String> = r.runs.iter().map(|x| format!("{:.2}", x.success_rate)).collect();
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.2} [{:.2}, {:.2}] | {} | {} | {} |\n",
            r.task,
            r.variant,
            r.settings,
            match r.learner {
                Learner::Q => "q",
                Learner::Ppo => "ppo",
            },
            r.success_mean,
            r.success_interval.0,
            r.success_interval.1,
            seeds.join(" "),
            opt(r.steps_to_90_median, 0),
            opt(r.optimality_gap_mean, 2),
        ));
    }
    s
}
