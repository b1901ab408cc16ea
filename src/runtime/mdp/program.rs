//! The predicates of an augmented MDP compiled for a step: the shapes robotics predicates
//! mostly have, a distance to a point (`norm(x - a, y - b)`, `abs(x - a) + abs(y - b)`) or
//! a difference (`x - a`), evaluated in place; any other expression as closures, one a node,
//! that read observation components directly. Either way a step evaluates every predicate
//! without walking expression trees or looking vars up, and computes exactly what
//! [`Predicate::eval`] does, in the same order of operations.

use std::fmt;
use std::sync::Arc;

use crate::logic::{arith, verdict, ArithOp, CmpOp, Expr, Func, Predicate, VarId};

/// An expression over the observation.
type Node = Arc<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// `o[i] - o[j]`, or `o[i] - c` (a plain component is `o[i] - 0`, and `o[i] + c` is
/// `o[i] - (-c)`: the same numbers in IEEE arithmetic).
#[derive(Clone, Copy, Debug)]
enum Difference {
    Obs(usize, usize),
    Num(usize, f64),
}

impl Difference {
    #[inline(always)]
    fn eval(self, o: &[f64]) -> f64 {
        match self {
            Difference::Obs(i, j) => o[i] - o[j],
            Difference::Num(i, c) => o[i] - c,
        }
    }
}

/// `norm(a, b)`, as [`Func::Norm`] computes it.
#[inline(always)]
fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// A side of a comparison.
#[derive(Clone)]
enum Side {
    /// `norm(d1, d2)`
    Norm(Difference, Difference),
    /// `abs(d1) + abs(d2)`
    Manhattan(Difference, Difference),
    Difference(Difference),
    Num(f64),
    Node(Node),
}

impl Side {
    #[inline(always)]
    fn eval(&self, o: &[f64]) -> f64 {
        match self {
            Side::Norm(a, b) => norm(a.eval(o), b.eval(o)),
            Side::Manhattan(a, b) => a.eval(o).abs() + b.eval(o).abs(),
            Side::Difference(d) => d.eval(o),
            Side::Num(v) => *v,
            Side::Node(n) => n(o),
        }
    }
}

/// A compiled predicate.
#[derive(Clone)]
struct Test {
    lhs: Side,
    op: CmpOp,
    rhs: Side,
}

/// `norm(o[x] - o[a], o[y] - o[b]) op c`: the distance of a point to a point that moves
/// (a region's centre in the observation), the particle task's predicates; evaluated in a
/// loop of their own for each `op`, with nothing to choose between.
#[derive(Clone, Copy, Debug)]
struct Near {
    pred: u32,
    x: u32,
    a: u32,
    y: u32,
    b: u32,
    c: f64,
}

/// The comparisons in the order of [`Program::near`].
const OPS: [CmpOp; 4] = [CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge];

/// Evaluates `group`, whose comparison is `op`, on `o`, which has every component the
/// group reads.
#[inline(always)]
fn run_near(group: &[Near], op: CmpOp, o: &[f64], out: &mut impl FnMut(usize, bool, f64)) {
    for t in group {
        debug_assert!([t.x, t.a, t.y, t.b].iter().all(|&k| (k as usize) < o.len()));
        // SAFETY: `Program::run` checked that `o` is longer than every component a `Near`
        // reads (`Program::reads`)
        let at = |k: u32| unsafe { *o.get_unchecked(k as usize) };
        let (dx, dy) = (at(t.x) - at(t.a), at(t.y) - at(t.b));
        let (holds, rho) = verdict(op, norm(dx, dy), t.c);
        out(t.pred as usize, holds, rho);
    }
}

/// Every predicate of an MDP, compiled.
#[derive(Clone)]
pub struct Program {
    /// By comparison, in the order of [`OPS`].
    near: [Vec<Near>; 4],
    /// One more than the greatest component a `Near` reads (0 when there is none).
    reads: usize,
    /// The others, with their predicate's index.
    tests: Vec<(u32, Test)>,
}

impl fmt::Debug for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let near: usize = self.near.iter().map(Vec::len).sum();
        write!(f, "Program({near} + {} predicates)", self.tests.len())
    }
}

impl Program {
    /// The program of `preds`, whose var i is observation component `var_obs[i]`.
    pub fn new(preds: &[Predicate], var_obs: &[usize]) -> Program {
        let compiler = Compiler { var_obs };
        let mut program = Program { near: Default::default(), reads: 0, tests: Vec::new() };
        for (i, p) in preds.iter().enumerate() {
            let (pred, op) = (i as u32, p.op);
            match (compiler.side(&p.lhs), compiler.side(&p.rhs)) {
                (Side::Norm(Difference::Obs(x, a), Difference::Obs(y, b)), Side::Num(c)) => {
                    let [x, a, y, b] = [x, a, y, b].map(|k| k as u32);
                    let group = OPS.iter().position(|&o| o == op).expect("every comparison");
                    program.reads =
                        program.reads.max(1 + [x, a, y, b].into_iter().max().unwrap_or(0) as usize);
                    program.near[group].push(Near { pred, x, a, y, b, c });
                }
                (lhs, rhs) => program.tests.push((pred, Test { lhs, op, rhs })),
            }
        }
        program
    }

    /// Evaluates every predicate on `obs`, calling `out` with each one's index, verdict and
    /// (unbounded) robustness (in no fixed order).
    #[inline(always)]
    pub fn run(&self, o: &[f64], mut out: impl FnMut(usize, bool, f64)) {
        assert!(o.len() >= self.reads, "the observation lacks components the predicates read");
        // the comparison a constant in each loop
        let [lt, le, gt, ge] = &self.near;
        let [op_lt, op_le, op_gt, op_ge] = OPS;
        run_near(lt, op_lt, o, &mut out);
        run_near(le, op_le, o, &mut out);
        run_near(gt, op_gt, o, &mut out);
        run_near(ge, op_ge, o, &mut out);
        for (pred, t) in &self.tests {
            let (holds, rho) = verdict(t.op, t.lhs.eval(o), t.rhs.eval(o));
            out(*pred as usize, holds, rho);
        }
    }
}

struct Compiler<'a> {
    var_obs: &'a [usize],
}

impl Compiler<'_> {
    fn obs(&self, var: VarId) -> usize {
        self.var_obs[var.index()]
    }

    fn side(&self, e: &Expr) -> Side {
        let abs_of = |e: &Expr| match e {
            Expr::Call(Func::Abs, args) if args.len() == 1 => self.difference(&args[0]),
            _ => None,
        };
        let shape = match e {
            Expr::Num(v) => return Side::Num(*v),
            Expr::Call(Func::Norm, args) if args.len() == 2 => self
                .difference(&args[0])
                .zip(self.difference(&args[1]))
                .map(|(a, b)| Side::Norm(a, b)),
            Expr::Binary(ArithOp::Add, a, b) => {
                abs_of(a).zip(abs_of(b)).map(|(a, b)| Side::Manhattan(a, b))
            }
            e => self.difference(e).map(Side::Difference),
        };
        shape.unwrap_or_else(|| Side::Node(self.node(e)))
    }

    fn difference(&self, e: &Expr) -> Option<Difference> {
        Some(match e {
            Expr::Var(v) => Difference::Num(self.obs(*v), 0.0),
            Expr::Binary(op, a, b) => match (op, &**a, &**b) {
                (ArithOp::Sub, Expr::Var(a), Expr::Var(b)) => {
                    Difference::Obs(self.obs(*a), self.obs(*b))
                }
                (ArithOp::Sub, Expr::Var(a), Expr::Num(c)) => Difference::Num(self.obs(*a), *c),
                (ArithOp::Add, Expr::Var(a), Expr::Num(c)) => Difference::Num(self.obs(*a), -c),
                _ => return None,
            },
            _ => return None,
        })
    }

    /// `e` as closures, one a node.
    fn node(&self, e: &Expr) -> Node {
        match e {
            &Expr::Num(v) => Arc::new(move |_| v),
            &Expr::Var(v) => {
                let k = self.obs(v);
                Arc::new(move |o| o[k])
            }
            Expr::Neg(a) => {
                let a = self.node(a);
                Arc::new(move |o| -a(o))
            }
            Expr::Binary(op, a, b) => {
                let (op, a, b) = (*op, self.node(a), self.node(b));
                Arc::new(move |o| arith(op, a(o), b(o)))
            }
            Expr::Call(f, args) => {
                let f = *f;
                let args: Vec<Node> = args.iter().map(|a| self.node(a)).collect();
                Arc::new(move |o| f.apply(args.iter().map(|a| a(o))))
            }
            &Expr::Pow(ref a, n) => {
                let a = self.node(a);
                Arc::new(move |o| crate::logic::power(a(o), n))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    const VARS: u32 = 5;

    fn expr() -> impl Strategy<Value = Expr> {
        let leaf = prop_oneof![
            prop_oneof![Just(0.0), Just(-0.0), Just(1.5), Just(-3.0), Just(1e300), -10.0..10.0]
                .prop_map(Expr::Num),
            (0..VARS).prop_map(|v| Expr::Var(VarId(v))),
        ];
        leaf.prop_recursive(4, 24, 4, |inner| {
            let op = prop_oneof![
                Just(ArithOp::Add),
                Just(ArithOp::Sub),
                Just(ArithOp::Mul),
                Just(ArithOp::Div)
            ];
            let func = prop_oneof![
                Just(Func::Abs),
                Just(Func::Sqrt),
                Just(Func::Min),
                Just(Func::Max),
                Just(Func::Norm),
                Just(Func::Sin),
                Just(Func::Cos),
                Just(Func::Exp),
                Just(Func::Log)
            ];
            prop_oneof![
                inner.clone().prop_map(|e| Expr::Neg(Box::new(e))),
                (op, inner.clone(), inner.clone()).prop_map(|(op, a, b)| Expr::Binary(
                    op,
                    Box::new(a),
                    Box::new(b)
                )),
                (func, prop::collection::vec(inner.clone(), 0..4))
                    .prop_map(|(f, args)| Expr::Call(f, args)),
                (inner, -4i32..=4).prop_map(|(e, n)| Expr::Pow(Box::new(e), n)),
            ]
        })
    }

    /// The shapes the program evaluates in place (distances to a point, differences), or
    /// near misses of them.
    fn shaped() -> impl Strategy<Value = Expr> {
        let var = (0..VARS).prop_map(|v| Box::new(Expr::Var(VarId(v))));
        let num =
            prop_oneof![Just(0.0), Just(-0.0), -10.0..10.0].prop_map(|v| Box::new(Expr::Num(v)));
        let op = prop_oneof![Just(ArithOp::Add), Just(ArithOp::Sub), Just(ArithOp::Mul)];
        let difference = prop_oneof![
            var.clone().prop_map(|v| *v),
            (op.clone(), var.clone(), var.clone()).prop_map(|(op, a, b)| Expr::Binary(op, a, b)),
            (op, var, num).prop_map(|(op, a, c)| Expr::Binary(op, a, c)),
        ];
        let abs = difference.clone().prop_map(|d| Expr::Call(Func::Abs, vec![d]));
        prop_oneof![
            (difference.clone(), difference.clone())
                .prop_map(|(a, b)| Expr::Call(Func::Norm, vec![a, b])),
            (abs.clone(), abs).prop_map(|(a, b)| Expr::Binary(
                ArithOp::Add,
                Box::new(a),
                Box::new(b)
            )),
            difference,
        ]
    }

    fn predicate() -> impl Strategy<Value = Predicate> {
        let op = prop_oneof![Just(CmpOp::Lt), Just(CmpOp::Le), Just(CmpOp::Gt), Just(CmpOp::Ge)];
        let side = || prop_oneof![expr(), shaped()];
        let var = || (0..VARS).prop_map(|v| Box::new(Expr::Var(VarId(v))));
        let moving = (var(), var()).prop_map(|(x, a)| Expr::Binary(ArithOp::Sub, x, a));
        let near = (moving.clone(), moving, op.clone(), -2.0..2.0).prop_map(|(dx, dy, op, c)| {
            let lhs = Expr::Call(Func::Norm, vec![dx, dy]);
            Predicate { name: None, lhs, op, rhs: Expr::Num(c) }
        });
        prop_oneof![
            (side(), op, side()).prop_map(|(lhs, op, rhs)| Predicate { name: None, lhs, op, rhs }),
            near,
        ]
    }

    proptest! {
        /// The program gives every predicate the verdict and robustness of the tree
        /// evaluator, bit for bit (NaN for NaN), with vars bound to shuffled components.
        #[test]
        fn program_agrees_with_the_tree_evaluator(
            preds in prop::collection::vec(predicate(), 1..6),
            obs in prop::collection::vec(
                prop_oneof![Just(0.0), Just(-0.0), Just(f64::NAN), -100.0..100.0], 7),
        ) {
            let var_obs = [3usize, 0, 6, 2, 5];
            let program = Program::new(&preds, &var_obs);
            let mut holds = vec![false; preds.len()];
            let mut rho = vec![0.0; preds.len()];
            for _ in 0..2 {
                program.run(&obs, |i, h, r| (holds[i], rho[i]) = (h, r));
                for (i, p) in preds.iter().enumerate() {
                    let (h, r) = p.eval(&|v| obs[var_obs[v.index()]]);
                    prop_assert_eq!(holds[i], h);
                    // a NaN's sign and payload are unspecified in Rust (operand order)
                    let same = rho[i].to_bits() == r.to_bits() || rho[i].is_nan() && r.is_nan();
                    prop_assert!(same, "predicate {}: {} against {}", i, rho[i], r);
                }
            }
        }
    }
}
