//! `tlc plot`: the learning curves of several runs on one figure.

use std::path::Path;

use tlc::plot::{pool, Curve};
use tlc::runtime::train::{read_curve, run_kind};
use tlc::Result;

use crate::args::PlotArgs;
use crate::Outcome;

pub fn run(args: &PlotArgs) -> Result<Outcome> {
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
