//! Stage 2: syntax trees to a resolved, normalised [`Spec`].
//!
//! Lowering resolves names (vars, consts, predicates, tasks), folds constants (with `--set`
//! overrides), turns every inline comparison into an anonymous predicate, checks that each task
//! is co-safe and either flat (over predicates) or hierarchical (over tasks), rejects cycles,
//! and builds each task's formula in negation normal form through [`Formula`]'s smart
//! constructors.

mod expr;
mod formula;
mod lower;
mod print;

use std::sync::Arc;

pub use expr::{arith, power, verdict, ArithOp, CmpOp, Expr, Func, Predicate, MAX_EXPONENT};
pub use formula::{Atom, Formula, Literal, Node, PredId, TaskId, VarId};
pub use lower::{lower_formula, lower_spec, parse_override, spot_juxtaposition, Overrides};

use crate::error::{Error, ErrorKind, Result};
use crate::span::{Source, Span};

/// A state variable, bound by name to a column of the trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    /// Its name.
    pub name: String,
    /// Where it is declared (for a free proposition: where it is first used).
    pub span: Span,
}

/// A constant after folding and overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct Const {
    /// Its name.
    pub name: String,
    /// Its value.
    pub value: f64,
}

/// A task: a named formula over predicates (flat) or over tasks (hierarchical).
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Its name (`main` for a bare formula).
    pub name: String,
    /// The normalised formula.
    pub formula: Formula,
    /// Where the task is declared.
    pub span: Span,
}

impl Task {
    /// The formula's atoms, in order of first appearance.
    pub fn atoms(&self) -> Vec<Atom> {
        self.formula.atoms()
    }

    /// Whether the task's atoms are tasks.
    pub fn is_hierarchical(&self) -> bool {
        self.atoms().iter().any(|a| matches!(a, Atom::Task(_)))
    }
}

/// A lowered spec: every name resolved, every task checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    source: Arc<Source>,
    vars: Vec<Var>,
    consts: Vec<Const>,
    preds: Vec<Predicate>,
    tasks: Vec<Task>,
}

impl Spec {
    /// The source the spec was lowered from.
    pub fn source(&self) -> &Arc<Source> {
        &self.source
    }

    /// The vars, in declaration order.
    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    /// The constants, in declaration order, with their final values.
    pub fn consts(&self) -> &[Const] {
        &self.consts
    }

    /// The predicates: declared ones in declaration order, then inline comparisons.
    pub fn preds(&self) -> &[Predicate] {
        &self.preds
    }

    /// The tasks, in declaration order.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// The var with id `id`.
    pub fn var(&self, id: VarId) -> &Var {
        &self.vars[id.index()]
    }

    /// The predicate with id `id`.
    pub fn pred(&self, id: PredId) -> &Predicate {
        &self.preds[id.index()]
    }

    /// The task with id `id`.
    pub fn task(&self, id: TaskId) -> &Task {
        &self.tasks[id.index()]
    }

    /// The task named `name`.
    pub fn task_named(&self, name: &str) -> Option<TaskId> {
        self.tasks.iter().position(|t| t.name == name).map(|i| TaskId(i as u32))
    }

    /// The task to check or compile when none is named: `main` if declared, otherwise the one
    /// task that no other task uses.
    pub fn root(&self) -> Result<TaskId> {
        if let Some(id) = self.task_named("main") {
            return Ok(id);
        }
        let mut used = vec![false; self.tasks.len()];
        for t in &self.tasks {
            for a in t.atoms() {
                if let Atom::Task(c) = a {
                    used[c.index()] = true;
                }
            }
        }
        let tops: Vec<usize> = (0..self.tasks.len()).filter(|&i| !used[i]).collect();
        match tops.as_slice() {
            [one] => Ok(TaskId(*one as u32)),
            [] => Err(Error::new(ErrorKind::Usage, "the spec declares no task")
                .with_source(&self.source)
                .with_help("add a task, e.g. `task main = F A;`")),
            many => {
                let names: Vec<String> =
                    many.iter().map(|&i| format!("`{}`", self.tasks[i].name)).collect();
                Err(Error::new(
                    ErrorKind::Usage,
                    format!("the spec has several top-level tasks: {}", names.join(", ")),
                )
                .with_help("choose one with `--task NAME`, or name one `main`"))
            }
        }
    }

    /// The task named `name`, or the [`root`](Self::root) when `name` is `None`.
    pub fn select_task(&self, name: Option<&str>) -> Result<TaskId> {
        let Some(name) = name else { return self.root() };
        self.task_named(name).ok_or_else(|| {
            let names: Vec<String> = self.tasks.iter().map(|t| format!("`{}`", t.name)).collect();
            Error::new(ErrorKind::Usage, format!("the spec has no task `{name}`"))
                .with_help(format!("its tasks are {}", names.join(", ")))
        })
    }

    /// Every task that `task` depends on, children before parents, `task` last; each once.
    pub fn task_order(&self, task: TaskId) -> Vec<TaskId> {
        fn visit(spec: &Spec, t: TaskId, out: &mut Vec<TaskId>) {
            if out.contains(&t) {
                return;
            }
            for a in spec.task(t).atoms() {
                if let Atom::Task(c) = a {
                    visit(spec, c, out);
                }
            }
            out.push(t);
        }
        let mut out = Vec::new();
        visit(self, task, &mut out);
        out
    }

    /// How a literal's atom prints: a name, or an inline comparison in parentheses.
    pub fn atom_text(&self, atom: Atom) -> String {
        match atom {
            Atom::Task(t) => self.task(t).name.clone(),
            Atom::Pred(p) => match &self.pred(p).name {
                Some(name) => name.clone(),
                None => format!("({})", self.pred_text(p)),
            },
        }
    }

    /// A predicate's comparison as text.
    pub fn pred_text(&self, id: PredId) -> String {
        self.pred(id).text(&|v| self.var(v).name.clone())
    }

    /// The formula as text that parses back to it (ASCII operators, fewest parentheses).
    pub fn formula_text(&self, f: &Formula) -> String {
        print::formula_text(f, &|a| self.atom_text(a))
    }
}
