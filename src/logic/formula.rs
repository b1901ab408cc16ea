//! The normalised formula IR.
//!
//! Invariants, kept by the smart constructors (the only way to build a [`Formula`]):
//! - negation normal form: `!` only on literals; no `->`, no `G`;
//! - `&` and `|` are flat (no `&` directly under `&`), have at least two operands, sorted and
//!   without duplicates, and contain no `true`/`false`;
//! - constants are folded where the rewrite keeps both the Boolean verdict and the robustness
//!   exactly (for example `F F a = F a`, `true U a = F a`, `a U false = false`). Rewrites that
//!   keep only the Boolean verdict (`a & !a = false`) are not applied: robustness depends on how
//!   a formula is written.
//!
//! Formulas are immutable and cheap to clone (an `Arc` inside).

use std::sync::Arc;

/// Index of a predicate in its [`crate::logic::Spec`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PredId(pub u32);

/// Index of a task in its [`crate::logic::Spec`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TaskId(pub u32);

/// Index of a var in its [`crate::logic::Spec`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub u32);

macro_rules! index {
    ($($t:ty),*) => {$(
        impl $t {
            /// The id as an index into its table.
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    )*};
}
index!(PredId, TaskId, VarId);

/// What a literal stands for: a predicate over the state (flat tasks) or a child task
/// (hierarchical tasks).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Atom {
    /// A predicate.
    Pred(PredId),
    /// A task, true at step t when its automaton accepts s_0 … s_t.
    Task(TaskId),
}

/// An atom or its negation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Literal {
    /// The atom.
    pub atom: Atom,
    /// Whether it is negated.
    pub negated: bool,
}

/// A formula in normal form; see the module documentation for its invariants.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Formula(Arc<Node>);

/// The shape of a [`Formula`], for reading; build formulas with [`Formula`]'s constructors.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Node {
    /// ⊤
    True,
    /// ⊥
    False,
    /// An atom or its negation.
    Lit(Literal),
    /// Conjunction of two or more operands.
    And(Vec<Formula>),
    /// Disjunction of two or more operands.
    Or(Vec<Formula>),
    /// Strong next.
    Next(Formula),
    /// Eventually.
    Eventually(Formula),
    /// Until (LTLf suffix semantics).
    Until(Formula, Formula),
    /// Then: the left operand holds on a window that ends before the right one holds.
    Then(Formula, Formula),
    /// Never produced by lowering; the automaton construction's obligation that one more
    /// state comes: it holds at every position (like `true`), but unlike the constant it is not
    /// met by a trajectory that has ended. It is what `X true` leaves after one step.
    Exists,
    /// Never produced by lowering; a state of the automaton construction for `T`. `Window(ρ, ψ)`
    /// holds at t when some t' ≥ t has ψ at t' and ρ holds at t on the window s[t..=t']: ρ is
    /// what remains of a `T`'s left operand, still reading its window.
    Window(Formula, Formula),
}

impl Formula {
    fn new(node: Node) -> Formula {
        Formula(Arc::new(node))
    }

    /// The address of the shared node: an identity for memo tables whose keys stay alive
    /// (structurally equal formulas built apart have different addresses).
    pub fn addr(&self) -> usize {
        Arc::as_ptr(&self.0) as usize
    }

    /// The shape of the formula.
    pub fn node(&self) -> &Node {
        &self.0
    }

    /// ⊤.
    pub fn tt() -> Formula {
        Formula::new(Node::True)
    }

    /// ⊥.
    pub fn ff() -> Formula {
        Formula::new(Node::False)
    }

    /// `true` or `false`.
    pub fn constant(value: bool) -> Formula {
        if value {
            Formula::tt()
        } else {
            Formula::ff()
        }
    }

    /// The literal `atom` or `!atom`.
    pub fn lit(atom: Atom, negated: bool) -> Formula {
        Formula::new(Node::Lit(Literal { atom, negated }))
    }

    /// The conjunction of `operands` (⊤ when there are none).
    pub fn and(operands: impl IntoIterator<Item = Formula>) -> Formula {
        Formula::nary(operands, true)
    }

    /// The disjunction of `operands` (⊥ when there are none).
    pub fn or(operands: impl IntoIterator<Item = Formula>) -> Formula {
        Formula::nary(operands, false)
    }

    fn nary(operands: impl IntoIterator<Item = Formula>, is_and: bool) -> Formula {
        let mut flat = Vec::new();
        for f in operands {
            match (f.node(), is_and) {
                (Node::True, true) | (Node::False, false) => {}
                (Node::False, true) | (Node::True, false) => return Formula::constant(!is_and),
                (Node::And(fs), true) | (Node::Or(fs), false) => flat.extend(fs.iter().cloned()),
                _ => flat.push(f),
            }
        }
        flat.sort();
        flat.dedup();
        match flat.len() {
            0 => Formula::constant(is_and),
            1 => flat.pop().expect("one operand"),
            _ if is_and => Formula::new(Node::And(flat)),
            _ => Formula::new(Node::Or(flat)),
        }
    }

    /// `X f` (strong next: false at the last step).
    pub fn next(f: Formula) -> Formula {
        match f.node() {
            Node::False => f,
            _ => Formula::new(Node::Next(f)),
        }
    }

    /// `F f`.
    pub fn eventually(f: Formula) -> Formula {
        match f.node() {
            Node::True | Node::False | Node::Eventually(_) => f,
            _ => Formula::new(Node::Eventually(f)),
        }
    }

    /// `a U b`.
    pub fn until(a: Formula, b: Formula) -> Formula {
        match (a.node(), b.node()) {
            (_, Node::True | Node::False) => b,
            (Node::False, _) => b,
            (Node::True, _) => Formula::eventually(b),
            _ => Formula::new(Node::Until(a, b)),
        }
    }

    /// `a T b`.
    pub fn then(a: Formula, b: Formula) -> Formula {
        match (a.node(), b.node()) {
            (Node::False, _) | (_, Node::False) => Formula::ff(),
            (Node::True, _) => Formula::next(Formula::eventually(b)),
            _ => Formula::new(Node::Then(a, b)),
        }
    }

    /// [`Node::Exists`].
    pub fn exists() -> Formula {
        Formula::new(Node::Exists)
    }

    /// `Window(rho, psi)` (see [`Node::Window`]).
    pub fn window(rho: Formula, psi: Formula) -> Formula {
        match (rho.node(), psi.node()) {
            (Node::False, _) | (_, Node::False) => Formula::ff(),
            (Node::True, _) => Formula::eventually(psi),
            _ => Formula::new(Node::Window(rho, psi)),
        }
    }

    /// Whether the formula has no temporal operator (it judges one state).
    pub fn is_state_formula(&self) -> bool {
        match self.node() {
            Node::True | Node::False | Node::Lit(_) | Node::Exists => true,
            Node::And(fs) | Node::Or(fs) => fs.iter().all(Formula::is_state_formula),
            Node::Next(_)
            | Node::Eventually(_)
            | Node::Until(..)
            | Node::Then(..)
            | Node::Window(..) => false,
        }
    }

    /// The atoms of the formula, each once, in the order a left-to-right reading meets them.
    pub fn atoms(&self) -> Vec<Atom> {
        // (a set beside the list: a linear search made 100 000 atoms quadratic, issue 26)
        let mut seen = rustc_hash::FxHashSet::default();
        let mut out = Vec::new();
        self.visit_literals(&mut |l| {
            if seen.insert(l.atom) {
                out.push(l.atom);
            }
        });
        out
    }

    /// Calls `f` on every literal, left to right.
    pub fn visit_literals(&self, f: &mut impl FnMut(Literal)) {
        match self.node() {
            Node::True | Node::False | Node::Exists => {}
            Node::Lit(l) => f(*l),
            Node::And(fs) | Node::Or(fs) => fs.iter().for_each(|g| g.visit_literals(f)),
            Node::Next(g) | Node::Eventually(g) => g.visit_literals(f),
            Node::Until(a, b) | Node::Then(a, b) | Node::Window(a, b) => {
                a.visit_literals(f);
                b.visit_literals(f);
            }
        }
    }

    /// The formula with every atom replaced by `map(atom)`, rebuilt through the smart
    /// constructors (so operands are sorted again).
    pub fn map_atoms(&self, map: &impl Fn(Atom) -> Atom) -> Formula {
        match self.node() {
            Node::True | Node::False | Node::Exists => self.clone(),
            Node::Lit(l) => Formula::lit(map(l.atom), l.negated),
            Node::And(fs) => Formula::and(fs.iter().map(|g| g.map_atoms(map))),
            Node::Or(fs) => Formula::or(fs.iter().map(|g| g.map_atoms(map))),
            Node::Next(g) => Formula::next(g.map_atoms(map)),
            Node::Eventually(g) => Formula::eventually(g.map_atoms(map)),
            Node::Until(a, b) => Formula::until(a.map_atoms(map), b.map_atoms(map)),
            Node::Then(a, b) => Formula::then(a.map_atoms(map), b.map_atoms(map)),
            Node::Window(a, b) => Formula::window(a.map_atoms(map), b.map_atoms(map)),
        }
    }

    /// The number of nodes.
    pub fn size(&self) -> usize {
        match self.node() {
            Node::True | Node::False | Node::Lit(_) | Node::Exists => 1,
            Node::And(fs) | Node::Or(fs) => 1 + fs.iter().map(Formula::size).sum::<usize>(),
            Node::Next(g) | Node::Eventually(g) => 1 + g.size(),
            Node::Until(a, b) | Node::Then(a, b) | Node::Window(a, b) => 1 + a.size() + b.size(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(i: u32) -> Formula {
        Formula::lit(Atom::Pred(PredId(i)), false)
    }

    #[test]
    fn nary_is_flat_sorted_and_deduplicated() {
        let f = Formula::and([p(2), Formula::and([p(1), p(2)]), Formula::tt()]);
        assert_eq!(f, Formula::and([p(1), p(2)]));
        assert_eq!(Formula::and([p(1), Formula::ff()]), Formula::ff());
        assert_eq!(Formula::or([p(1), Formula::tt()]), Formula::tt());
        assert_eq!(Formula::or([p(1), p(1)]), p(1));
        assert_eq!(Formula::and([]), Formula::tt());
    }

    #[test]
    fn exact_folds() {
        assert_eq!(Formula::eventually(Formula::eventually(p(0))), Formula::eventually(p(0)));
        assert_eq!(Formula::until(Formula::tt(), p(0)), Formula::eventually(p(0)));
        assert_eq!(Formula::until(p(1), Formula::ff()), Formula::ff());
        assert_eq!(Formula::then(Formula::tt(), p(0)), Formula::next(Formula::eventually(p(0))));
        assert!(matches!(Formula::next(Formula::tt()).node(), Node::Next(_)));
    }
}
