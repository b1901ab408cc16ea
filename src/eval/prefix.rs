//! A formula's value at 0 on every prefix s_0 … s_t, in one forward pass over the trajectory.
//!
//! Every operator looks only forward, so a formula's value at a position is a lattice
//! polynomial (min, max) in the values of state formulas at that position and of obligations
//! one step later: its one-step expansion, as in the automaton construction (`F φ = φ | X F φ`,
//! `φ U ψ = ψ | φ & X(φ U ψ)`, and `T` through the windows of its left operand). Written in
//! disjunctive form, each term is a set of state formulas (their meet) and a set of obligations
//! for the next step; a set of obligations is a state of a nondeterministic automaton whose
//! transitions carry state formulas. The value on a prefix that ends at t is the join, over the
//! runs that read s_0 … s_{t−1}, of the meet of the weights along the run and of the run's last
//! set evaluated as if the trajectory ended at t (its *end* value: `X φ` is ⊥ there, `F φ` is
//! φ's end value, …). Distributivity of min and max makes this exactly the recursive
//! definition's value, so one pass keeps, for every reachable set, the best weight of a run to
//! it (the Viterbi recurrence in the (max, min) semiring).
//!
//! The cost is O(n) times the work per step (reachable sets × their transitions), which depends
//! on the formula only. Conjunctions and disjunctions at the top are split first: their prefix
//! columns are the pointwise meet and join of their operands' columns.

use std::collections::HashMap;

use super::{Columns, Domain};
use crate::logic::{Formula, Node};

/// The value of `f` at 0 on every prefix s_0 … s_t, for t = 0 … n−1.
pub(super) fn prefix_column<D: Domain>(
    d: &D,
    cols: &Columns<D::V>,
    f: &Formula,
    n: usize,
) -> Vec<D::V> {
    match f.node() {
        Node::And(fs) | Node::Or(fs) => {
            let is_and = matches!(f.node(), Node::And(_));
            let mut out = prefix_column(d, cols, &fs[0], n);
            for g in &fs[1..] {
                for (o, v) in out.iter_mut().zip(prefix_column(d, cols, g, n)) {
                    *o = if is_and { d.meet(*o, v) } else { d.join(*o, v) };
                }
            }
            out
        }
        _ if f.is_state_formula() => vec![state_value(d, cols, f, 0); n],
        _ => Runs::new(d, cols, f).column(n),
    }
}

/// The value of a formula without temporal operators at step t.
fn state_value<D: Domain>(d: &D, cols: &Columns<D::V>, f: &Formula, t: usize) -> D::V {
    match f.node() {
        Node::True | Node::Exists => d.top(),
        Node::False => d.bottom(),
        Node::Lit(l) => {
            let v = cols.atom(l.atom)[t];
            if l.negated {
                d.negate(v)
            } else {
                v
            }
        }
        Node::And(fs) => fs.iter().fold(d.top(), |acc, g| d.meet(acc, state_value(d, cols, g, t))),
        Node::Or(fs) => {
            fs.iter().fold(d.bottom(), |acc, g| d.join(acc, state_value(d, cols, g, t)))
        }
        Node::Next(_)
        | Node::Eventually(_)
        | Node::Until(..)
        | Node::Then(..)
        | Node::Window(..) => unreachable!("a state formula has no temporal operator"),
    }
}

/// One disjunct of an expansion: state formulas that must hold now, obligations for the next
/// step (both conjoined; `False` among the obligations has been dropped with its term).
#[derive(Clone, Default)]
struct Term {
    now: Vec<Formula>,
    next: Vec<Formula>,
}

impl Term {
    fn product(a: &[Term], b: &[Term]) -> Vec<Term> {
        let mut out = Vec::with_capacity(a.len() * b.len());
        for x in a {
            for y in b {
                let mut now = x.now.clone();
                now.extend(y.now.iter().cloned());
                let mut next = x.next.clone();
                next.extend(y.next.iter().cloned());
                out.push(Term { now, next });
            }
        }
        out
    }

    /// The term whose only obligation is `f` (split into its conjuncts), or none for `False`.
    fn obligation(f: Formula) -> Vec<Term> {
        match f.node() {
            Node::False => Vec::new(),
            Node::True => vec![Term::default()],
            Node::And(fs) => vec![Term { now: Vec::new(), next: fs.clone() }],
            _ => vec![Term { now: Vec::new(), next: vec![f] }],
        }
    }
}

/// The one-step expansion of `f` at a position that is not the last one.
fn expand(f: &Formula) -> Vec<Term> {
    if f.is_state_formula() {
        return vec![Term { now: vec![f.clone()], next: Vec::new() }];
    }
    match f.node() {
        Node::And(fs) => {
            fs[1..].iter().fold(expand(&fs[0]), |acc, g| Term::product(&acc, &expand(g)))
        }
        Node::Or(fs) => fs.iter().flat_map(expand).collect(),
        Node::Next(g) => Term::obligation(g.clone()),
        Node::Eventually(g) => {
            let mut out = expand(g);
            out.extend(Term::obligation(f.clone()));
            out
        }
        Node::Until(a, b) => {
            let mut out = expand(b);
            out.extend(Term::product(&expand(a), &Term::obligation(f.clone())));
            out
        }
        // φ T ψ: φ's window opens here and goes on to the next step (ψ comes strictly later),
        // or it opens later.
        Node::Then(a, b) => {
            let mut out = windows(&expand(a), b);
            out.extend(Term::obligation(f.clone()));
            out
        }
        // The window ends here (ρ at its end, ψ from here on), or goes on.
        Node::Window(rho, psi) => {
            let here = Term { now: vec![end(rho)], next: Vec::new() };
            let mut out = Term::product(&[here], &expand(psi));
            out.extend(windows(&expand(rho), psi));
            out
        }
        Node::True | Node::False | Node::Lit(_) | Node::Exists => unreachable!("state formulas"),
    }
}

/// The terms of a window's expansion `rho`, each with its obligations carried on as the rest
/// of a window that ends where `psi` holds.
fn windows(rho: &[Term], psi: &Formula) -> Vec<Term> {
    rho.iter()
        .flat_map(|t| {
            let rest = Formula::window(Formula::and(t.next.iter().cloned()), psi.clone());
            Term::product(&[Term { now: t.now.clone(), next: Vec::new() }], &Term::obligation(rest))
        })
        .collect()
}

/// The value of `f` at the last position of the trajectory, as a state formula.
fn end(f: &Formula) -> Formula {
    match f.node() {
        Node::True | Node::False | Node::Lit(_) | Node::Exists => f.clone(),
        Node::And(fs) => Formula::and(fs.iter().map(end)),
        Node::Or(fs) => Formula::or(fs.iter().map(end)),
        Node::Next(_) | Node::Then(..) => Formula::ff(),
        Node::Eventually(g) => end(g),
        Node::Until(_, b) => end(b),
        Node::Window(rho, psi) => Formula::and([end(rho), end(psi)]),
    }
}

/// An interned expansion term: condition ids that must hold now, obligation ids for the next
/// step.
type IdTerm = (Vec<u32>, Vec<u32>);

/// A set of obligations: its end value and, once asked for, its transitions.
struct Set {
    obligations: Vec<u32>,
    end: Vec<u32>,
    transitions: Option<Vec<(Vec<u32>, u32)>>,
}

/// The automaton of obligation sets, built as the runs reach it, and the weights of the runs.
struct Runs<'a, D: Domain> {
    d: &'a D,
    cols: &'a Columns<D::V>,
    obligations: Vec<Formula>,
    obligation_ids: HashMap<Formula, u32>,
    expansions: Vec<Option<Vec<IdTerm>>>,
    conditions: Vec<Formula>,
    condition_ids: HashMap<Formula, u32>,
    sets: Vec<Set>,
    set_ids: HashMap<Vec<u32>, u32>,
    initial: u32,
}

impl<'a, D: Domain> Runs<'a, D> {
    fn new(d: &'a D, cols: &'a Columns<D::V>, f: &Formula) -> Self {
        let mut runs = Runs {
            d,
            cols,
            obligations: Vec::new(),
            obligation_ids: HashMap::new(),
            expansions: Vec::new(),
            conditions: Vec::new(),
            condition_ids: HashMap::new(),
            sets: Vec::new(),
            set_ids: HashMap::new(),
            initial: 0,
        };
        let start = Term::obligation(f.clone());
        let ids =
            runs.obligation_set(&start.first().expect("a temporal formula is not false").next);
        runs.initial = runs.set(ids);
        runs
    }

    fn column(mut self, n: usize) -> Vec<D::V> {
        let d = self.d;
        let mut out = Vec::with_capacity(n);
        // The best weight of a run to each set (None: no run reaches it), and the sets reached.
        let mut weight: Vec<Option<D::V>> = Vec::new();
        let mut next_weight: Vec<Option<D::V>> = Vec::new();
        let mut active = vec![self.initial];
        let mut next_active = Vec::new();
        let mut values: Vec<Option<D::V>> = Vec::new();
        weight.resize(self.sets.len(), None);
        weight[self.initial as usize] = Some(d.top());
        for t in 0..n {
            let last = t + 1 == n;
            if !last {
                for &s in &active {
                    self.build_transitions(s);
                }
            }
            values.clear();
            values.resize(self.conditions.len(), None);
            weight.resize(self.sets.len(), None);
            next_weight.resize(self.sets.len(), None);
            let mut best = d.bottom();
            for &s in &active {
                let w = weight[s as usize].expect("active sets have a weight");
                let set = &self.sets[s as usize];
                best = d.join(best, d.meet(w, self.meet(&set.end, t, &mut values)));
                if last {
                    continue;
                }
                for (now, target) in set.transitions.as_deref().expect("built above") {
                    let v = d.meet(w, self.meet(now, t, &mut values));
                    if d.is_bottom(v) {
                        continue;
                    }
                    let slot = &mut next_weight[*target as usize];
                    match *slot {
                        None => {
                            *slot = Some(v);
                            next_active.push(*target);
                        }
                        Some(old) => *slot = Some(d.join(old, v)),
                    }
                }
            }
            out.push(best);
            for &s in &active {
                weight[s as usize] = None;
            }
            std::mem::swap(&mut weight, &mut next_weight);
            std::mem::swap(&mut active, &mut next_active);
            next_active.clear();
        }
        out
    }

    /// The meet of the conditions `ids` at step t (values cached for the step).
    fn meet(&self, ids: &[u32], t: usize, values: &mut [Option<D::V>]) -> D::V {
        ids.iter().fold(self.d.top(), |acc, &c| {
            let v = *values[c as usize].get_or_insert_with(|| {
                state_value(self.d, self.cols, &self.conditions[c as usize], t)
            });
            self.d.meet(acc, v)
        })
    }

    /// The transitions of set `s`: the product of its obligations' expansions.
    fn build_transitions(&mut self, s: u32) {
        if self.sets[s as usize].transitions.is_some() {
            return;
        }
        let mut product: Vec<IdTerm> = vec![(Vec::new(), Vec::new())];
        for o in self.sets[s as usize].obligations.clone() {
            let expansion = self.expansion(o);
            let mut next = Vec::with_capacity(product.len() * expansion.len());
            for (now, obligations) in &product {
                for (more_now, more) in &expansion {
                    let mut a = now.clone();
                    a.extend_from_slice(more_now);
                    let mut b = obligations.clone();
                    b.extend_from_slice(more);
                    next.push((a, b));
                }
            }
            product = next;
        }
        let mut seen = HashMap::new();
        let mut ts = Vec::new();
        for (mut now, obligations) in product {
            now.sort_unstable();
            now.dedup();
            let target = self.set(obligations);
            if seen.insert((now.clone(), target), ()).is_none() {
                ts.push((now, target));
            }
        }
        self.sets[s as usize].transitions = Some(ts);
    }

    fn expansion(&mut self, o: u32) -> Vec<IdTerm> {
        if let Some(e) = &self.expansions[o as usize] {
            return e.clone();
        }
        let terms = expand(&self.obligations[o as usize].clone());
        let e: Vec<IdTerm> = terms
            .iter()
            .map(|t| {
                let now = t.now.iter().map(|c| self.condition(c)).collect();
                (now, self.obligation_set(&t.next))
            })
            .collect();
        self.expansions[o as usize] = Some(e.clone());
        e
    }

    /// The ids of obligations `fs`, conjuncts split (a term holding `False` was dropped before).
    fn obligation_set(&mut self, fs: &[Formula]) -> Vec<u32> {
        let mut ids = Vec::new();
        for f in fs {
            match f.node() {
                Node::True => {}
                Node::And(gs) => ids.extend(self.obligation_set(gs)),
                _ => ids.push(self.obligation(f)),
            }
        }
        ids
    }

    fn obligation(&mut self, f: &Formula) -> u32 {
        if let Some(&id) = self.obligation_ids.get(f) {
            return id;
        }
        let id = self.obligations.len() as u32;
        self.obligations.push(f.clone());
        self.obligation_ids.insert(f.clone(), id);
        self.expansions.push(None);
        id
    }

    fn condition(&mut self, f: &Formula) -> u32 {
        if let Some(&id) = self.condition_ids.get(f) {
            return id;
        }
        let id = self.conditions.len() as u32;
        self.conditions.push(f.clone());
        self.condition_ids.insert(f.clone(), id);
        id
    }

    fn set(&mut self, mut obligations: Vec<u32>) -> u32 {
        obligations.sort_unstable();
        obligations.dedup();
        if let Some(&id) = self.set_ids.get(&obligations) {
            return id;
        }
        let end = Formula::and(obligations.iter().map(|&o| end(&self.obligations[o as usize])));
        let end = match end.node() {
            Node::True => Vec::new(),
            _ => vec![self.condition(&end)],
        };
        let id = self.sets.len() as u32;
        self.set_ids.insert(obligations.clone(), id);
        self.sets.push(Set { obligations, end, transitions: None });
        id
    }
}
