//! `tlc plot`: the learning curves of several runs on one figure, against environment steps
//! (the axis every learner shares, so Q-learning and PPO runs may be drawn together).

use std::path::Path;

use tlc::plot::{pool, Curve};
use tlc::runtime::run::metrics::{read_curve, run_kind};
use tlc::{Error, ErrorKind, Result};

use crate::args::PlotArgs;
use crate::Outcome;

pub fn run(args: &PlotArgs) -> Result<Outcome> {
    refuse_non_png(Path::new(&args.output), args.force)?;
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
    tlc::plot::learning_curves(Path::new(&args.output), &args.title, &curves)?;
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
