//! Lowering of arithmetic: constants (evaluated once, cycles refused), var references,
//! expressions with their constant parts folded, and comparisons, each inline comparison
//! interned once (looked up by [`pred_hash`]).

use super::*;

impl Lowerer<'_> {
    pub(super) fn const_value(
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

    pub(super) fn const_expr(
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
            ExprKind::Power(a, n) => {
                let a = self.const_expr(a, decls, stack)?;
                let value = self.const_expr(n, decls, stack)?;
                crate::logic::power(a, self.exponent(value, n)?)
            }
            ExprKind::Binary(op, a, b) => {
                let a = self.const_expr(a, decls, stack)?;
                crate::logic::expr::arith(*op, a, self.const_expr(b, decls, stack)?)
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

    /// The exponent `value` of `e ^ n` as an integer, or the error at `n`.
    fn exponent(&self, value: f64, n: &ExprAst) -> Result<i32> {
        let m = crate::logic::MAX_EXPONENT;
        if value.fract() == 0.0 && value.abs() <= f64::from(m) {
            return Ok(value as i32);
        }
        Err(Error::at(
            ErrorKind::WrongSort,
            format!("the exponent of `^` is {value}, not an integer from -{m} to {m}"),
            self.source,
            n.span,
            "this exponent",
        )
        .with_help("write `sqrt(x)` for x to the power 1/2, and `exp(y * log(x))` for x to the power y (x > 0)"))
    }

    pub(super) fn var_id(&mut self, name: &Ident) -> VarId {
        if let Some(i) = self.vars.iter().position(|v| v.name == name.name) {
            return VarId(i as u32);
        }
        self.vars.push(Var { name: name.name.clone(), span: name.span });
        VarId(self.vars.len() as u32 - 1)
    }

    pub(super) fn expr(&mut self, e: &ExprAst) -> Result<Expr> {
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
            ExprKind::Power(a, n) => {
                let a = self.expr(a)?;
                let Expr::Num(value) = self.expr(n)? else {
                    return Err(Error::at(
                        ErrorKind::WrongSort,
                        "the exponent of `^` reads a var",
                        self.source,
                        n.span,
                        "not a constant",
                    )
                    .with_help(format!(
                        "an exponent is an integer constant from -{m} to {m}: `x ^ 2`, `x ^ k` with `const k = 3;`; `exp(y * log(x))` is x to the power y for x > 0",
                        m = crate::logic::MAX_EXPONENT
                    )));
                };
                Expr::pow(a, self.exponent(value, n)?)
            }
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

    pub(super) fn comparison(&mut self, c: &Comparison) -> Result<Predicate> {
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

    pub(super) fn inline_pred(&mut self, c: &Comparison) -> Result<PredId> {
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
}

/// A hash of a predicate's comparison that agrees with `==` (numbers by value: `0` and `-0`
/// alike).
pub(super) fn pred_hash(p: &Predicate) -> u64 {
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
                Expr::Pow(a, n) => {
                    n.hash(h);
                    stack.push(a);
                }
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
