//! Stage 4: self-contained FSA artifacts (SPEC 5): everything the runtime needs, so that it
//! never reruns the compiler. The JSON layout, version 1, is documented in
//! `grammar/artifact-v1.md`; [`Artifact::to_json`] writes it, [`Artifact::from_json`] reads and
//! validates it (format label and version first, then structure, references, determinism,
//! completeness and the stored flags and progress guards), reporting errors by JSON path.

mod json;
mod judge;

use std::sync::Arc;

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

    /// Reads and validates an artifact; errors name the JSON path of what is wrong.
    ///
    /// Every artifact `tlc compile` writes reads back: a predicate's expression may nest as
    /// deep as the spec language lets it ([`crate::syntax::NEST_LIMIT`] levels), which in JSON
    /// is up to [`JSON_NEST_LIMIT`] levels, far past serde_json's own recursion limit (128).
    /// The text is checked against that limit first (an error located at the first bracket
    /// past it), then read without serde_json's limit on a stack of its own.
    pub fn from_json(source: &Arc<Source>) -> Result<Artifact> {
        check_json_nesting(source)?;
        stacker::grow(READ_STACK, || Artifact::read_json(source))
    }

    fn read_json(source: &Arc<Source>) -> Result<Artifact> {
        if source.text().trim().is_empty() {
            return Err(Error::new(
                ErrorKind::BadArtifact,
                format!(
                    "{}: the file is empty, where an artifact (JSON) was expected",
                    source.name()
                ),
            )
            .with_help("an artifact is what `tlc compile SPEC.tl -o fsa.json` writes"));
        }
        let value: serde_json::Value = {
            use serde::Deserialize;
            let mut de = serde_json::Deserializer::from_str(source.text());
            // the depth was checked by `check_json_nesting`, and the stack is ours
            de.disable_recursion_limit();
            serde_json::Value::deserialize(&mut de).and_then(|v| de.end().map(|()| v))
        }
        .map_err(|e| {
            // serde_json counts lines from 1 and columns in bytes from 1
            let lines = source.text().split('\n').count();
            let line_start = source.line_start(e.line().clamp(1, lines));
            let offset = source.clamp(line_start + e.column().saturating_sub(1));
            Error::at(
                ErrorKind::BadArtifact,
                format!("malformed JSON: {e}"),
                source,
                Span::new(offset, offset + 1),
                "here",
            )
        })?;
        let bad = |path: &str, message: String| {
            Error::new(ErrorKind::BadArtifact, format!("{}: {path}: {message}", source.name()))
        };
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(other) => {
                return Err(bad("$.format", format!("expected \"{FORMAT}\", found \"{other}\"")))
            }
            None => {
                return Err(bad(
                    "$.format",
                    format!("missing: a tlc artifact starts with \"format\": \"{FORMAT}\""),
                )
                .with_help("write artifacts with `tlc compile`"))
            }
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == u64::from(VERSION) => {}
            Some(v) => {
                return Err(bad(
                    "$.version",
                    format!("version {v} is not supported; this tlc reads version {VERSION}"),
                )
                .with_help("compile the spec again with this tlc"))
            }
            None => return Err(bad("$.version", "missing or not a number".to_string())),
        }
        let json: ArtifactJson = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            bad(&format!("$.{path}"), e.into_inner().to_string())
        })?;
        Loader { bad: &bad }.artifact(json)
    }
}

/// The deepest JSON nesting an artifact may have: an expression level takes at most 3 JSON
/// levels (`{"call": {"args": [...]}}`), below 4 of the artifact itself (`$`, `predicates`,
/// one predicate, `lhs`), with room for the loader to name an expression too deep by its path.
pub const JSON_NEST_LIMIT: usize = 3 * (crate::syntax::NEST_LIMIT + 4) + 8;

/// The stack [`Artifact::from_json`] reads on (the reader and the drop of the JSON tree
/// recurse once per level).
const READ_STACK: usize = 64 << 20;

/// Fails, located, at the first `[` or `{` nested deeper than [`JSON_NEST_LIMIT`] (outside
/// strings).
fn check_json_nesting(source: &Arc<Source>) -> Result<()> {
    let (mut depth, mut in_string, mut escaped) = (0usize, false, false);
    for (i, b) in source.text().bytes().enumerate() {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match b {
            b'"' => in_string = true,
            b'[' | b'{' => {
                depth += 1;
                if depth > JSON_NEST_LIMIT {
                    return Err(Error::at(
                        ErrorKind::TooDeep,
                        "the artifact's JSON is nested too deeply",
                        source,
                        Span::new(i, i + 1),
                        format!("more than {JSON_NEST_LIMIT} levels deep"),
                    )
                    .with_help(format!(
                        "tlc writes at most {JSON_NEST_LIMIT} levels (expressions nest at most {} levels in a spec): the file was not written by tlc compile, or was edited",
                        crate::syntax::NEST_LIMIT
                    )));
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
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

struct Loader<'a> {
    bad: &'a dyn Fn(&str, String) -> Error,
}

impl Loader<'_> {
    fn artifact(&self, json: ArtifactJson) -> Result<Artifact> {
        let bad = self.bad;
        for (i, v) in json.vars.iter().enumerate() {
            if json.vars[..i].contains(v) {
                return Err(bad(&format!("$.vars[{i}]"), format!("var `{v}` appears twice")));
            }
        }
        let mut preds = Vec::new();
        let mut pred_texts = Vec::new();
        for (i, p) in json.predicates.iter().enumerate() {
            let path = format!("$.predicates[{i}]");
            let op = match p.op.as_str() {
                "<" => CmpOp::Lt,
                "<=" => CmpOp::Le,
                ">" => CmpOp::Gt,
                ">=" => CmpOp::Ge,
                other => {
                    return Err(bad(
                        &format!("{path}.op"),
                        format!("`{other}` is not one of <, <=, >, >="),
                    ))
                }
            };
            let lhs = self.expr(&p.lhs, &format!("{path}.lhs"), json.vars.len())?;
            let rhs = self.expr(&p.rhs, &format!("{path}.rhs"), json.vars.len())?;
            let pred = Predicate { name: p.name.clone(), lhs, op, rhs };
            // the text is what `check` and `stats` show and re-read; the expression is what the
            // runtime evaluates: they must agree, or the file was edited by hand
            let derived = pred.text(&|v| json.vars[v.index()].clone());
            if derived != p.text {
                return Err(bad(
                    &format!("{path}.text"),
                    format!(
                        "`{}` does not match the predicate's expression (lhs, op, rhs), which reads `{derived}`: the file was edited after tlc wrote it",
                        p.text
                    ),
                )
                .with_help("compile the spec again (`tlc compile SPEC.tl -o ...`), or edit the text and the expression alike"));
            }
            preds.push(pred);
            pred_texts.push(p.text.clone());
        }
        let n_tasks = json.tasks.len();
        if json.root >= n_tasks {
            return Err(bad(
                "$.root",
                format!("task {} does not exist (the artifact has {n_tasks})", json.root),
            ));
        }
        let mut tasks = Vec::new();
        for (i, t) in json.tasks.iter().enumerate() {
            let path = format!("$.tasks[{i}]");
            if json.tasks[..i].iter().any(|u| u.name == t.name) {
                return Err(bad(
                    &format!("{path}.name"),
                    format!("task `{}` appears twice", t.name),
                ));
            }
            tasks.push(self.task(t, &path, preds.len(), n_tasks)?);
        }
        // tasks read tasks: no cycles
        fn depth(
            tasks: &[CompiledTask],
            t: usize,
            open: &mut Vec<usize>,
        ) -> std::result::Result<(), usize> {
            if open.contains(&t) {
                return Err(t);
            }
            open.push(t);
            for a in &tasks[t].automaton.atoms {
                if let Atom::Task(c) = a {
                    depth(tasks, c.index(), open)?;
                }
            }
            open.pop();
            Ok(())
        }
        for t in 0..tasks.len() {
            if let Err(c) = depth(&tasks, t, &mut Vec::new()) {
                return Err(bad(
                    &format!("$.tasks[{c}].atoms"),
                    format!("task `{}` depends on itself", tasks[c].name),
                ));
            }
        }
        Ok(Artifact {
            source_name: json.source.name,
            source_hash: json.source.hash,
            overrides: json.source.overrides.into_iter().map(|c| (c.name, c.value)).collect(),
            vars: json.vars,
            consts: json.consts.into_iter().map(|c| (c.name, c.value)).collect(),
            preds,
            pred_texts,
            tasks,
            root: TaskId(json.root as u32),
        })
    }

    fn expr(&self, e: &ExprJson, path: &str, vars: usize) -> Result<Expr> {
        self.expr_at(e, path, vars, 1)
    }

    /// An expression `depth` levels deep (1 for a predicate's side).
    fn expr_at(&self, e: &ExprJson, path: &str, vars: usize, depth: usize) -> Result<Expr> {
        if depth > crate::syntax::NEST_LIMIT {
            return Err((self.bad)(
                path,
                format!(
                    "the expression nests more than {} levels, the spec language's limit",
                    crate::syntax::NEST_LIMIT
                ),
            )
            .with_help("tlc never writes such an expression: the file was edited"));
        }
        let sub = |e: &ExprJson, p: &str| self.expr_at(e, &format!("{path}.{p}"), vars, depth + 1);
        Ok(match e {
            ExprJson::Num(v) if v.is_finite() => Expr::Num(*v),
            ExprJson::Num(_) => {
                return Err((self.bad)(&format!("{path}.num"), "not a finite number".into()))
            }
            ExprJson::Var(v) if *v < vars => Expr::Var(VarId(*v as u32)),
            ExprJson::Var(v) => {
                return Err((self.bad)(
                    &format!("{path}.var"),
                    format!("var {v} does not exist (the artifact has {vars})"),
                ))
            }
            ExprJson::Neg(a) => Expr::Neg(Box::new(sub(a, "neg")?)),
            ExprJson::Add(a, b) => {
                Expr::Binary(ArithOp::Add, Box::new(sub(a, "add[0]")?), Box::new(sub(b, "add[1]")?))
            }
            ExprJson::Sub(a, b) => {
                Expr::Binary(ArithOp::Sub, Box::new(sub(a, "sub[0]")?), Box::new(sub(b, "sub[1]")?))
            }
            ExprJson::Mul(a, b) => {
                Expr::Binary(ArithOp::Mul, Box::new(sub(a, "mul[0]")?), Box::new(sub(b, "mul[1]")?))
            }
            ExprJson::Div(a, b) => {
                Expr::Binary(ArithOp::Div, Box::new(sub(a, "div[0]")?), Box::new(sub(b, "div[1]")?))
            }
            ExprJson::Call { name, args } => {
                let f = Func::from_name(name).ok_or_else(|| {
                    (self.bad)(&format!("{path}.call.name"), format!("unknown function `{name}`"))
                })?;
                let args = args
                    .iter()
                    .enumerate()
                    .map(|(i, a)| sub(a, &format!("call.args[{i}]")))
                    .collect::<Result<Vec<_>>>()?;
                let unary = matches!(f, Func::Abs | Func::Sqrt);
                if args.is_empty() || (unary && args.len() != 1) {
                    return Err((self.bad)(
                        &format!("{path}.call.args"),
                        format!("wrong number of arguments for `{name}`"),
                    ));
                }
                Expr::Call(f, args)
            }
        })
    }

    fn task(
        &self,
        t: &TaskJson,
        path: &str,
        n_preds: usize,
        n_tasks: usize,
    ) -> Result<CompiledTask> {
        let bad = self.bad;
        let mut atoms = Vec::new();
        for (j, a) in t.atoms.iter().enumerate() {
            atoms.push(match *a {
                AtomJson::Predicate(p) if p < n_preds => Atom::Pred(PredId(p as u32)),
                AtomJson::Task(c) if c < n_tasks => Atom::Task(TaskId(c as u32)),
                AtomJson::Predicate(p) => {
                    return Err(bad(
                        &format!("{path}.atoms[{j}]"),
                        format!("predicate {p} does not exist (the artifact has {n_preds})"),
                    ))
                }
                AtomJson::Task(c) => {
                    return Err(bad(
                        &format!("{path}.atoms[{j}]"),
                        format!("task {c} does not exist (the artifact has {n_tasks})"),
                    ))
                }
            });
        }
        if atoms.len() > MAX_ATOMS {
            return Err(bad(
                &format!("{path}.atoms"),
                format!("{} atoms; an automaton reads at most {MAX_ATOMS}", atoms.len()),
            ));
        }
        if t.atom_names.len() != atoms.len() {
            return Err(bad(
                &format!("{path}.atom_names"),
                format!("{} names for {} atoms", t.atom_names.len(), atoms.len()),
            ));
        }
        let composition_of = match t.composition_of {
            Some(c) if c < n_tasks => Some(TaskId(c as u32)),
            Some(c) => {
                return Err(bad(
                    &format!("{path}.composition_of"),
                    format!("task {c} does not exist"),
                ))
            }
            None => None,
        };
        let k = atoms.len();
        let names = &t.atom_names;
        let a = &t.automaton;
        let apath = format!("{path}.automaton");
        if a.states.is_empty() {
            return Err(bad(
                &format!("{apath}.states"),
                "an automaton has at least one state".into(),
            ));
        }
        if a.initial != 0 {
            return Err(bad(
                &format!("{apath}.initial"),
                "the initial state is state 0 in version 1".into(),
            ));
        }
        let guard = |cubes: &[String], gpath: &str, text: &str| -> Result<Guard> {
            let mut parsed = Vec::new();
            for (c, pattern) in cubes.iter().enumerate() {
                match Cube::from_pattern(pattern) {
                    Some(cube) if pattern.len() == k => parsed.push(cube),
                    _ => {
                        return Err(bad(
                            &format!("{gpath}.cubes[{c}]"),
                            format!(
                            "`{pattern}` is not a cube over {k} atoms (one of 0, 1, - per atom)"
                        ),
                        ))
                    }
                }
            }
            let g = Guard::from_cubes(parsed);
            if g.text(names) != text {
                return Err(bad(
                    &format!("{gpath}.guard"),
                    format!("`{text}` does not match its cubes, which read `{}`", g.text(names)),
                ));
            }
            Ok(g)
        };
        let mut edges = Vec::new();
        for (e, edge) in a.edges.iter().enumerate() {
            let g = guard(&edge.cubes, &format!("{apath}.edges[{e}]"), &edge.guard)?;
            edges.push(Edge { from: edge.from, to: edge.to, guard: g });
        }
        let accepting: Vec<bool> = a.states.iter().map(|s| s.accepting).collect();
        let automaton = Automaton::from_edges(k, accepting, edges, names).map_err(
            |(edge, message)| match edge {
                Some(e) => bad(&format!("{apath}.edges[{e}]"), message),
                None => bad(&format!("{apath}.edges"), message),
            },
        )?;
        for (q, s) in a.states.iter().enumerate() {
            let spath = format!("{apath}.states[{q}]");
            let is_trap = automaton.trap() == Some(q as u32);
            if s.trap != is_trap {
                let why = if s.trap {
                    "is marked trap but is not a rejecting sink"
                } else {
                    "is the rejecting sink but is not marked trap"
                };
                return Err(bad(&format!("{spath}.trap"), format!("state {q} {why}")));
            }
            let stored = guard(&s.progress.cubes, &format!("{spath}.progress"), &s.progress.guard)?;
            if stored.letters(k) != automaton.progress_letters(q as u32) {
                let derived = automaton.progress_guard(q as u32);
                return Err(bad(
                    &format!("{spath}.progress"),
                    format!(
                        "does not match the edges that leave state {q}, which give `{}`",
                        derived.text(names)
                    ),
                ));
            }
        }
        Ok(CompiledTask {
            name: t.name.clone(),
            formula: t.formula.clone(),
            composition_of,
            automaton: TaskAutomaton { atoms, automaton },
            atom_names: t.atom_names.clone(),
        })
    }
}
