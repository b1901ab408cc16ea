//! A trajectory judged by a task of an artifact (`tlc check`, and `check` in Python): the
//! verdict of the task's automaton, and beside it the evaluator's and the robustness where the
//! task has a formula.

use super::Artifact;
use crate::automaton::Monitor;
use crate::error::Result;
use crate::eval::{evaluate, Settings, Trace};
use crate::logic::{Spec, TaskId};

/// What [`Artifact::judge`] finds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Judgement {
    /// The evaluator's verdict; for a task without a formula (an imported automaton), the
    /// automaton's.
    pub satisfied: bool,
    /// The robustness; `None` for a task without a formula.
    pub robustness: Option<f64>,
    /// Whether the task's automaton accepts after the whole trajectory.
    pub accepted: bool,
    /// The first step after which the automaton accepts, if any.
    pub accepted_at: Option<usize>,
}

impl Artifact {
    /// Judges `trace` by task `task`: its automaton is run over the trajectory, and the
    /// evaluator judges the task's formula on `spec` (the spec the artifact was compiled from,
    /// or [`Artifact::spec`]; only read when the task has a formula). A flat composition is
    /// judged by the evaluator through the task it composes. The two verdicts are returned
    /// side by side: when they differ, tlc has a bug, which the caller reports.
    pub fn judge(
        &self,
        spec: Result<Spec>,
        task: TaskId,
        trace: &Trace,
        settings: Settings,
    ) -> Result<Judgement> {
        let compiled = &self.tasks[task.index()];
        let judged = &self.tasks[compiled.composition_of.unwrap_or(task).index()];
        let automata = self.automata();
        let accepting =
            Monitor::new(&automata, task.index()).run(&self.preds, &self.vars, trace)?;
        let accepted = *accepting.last().expect("a trajectory has a state");
        let accepted_at = accepting.iter().position(|&a| a);
        // An imported automaton has no formula: only its verdict is known, not a robustness.
        let (satisfied, robustness) = match &judged.formula {
            Some(_) => {
                let spec = spec?;
                let spec_task = spec.select_task(Some(&judged.name))?;
                let v = evaluate(&spec, spec_task, trace, settings)?;
                (v.satisfied, Some(v.robustness))
            }
            None => (accepted, None),
        };
        Ok(Judgement { satisfied, robustness, accepted, accepted_at })
    }
}
