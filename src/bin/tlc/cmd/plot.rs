//! `tlc plot`: the learning curves of several runs on one figure.

use std::path::Path;

use tlc::plot::{pool, Curve};
use tlc::runtime::run::metrics::{read_curve, run_kind, RunKind};
use tlc::{Error, ErrorKind, Result};

use crate::args::PlotArgs;
use crate::Outcome;

pub fn run(args: &PlotArgs) -> Result<Outcome> {
    refuse_non_png(Path::new(&args.output), args.force)?;
    let x_name = axis(&args.runs)?;
    let runs = args
        .runs
        .iter()
        .map(|d| Ok((run_kind(Path::new(d)), read_curve(Path::new(d))?)))
        .collect::<Result<Vec<_>>>()?;
    let curves: Vec<Curve> = if args.pool {
        let mut kinds: Vec<(String, Vec<Curve>)> = Vec::new();
        for (kind, curve) in runs {
            let kind = kind.unwrap_or_else(|| curve.label.clone());
            match kinds.iter_mut().find(|(k, _)| *k == kind) {
                Some((_, curves)) => curves.push(curve),
                None => kinds.push((kind, vec![curve])),
            }
        }
        kinds
            .iter()
            .map(|(kind, curves)| pool(&format!("{kind}, {} runs", curves.len()), curves))
            .collect()
    } else {
        runs.into_iter().map(|(_, c)| c).collect()
    };
    tlc::plot::learning_curves_over(Path::new(&args.output), &args.title, x_name, &curves)?;
    Ok(Outcome::Yes)
}

/// `-o` onto an existing regular file that is not a PNG (a run's `metrics.csv`, a spec) is
/// refused unless `--force`: `tlc plot` only ever writes PNGs.
fn refuse_non_png(path: &Path, force: bool) -> Result<()> {
    use std::io::Read;
    if force || !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return Ok(());
    }
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path).and_then(|mut f| f.read(&mut head)).unwrap_or(0);
    if head[..n] == *b"\x89PNG\r\n\x1a\n" || n == 0 {
        return Ok(());
    }
    Err(Error::new(
        ErrorKind::Usage,
        format!("`{}` exists and is not a PNG: the plot would replace it", path.display()),
    )
    .with_help(
        "choose another -o (the default is learning_curves.png), or pass --force to replace it",
    ))
}

/// The x axis of the runs' curves: grid runs count Q-learning updates and PPO runs
/// iterations, so a figure that mixes them is refused.
fn axis(runs: &[String]) -> Result<&'static str> {
    let kinds: Vec<(&String, Option<RunKind>)> =
        runs.iter().map(|d| (d, RunKind::of(Path::new(d)))).collect();
    let grid = kinds.iter().find(|k| k.1 == Some(RunKind::QLearning));
    let ppo = kinds.iter().find(|k| k.1 == Some(RunKind::Ppo));
    match (grid, ppo) {
        (Some(g), Some(p)) => Err(Error::new(
            ErrorKind::Usage,
            format!(
                "`{}` is a grid run (x: Q-learning updates) and `{}` a PPO run (x: iterations): their curves do not share an axis",
                g.0, p.0
            ),
        )
        .with_help("plot the grid runs and the PPO runs in separate figures")),
        (None, Some(_)) => Ok(RunKind::Ppo.x_axis()),
        (Some(_), None) => Ok(RunKind::QLearning.x_axis()),
        (None, None) => Ok("policy updates"),
    }
}
