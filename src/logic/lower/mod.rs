//! Lowering: [`SpecAst`] / [`FormulaAst`] to [`Spec`]. See the module documentation of
//! [`crate::logic`].
//!
//! This module holds the entry points and the lowering of declarations and formulas; [`arith`]
//! lowers constants and expressions, [`checks`] holds the whole-formula checks and the helpers
//! of messages.

use std::collections::HashMap;
use std::sync::Arc;

use super::expr::{Expr, Func, Predicate};
use super::formula::{Atom, Formula, PredId, TaskId, VarId};
use super::{Const, Spec, Task, Var};
use crate::error::{Error, ErrorKind, Result};
use crate::span::{Source, Span};
use crate::syntax::{
    BinaryOp, CmpOp, Comparison, DeclKind, ExprAst, ExprKind, FormulaAst, FormulaKind, Ident,
    NaryOp, SpecAst, UnaryOp,
};

mod arith;
mod checks;

pub use checks::spot_juxtaposition;
use checks::*;

/// `--set NAME=VALUE` values that replace constants of a spec.
pub type Overrides = [(String, f64)];

/// Lowers a parsed spec file. `overrides` replace the values of named constants.
pub fn lower_spec(ast: &SpecAst, source: &Arc<Source>, overrides: &Overrides) -> Result<Spec> {
    let mut l = Lowerer::new(source, false);
    let mut const_decls = Vec::new();
    let mut pred_decls = Vec::new();
    let mut task_decls = Vec::new();
    for decl in &ast.decls {
        match &decl.kind {
            DeclKind::Var(names) => {
                for name in names {
                    l.declare(name, Sort::Var, l.vars.len())?;
                    l.vars.push(Var { name: name.name.clone(), span: name.span });
                }
            }
            DeclKind::Const { name, value } => {
                l.declare(name, Sort::Const, const_decls.len())?;
                const_decls.push((name, value));
            }
            DeclKind::Pred { name, body } => {
                l.declare(name, Sort::Pred, pred_decls.len())?;
                pred_decls.push((name, body));
            }
            DeclKind::Task { name, body } => {
                l.declare(name, Sort::Task, task_decls.len())?;
                task_decls.push((name, body));
            }
        }
    }
    l.const_values = vec![ConstState::Pending; const_decls.len()];
    for (name, value) in overrides {
        match l.names.get(name.as_str()) {
            Some(entry) if entry.sort == Sort::Const => {
                l.const_values[entry.index] = ConstState::Done(*value)
            }
            found => {
                let consts: Vec<String> =
                    const_decls.iter().map(|(n, _)| format!("`{}`", n.name)).collect();
                let what = match found {
                    Some(e) => format!("`{name}` is a {}, not a const", e.sort.noun()),
                    None => format!("the spec has no const `{name}`"),
                };
                let help = if consts.is_empty() {
                    "the spec declares no constants".to_string()
                } else {
                    format!("its constants are {}", consts.join(", "))
                };
                return Err(
                    Error::new(ErrorKind::Usage, format!("--set {name}: {what}")).with_help(help)
                );
            }
        }
    }
    let mut consts = Vec::new();
    for (i, (name, _)) in const_decls.iter().enumerate() {
        let value = l.const_value(i, &const_decls, &mut Vec::new())?;
        consts.push(Const { name: name.name.clone(), value });
    }
    for (name, body) in &pred_decls {
        let mut pred = l.comparison(body)?;
        pred.name = Some(name.name.clone());
        l.preds.push(pred);
    }
    let mut tasks = Vec::new();
    let mut uses = Vec::new();
    for (name, body) in &task_decls {
        let mut task_uses = Vec::new();
        let formula = l.formula(body, None, &mut task_uses)?;
        check_not_mixed(source, name, &task_uses, &l)?;
        tasks.push(Task { name: name.name.clone(), formula, span: name.span });
        uses.push(task_uses);
    }
    check_task_cycles(source, &tasks, &uses)?;
    let spec = Spec { source: source.clone(), vars: l.vars, consts, preds: l.preds, tasks };
    check_printable(number_canonically(spec, pred_decls.len()))
}

/// Lowers a bare formula into a spec with one task, `main`. Every name used as an atom is a
/// free proposition `p`, read from the trajectory's column `p` as the predicate `p > 0`; every
/// name inside a comparison is a var.
pub fn lower_formula(ast: &FormulaAst, source: &Arc<Source>) -> Result<Spec> {
    let mut l = Lowerer::new(source, true);
    let formula = l.formula(ast, None, &mut Vec::new())?;
    let task = Task { name: "main".to_string(), formula, span: ast.span };
    let spec = Spec {
        source: source.clone(),
        vars: l.vars,
        consts: Vec::new(),
        preds: l.preds,
        tasks: vec![task],
    };
    check_printable(number_canonically(spec, 0))
}

/// Rejects a task whose normal form prints nested deeper than the parser accepts (printing can
/// add a level, as in `F x < 1`, printed `F (x < 1)`), so that every formula tlc accepts prints
/// as text that it accepts again.
fn check_printable(spec: Spec) -> Result<Spec> {
    for task in spec.tasks() {
        let text = spec.formula_text(&task.formula);
        // every level of nesting takes at least one character
        if text.len() < crate::syntax::NEST_LIMIT {
            continue;
        }
        let printed = Source::new("<normal form>", text);
        if let Err(e) = crate::syntax::parse_formula(&printed) {
            debug_assert_eq!(
                e.kind(),
                ErrorKind::TooDeep,
                "printed formulas parse: {}",
                e.render()
            );
            return Err(Error::at(
                ErrorKind::TooDeep,
                format!("task `{}` is nested too deeply once normalised", task.name),
                &spec.source,
                task.span,
                format!("its normal form nests more than {} levels", crate::syntax::NEST_LIMIT),
            )
            .with_help("split the formula into tasks, or the expression into constants"));
        }
    }
    Ok(spec)
}

/// Renumbers the predicates after the first `declared` ones (inline comparisons, and the free
/// propositions of a bare formula) in the order of their text. Ids then depend only on which
/// predicates a spec has, not on where they first appear, so that the operand order of `&` and
/// `|` (which follows ids) survives printing and parsing again.
fn number_canonically(mut spec: Spec, declared: usize) -> Spec {
    let mut order: Vec<usize> = (declared..spec.preds.len()).collect();
    order.sort_by_cached_key(|&i| spec.atom_text(Atom::Pred(PredId(i as u32))));
    let mut new_id: Vec<usize> = (0..spec.preds.len()).collect();
    for (k, &old) in order.iter().enumerate() {
        new_id[old] = declared + k;
    }
    let mut slots: Vec<Option<Predicate>> = spec.preds.drain(..).map(Some).collect();
    let mut by_new = vec![None; slots.len()];
    for (old, slot) in slots.iter_mut().enumerate() {
        by_new[new_id[old]] = slot.take();
    }
    spec.preds = by_new.into_iter().map(|p| p.expect("a permutation")).collect();
    let map = |a: Atom| match a {
        Atom::Pred(p) => Atom::Pred(PredId(new_id[p.index()] as u32)),
        task => task,
    };
    for task in &mut spec.tasks {
        task.formula = task.formula.map_atoms(&map);
    }
    spec
}

/// Parses a `NAME=VALUE` override.
pub fn parse_override(text: &str) -> Result<(String, f64)> {
    let usage = || {
        Error::new(
            ErrorKind::Usage,
            format!("--set expects NAME=VALUE with a finite number, got `{text}`"),
        )
        .with_help("for example `--set th=2`")
    };
    let (name, value) = text.split_once('=').ok_or_else(usage)?;
    let value: f64 = value.trim().parse().map_err(|_| usage())?;
    if name.trim().is_empty() || !value.is_finite() {
        return Err(usage());
    }
    Ok((name.trim().to_string(), value))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sort {
    Var,
    Const,
    Pred,
    Task,
}

impl Sort {
    fn noun(self) -> &'static str {
        match self {
            Sort::Var => "var",
            Sort::Const => "const",
            Sort::Pred => "predicate",
            Sort::Task => "task",
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    sort: Sort,
    index: usize,
    span: Span,
}

#[derive(Clone, Copy, Debug)]
enum ConstState {
    Pending,
    InProgress,
    Done(f64),
}

/// Why a subformula is negated: by `!` or as the premise of `->`.
#[derive(Clone, Copy, Debug)]
struct Negation {
    span: Span,
    by_implication: bool,
}

struct Lowerer<'a> {
    source: &'a Arc<Source>,
    free: bool,
    names: HashMap<String, Entry>,
    vars: Vec<Var>,
    preds: Vec<Predicate>,
    const_values: Vec<ConstState>,
    free_props: HashMap<String, PredId>,
    /// The inline (unnamed) predicates by [`pred_hash`].
    inline: HashMap<u64, Vec<usize>>,
}

impl<'a> Lowerer<'a> {
    fn new(source: &'a Arc<Source>, free: bool) -> Self {
        Lowerer {
            source,
            free,
            names: HashMap::new(),
            vars: Vec::new(),
            preds: Vec::new(),
            const_values: Vec::new(),
            free_props: HashMap::new(),
            inline: HashMap::new(),
        }
    }

    fn declare(&mut self, name: &Ident, sort: Sort, index: usize) -> Result<()> {
        if let Some(previous) = self.names.get(&name.name) {
            return Err(Error::at(
                ErrorKind::DuplicateName,
                format!("`{}` is declared twice", name.name),
                self.source,
                name.span,
                "declared again here",
            )
            .with_note(previous.span, format!("first declared here, as a {}", previous.sort.noun()))
            .with_help("every var, const, predicate and task needs a name of its own"));
        }
        self.names.insert(name.name.clone(), Entry { sort, index, span: name.span });
        Ok(())
    }

    fn unknown(&self, name: &Ident, sorts: &[Sort], what: &str) -> Error {
        let candidates =
            self.names.iter().filter(|(_, e)| sorts.contains(&e.sort)).map(|(n, _)| n.as_str());
        let err = Error::at(
            ErrorKind::UnknownName,
            format!("unknown name `{}`", name.name),
            self.source,
            name.span,
            "not declared",
        );
        match closest(&name.name, candidates) {
            Some(best) => err.with_help(format!("did you mean `{best}`?")),
            None => err.with_help(format!("declare it first, as {what}")),
        }
    }

    fn atom(&mut self, name: &Ident) -> Result<Atom> {
        if self.free {
            if let Some(&id) = self.free_props.get(&name.name) {
                return Ok(Atom::Pred(id));
            }
            if let Some(spot) = spot_juxtaposition(&name.name) {
                return Err(Error::at(
                    ErrorKind::UnknownName,
                    format!("`{}` reads as Spot's juxtaposed operators", name.name),
                    self.source,
                    name.span,
                    "not taken as a free proposition",
                )
                .with_help(format!(
                    "did you mean {spot}? write --syntax spot for Spot's syntax; a proposition \
                     with this name must be declared in a spec file (`pred {} = ...;`)",
                    name.name
                )));
            }
            let var = self.var_id(name);
            self.preds.push(Predicate {
                name: Some(name.name.clone()),
                lhs: Expr::Var(var),
                op: CmpOp::Gt,
                rhs: Expr::Num(0.0),
            });
            let id = PredId(self.preds.len() as u32 - 1);
            self.free_props.insert(name.name.clone(), id);
            return Ok(Atom::Pred(id));
        }
        match self.names.get(&name.name).copied() {
            Some(Entry { sort: Sort::Pred, index, .. }) => Ok(Atom::Pred(PredId(index as u32))),
            Some(Entry { sort: Sort::Task, index, .. }) => Ok(Atom::Task(TaskId(index as u32))),
            Some(entry) => {
                let help = if entry.sort == Sort::Var {
                    format!(
                        "compare it, e.g. `F ({} > 0)`, or declare a predicate over it",
                        name.name
                    )
                } else {
                    "a formula's atoms are predicates and tasks".to_string()
                };
                Err(Error::at(
                    ErrorKind::WrongSort,
                    format!("`{}` is a {}, not a predicate or task", name.name, entry.sort.noun()),
                    self.source,
                    name.span,
                    "used as a formula",
                )
                .with_note(entry.span, "declared here")
                .with_help(help))
            }
            None => match spot_juxtaposition(&name.name) {
                Some(spot) => Err(self.unknown(name, &[], "").with_help(format!(
                    "did you mean {spot}? write --syntax spot for Spot's syntax, or declare \
                         `{}` as a predicate or task",
                    name.name
                ))),
                None => Err(self.unknown(
                    name,
                    &[Sort::Pred, Sort::Task],
                    "`pred NAME = ...;` or `task NAME = ...;`",
                )),
            },
        }
    }

    /// Lowers `f` in negation normal form; `negation` says whether (and why) `f` stands under
    /// an odd number of negations. `uses` collects every atom with the span that names it.
    fn formula(
        &mut self,
        f: &FormulaAst,
        negation: Option<Negation>,
        uses: &mut Vec<(Atom, Span)>,
    ) -> Result<Formula> {
        crate::automaton::poll();
        let negated = negation.is_some();
        Ok(match &f.kind {
            FormulaKind::Const(b) => Formula::constant(*b != negated),
            FormulaKind::Atom(name) => {
                let atom = self.atom(name)?;
                uses.push((atom, name.span));
                Formula::lit(atom, negated)
            }
            FormulaKind::Compare(c) => {
                let atom = Atom::Pred(self.inline_pred(c)?);
                uses.push((atom, c.span));
                Formula::lit(atom, negated)
            }
            FormulaKind::Unary { op: UnaryOp::Not, op_span, arg } => {
                let flipped = match negation {
                    Some(_) => None,
                    None => Some(Negation { span: *op_span, by_implication: false }),
                };
                self.formula(arg, flipped, uses)?
            }
            FormulaKind::Unary { op: UnaryOp::Always, op_span, arg } => {
                match negation {
                    // !G a is F !a: co-safe once the negation is pushed inward.
                    Some(_) => Formula::eventually(self.formula(arg, negation, uses)?),
                    None => return Err(Error::at(
                        ErrorKind::NotCoSafe,
                        "`G` (always) is not co-safe",
                        self.source,
                        *op_span,
                        "no finite prefix can witness this",
                    )
                    .with_help(
                        "scTLTL is the co-safe fragment: every satisfied task is witnessed by a \
                         finite prefix; say what must eventually happen with `F`, `U` or `T`",
                    )),
                }
            }
            FormulaKind::Unary { op, op_span, arg } => {
                if let Some(n) = negation {
                    return Err(self.negated_temporal(*op_span, op_name_unary(*op), n));
                }
                let arg = self.formula(arg, None, uses)?;
                match op {
                    UnaryOp::Eventually => Formula::eventually(arg),
                    UnaryOp::Next => Formula::next(arg),
                    UnaryOp::Not | UnaryOp::Always => unreachable!(),
                }
            }
            FormulaKind::Binary { op: BinaryOp::Implies, op_span, lhs, rhs } => match negation {
                None => {
                    let premise = Some(Negation { span: *op_span, by_implication: true });
                    let a = self.formula(lhs, premise, uses)?;
                    Formula::or([a, self.formula(rhs, None, uses)?])
                }
                Some(_) => {
                    let a = self.formula(lhs, None, uses)?;
                    Formula::and([a, self.formula(rhs, negation, uses)?])
                }
            },
            FormulaKind::Binary { op, op_span, lhs, rhs } => {
                if let Some(n) = negation {
                    return Err(self.negated_temporal(*op_span, op_name_binary(*op), n));
                }
                let a = self.formula(lhs, None, uses)?;
                let b = self.formula(rhs, None, uses)?;
                match op {
                    BinaryOp::Until => Formula::until(a, b),
                    BinaryOp::Then => Formula::then(a, b),
                    BinaryOp::Implies => unreachable!(),
                }
            }
            FormulaKind::Nary { op, operands } => {
                let parts = operands
                    .iter()
                    .map(|g| self.formula(g, negation, uses))
                    .collect::<Result<Vec<_>>>()?;
                match (op, negated) {
                    (NaryOp::And, false) | (NaryOp::Or, true) => Formula::and(parts),
                    (NaryOp::Or, false) | (NaryOp::And, true) => Formula::or(parts),
                }
            }
        })
    }

    fn negated_temporal(&self, op_span: Span, op: (&str, &str), n: Negation) -> Error {
        let (name, dual) = op;
        if n.by_implication {
            Error::at(
                ErrorKind::NotCoSafe,
                format!("an implication whose premise contains `{name}` is not co-safe"),
                self.source,
                n.span,
                "`a -> b` means `!a | b`: the premise is negated",
            )
            .with_note(op_span, "temporal operator in the premise")
            .with_help(format!(
                "negated, `{name}` becomes {dual}, which no finite prefix can witness; keep \
                 temporal operators out of premises, or state the task positively"
            ))
        } else {
            Error::at(
                ErrorKind::NotCoSafe,
                format!("`{name}` under a negation is not co-safe"),
                self.source,
                op_span,
                "negated temporal operator",
            )
            .with_note(n.span, "negated here")
            .with_help(format!(
                "scTLTL allows `!` only in front of formulas without temporal operators; negated, \
                 `{name}` becomes {dual}, which no finite prefix can witness"
            ))
        }
    }
}
