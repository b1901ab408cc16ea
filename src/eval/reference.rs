//! The reference semantics: SPEC 2's table, computed straight from the definitions on the
//! syntax tree, with no normalisation and no automaton.
//!
//! It is exponential in the temporal nesting depth and exists to be obviously right: the tests
//! compare [`super::evaluate`] against it, and the automata are later checked against it. It
//! expects input that lowers without error (it panics on unresolved names).

use std::collections::HashMap;

use super::{Trace, Verdict};
use crate::logic::{arith, Func};
use crate::syntax::{
    BinaryOp, CmpOp, Comparison, DeclKind, ExprAst, ExprKind, FormulaAst, FormulaKind, NaryOp,
    SpecAst, UnaryOp,
};

/// What to evaluate.
#[derive(Clone, Copy, Debug)]
pub enum Input<'a> {
    /// A task of a spec file, with `--set` overrides.
    Spec {
        /// The parsed spec.
        ast: &'a SpecAst,
        /// The task to judge.
        task: &'a str,
        /// Constant overrides.
        overrides: &'a [(String, f64)],
    },
    /// A bare formula over free propositions (a name `p` reads column `p` as `p > 0`).
    Formula(&'a FormulaAst),
}

/// The verdict at t = 0 on the whole trajectory, with ρ_max `rho_max`.
pub fn verdict(input: Input<'_>, trace: &Trace, rho_max: f64) -> Verdict {
    let (r, f) = Reference::new(input, trace, rho_max);
    let hi = trace.len() - 1;
    Verdict { satisfied: r.sat(f, hi, 0), robustness: r.rho(f, hi, 0) }
}

struct Reference<'a> {
    decls: HashMap<&'a str, &'a DeclKind>,
    overrides: &'a [(String, f64)],
    free: bool,
    trace: &'a Trace,
    rho_max: f64,
}

impl<'a> Reference<'a> {
    fn new(input: Input<'a>, trace: &'a Trace, rho_max: f64) -> (Self, &'a FormulaAst) {
        let mut r =
            Reference { decls: HashMap::new(), overrides: &[], free: false, trace, rho_max };
        match input {
            Input::Formula(f) => {
                r.free = true;
                (r, f)
            }
            Input::Spec { ast, task, overrides } => {
                r.overrides = overrides;
                for d in &ast.decls {
                    match &d.kind {
                        DeclKind::Var(names) => {
                            for n in names {
                                r.decls.insert(&n.name, &d.kind);
                            }
                        }
                        DeclKind::Const { name, .. }
                        | DeclKind::Pred { name, .. }
                        | DeclKind::Task { name, .. } => {
                            r.decls.insert(&name.name, &d.kind);
                        }
                    }
                }
                let f = match r.decls.get(task) {
                    Some(DeclKind::Task { body, .. }) => body,
                    _ => panic!("no task `{task}`"),
                };
                (r, f)
            }
        }
    }

    fn column(&self, name: &str, t: usize) -> f64 {
        let col = self.trace.column(name).unwrap_or_else(|| panic!("no column `{name}`"));
        self.trace.value(t, col)
    }

    fn value(&self, e: &ExprAst, t: usize) -> f64 {
        match &e.kind {
            ExprKind::Num(v) => *v,
            ExprKind::Name(n) if self.free => self.column(&n.name, t),
            ExprKind::Name(n) => match self.decls.get(n.name.as_str()) {
                Some(DeclKind::Var(_)) => self.column(&n.name, t),
                Some(DeclKind::Const { value, .. }) => {
                    match self.overrides.iter().find(|(name, _)| *name == n.name) {
                        Some((_, v)) => *v,
                        None => self.value(value, t),
                    }
                }
                _ => panic!("`{}` is not a number", n.name),
            },
            ExprKind::Neg(a) => -self.value(a, t),
            // the exponent a checked integer; repeated multiplication, as SPEC's semantics say
            ExprKind::Power(a, n) => {
                let (x, n) = (self.value(a, t), self.value(n, t));
                let p = (0..n.abs() as u32).fold(1.0, |acc, _| acc * x);
                if n < 0.0 {
                    1.0 / p
                } else {
                    p
                }
            }
            ExprKind::Binary(op, a, b) => arith(*op, self.value(a, t), self.value(b, t)),
            ExprKind::Call(f, args) => Func::from_name(&f.name)
                .expect("known function")
                .apply(args.iter().map(|a| self.value(a, t))),
        }
    }

    fn compare(&self, c: &Comparison, t: usize) -> (bool, f64) {
        let (a, b) = (self.value(&c.lhs, t), self.value(&c.rhs, t));
        let (holds, rho) = match c.op {
            CmpOp::Lt => (a < b, b - a),
            CmpOp::Le => (a <= b, b - a),
            CmpOp::Gt => (a > b, a - b),
            CmpOp::Ge => (a >= b, a - b),
        };
        (holds, rho.clamp(-self.rho_max, self.rho_max))
    }

    /// An atom at step t: a predicate of the state, or a child task judged on s_0 … s_t.
    fn atom(&self, name: &str, t: usize) -> (bool, f64) {
        if self.free {
            let v = self.column(name, t);
            return (v > 0.0, v.clamp(-self.rho_max, self.rho_max));
        }
        match self.decls.get(name) {
            Some(DeclKind::Pred { body, .. }) => self.compare(body, t),
            Some(DeclKind::Task { body, .. }) => (self.sat(body, t, 0), self.rho(body, t, 0)),
            _ => panic!("`{name}` is not a predicate or task"),
        }
    }

    /// (s[..=hi], t) ⊨ f
    fn sat(&self, f: &FormulaAst, hi: usize, t: usize) -> bool {
        match &f.kind {
            FormulaKind::Const(b) => *b,
            FormulaKind::Atom(n) => self.atom(&n.name, t).0,
            FormulaKind::Compare(c) => self.compare(c, t).0,
            FormulaKind::Unary { op, arg, .. } => match op {
                UnaryOp::Not => !self.sat(arg, hi, t),
                UnaryOp::Next => t < hi && self.sat(arg, hi, t + 1),
                UnaryOp::Eventually => (t..=hi).any(|u| self.sat(arg, hi, u)),
                UnaryOp::Always => (t..=hi).all(|u| self.sat(arg, hi, u)),
            },
            FormulaKind::Binary { op, lhs, rhs, .. } => {
                match op {
                    BinaryOp::Implies => !self.sat(lhs, hi, t) || self.sat(rhs, hi, t),
                    BinaryOp::Until => (t..=hi)
                        .any(|u| self.sat(rhs, hi, u) && (t..u).all(|v| self.sat(lhs, hi, v))),
                    BinaryOp::Then => (t..=hi)
                        .any(|u| self.sat(rhs, hi, u) && (t..u).any(|v| self.sat(lhs, u, v))),
                }
            }
            FormulaKind::Nary { op: NaryOp::And, operands } => {
                operands.iter().all(|g| self.sat(g, hi, t))
            }
            FormulaKind::Nary { op: NaryOp::Or, operands } => {
                operands.iter().any(|g| self.sat(g, hi, t))
            }
        }
    }

    fn max_over(&self, values: impl Iterator<Item = f64>) -> f64 {
        values.fold(-self.rho_max, f64::max)
    }

    fn min_over(&self, values: impl Iterator<Item = f64>) -> f64 {
        values.fold(self.rho_max, f64::min)
    }

    /// ρ(s[..=hi], t, f)
    fn rho(&self, f: &FormulaAst, hi: usize, t: usize) -> f64 {
        match &f.kind {
            FormulaKind::Const(true) => self.rho_max,
            FormulaKind::Const(false) => -self.rho_max,
            FormulaKind::Atom(n) => self.atom(&n.name, t).1,
            FormulaKind::Compare(c) => self.compare(c, t).1,
            FormulaKind::Unary { op, arg, .. } => match op {
                UnaryOp::Not => -self.rho(arg, hi, t),
                UnaryOp::Next if t < hi => self.rho(arg, hi, t + 1),
                UnaryOp::Next => -self.rho_max,
                UnaryOp::Eventually => self.max_over((t..=hi).map(|u| self.rho(arg, hi, u))),
                UnaryOp::Always => self.min_over((t..=hi).map(|u| self.rho(arg, hi, u))),
            },
            FormulaKind::Binary { op, lhs, rhs, .. } => match op {
                BinaryOp::Implies => (-self.rho(lhs, hi, t)).max(self.rho(rhs, hi, t)),
                BinaryOp::Until => self.max_over((t..=hi).map(|u| {
                    self.rho(rhs, hi, u).min(self.min_over((t..u).map(|v| self.rho(lhs, hi, v))))
                })),
                BinaryOp::Then => self.max_over((t..=hi).map(|u| {
                    self.rho(rhs, hi, u).min(self.max_over((t..u).map(|v| self.rho(lhs, u, v))))
                })),
            },
            FormulaKind::Nary { op: NaryOp::And, operands } => {
                self.min_over(operands.iter().map(|g| self.rho(g, hi, t)))
            }
            FormulaKind::Nary { op: NaryOp::Or, operands } => {
                self.max_over(operands.iter().map(|g| self.rho(g, hi, t)))
            }
        }
    }
}
