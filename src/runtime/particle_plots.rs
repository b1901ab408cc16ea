//! The plots of a PPO run on the particle world (SPEC 9): the learning curve, and sample
//! trajectories of the deterministic policy over the regions (the paper's Figure 5).

use std::path::Path;

use super::train::read_curve;
use crate::error::Result;
use crate::plot;

/// Writes `learning_curve.png` of the run in `dir`.
pub fn write(dir: &Path) -> Result<()> {
    let curve = read_curve(dir)?;
    let title = curve.label.clone();
    plot::learning_curves(&dir.join("learning_curve.png"), &title, &[curve])
}
