//! The predicates of an augmented MDP compiled to closures over the observation: each
//! expression node a closure that reads observation components directly, with the common
//! leaves (`x - c`, `x - y`) fused, so a step evaluates every predicate without walking
//! expression trees or looking vars up. It computes exactly what [`Predicate::eval`] does, in
//! the same order of operations.

use std::fmt;
use std::sync::Arc;

use crate::logic::{verdict, ArithOp, Expr, Func, Predicate, VarId};

/// An expression over the observation.
type Node = Arc<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// A predicate over the observation: its verdict and (unbounded) robustness.
type Test = Arc<dyn Fn(&[f64]) -> (bool, f64) + Send + Sync>;

/// Every predicate of an MDP, compiled.
#[derive(Clone)]
pub struct Program {
    tests: Vec<Test>,
}

impl fmt::Debug for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Program({} predicates)", self.tests.len())
    }
}

impl Program {
    /// The program of `preds`, whose var i is observation component `var_obs[i]`.
    pub fn new(preds: &[Predicate], var_obs: &[usize]) -> Program {
        let compiler = Compiler { var_obs };
        Program { tests: preds.iter().map(|p| compiler.predicate(p)).collect() }
    }

    /// Evaluates every predicate on `obs`: its verdict in `holds` and its (unbounded)
    /// robustness in `rho`, both by predicate index.
    pub fn run(&self, obs: &[f64], holds: &mut [bool], rho: &mut [f64]) {
        for ((test, h), r) in self.tests.iter().zip(holds).zip(rho) {
            (*h, *r) = test(obs);
        }
    }
}

/// A compiled operand: an observation component and a number are kept apart so that the
/// operation reading them reads them itself.
enum Operand {
    Obs(usize),
    Num(f64),
    Node(Node),
}

impl Operand {
    fn into_node(self) -> Node {
        match self {
            Operand::Obs(k) => Arc::new(move |o| o[k]),
            Operand::Num(v) => Arc::new(move |_| v),
            Operand::Node(n) => n,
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

    fn predicate(&self, p: &Predicate) -> Test {
        let op = p.op;
        let lhs = self.operand(&p.lhs).into_node();
        match self.operand(&p.rhs) {
            Operand::Num(v) => Arc::new(move |o| verdict(op, lhs(o), v)),
            rhs => {
                let rhs = rhs.into_node();
                Arc::new(move |o| verdict(op, lhs(o), rhs(o)))
            }
        }
    }

    fn operand(&self, e: &Expr) -> Operand {
        match e {
            Expr::Num(v) => Operand::Num(*v),
            Expr::Var(v) => Operand::Obs(self.obs(*v)),
            Expr::Neg(a) => {
                let a = self.operand(a).into_node();
                Operand::Node(Arc::new(move |o| -a(o)))
            }
            Expr::Binary(op, a, b) => {
                let (a, b) = (self.operand(a), self.operand(b));
                Operand::Node(match op {
                    ArithOp::Add => binary(a, b, |x, y| x + y),
                    ArithOp::Sub => binary(a, b, |x, y| x - y),
                    ArithOp::Mul => binary(a, b, |x, y| x * y),
                    ArithOp::Div => binary(a, b, |x, y| x / y),
                })
            }
            Expr::Call(f, args) => {
                let f = *f;
                let mut args: Vec<Node> =
                    args.iter().map(|a| self.operand(a).into_node()).collect();
                Operand::Node(match (f, args.len()) {
                    (Func::Abs | Func::Sqrt, 1) => {
                        let a = args.pop().expect("one argument");
                        Arc::new(move |o| f.apply(std::iter::once(a(o))))
                    }
                    (Func::Norm, 2) => {
                        let (b, a) = (args.pop().expect("two"), args.pop().expect("two"));
                        Arc::new(move |o| {
                            let (a, b) = (a(o), b(o));
                            (a * a + b * b).sqrt()
                        })
                    }
                    (_, 2) => {
                        let (b, a) = (args.pop().expect("two"), args.pop().expect("two"));
                        Arc::new(move |o| f.apply([a(o), b(o)].into_iter()))
                    }
                    _ => Arc::new(move |o| f.apply(args.iter().map(|a| a(o)))),
                })
            }
        }
    }
}

/// `a op b`, reading observation components and numbers in place.
fn binary(a: Operand, b: Operand, op: impl Fn(f64, f64) -> f64 + Send + Sync + 'static) -> Node {
    match (a, b) {
        (Operand::Obs(i), Operand::Obs(j)) => Arc::new(move |o| op(o[i], o[j])),
        (Operand::Obs(i), Operand::Num(v)) => Arc::new(move |o| op(o[i], v)),
        (Operand::Num(v), Operand::Obs(j)) => Arc::new(move |o| op(v, o[j])),
        (Operand::Node(a), Operand::Num(v)) => Arc::new(move |o| op(a(o), v)),
        (Operand::Node(a), Operand::Obs(j)) => Arc::new(move |o| op(a(o), o[j])),
        (Operand::Num(v), Operand::Node(b)) => Arc::new(move |o| op(v, b(o))),
        (Operand::Obs(i), Operand::Node(b)) => Arc::new(move |o| op(o[i], b(o))),
        (a, b) => {
            let (a, b) = (a.into_node(), b.into_node());
            Arc::new(move |o| op(a(o), b(o)))
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::logic::CmpOp;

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
                Just(Func::Norm)
            ];
            prop_oneof![
                inner.clone().prop_map(|e| Expr::Neg(Box::new(e))),
                (op, inner.clone(), inner.clone()).prop_map(|(op, a, b)| Expr::Binary(
                    op,
                    Box::new(a),
                    Box::new(b)
                )),
                (func, prop::collection::vec(inner, 0..4))
                    .prop_map(|(f, args)| Expr::Call(f, args)),
            ]
        })
    }

    fn predicate() -> impl Strategy<Value = Predicate> {
        let op = prop_oneof![Just(CmpOp::Lt), Just(CmpOp::Le), Just(CmpOp::Gt), Just(CmpOp::Ge)];
        (expr(), op, expr()).prop_map(|(lhs, op, rhs)| Predicate { name: None, lhs, op, rhs })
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
                program.run(&obs, &mut holds, &mut rho);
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
