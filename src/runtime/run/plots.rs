//! The plots of a PPO run (SPEC 9): the learning curve, and sample trajectories of the
//! deterministic policy over the regions (the paper's Figures 4 and 5).

use std::path::Path;

use super::metrics::read_curve;
use super::ppo::{open_run, OpenRun, GRID_SIZE};
use crate::error::Result;
use crate::plot::{self, Disc, PlanePanel};
use crate::runtime::env::particle::{Particle, REGION_RADIUS, SUB_NAMES};

/// The most evaluation episodes `trajectories.png` draws.
pub const TRAJECTORIES: usize = 6;

/// How many episodes `trajectories.png` draws: the evaluation's, at most [`TRAJECTORIES`]
/// (issue 26 row 11: 6 panels were drawn for 5 episodes, one of them a seventh episode).
fn panels_shown(eval_episodes: usize) -> usize {
    TRAJECTORIES.min(eval_episodes)
}

/// Writes `learning_curve.png` and `trajectories.png` (the first evaluation episodes, the
/// same as `summary.json`'s) of the PPO run in `dir`.
pub fn write(dir: &Path) -> Result<()> {
    let curve = read_curve(dir)?;
    let title = curve.label.clone();
    plot::learning_curves(&dir.join("learning_curve.png"), &title, &[curve])?;
    let run = open_run(dir)?;
    let shown = panels_shown(run.config().eval_episodes);
    match run {
        OpenRun::Particle(mut trainer) => {
            let th = trainer.env().th();
            let panels: Vec<PlanePanel> = (0..shown)
                .map(|e| {
                    let t = trainer.record(e);
                    let env: &Particle = trainer.env();
                    let mut discs: Vec<Disc> = env
                        .regions()
                        .iter()
                        .enumerate()
                        .map(|(k, &centre)| Disc {
                            name: format!("R{}", k + 1),
                            centre,
                            radius: REGION_RADIUS,
                            color: k,
                        })
                        .collect();
                    for (s, &centre) in env.sub_regions().iter().enumerate() {
                        let name = SUB_NAMES[s].to_string();
                        discs.push(Disc {
                            name,
                            centre,
                            radius: th,
                            color: Particle::region_of(s),
                        });
                    }
                    let outcome = if t.success { "success" } else { "failure" };
                    let steps = t.observations.len().saturating_sub(1);
                    PlanePanel {
                        title: format!("episode {e}: {outcome} in {steps} steps"),
                        discs,
                        path: t.observations.iter().map(|o| [o[0], o[1]]).collect(),
                    }
                })
                .collect();
            plot::plane_trajectories(&dir.join("trajectories.png"), 1.0, &panels)
        }
        OpenRun::Grid(mut trainer) => {
            let artifact = super::ppo::load_run(dir)?.2;
            let regions = super::grid::grid_regions(&artifact, GRID_SIZE);
            let paths: Vec<Vec<(i64, i64)>> = (0..shown)
                .map(|e| {
                    let t = trainer.record(e);
                    t.observations.iter().map(|o| (o[0] as i64, o[1] as i64)).collect()
                })
                .collect();
            let size = GRID_SIZE as usize;
            plot::grid_trajectories(&dir.join("trajectories.png"), &title, size, &regions, &paths)
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn no_more_panels_than_evaluation_episodes() {
        assert_eq!(super::panels_shown(5), 5);
        assert_eq!(super::panels_shown(1), 1);
        assert_eq!(super::panels_shown(50), super::TRAJECTORIES);
    }
}
