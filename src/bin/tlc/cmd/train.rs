//! `tlc train` and `tlc eval`: learning on an FSA-augmented MDP, and evaluating a saved run.

use std::io::Write;
use std::path::Path;

use tlc::runtime::learn::ppo::{IterationRow, PpoConfig, PpoSummary};
use tlc::runtime::run::grid::{train_grid, GridConfig};
use tlc::runtime::run::metrics::RunKind;
use tlc::runtime::run::ppo::{self, World};
use tlc::{Error, ErrorKind, Result};

use crate::args::{EnvArg, EvalArgs, LearnerArg, SpecArgs, TrainArgs};
use crate::input::{artifact, lock_dir, read_source};
use crate::{print_line, Outcome};

pub fn run(args: &TrainArgs) -> Result<Outcome> {
    let usage = |m: &str| Err(Error::new(ErrorKind::Usage, m.to_string()));
    match (args.env, args.learner) {
        (EnvArg::Grid, None | Some(LearnerArg::Q)) => grid(args),
        (EnvArg::Grid, Some(LearnerArg::Ppo)) => ppo_run(args, World::Grid),
        (EnvArg::Particle, None | Some(LearnerArg::Ppo)) => ppo_run(args, World::Particle),
        (EnvArg::Particle, Some(LearnerArg::Q)) => usage(
            "the particle world is continuous: it is learned with PPO (--learner ppo); tabular Q-learning needs finitely many states",
        ),
    }
}

fn grid(args: &TrainArgs) -> Result<Outcome> {
    if args.resume {
        return Err(Error::new(ErrorKind::Usage, "--resume applies to PPO runs (--learner ppo)")
            .with_help("a grid run takes a fraction of a second: run it again"));
    }
    refuse_existing_run(Path::new(&args.out), args.force, "")?;
    let mut config = match &args.config {
        Some(path) => {
            let source = read_source(path)?;
            GridConfig::from_toml(source.name(), source.text())?
        }
        None => GridConfig::default(),
    };
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let fsa = args.fsa.as_deref().expect("clap requires --fsa without --resume");
    let art = artifact(fsa, &SpecArgs { set: Vec::new() }, args.bound.max_states)?;
    let task = art.select_task(args.task.as_deref())?;
    let _lock = lock_dir(Path::new(&args.out))?;
    let bar = progress_bar(config.q.updates, "updates");
    let trace = args.trace_rewards.as_deref().map(Path::new);
    let summary = train_grid(&art, task.index(), &config, Path::new(&args.out), trace, |row| {
        bar.set_position(row.updates);
        bar.set_message(format!(
            "success {:.2}, length {:.1}",
            row.success_fraction, row.episode_length_mean
        ));
    })?;
    bar.finish_and_clear();
    print_line(
        &mut std::io::stdout().lock(),
        &format!(
            "{}: success {:.2} over {} episodes, length {:.1} ± {:.1}, optimality gap {} (run in {})",
            summary.task,
            summary.success_rate,
            summary.episodes,
            summary.episode_length_mean,
            summary.episode_length_std,
            gap(summary.optimality_gap_mean),
            args.out
        ),
    )?;
    Ok(Outcome::Yes)
}

/// The optimality gap as the console shows it: `–` when no episode succeeded (JSON has
/// `null`), never `NaN`.
fn gap(g: f64) -> String {
    if g.is_finite() {
        format!("{g:.2}")
    } else {
        "– (no successful episode)".to_string()
    }
}

fn ppo_run(args: &TrainArgs, world: World) -> Result<Outcome> {
    if args.trace_rewards.is_some() {
        return Err(Error::new(ErrorKind::Usage, "--trace-rewards applies to Q-learning runs"));
    }
    let out = Path::new(&args.out);
    if !args.resume {
        refuse_existing_run(out, args.force, ", --resume to continue it,")?;
    }
    // --resume without --fsa continues with the run's own artifact, and without --config with
    // its own config too
    let read_config = |path: &str| -> Result<PpoConfig> {
        let source = read_source(path)?;
        PpoConfig::from_toml_over(source.name(), source.text(), &world.ppo_defaults())
    };
    let from_checkpoint = args.resume && args.fsa.is_none() && out.join("checkpoint.json").exists();
    let (config, art, root) = if from_checkpoint {
        if args.seed.is_some() {
            return Err(Error::new(ErrorKind::Usage, "a resumed run keeps its seed: drop --seed"));
        }
        let (saved_world, saved, art, root) = ppo::load_run(out)?;
        if saved_world != world {
            return Err(Error::new(
                ErrorKind::Usage,
                format!(
                    "`{}` holds a {} run, not a {} run",
                    out.display(),
                    saved_world.name(),
                    world.name()
                ),
            ));
        }
        let config = match &args.config {
            Some(path) => read_config(path)?,
            None => saved,
        };
        (config, art, root)
    } else {
        let Some(fsa) = args.fsa.as_deref() else {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("`{}` has no checkpoint to resume from", out.display()),
            )
            .with_help("start the run with --fsa"));
        };
        if args.resume && args.config.is_none() && out.join("checkpoint.json").exists() {
            return Err(Error::new(
                ErrorKind::Usage,
                "a resumed run keeps its seed and artifact: drop --seed and --fsa",
            ));
        }
        let mut config = match &args.config {
            Some(path) => read_config(path)?,
            None => world.ppo_defaults(),
        };
        if let Some(seed) = args.seed {
            config.seed = seed;
        }
        let art = artifact(fsa, &SpecArgs { set: Vec::new() }, args.bound.max_states)?;
        let root = art.select_task(args.task.as_deref())?.index();
        (config, art, root)
    };
    // held before the checkpoint is read: a resume never races the run it continues
    let _lock = lock_dir(out)?;
    let bar = progress_bar(config.iterations as u64, "iterations");
    // the running success rate: over the last 10 iterations
    let mut recent = std::collections::VecDeque::new();
    let mut progress = |row: &IterationRow| {
        let row = &row.episodes;
        recent.push_back(row.success_fraction);
        if recent.len() > 10 {
            recent.pop_front();
        }
        bar.set_position(row.updates);
        bar.set_message(format!(
            "success {:.2} (last 10), length {:.1}",
            recent.iter().sum::<f64>() / recent.len() as f64,
            row.episode_length_mean
        ));
    };
    let summary = ppo::train_ppo(world, &config, &art, root, out, args.resume, &mut progress)?;
    bar.finish_and_clear();
    print_line(&mut std::io::stdout().lock(), &describe(&summary, &args.out))?;
    Ok(Outcome::Yes)
}

/// The files that make a directory a run (grid or PPO).
const RUN_FILES: [&str; 5] =
    ["metrics.csv", "summary.json", "config.toml", "checkpoint.json", "qtable.json"];

/// Training into a directory that already holds a run would replace it: refused unless
/// `--force`.
fn refuse_existing_run(out: &Path, force: bool, resume: &str) -> Result<()> {
    let Some(found) = RUN_FILES.iter().find(|f| out.join(f).exists()) else {
        return Ok(());
    };
    if force {
        return Ok(());
    }
    Err(Error::new(
        ErrorKind::Usage,
        format!("`{}` already holds a run ({found}): training would replace it", out.display()),
    )
    .with_help(format!("choose another --out{resume} or pass --force to replace it")))
}

fn describe(s: &PpoSummary, dir: &str) -> String {
    format!(
        "{}: success {:.2} over {} episodes, length {:.1} ± {:.1}, after {} iterations (run in {dir})",
        s.task, s.success_rate, s.episodes, s.episode_length_mean, s.episode_length_std, s.iterations
    )
}

pub fn eval(args: &EvalArgs, out: &mut impl Write) -> Result<Outcome> {
    if RunKind::of(Path::new(&args.run)) == Some(RunKind::QLearning) {
        return Err(Error::new(
            ErrorKind::Usage,
            format!("`{}` is a Q-learning run: `tlc eval` evaluates PPO runs", args.run),
        )
        .with_help("a grid run's evaluation is its summary.json (greedy episodes from random starts, with their optimal lengths); train again with eval_episodes = N for more"));
    }
    let summary = ppo::evaluate(Path::new(&args.run), args.episodes)?;
    let line = if args.json {
        serde_json::to_string(&summary).expect("summaries serialize")
    } else {
        describe(&summary, &args.run)
    };
    print_line(out, &line)?;
    Ok(Outcome::Yes)
}

/// A progress bar on standard error (hidden when it is not a terminal).
pub fn progress_bar(len: u64, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {unit}  {{msg}}"
        ))
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar
}
