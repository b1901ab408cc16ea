//! PPO runs (SPEC 9) over the grid or the particle world: the run directory, resume, and
//! evaluation of a saved run.
//!
//! # The run directory
//!
//! - `config.toml`: the config actually used (with its seed and horizon);
//! - `fsa.json`: the artifact trained on, and `task.txt` its task (so that [`evaluate`] needs
//!   nothing else);
//! - `world.txt`: the world, `grid` or `particle` (a directory without it is a particle run);
//! - `metrics.csv`: one row per iteration ([`IterationRow`]);
//! - `checkpoint.json`: networks, Adam states, the iteration count and the metrics so far,
//!   written atomically (temporary file, then rename) every `checkpoint_every` iterations and
//!   after the last one;
//! - `summary.json`: [`PpoSummary`], over `eval_episodes` episodes of the deterministic policy;
//! - `learning_curve.png` and `trajectories.png` ([`super::plots`]).

use std::path::Path;

use super::write_atomic;
use crate::artifact::Artifact;
use crate::error::{Error, ErrorKind, Result};
use crate::runtime::env::grid::Grid;
use crate::runtime::env::particle::Particle;
use crate::runtime::env::Env;
use crate::runtime::learn::ppo::{IterationRow, PolicyAction, PpoConfig, PpoSummary, PpoTrainer};
use crate::runtime::mdp::Mdp;
use crate::span::Source;

/// The worlds PPO runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum World {
    /// The grid of SPEC 8.1 (9×9, five actions: a categorical policy).
    Grid,
    /// The particle world of SPEC 8.2 (a 2-D force: a Gaussian policy).
    Particle,
}

impl World {
    /// The name `world.txt` holds.
    pub fn name(self) -> &'static str {
        match self {
            World::Grid => "grid",
            World::Particle => "particle",
        }
    }

    /// What `tlc train --learner ppo` in this world uses where its config is silent: the
    /// paper's Table 1 ([`PpoConfig::default`]) on the grid, and Table 1 with `guidance` in
    /// the particle world, where the particle study (`studies/particle.toml`,
    /// `docs/study-particle`) found the paper's settings at 0.00 success hierarchical and flat
    /// and guidance at 1.00 and 0.99 over 5 seeds (issue 29). `configs/paper-particle.toml`
    /// keeps the paper's.
    pub fn ppo_defaults(self) -> PpoConfig {
        match self {
            World::Grid => PpoConfig::default(),
            World::Particle => PpoConfig { guidance: true, ..PpoConfig::default() },
        }
    }

    /// The horizon when `[mdp] horizon` is unset (SPEC 8).
    pub fn horizon(self) -> usize {
        match self {
            World::Grid => super::grid::GRID_HORIZON,
            World::Particle => PARTICLE_HORIZON,
        }
    }
}

/// The particle world's horizon when `[mdp] horizon` is unset (SPEC 8.2, Table 1).
pub const PARTICLE_HORIZON: usize = 150;

/// The side of the grid PPO runs on (SPEC 8.1).
pub const GRID_SIZE: i64 = 9;

/// The threshold of the particle world: the artifact's constant `th`, 0.1 when it has none.
pub fn particle_threshold(artifact: &Artifact) -> f64 {
    artifact.consts.iter().find(|(n, _)| n == "th").map_or(0.1, |&(_, v)| v)
}

/// A learner for `artifact`'s task `root` (by index) on the particle world, as `tlc train
/// --env particle` makes it.
pub fn particle_trainer(
    config: &PpoConfig,
    artifact: &Artifact,
    root: usize,
) -> Result<PpoTrainer<Particle>> {
    let env =
        Particle::new(particle_threshold(artifact))?.relative_positions(config.relative_positions);
    trainer(config, env, World::Particle, artifact, root)
}

/// A learner for `artifact`'s task `root` (by index) on the grid, as `tlc train --env grid
/// --learner ppo` makes it.
pub fn grid_trainer(
    config: &PpoConfig,
    artifact: &Artifact,
    root: usize,
) -> Result<PpoTrainer<Grid>> {
    let (grid, _) = super::grid::grid_world(artifact, GRID_SIZE)?;
    trainer(config, grid, World::Grid, artifact, root)
}

fn trainer<E>(
    config: &PpoConfig,
    env: E,
    world: World,
    artifact: &Artifact,
    root: usize,
) -> Result<PpoTrainer<E>>
where
    E: Env + Clone + Send,
    E::Action: PolicyAction,
{
    config.check()?;
    if root >= artifact.tasks.len() {
        return Err(Error::new(ErrorKind::Usage, format!("no task {root} in the artifact")));
    }
    let mdp = Mdp::new(env, artifact, root, config.settings(world.horizon()))?;
    PpoTrainer::new(config, mdp, &artifact.tasks[root].name)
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
            .with_help("is it the directory of a `tlc train --learner ppo` run?")
    })
}

/// The world of the run in `dir` (`world.txt`; a particle run when there is none).
pub fn world_of(dir: &Path) -> Result<World> {
    match std::fs::read_to_string(dir.join("world.txt")) {
        Err(_) => Ok(World::Particle),
        Ok(text) => match text.trim_end() {
            "grid" => Ok(World::Grid),
            "particle" => Ok(World::Particle),
            other => Err(Error::new(
                ErrorKind::Usage,
                format!("{}: unknown world `{other}`", shown(dir, "world.txt")),
            )
            .with_help("a PPO run's world.txt holds `grid` or `particle`")),
        },
    }
}

/// Trains `artifact`'s task `root` (by index, e.g. `artifact.select_task(name)?.index()`) with
/// PPO in `world`, writing the run directory `out` (see the module documentation). `progress`
/// sees each iteration's row.
///
/// With `resume`, the run continues from `out/checkpoint.json` (if there is none, it starts
/// afresh): `config` must be the saved run's except for `iterations`, which may be raised, and
/// `threads`; the finished directory is then byte for byte the uninterrupted run's.
///
/// A loss, parameter or sample that is not finite stops the run with an error; the last good
/// checkpoint stays in place.
pub fn train_ppo(
    world: World,
    config: &PpoConfig,
    artifact: &Artifact,
    root: usize,
    out: &Path,
    resume: bool,
    progress: &mut dyn FnMut(&IterationRow),
) -> Result<PpoSummary> {
    let mut config = config.clone();
    resolve_horizon(&mut config, world);
    match world {
        World::Grid => {
            let trainer = grid_trainer(&config, artifact, root)?;
            run(trainer, world, &config, artifact, out, resume, progress)
        }
        World::Particle => {
            let trainer = particle_trainer(&config, artifact, root)?;
            run(trainer, world, &config, artifact, out, resume, progress)
        }
    }
}

/// The horizon a run uses, written into its config (so that `config.toml` says it).
pub(super) fn resolve_horizon(config: &mut PpoConfig, world: World) {
    let h = config.horizon.take().unwrap_or(world.horizon());
    config.mdp.horizon.get_or_insert(h);
}

fn run<E>(
    mut trainer: PpoTrainer<E>,
    world: World,
    config: &PpoConfig,
    artifact: &Artifact,
    out: &Path,
    resume: bool,
    progress: &mut dyn FnMut(&IterationRow),
) -> Result<PpoSummary>
where
    E: Env + Clone + Send,
    E::Action: PolicyAction,
{
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    let checkpoint = out.join("checkpoint.json");
    if resume && checkpoint.exists() {
        let mut saved =
            PpoConfig::from_toml(&shown(out, "config.toml"), &read(out, "config.toml")?)?;
        resolve_horizon(&mut saved, world);
        if world_of(out)? != world {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("`{}` holds a run in another world", out.display()),
            ));
        }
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
    write_atomic(out, "task.txt", &format!("{}\n", trainer.task()))?;
    write_atomic(out, "world.txt", &format!("{}\n", world.name()))?;
    while trainer.iterations_done() < config.iterations {
        let row = trainer.iteration()?;
        progress(&row);
        let done = trainer.iterations_done();
        if done.is_multiple_of(config.checkpoint_every) || done == config.iterations {
            write_atomic(out, "metrics.csv", &trainer.metrics_csv())?;
            write_atomic(out, "checkpoint.json", &trainer.checkpoint_json())?;
        }
    }
    write_atomic(out, "metrics.csv", &trainer.metrics_csv())?;
    write_atomic(out, "checkpoint.json", &trainer.checkpoint_json())?;
    let summary = trainer.evaluate(config.eval_episodes);
    let json = serde_json::to_string_pretty(&summary).expect("summaries serialize");
    write_atomic(out, "summary.json", &format!("{json}\n"))?;
    super::plots::write(out)?;
    Ok(summary)
}

/// Loads a run directory: its world, config, artifact and task index.
pub fn load_run(dir: &Path) -> Result<(World, PpoConfig, Artifact, usize)> {
    let world = world_of(dir)?;
    let mut config = PpoConfig::from_toml(&shown(dir, "config.toml"), &read(dir, "config.toml")?)?;
    resolve_horizon(&mut config, world);
    let fsa = read(dir, "fsa.json")?;
    let artifact =
        Artifact::from_json(&Source::new(dir.join("fsa.json").display().to_string(), fsa))?;
    let task = read(dir, "task.txt")?;
    let root = artifact.select_task(Some(task.trim_end()))?.index();
    Ok((world, config, artifact, root))
}

/// Continues the run in `dir` from its last checkpoint with its saved config, up to
/// `iterations` when given (else the saved count).
pub fn resume(
    dir: &Path,
    iterations: Option<usize>,
    progress: &mut dyn FnMut(&IterationRow),
) -> Result<PpoSummary> {
    let (world, mut config, artifact, root) = load_run(dir)?;
    if let Some(n) = iterations {
        config.iterations = n;
    }
    train_ppo(world, &config, &artifact, root, dir, true, progress)
}

/// A saved run at its last checkpoint, in its world.
pub enum OpenRun {
    /// A grid run.
    Grid(PpoTrainer<Grid>),
    /// A particle run.
    Particle(PpoTrainer<Particle>),
}

impl OpenRun {
    /// The run's config.
    pub fn config(&self) -> &PpoConfig {
        match self {
            OpenRun::Grid(t) => t.config(),
            OpenRun::Particle(t) => t.config(),
        }
    }

    /// Evaluates over `episodes` episodes of the deterministic policy.
    pub fn evaluate(&mut self, episodes: usize) -> PpoSummary {
        match self {
            OpenRun::Grid(t) => t.evaluate(episodes),
            OpenRun::Particle(t) => t.evaluate(episodes),
        }
    }
}

/// Opens the run in `dir` at its last checkpoint (for evaluation, trajectories, plots).
pub fn open_run(dir: &Path) -> Result<OpenRun> {
    let (world, config, artifact, root) = load_run(dir)?;
    let checkpoint = (shown(dir, "checkpoint.json"), read(dir, "checkpoint.json")?);
    Ok(match world {
        World::Grid => {
            let mut t = grid_trainer(&config, &artifact, root)?;
            t.restore(&checkpoint.0, &checkpoint.1)?;
            OpenRun::Grid(t)
        }
        World::Particle => {
            let mut t = particle_trainer(&config, &artifact, root)?;
            t.restore(&checkpoint.0, &checkpoint.1)?;
            OpenRun::Particle(t)
        }
    })
}

/// Evaluates the last checkpoint of the run in `dir` over `episodes` episodes with the
/// deterministic policy, from the run's evaluation stream (the first `eval_episodes` are
/// `summary.json`'s).
pub fn evaluate(dir: &Path, episodes: usize) -> Result<PpoSummary> {
    if episodes == 0 || episodes > 100_000 {
        return Err(Error::new(ErrorKind::Usage, "--episodes must be in 1..=100000"));
    }
    Ok(open_run(dir)?.evaluate(episodes))
}
