//! Predicate expressions after name resolution: vars by id, constants folded to numbers.

use super::formula::VarId;
pub use crate::syntax::{ArithOp, CmpOp};

/// A function of predicate expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    /// `abs(e)`
    Abs,
    /// `sqrt(e)`
    Sqrt,
    /// `min(e, ...)`
    Min,
    /// `max(e, ...)`
    Max,
    /// `norm(e1, ..., ek)`, the Euclidean norm.
    Norm,
    /// `sin(e)`, of radians
    Sin,
    /// `cos(e)`, of radians
    Cos,
    /// `exp(e)`
    Exp,
    /// `log(e)`, the natural logarithm (−∞ at 0, NaN below)
    Log,
}

impl Func {
    /// The function named `name`.
    pub fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "abs" => Func::Abs,
            "sqrt" => Func::Sqrt,
            "min" => Func::Min,
            "max" => Func::Max,
            "norm" => Func::Norm,
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "exp" => Func::Exp,
            "log" => Func::Log,
            _ => return None,
        })
    }

    /// The function's name.
    pub fn name(self) -> &'static str {
        match self {
            Func::Abs => "abs",
            Func::Sqrt => "sqrt",
            Func::Min => "min",
            Func::Max => "max",
            Func::Norm => "norm",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Exp => "exp",
            Func::Log => "log",
        }
    }

    /// Applies the function.
    pub fn apply(self, args: impl Iterator<Item = f64>) -> f64 {
        let mut args = args;
        match self {
            Func::Abs => args.next().map_or(f64::NAN, f64::abs),
            Func::Sqrt => args.next().map_or(f64::NAN, f64::sqrt),
            Func::Min => args.fold(f64::INFINITY, f64::min),
            Func::Max => args.fold(f64::NEG_INFINITY, f64::max),
            Func::Norm => args.map(|a| a * a).sum::<f64>().sqrt(),
            Func::Sin => args.next().map_or(f64::NAN, f64::sin),
            Func::Cos => args.next().map_or(f64::NAN, f64::cos),
            Func::Exp => args.next().map_or(f64::NAN, f64::exp),
            Func::Log => args.next().map_or(f64::NAN, f64::ln),
        }
    }
}

/// An arithmetic expression over vars. Subtrees without vars are folded to numbers.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A finite number.
    Num(f64),
    /// The value of a var in the current state.
    Var(VarId),
    /// `-e`
    Neg(Box<Expr>),
    /// `e1 op e2`
    Binary(ArithOp, Box<Expr>, Box<Expr>),
    /// `f(e, ...)`
    Call(Func, Vec<Expr>),
    /// `e ^ n`, an integer power (see [`power`]).
    Pow(Box<Expr>, i32),
}

/// The largest exponent magnitude of `e ^ n`.
pub const MAX_EXPONENT: i32 = 64;

/// `x ^ n`: `x` multiplied by itself `n` times from the left (1 for `n = 0`, `0 ^ 0`
/// included), and `1 / x ^ -n` for negative `n`; the same bits on every machine (not
/// `powi`, whose method the compiler chooses).
pub fn power(x: f64, n: i32) -> f64 {
    let p = (0..n.unsigned_abs()).fold(1.0, |acc, _| acc * x);
    if n < 0 {
        1.0 / p
    } else {
        p
    }
}

/// Applies an arithmetic operator.
pub fn arith(op: ArithOp, a: f64, b: f64) -> f64 {
    match op {
        ArithOp::Add => a + b,
        ArithOp::Sub => a - b,
        ArithOp::Mul => a * b,
        ArithOp::Div => a / b,
    }
}

impl Expr {
    /// `-e`, folded when `e` is a number.
    pub fn negated(e: Expr) -> Expr {
        match e {
            Expr::Num(v) => Expr::Num(-v),
            e => Expr::Neg(Box::new(e)),
        }
    }

    /// `a op b`, folded when both are numbers.
    pub fn binary(op: ArithOp, a: Expr, b: Expr) -> Expr {
        match (a, b) {
            (Expr::Num(x), Expr::Num(y)) => Expr::Num(arith(op, x, y)),
            (a, b) => Expr::Binary(op, Box::new(a), Box::new(b)),
        }
    }

    /// `e ^ n`, folded when `e` is a number.
    pub fn pow(e: Expr, n: i32) -> Expr {
        match e {
            Expr::Num(v) => Expr::Num(power(v, n)),
            e => Expr::Pow(Box::new(e), n),
        }
    }

    /// `f(args)`, folded when every argument is a number.
    pub fn call(f: Func, args: Vec<Expr>) -> Expr {
        if args.iter().all(|a| matches!(a, Expr::Num(_))) {
            let values = args.iter().map(|a| match a {
                Expr::Num(v) => *v,
                _ => unreachable!(),
            });
            return Expr::Num(f.apply(values));
        }
        Expr::Call(f, args)
    }

    /// The value in a state, reading vars through `var`.
    pub fn eval(&self, var: &impl Fn(VarId) -> f64) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Var(id) => var(*id),
            Expr::Neg(e) => -e.eval(var),
            Expr::Binary(op, a, b) => arith(*op, a.eval(var), b.eval(var)),
            Expr::Call(f, args) => f.apply(args.iter().map(|a| a.eval(var))),
            Expr::Pow(e, n) => power(e.eval(var), *n),
        }
    }

    /// Whether a folded number in the expression is infinite or NaN.
    pub fn has_non_finite(&self) -> bool {
        match self {
            Expr::Num(v) => !v.is_finite(),
            Expr::Var(_) => false,
            Expr::Neg(e) => e.has_non_finite(),
            Expr::Binary(_, a, b) => a.has_non_finite() || b.has_non_finite(),
            Expr::Call(_, args) => args.iter().any(Expr::has_non_finite),
            Expr::Pow(e, _) => e.has_non_finite(),
        }
    }

    /// Writes the expression with the fewest parentheses that parse back to it;
    /// `var` names the vars.
    pub fn write(&self, out: &mut String, var: &impl Fn(VarId) -> String) {
        self.write_at(out, 0, var);
    }

    fn level(&self) -> u8 {
        match self {
            Expr::Binary(ArithOp::Add | ArithOp::Sub, ..) => 1,
            Expr::Binary(ArithOp::Mul | ArithOp::Div, ..) => 2,
            Expr::Neg(_) => 3,
            Expr::Num(v) if v.is_sign_negative() => 3,
            Expr::Pow(..) => 4,
            _ => 5,
        }
    }

    fn write_at(&self, out: &mut String, min_level: u8, var: &impl Fn(VarId) -> String) {
        let paren = self.level() < min_level;
        if paren {
            out.push('(');
        }
        match self {
            Expr::Num(v) => {
                // `1e300`, not three hundred digits: the shortest text that reads back
                let plain = format!("{v}");
                let exponent = format!("{v:e}");
                out.push_str(if plain.len() > 16 && exponent.len() < plain.len() {
                    &exponent
                } else {
                    &plain
                });
            }
            Expr::Var(id) => out.push_str(&var(*id)),
            Expr::Neg(e) => {
                out.push('-');
                e.write_at(out, 3, var);
            }
            Expr::Binary(op, a, b) => {
                let level = self.level();
                a.write_at(out, level, var);
                let sym = match op {
                    ArithOp::Add => " + ",
                    ArithOp::Sub => " - ",
                    ArithOp::Mul => " * ",
                    ArithOp::Div => " / ",
                };
                out.push_str(sym);
                b.write_at(out, level + 1, var);
            }
            Expr::Pow(e, n) => {
                // the base an atom: `(x - 1) ^ 2`, `(x ^ 2) ^ 3`, `(-2) ^ 2`
                e.write_at(out, 5, var);
                out.push_str(&format!(" ^ {n}"));
            }
            Expr::Call(f, args) => {
                out.push_str(f.name());
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    a.write_at(out, 0, var);
                }
                out.push(')');
            }
        }
        if paren {
            out.push(')');
        }
    }
}

/// The verdict and robustness of `a op b`: `b - a` for `<` and `<=`, `a - b` for `>` and `>=`.
pub fn verdict(op: CmpOp, a: f64, b: f64) -> (bool, f64) {
    match op {
        CmpOp::Lt => (a < b, b - a),
        CmpOp::Le => (a <= b, b - a),
        CmpOp::Gt => (a > b, a - b),
        CmpOp::Ge => (a >= b, a - b),
    }
}

/// A predicate: one comparison of two expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct Predicate {
    /// The declared name; `None` for a comparison written inline in a formula.
    pub name: Option<String>,
    /// Left side.
    pub lhs: Expr,
    /// Operator.
    pub op: CmpOp,
    /// Right side.
    pub rhs: Expr,
}

impl Predicate {
    /// The vars the comparison reads, each once, in the order of their ids.
    pub fn vars(&self) -> Vec<VarId> {
        let mut out = Vec::new();
        // iteratively: expressions may nest as deep as the nesting limit
        let mut stack = vec![&self.lhs, &self.rhs];
        while let Some(e) = stack.pop() {
            match e {
                Expr::Num(_) => {}
                Expr::Var(v) => out.push(*v),
                Expr::Neg(a) | Expr::Pow(a, _) => stack.push(a),
                Expr::Binary(_, a, b) => stack.extend([&**a, &**b]),
                Expr::Call(_, args) => stack.extend(args),
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Boolean verdict and (unbounded) robustness in a state: `e2 - e1` for `<` and `<=`,
    /// `e1 - e2` for `>` and `>=`.
    pub fn eval(&self, var: &impl Fn(VarId) -> f64) -> (bool, f64) {
        verdict(self.op, self.lhs.eval(var), self.rhs.eval(var))
    }

    /// The comparison as text, `abs(x - 1) + abs(y - 1) < 1.5`.
    pub fn text(&self, var: &impl Fn(VarId) -> String) -> String {
        let mut out = String::new();
        self.lhs.write(&mut out, var);
        out.push(' ');
        out.push_str(self.op.as_str());
        out.push(' ');
        self.rhs.write(&mut out, var);
        out
    }
}
