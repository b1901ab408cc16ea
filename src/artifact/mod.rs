//! Stage 4: self-contained FSA artifacts (SPEC 5): everything the runtime needs, so that it
//! never reruns the compiler. The JSON layout, version 1, is documented in
//! `grammar/artifact-v1.md`; [`Artifact::to_json`] writes it, [`Artifact::from_json`] reads and
//! validates it (format label and version first, then structure, references, determinism,
//! completeness and the stored flags and progress guards), reporting errors by JSON path.

mod json;
mod judge;
mod load;

pub use load::JSON_NEST_LIMIT;

use json::*;
pub use json::{FORMAT, VERSION};
pub use judge::Judgement;

use crate::automaton::{
    compile_flat, compile_task, Automaton, Cube, Edge, Guard, TaskAutomaton, MAX_ATOMS,
};
use crate::error::{Error, ErrorKind, Result};
use crate::logic::{ArithOp, Atom, CmpOp, Expr, Func, PredId, Predicate, Spec, TaskId, VarId};
use crate::span::{Source, Span};

/// A task of an artifact.
#[derive(Clone, Debug, PartialEq)]
pub struct CompiledTask {
    /// Its name; the flat composition of task `t` is named `t.flat`.
    pub name: String,
    /// Its normalised formula; `None` for a flat composition.
    pub formula: Option<String>,
    /// For a flat composition, the task it is the flat equivalent of.
    pub composition_of: Option<TaskId>,
    /// The automaton and the atoms it reads.
    pub automaton: TaskAutomaton,
    /// The atoms' names, as guards print them.
    pub atom_names: Vec<String>,
}

impl CompiledTask {
    /// The task's title in the exports (`tlc dot`, `tlc hoa`): `name: formula`,
    /// `name (flat composition)`, or `name (imported automaton)` for an automaton read from a
    /// HOA or Lomap file, which has neither formula nor hierarchy.
    pub fn title(&self) -> String {
        match (&self.formula, self.composition_of) {
            (Some(f), _) => format!("{}: {f}", self.name),
            (None, Some(_)) => format!("{} (flat composition)", self.name),
            (None, None) => format!("{} (imported automaton)", self.name),
        }
    }
}

/// A compiled spec: vars, predicates and every task's automaton.
#[derive(Clone, Debug, PartialEq)]
pub struct Artifact {
    /// The name of the spec it was compiled from.
    pub source_name: String,
    /// FNV-1a (64-bit) of the spec's text, as 16 hex digits.
    pub source_hash: String,
    /// The `--set` overrides it was compiled with.
    pub overrides: Vec<(String, f64)>,
    /// Var names, by [`VarId`].
    pub vars: Vec<String>,
    /// Constants after overrides.
    pub consts: Vec<(String, f64)>,
    /// Predicates, by [`PredId`].
    pub preds: Vec<Predicate>,
    /// Predicates as text, by [`PredId`].
    pub pred_texts: Vec<String>,
    /// Tasks, by [`TaskId`].
    pub tasks: Vec<CompiledTask>,
    /// The task to train or check by default.
    pub root: TaskId,
}

impl Artifact {
    /// Compiles every task of `spec`; with `flat`, also the flat composition of `root`, which
    /// becomes the root.
    pub fn compile(
        spec: &Spec,
        overrides: &[(String, f64)],
        root: TaskId,
        flat: bool,
        max_states: usize,
    ) -> Result<Artifact> {
        let mut tasks = Vec::new();
        for (i, t) in spec.tasks().iter().enumerate() {
            let automaton = compile_task(spec, TaskId(i as u32), max_states)?;
            let atom_names = automaton.atom_names(spec);
            tasks.push(CompiledTask {
                name: t.name.clone(),
                formula: Some(spec.formula_text(&t.formula)),
                composition_of: None,
                automaton,
                atom_names,
            });
        }
        let mut root = root;
        if flat {
            let automaton = compile_flat(spec, root, max_states)?;
            let atom_names = automaton.atom_names(spec);
            tasks.push(CompiledTask {
                name: format!("{}.flat", spec.task(root).name),
                formula: None,
                composition_of: Some(root),
                automaton,
                atom_names,
            });
            root = TaskId(tasks.len() as u32 - 1);
        }
        Ok(Artifact {
            source_name: spec.source().name().to_string(),
            source_hash: format!("{:016x}", fnv1a(spec.source().text().as_bytes())),
            overrides: overrides.to_vec(),
            vars: spec.vars().iter().map(|v| v.name.clone()).collect(),
            consts: spec.consts().iter().map(|c| (c.name.clone(), c.value)).collect(),
            preds: spec.preds().to_vec(),
            pred_texts: (0..spec.preds().len()).map(|i| spec.pred_text(PredId(i as u32))).collect(),
            tasks,
            root,
        })
    }

    /// An artifact of imported automata (HOA, Lomap): each atom name becomes a free proposition
    /// `p`, read from column `p` as `p > 0` (as in a bare formula); the tasks have no formula;
    /// the last task is the root.
    pub fn imported(
        source_name: &str,
        source_text: &str,
        automata: Vec<(String, Vec<String>, Automaton)>,
    ) -> Artifact {
        let mut vars: Vec<String> =
            automata.iter().flat_map(|(_, names, _)| names.iter().cloned()).collect();
        vars.sort();
        vars.dedup();
        let preds: Vec<Predicate> = (0..vars.len())
            .map(|i| Predicate {
                name: Some(vars[i].clone()),
                lhs: Expr::Var(VarId(i as u32)),
                op: CmpOp::Gt,
                rhs: Expr::Num(0.0),
            })
            .collect();
        let pred_texts = vars.iter().map(|v| format!("{v} > 0")).collect();
        let tasks: Vec<CompiledTask> = automata
            .into_iter()
            .map(|(name, names, automaton)| {
                let atoms = names
                    .iter()
                    .map(|n| Atom::Pred(PredId(vars.binary_search(n).expect("collected") as u32)))
                    .collect();
                CompiledTask {
                    name,
                    formula: None,
                    composition_of: None,
                    automaton: TaskAutomaton { atoms, automaton },
                    atom_names: names,
                }
            })
            .collect();
        let root = TaskId(tasks.len().saturating_sub(1) as u32);
        Artifact {
            source_name: source_name.to_string(),
            source_hash: format!("{:016x}", fnv1a(source_text.as_bytes())),
            overrides: Vec::new(),
            vars,
            consts: Vec::new(),
            preds,
            pred_texts,
            tasks,
            root,
        }
    }

    /// Task `root` and every task beneath it, children first (as `tlc dot` and `tlc hoa` list
    /// them).
    pub fn below(&self, root: usize) -> Vec<usize> {
        crate::automaton::task_order(&self.automata(), root)
    }

    /// Whether task `t` reads other tasks (a hierarchy's inner node).
    pub fn is_hierarchical(&self, t: TaskId) -> bool {
        self.tasks[t.index()].automaton.atoms.iter().any(|a| matches!(a, Atom::Task(_)))
    }

    /// The flat composition of task `t` (one automaton over predicates that accepts where
    /// `t` does; SPEC 4): the artifact's own when it has one (`--flat`), else composed here
    /// (at most `max_states` states). `None` when `t` reads no task: it is flat itself.
    pub fn flat_task(&self, t: TaskId, max_states: usize) -> Result<Option<CompiledTask>> {
        if !self.is_hierarchical(t) {
            return Ok(None);
        }
        if let Some(flat) = self.tasks.iter().find(|u| u.composition_of == Some(t)) {
            return Ok(Some(flat.clone()));
        }
        let automaton = crate::automaton::flatten(&self.automata(), t.index(), max_states)?;
        let atom_names = automaton
            .atoms
            .iter()
            .map(|a| match a {
                Atom::Pred(p) => self.preds[p.index()]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("({})", self.pred_texts[p.index()])),
                Atom::Task(_) => unreachable!("a flat composition reads predicates"),
            })
            .collect();
        Ok(Some(CompiledTask {
            name: format!("{}.flat", self.tasks[t.index()].name),
            formula: None,
            composition_of: Some(t),
            automaton,
            atom_names,
        }))
    }

    /// The task named `name`, or the root.
    pub fn select_task(&self, name: Option<&str>) -> Result<TaskId> {
        let Some(name) = name else { return Ok(self.root) };
        self.tasks.iter().position(|t| t.name == name).map(|i| TaskId(i as u32)).ok_or_else(|| {
            let names: Vec<String> = self.tasks.iter().map(|t| format!("`{}`", t.name)).collect();
            Error::new(ErrorKind::Usage, format!("the artifact has no task `{name}`"))
                .with_help(format!("its tasks are {}", names.join(", ")))
        })
    }

    /// The spec the artifact states, rebuilt from its predicates' and formulas' text (for the
    /// evaluator; no automaton is rebuilt). Flat compositions have no formula and are left out.
    pub fn spec(&self) -> Result<Spec> {
        let name = format!("{} (as stored in the artifact)", self.source_name);
        let named = |p: &Predicate| p.name.clone();
        // A bare formula's free proposition `p` is a var and a predicate of the same name.
        if self.preds.iter().filter_map(named).any(|n| self.vars.contains(&n)) {
            let formula = self.tasks.iter().find_map(|t| t.formula.clone()).unwrap_or_default();
            return crate::load_formula(&Source::new(name, formula));
        }
        let mut text = String::new();
        if !self.vars.is_empty() {
            text.push_str(&format!("var {};\n", self.vars.join(", ")));
        }
        for (p, t) in self.preds.iter().zip(&self.pred_texts) {
            if let Some(n) = &p.name {
                text.push_str(&format!("pred {n} = {t};\n"));
            }
        }
        for t in &self.tasks {
            if let Some(f) = &t.formula {
                text.push_str(&format!("task {} = {f};\n", t.name));
            }
        }
        crate::load_spec(&Source::new(name, text), &[])
    }

    /// The predicates' names, by [`PredId`]: a predicate's own name, or its text over the
    /// vars' names when it has none (as the runtime's plots and `info["literal"]` in Python
    /// name them).
    pub fn pred_names(&self) -> Vec<String> {
        self.preds
            .iter()
            .map(|p| p.name.clone().unwrap_or_else(|| p.text(&|v| self.vars[v.index()].clone())))
            .collect()
    }

    /// The automata of every task, by [`TaskId`], as [`crate::automaton::Monitor`] reads them.
    pub fn automata(&self) -> Vec<TaskAutomaton> {
        self.tasks.iter().map(|t| t.automaton.clone()).collect()
    }

    /// The artifact as JSON (pretty-printed, deterministic: the same input gives the same bytes).
    pub fn to_json(&self) -> String {
        crate::automaton::set_phase(crate::automaton::Phase::Writing);
        let json = ArtifactJson {
            format: FORMAT.to_string(),
            version: VERSION,
            source: SourceJson {
                name: self.source_name.clone(),
                hash: self.source_hash.clone(),
                overrides: self
                    .overrides
                    .iter()
                    .map(|(n, v)| ConstJson { name: n.clone(), value: *v })
                    .collect(),
            },
            vars: self.vars.clone(),
            consts: self
                .consts
                .iter()
                .map(|(n, v)| ConstJson { name: n.clone(), value: *v })
                .collect(),
            predicates: self
                .preds
                .iter()
                .zip(&self.pred_texts)
                .map(|(p, text)| PredicateJson {
                    name: p.name.clone(),
                    text: text.clone(),
                    lhs: expr_json(&p.lhs),
                    op: p.op.as_str().to_string(),
                    rhs: expr_json(&p.rhs),
                })
                .collect(),
            tasks: self.tasks.iter().map(task_json).collect(),
            root: self.root.index(),
        };
        let mut text = serde_json::to_string_pretty(&json).expect("artifacts serialize");
        text.push('\n');
        text
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn expr_json(e: &Expr) -> ExprJson {
    let b = |e: &Expr| Box::new(expr_json(e));
    match e {
        Expr::Num(v) => ExprJson::Num(*v),
        Expr::Var(v) => ExprJson::Var(v.index()),
        Expr::Neg(a) => ExprJson::Neg(b(a)),
        Expr::Binary(ArithOp::Add, x, y) => ExprJson::Add(b(x), b(y)),
        Expr::Binary(ArithOp::Sub, x, y) => ExprJson::Sub(b(x), b(y)),
        Expr::Binary(ArithOp::Mul, x, y) => ExprJson::Mul(b(x), b(y)),
        Expr::Binary(ArithOp::Div, x, y) => ExprJson::Div(b(x), b(y)),
        Expr::Pow(a, n) => ExprJson::Pow(b(a), *n),
        Expr::Call(f, args) => ExprJson::Call {
            name: f.name().to_string(),
            args: args.iter().map(expr_json).collect(),
        },
    }
}

fn guard_json(g: &Guard, atoms: usize, names: &[String]) -> GuardJson {
    GuardJson { guard: g.text(names), cubes: g.cubes().iter().map(|c| c.pattern(atoms)).collect() }
}

fn task_json(t: &CompiledTask) -> TaskJson {
    let a = &t.automaton.automaton;
    let k = t.automaton.atoms.len();
    TaskJson {
        name: t.name.clone(),
        formula: t.formula.clone(),
        composition_of: t.composition_of.map(TaskId::index),
        atoms: t
            .automaton
            .atoms
            .iter()
            .map(|a| match a {
                Atom::Pred(p) => AtomJson::Predicate(p.index()),
                Atom::Task(t) => AtomJson::Task(t.index()),
            })
            .collect(),
        atom_names: t.atom_names.clone(),
        automaton: AutomatonJson {
            initial: 0,
            states: (0..a.len() as u32)
                .map(|q| {
                    crate::automaton::poll();
                    StateJson {
                        accepting: a.is_accepting(q),
                        trap: a.trap() == Some(q),
                        progress: guard_json(&a.progress_guard(q), k, &t.atom_names),
                    }
                })
                .collect(),
            edges: a
                .edges()
                .iter()
                .map(|e| {
                    crate::automaton::poll();
                    let g = guard_json(&e.guard, k, &t.atom_names);
                    EdgeJson { from: e.from, to: e.to, guard: g.guard, cubes: g.cubes }
                })
                .collect(),
        },
    }
}
