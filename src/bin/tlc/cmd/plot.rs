//! `tlc plot`: the learning curves of several runs on one figure.

use std::path::Path;

use tlc::runtime::train::read_curve;
use tlc::Result;

use crate::args::PlotArgs;
use crate::Outcome;

pub fn run(args: &PlotArgs) -> Result<Outcome> {
    let curves = args.runs.iter().map(|d| read_curve(Path::new(d))).collect::<Result<Vec<_>>>()?;
    tlc::plot::learning_curves(Path::new(&args.output), &args.title, &curves)?;
    Ok(Outcome::Yes)
}
