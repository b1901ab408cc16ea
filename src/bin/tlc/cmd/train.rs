//! `tlc train`: learning on an FSA-augmented MDP.

use tlc::runtime::train::{train_grid, GridConfig};
use tlc::{Error, ErrorKind, Result};

use crate::args::{AlgoArg, EnvArg, SpecArgs, TrainArgs};
use crate::input::{artifact, read_source};
use crate::Outcome;

pub fn run(args: &TrainArgs) -> Result<Outcome> {
    match (args.env, args.algo.unwrap_or(AlgoArg::Q)) {
        (EnvArg::Grid, AlgoArg::Q) => {}
        (EnvArg::Grid, AlgoArg::Ppo) => {
            return Err(Error::new(
                ErrorKind::Usage,
                "the grid is learned with tabular Q-learning (--algo q)",
            ))
        }
        (EnvArg::Particle, _) => {
            return Err(Error::new(ErrorKind::Usage, "the particle world is not available yet")
                .with_help("train on the grid: --env grid"))
        }
    }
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
    let art = artifact(&args.fsa, &SpecArgs { set: Vec::new() }, args.bound.max_states)?;
    let task = art.select_task(args.task.as_deref())?;
    let bar = progress_bar(config.q.updates);
    let trace = args.trace_rewards.as_deref().map(std::path::Path::new);
    let summary =
        train_grid(&art, task.index(), &config, std::path::Path::new(&args.out), trace, |row| {
            bar.set_position(row.updates);
            bar.set_message(format!(
                "success {:.2}, length {:.1}",
                row.success_fraction, row.episode_length_mean
            ));
        })?;
    bar.finish_and_clear();
    crate::print_line(
        &mut std::io::stdout().lock(),
        &format!(
            "{}: success {:.2} over {} episodes, length {:.1} ± {:.1}, optimality gap {:.2} (run in {})",
            summary.task,
            summary.success_rate,
            summary.episodes,
            summary.episode_length_mean,
            summary.episode_length_std,
            summary.optimality_gap_mean,
            args.out
        ),
    )?;
    Ok(Outcome::Yes)
}

/// A progress bar on standard error (hidden when it is not a terminal).
pub fn progress_bar(len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} updates  {msg}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar
}
