//! Lowering: [`SpecAst`] / [`FormulaAst`] to [`Spec`]. See the module documentation of
//! [`crate::logic`].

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

    fn const_value(
        &mut self,
        i: usize,
        decls: &[(&Ident, &ExprAst)],
        stack: &mut Vec<usize>,
    ) -> Result<f64> {
        match self.const_values[i] {
            ConstState::Done(v) => return Ok(v),
            ConstState::InProgress => {
                let start = stack.iter().position(|&j| j == i).unwrap_or(0);
                let mut path: Vec<&str> =
                    stack[start..].iter().map(|&j| decls[j].0.name.as_str()).collect();
                path.push(&decls[i].0.name);
                return Err(Error::at(
                    ErrorKind::Cycle,
                    format!("constants depend on themselves: {}", path.join(" -> ")),
                    self.source,
                    decls[i].0.span,
                    "this constant is part of the cycle",
                )
                .with_help("give one of them a value that does not use the others"));
            }
            ConstState::Pending => {}
        }
        self.const_values[i] = ConstState::InProgress;
        stack.push(i);
        let value = self.const_expr(decls[i].1, decls, stack)?;
        stack.pop();
        if !value.is_finite() {
            return Err(Error::at(
                ErrorKind::NotFinite,
                format!("const `{}` is not a finite number ({value})", decls[i].0.name),
                self.source,
                decls[i].1.span,
                "evaluates to a value that is not finite",
            )
            .with_help("check for a division by zero or the square root of a negative number"));
        }
        self.const_values[i] = ConstState::Done(value);
        Ok(value)
    }

    fn const_expr(
        &mut self,
        e: &ExprAst,
        decls: &[(&Ident, &ExprAst)],
        stack: &mut Vec<usize>,
    ) -> Result<f64> {
        Ok(match &e.kind {
            ExprKind::Num(v) => *v,
            ExprKind::Name(name) => match self.names.get(&name.name).copied() {
                Some(Entry { sort: Sort::Const, index, .. }) => {
                    self.const_value(index, decls, stack)?
                }
                Some(entry) => {
                    return Err(Error::at(
                        ErrorKind::WrongSort,
                        format!("a const cannot use the {} `{}`", entry.sort.noun(), name.name),
                        self.source,
                        name.span,
                        format!("a {}", entry.sort.noun()),
                    )
                    .with_note(entry.span, "declared here")
                    .with_help("a const's value is computed from numbers and other constants"))
                }
                None => return Err(self.unknown(name, &[Sort::Const], "`const NAME = VALUE;`")),
            },
            ExprKind::Neg(a) => -self.const_expr(a, decls, stack)?,
            ExprKind::Binary(op, a, b) => {
                let a = self.const_expr(a, decls, stack)?;
                super::expr::arith(*op, a, self.const_expr(b, decls, stack)?)
            }
            ExprKind::Call(f, args) => {
                let mut values = Vec::new();
                for a in args {
                    values.push(self.const_expr(a, decls, stack)?);
                }
                Func::from_name(&f.name)
                    .expect("the parser checks function names")
                    .apply(values.into_iter())
            }
        })
    }

    fn var_id(&mut self, name: &Ident) -> VarId {
        if let Some(i) = self.vars.iter().position(|v| v.name == name.name) {
            return VarId(i as u32);
        }
        self.vars.push(Var { name: name.name.clone(), span: name.span });
        VarId(self.vars.len() as u32 - 1)
    }

    fn expr(&mut self, e: &ExprAst) -> Result<Expr> {
        Ok(match &e.kind {
            ExprKind::Num(v) => Expr::Num(*v),
            ExprKind::Name(name) if self.free => Expr::Var(self.var_id(name)),
            ExprKind::Name(name) => match self.names.get(&name.name).copied() {
                Some(Entry { sort: Sort::Var, index, .. }) => Expr::Var(VarId(index as u32)),
                Some(Entry { sort: Sort::Const, index, .. }) => match self.const_values[index] {
                    ConstState::Done(v) => Expr::Num(v),
                    _ => unreachable!("constants are evaluated before predicates"),
                },
                Some(entry) => return Err(Error::at(
                    ErrorKind::WrongSort,
                    format!("`{}` is a {}, not a number", name.name, entry.sort.noun()),
                    self.source,
                    name.span,
                    "used in arithmetic",
                )
                .with_note(entry.span, "declared here")
                .with_help(
                    "arithmetic reads vars and constants; combine predicates in a task's formula",
                )),
                None => {
                    return Err(self.unknown(
                        name,
                        &[Sort::Var, Sort::Const],
                        "`var NAME;` or `const NAME = VALUE;`",
                    ))
                }
            },
            ExprKind::Neg(a) => Expr::negated(self.expr(a)?),
            ExprKind::Binary(op, a, b) => {
                let a = self.expr(a)?;
                Expr::binary(*op, a, self.expr(b)?)
            }
            ExprKind::Call(f, args) => {
                let args = args.iter().map(|a| self.expr(a)).collect::<Result<Vec<_>>>()?;
                Expr::call(
                    Func::from_name(&f.name).expect("the parser checks function names"),
                    args,
                )
            }
        })
    }

    fn comparison(&mut self, c: &Comparison) -> Result<Predicate> {
        let pred =
            Predicate { name: None, lhs: self.expr(&c.lhs)?, op: c.op, rhs: self.expr(&c.rhs)? };
        if pred.lhs.has_non_finite() || pred.rhs.has_non_finite() {
            return Err(Error::at(
                ErrorKind::NotFinite,
                "a comparison holds a value that is not a finite number",
                self.source,
                c.span,
                "a constant part of this evaluates to infinity or NaN",
            )
            .with_help("check for a division by zero or the square root of a negative number"));
        }
        Ok(pred)
    }

    fn inline_pred(&mut self, c: &Comparison) -> Result<PredId> {
        let pred = self.comparison(c)?;
        // equal inline comparisons are one predicate: looked up by a hash that agrees with
        // `==` (issue 26: a linear search made 100 000 comparisons quadratic)
        let key = pred_hash(&pred);
        let same = self.inline.entry(key).or_default();
        if let Some(&i) = same.iter().find(|&&i| self.preds[i] == pred) {
            return Ok(PredId(i as u32));
        }
        same.push(self.preds.len());
        self.preds.push(pred);
        Ok(PredId(self.preds.len() as u32 - 1))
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

/// A hash of a predicate's comparison that agrees with `==` (numbers by value: `0` and `-0`
/// alike).
fn pred_hash(p: &Predicate) -> u64 {
    use std::hash::{Hash, Hasher};
    fn expr(e: &Expr, h: &mut impl Hasher) {
        // iteratively: expressions may nest as deep as the nesting limit
        let mut stack = vec![e];
        while let Some(e) = stack.pop() {
            std::mem::discriminant(e).hash(h);
            match e {
                Expr::Num(v) => (if *v == 0.0 { 0.0f64 } else { *v }).to_bits().hash(h),
                Expr::Var(v) => v.hash(h),
                Expr::Neg(a) => stack.push(a),
                Expr::Binary(op, a, b) => {
                    std::mem::discriminant(op).hash(h);
                    stack.push(b);
                    stack.push(a);
                }
                Expr::Call(f, args) => {
                    std::mem::discriminant(f).hash(h);
                    args.len().hash(h);
                    stack.extend(args.iter().rev());
                }
            }
        }
    }
    let mut h = std::collections::hash_map::DefaultHasher::new();
    std::mem::discriminant(&p.op).hash(&mut h);
    expr(&p.lhs, &mut h);
    expr(&p.rhs, &mut h);
    h.finish()
}

/// How Spot would read `name` if it starts with operator capitals glued to an atom: `Fc` is
/// `F c`, `XFa` is `X F a`, `GFa` is `G F a` (Spot's lexer lets a name start with `F`, `G` or
/// `X` only before a digit; `U`, `W`, `R`, `M` start names). `None` for other names.
pub fn spot_juxtaposition(name: &str) -> Option<String> {
    let run = name.find(|c: char| !"FXG".contains(c)).unwrap_or(name.len());
    let rest = &name[run..];
    if run == 0 || !rest.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        return None;
    }
    let mut out: Vec<String> = name[..run].chars().map(|c| c.to_string()).collect();
    out.push(rest.to_string());
    Some(out.join(" "))
}

fn op_name_unary(op: UnaryOp) -> (&'static str, &'static str) {
    match op {
        UnaryOp::Eventually => ("F", "`G`"),
        UnaryOp::Next => ("X", "a weak next"),
        UnaryOp::Not | UnaryOp::Always => unreachable!("handled by the caller"),
    }
}

fn op_name_binary(op: BinaryOp) -> (&'static str, &'static str) {
    match op {
        BinaryOp::Until => ("U", "a release"),
        BinaryOp::Then => ("T", "its dual, an invariant"),
        BinaryOp::Implies => unreachable!("handled by the caller"),
    }
}

fn check_not_mixed(
    source: &Arc<Source>,
    task: &Ident,
    uses: &[(Atom, Span)],
    l: &Lowerer,
) -> Result<()> {
    let pred = uses.iter().find(|(a, _)| matches!(a, Atom::Pred(_)));
    let child = uses.iter().find(|(a, _)| matches!(a, Atom::Task(_)));
    let (Some(&(Atom::Pred(p), pred_span)), Some(&(_, task_span))) = (pred, child) else {
        return Ok(());
    };
    let pred_text = &source.text()[pred_span.start..pred_span.end];
    let (shown, suggestion) = match &l.preds[p.index()].name {
        Some(name) => (name.clone(), format!("task {name}_task = F {name};")),
        None => (pred_text.to_string(), format!("task reached = F ({pred_text});")),
    };
    Err(Error::at(
        ErrorKind::MixedTask,
        format!("task `{}` mixes predicates and tasks", task.name),
        source,
        pred_span,
        "a predicate",
    )
    .with_note(task_span, "a task")
    .with_help(format!(
        "a hierarchical task's atoms are all tasks, and a task atom holds at step t when that \
         task is satisfied by s_0 … s_t (for good, once it is): no task means `{shown}` holds \
         now. `{suggestion}` means `{shown}` has held at some step so far; using it here keeps \
         the meaning only where `{shown}` is positive with nothing else due at the same step \
         (as in `F {shown}` or `F ({shown} & F child)`) and changes it elsewhere (in \
         `F (child & {shown})` it would no longer have to hold when `child` is done). \
         Otherwise write this task flat, over predicates only"
    )))
}

fn check_task_cycles(
    source: &Arc<Source>,
    tasks: &[Task],
    uses: &[Vec<(Atom, Span)>],
) -> Result<()> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        t: usize,
        tasks: &[Task],
        uses: &[Vec<(Atom, Span)>],
        marks: &mut [Mark],
        stack: &mut Vec<usize>,
        source: &Arc<Source>,
    ) -> Result<()> {
        marks[t] = Mark::Open;
        stack.push(t);
        for &(atom, span) in &uses[t] {
            let Atom::Task(c) = atom else { continue };
            let c = c.index();
            match marks[c] {
                Mark::Done => {}
                Mark::New => visit(c, tasks, uses, marks, stack, source)?,
                Mark::Open => {
                    let start =
                        stack.iter().position(|&s| s == c).expect("open tasks are on the stack");
                    let mut path: Vec<&str> =
                        stack[start..].iter().map(|&s| tasks[s].name.as_str()).collect();
                    path.push(&tasks[c].name);
                    return Err(Error::at(
                        ErrorKind::Cycle,
                        format!("tasks depend on themselves: {}", path.join(" -> ")),
                        source,
                        span,
                        "this use closes the cycle",
                    )
                    .with_note(tasks[c].span, "declared here")
                    .with_help("a task cannot use itself, directly or through other tasks"));
                }
            }
        }
        stack.pop();
        marks[t] = Mark::Done;
        Ok(())
    }
    let mut marks = vec![Mark::New; tasks.len()];
    for t in 0..tasks.len() {
        if marks[t] == Mark::New {
            visit(t, tasks, uses, &mut marks, &mut Vec::new(), source)?;
        }
    }
    Ok(())
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a typo.
fn closest<'c>(name: &str, candidates: impl Iterator<Item = &'c str>) -> Option<&'c str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("phi1", "phi2"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(closest("Aa", ["A", "B", "phi1"].into_iter()), Some("A"));
        assert_eq!(closest("zzz", ["A", "B"].into_iter()), None);
    }
}
