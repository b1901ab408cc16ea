//! The plots of a PPO run on the particle world (SPEC 9): the learning curve, and sample
//! trajectories of the deterministic policy over the regions (the paper's Figure 5).

use std::path::Path;

use super::particle::{Particle, REGION_RADIUS, SUB_NAMES};
use super::ppo_train::open_run;
use super::train::read_curve;
use crate::error::Result;
use crate::plot::{self, Disc, PlanePanel};

/// How many evaluation episodes `trajectories.png` draws.
pub const TRAJECTORIES: usize = 6;

/// Writes `learning_curve.png` and `trajectories.png` (the first evaluation episodes, the
/// same as `summary.json`'s) of the run in `dir`.
pub fn write(dir: &Path) -> Result<()> {
    let curve = read_curve(dir)?;
    let title = curve.label.clone();
    let x_name = super::train::RunKind::Ppo.x_axis();
    plot::learning_curves_over(&dir.join("learning_curve.png"), &title, x_name, &[curve])?;
    let mut trainer = open_run(dir)?;
    let th = trainer.threshold();
    let panels: Vec<PlanePanel> = (0..TRAJECTORIES)
        .map(|e| {
            let t = trainer.trajectory(e);
            let mut discs: Vec<Disc> = t
                .regions
                .iter()
                .enumerate()
                .map(|(k, &centre)| Disc {
                    name: format!("R{}", k + 1),
                    centre,
                    radius: REGION_RADIUS,
                    color: k,
                })
                .collect();
            for (s, &centre) in t.sub_regions.iter().enumerate() {
                let name = SUB_NAMES[s].to_string();
                discs.push(Disc { name, centre, radius: th, color: Particle::region_of(s) });
            }
            let outcome = if t.success { "success" } else { "failure" };
            let steps = t.positions.len().saturating_sub(1);
            PlanePanel {
                title: format!("episode {e}: {outcome} in {steps} steps"),
                discs,
                path: t.positions,
            }
        })
        .collect();
    plot::plane_trajectories(&dir.join("trajectories.png"), 1.0, &panels)
}
