//! What every augmented-MDP class (`Monitor`, `GridMdp`, `ParticleMdp`, `ParticleVec`) shares:
//! its settings, read from the keyword arguments they all take, and the report of a step
//! (`info`).

use pyo3::prelude::*;
use pyo3::types::PyDict;

use tlc::artifact::Artifact;

use tlc::runtime::mdp::{Reward, Settings, Transition};

use crate::errors::usage;

/// The settings of an augmented MDP from the keyword arguments every runtime class takes.
pub(crate) fn settings(
    reward: &str,
    gamma: f64,
    w: f64,
    rho_max: f64,
    end_on_trap: bool,
    horizon: usize,
) -> PyResult<Settings> {
    let reward = match reward {
        "paper" => Reward::Paper,
        "potential" => Reward::Potential { gamma },
        "acceptance" => Reward::Acceptance { gamma },
        "progress" => Reward::Progress { gamma },
        _ => {
            return Err(usage(format!(
                "reward `{reward}`: use \"paper\", \"potential\", \"acceptance\" or \"progress\""
            )))
        }
    };
    if !(w >= 0.0 && w.is_finite()) {
        return Err(usage("w must be a non-negative number"));
    }
    if !(rho_max > 0.0 && rho_max.is_finite()) {
        return Err(usage("rho_max must be positive"));
    }
    if !(0.0..=1.0).contains(&gamma) {
        return Err(usage("gamma must be in [0, 1]"));
    }
    if horizon == 0 {
        return Err(usage("horizon must be positive"));
    }
    Ok(Settings { w, rho_max, end_on_trap, horizon, reward, discount: gamma })
}

/// What every augmented MDP reports beside the observation.
pub(crate) struct Report {
    pub(crate) pred_names: Vec<String>,
    pub(crate) task_names: Vec<String>,
}

impl Report {
    pub(crate) fn new(artifact: &Artifact, order: &[usize]) -> Report {
        Report {
            pred_names: artifact.pred_names(),
            task_names: order.iter().map(|&t| artifact.tasks[t].name.clone()).collect(),
        }
    }

    fn literal(&self, t: &Transition) -> Option<String> {
        t.witness.map(|(p, positive)| {
            format!("{}{}", if positive { "" } else { "!" }, self.pred_names[p.index()])
        })
    }

    /// The `info` of a step: the automaton states before and after (children first, the root
    /// last), the root's edge, the sparse and dense terms, the dense literal, success.
    pub(crate) fn info<'py>(
        &self,
        py: Python<'py>,
        t: &Transition,
        before: &[u32],
        after: &[u32],
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("states_before", before.to_vec())?;
        d.set_item("states", after.to_vec())?;
        d.set_item("root_edge", t.root_edge)?;
        d.set_item("sparse", t.sparse)?;
        d.set_item("dense", t.dense)?;
        d.set_item("literal", self.literal(t))?;
        d.set_item("success", t.success)?;
        Ok(d)
    }
}
