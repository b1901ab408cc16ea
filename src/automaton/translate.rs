//! scTLTL to DFA by symbolic formula progression.
//!
//! A state is an obligation on the rest of the trajectory, from the next letter on: a positive
//! Boolean combination of *obligations* (literals and temporal formulas), kept as a BDD whose
//! variables are the obligations. This form is canonical up to propositional equivalence and
//! does not grow under `|` the way a disjunctive normal form does.
//!
//! Reading letter v turns obligation φ into prog(φ, v):
//!
//! | φ | prog(φ, v) |
//! |---|---|
//! | literal | `true` or `false`, as v says |
//! | `a & b`, `a \| b` | prog(a, v) & prog(b, v), prog(a, v) \| prog(b, v) |
//! | `X a` | a (`exists` when a is `true`: the next position must still come) |
//! | `exists` | `true` |
//! | `F a` | prog(a, v) \| F a |
//! | `a U b` | prog(b, v) \| (prog(a, v) & a U b) |
//! | `a T b` | window(prog(a, v), b) \| a T b |
//! | `window(r, b)` | (prog(b, v) if prog(r, v) = true, else false) \| window(prog(r, v), b) |
//!
//! `window(r, b)` is a `T`'s left operand still reading its window (r is itself a state): the
//! window closes at a letter where b's obligation starts, and r must then be met by the window
//! alone.
//!
//! Symbolically (as in Couvreur's translation behind Spot's `ltl_to_tgba_fm`), each
//! obligation's one-step expansion is one BDD over the atoms (ordered first) and the successor
//! obligations: E(φ)(v, next) = prog(φ, v) read over `next`. A state's expansion is its BDD
//! with every obligation variable replaced by that obligation's expansion; cutting that diagram
//! where the atoms end gives the partition of the alphabet into letter classes with one
//! successor state each. So each state costs what its diagram costs, never 2^atoms.
//!
//! Every obligation other than `true` needs at least one more letter, so the trajectory is
//! accepted exactly when the state after its last letter is `true`; `true` is absorbing and
//! `false` is the trap. `exists` next to another obligation is dropped (that one needs the
//! next position anyway). The result is minimised afterwards.

use std::collections::HashMap;

use biodivine_lib_bdd::{Bdd, BddPointer, BddVariable};
use rustc_hash::FxHashMap;

use super::dfa::Dfa;
use super::letters::{sub_diagram, Builder, Letters, ONE, ZERO};
use super::Limits;
use crate::error::{Error, ErrorKind, Result};
use crate::logic::{Atom, Formula, Node};

/// The most BDD variables of a translation (atoms and obligations together).
const MAX_VARIABLES: u16 = u16::MAX - 2;

/// Implications are looked for between the first this many obligations (each new one is
/// compared with those before it).
const MAX_IMPLICATION_CHECKS: usize = 2000;

/// The DFA of `formula` over letters of `atoms` (bit i is `atoms[i]`), not yet minimised,
/// within `limits`.
pub fn translate(formula: &Formula, atoms: &[Atom], limits: &Limits) -> Result<Dfa> {
    let mut t = Translator::new(atoms);
    let initial = t.state_of(formula)?;
    let mut ids: FxHashMap<Bdd, u32> = FxHashMap::default();
    let mut states = vec![initial.clone()];
    ids.insert(initial, 0);
    let mut out = Vec::new();
    let mut i = 0;
    while i < states.len() {
        limits.check(states.len(), states.len() - i)?;
        let expansion = t.expand_state(&states[i].clone())?;
        let mut edges = Vec::new();
        for (letters, next) in t.classes(&expansion) {
            let next = t.simplify(next);
            let next = t.drop_exists(next);
            let id = match ids.get(&next) {
                Some(&id) => id,
                None => {
                    limits.check_states(states.len() + 1)?;
                    let id = states.len() as u32;
                    ids.insert(next.clone(), id);
                    states.push(next);
                    id
                }
            };
            edges.push((id, letters));
        }
        out.push(edges);
        i += 1;
    }
    let accepting = states.iter().map(Bdd::is_true).collect();
    Ok(Dfa::new(atoms.len(), out, accepting))
}

/// An obligation: a BDD variable of the translation.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Obligation {
    /// A literal or temporal formula (or `exists`).
    Formula(Formula),
    /// `window(r, b)`, r a state.
    Window(Bdd, Formula),
}

struct Translator {
    atoms: usize,
    bit: HashMap<Atom, usize>,
    obligations: Vec<Obligation>,
    ids: FxHashMap<Obligation, u32>,
    expansions: Vec<Option<Bdd>>,
    exists: u32,
    /// Each obligation's direct implications (obligations it implies), by syntactic rules.
    implies: Vec<Vec<u32>>,
    /// Memo of the syntactic implication check, by the formulas' addresses (every formula it
    /// sees is kept alive by an obligation).
    implication_memo: FxHashMap<(usize, usize), bool>,
    /// Obligations by the address of their formula, before the structural lookup.
    by_addr: FxHashMap<usize, u32>,
    /// Formulas whose addresses key `by_addr`.
    keep_alive: Vec<Formula>,
}

impl Translator {
    fn new(atoms: &[Atom]) -> Translator {
        let mut t = Translator {
            atoms: atoms.len(),
            bit: atoms.iter().enumerate().map(|(i, &a)| (a, i)).collect(),
            obligations: Vec::new(),
            ids: FxHashMap::default(),
            expansions: Vec::new(),
            exists: 0,
            implies: Vec::new(),
            implication_memo: FxHashMap::default(),
            by_addr: FxHashMap::default(),
            keep_alive: Vec::new(),
        };
        t.exists = t.intern(Obligation::Formula(Formula::exists())).expect("room for one");
        t
    }

    fn intern(&mut self, o: Obligation) -> Result<u32> {
        if let Some(&k) = self.ids.get(&o) {
            return Ok(k);
        }
        let k = self.obligations.len() as u32;
        if self.atoms + k as usize >= MAX_VARIABLES as usize {
            return Err(Error::new(
                ErrorKind::TooLarge,
                format!(
                    "the formula needs more than {} obligations to translate",
                    MAX_VARIABLES as usize - self.atoms
                ),
            )
            .with_help("split the task into smaller tasks"));
        }
        self.obligations.push(o.clone());
        self.expansions.push(None);
        self.implies.push(Vec::new());
        if let Obligation::Formula(f) = &o {
            if k as usize <= MAX_IMPLICATION_CHECKS && !matches!(f.node(), Node::Exists) {
                for i in 0..k {
                    let Obligation::Formula(g) = self.obligations[i as usize].clone() else {
                        continue;
                    };
                    if i == self.exists {
                        continue;
                    }
                    if self.syntactically_implies(f, &g) {
                        self.implies[k as usize].push(i);
                    }
                    if self.syntactically_implies(&g, f) {
                        self.implies[i as usize].push(k);
                    }
                }
            }
        }
        self.ids.insert(o, k);
        Ok(k)
    }

    /// Whether f implies g at every position, by sound syntactic rules (Spot's, in part).
    fn syntactically_implies(&mut self, f: &Formula, g: &Formula) -> bool {
        if f == g {
            return true;
        }
        let key = (f.addr(), g.addr());
        if let Some(&r) = self.implication_memo.get(&key) {
            return r;
        }
        let r = self.implies_by_rules(f, g);
        self.implication_memo.insert(key, r);
        r
    }

    fn implies_by_rules(&mut self, f: &Formula, g: &Formula) -> bool {
        match g.node() {
            Node::True => return true,
            Node::Or(gs) if gs.iter().any(|h| self.syntactically_implies(f, h)) => return true,
            Node::And(gs) if gs.iter().all(|h| self.syntactically_implies(f, h)) => return true,
            Node::Eventually(h) if self.syntactically_implies(f, h) => return true,
            Node::Until(_, b) if self.syntactically_implies(f, b) => return true,
            _ => {}
        }
        match (f.node(), g.node()) {
            (Node::False, _) => true,
            (Node::And(fs), _) => fs.iter().any(|h| self.syntactically_implies(h, g)),
            (Node::Or(fs), _) => fs.iter().all(|h| self.syntactically_implies(h, g)),
            // F h ⇒ F k when h ⇒ F k
            (Node::Eventually(h), Node::Eventually(_)) => self.syntactically_implies(h, g),
            (Node::Until(a, b), _) => {
                let pairwise = match g.node() {
                    Node::Until(c, d) => {
                        self.syntactically_implies(a, c) && self.syntactically_implies(b, d)
                    }
                    _ => false,
                };
                // a U b ⇒ F k when b ⇒ F k; and a U b holds a or b now
                pairwise
                    || (matches!(g.node(), Node::Eventually(_)) && self.syntactically_implies(b, g))
                    || (self.syntactically_implies(a, g) && self.syntactically_implies(b, g))
            }
            (Node::Next(h), Node::Next(k)) => self.syntactically_implies(h, k),
            (Node::Next(h), Node::Eventually(_)) => self.syntactically_implies(h, g),
            _ => false,
        }
    }

    /// A state simplified by the implications between its obligations (o ⇒ o'): o is dropped
    /// where it stands in a disjunction with o' (the state does not depend on o once o'
    /// holds), and o' where it stands in a conjunction with o (the state does not depend on o'
    /// once o fails), until neither applies. On the assignments real trajectories give (where an
    /// obligation holds, all it implies holds too) nothing changes, so the result means the
    /// same: `F (a & F b) | F b` becomes `F b`, `a U (b U c) | b U c` becomes `a U (b U c)`.
    fn simplify(&self, mut state: Bdd) -> Bdd {
        'again: loop {
            let mut support: Vec<u32> = state
                .support_set()
                .into_iter()
                .map(|v| (v.to_index() - self.atoms) as u32)
                .collect();
            if support.len() < 2 {
                return state;
            }
            support.sort_unstable();
            for &a in &support {
                for &b in &self.implies[a as usize] {
                    if support.binary_search(&b).is_err() {
                        continue;
                    }
                    let (va, vb) = (self.var(a), self.var(b));
                    let s01 = restrict(&state, &[(va, false), (vb, true)]);
                    if restrict(&state, &[(va, true), (vb, true)]) == s01 {
                        state = restrict(&state, &[(va, false)]);
                        continue 'again;
                    }
                    if restrict(&state, &[(va, false), (vb, false)]) == s01 {
                        state = restrict(&state, &[(vb, true)]);
                        continue 'again;
                    }
                }
            }
            return state;
        }
    }

    /// The BDD variable of obligation k.
    fn var(&self, k: u32) -> BddVariable {
        BddVariable::from_index(self.atoms + k as usize)
    }

    /// An expansion whose successor states are each [simplified](Self::simplify).
    fn simplify_successors(&self, expansion: Bdd) -> Bdd {
        let classes = self.classes(&expansion);
        let mut changed = false;
        let mut acc = self.constant(false);
        for (class, next) in classes {
            let simple = self.simplify(next.clone());
            changed |= simple != next;
            acc = acc.or(&self.in_universe(&class).and(&simple));
        }
        if changed {
            acc
        } else {
            expansion
        }
    }

    fn literal(&self, var: usize, positive: bool) -> Bdd {
        let mut b = Builder::new(MAX_VARIABLES);
        let root = if positive { b.mk(var as u16, ZERO, ONE) } else { b.mk(var as u16, ONE, ZERO) };
        b.finish(root)
    }

    fn constant(&self, value: bool) -> Bdd {
        Builder::new(MAX_VARIABLES).finish(if value { ONE } else { ZERO })
    }

    fn obligation(&self, k: u32) -> Bdd {
        self.literal(self.atoms + k as usize, true)
    }

    /// A formula as a state: its Boolean structure over obligations.
    fn state_of(&mut self, f: &Formula) -> Result<Bdd> {
        self.boolean(f, |t, g| {
            let k = t.intern_formula(g)?;
            Ok(t.obligation(k))
        })
    }

    /// The Boolean structure of `f` (constants, `&`, `|`) over `leaf` of each other operand.
    fn boolean(
        &mut self,
        f: &Formula,
        leaf: fn(&mut Self, &Formula) -> Result<Bdd>,
    ) -> Result<Bdd> {
        Ok(match f.node() {
            Node::True => self.constant(true),
            Node::False => self.constant(false),
            Node::And(fs) => {
                let mut acc = self.constant(true);
                for g in fs {
                    acc = acc.and(&self.boolean(g, leaf)?);
                }
                acc
            }
            Node::Or(fs) => {
                let mut acc = self.constant(false);
                for g in fs {
                    acc = acc.or(&self.boolean(g, leaf)?);
                }
                acc
            }
            _ => leaf(self, f)?,
        })
    }

    fn intern_formula(&mut self, f: &Formula) -> Result<u32> {
        if let Some(&k) = self.by_addr.get(&f.addr()) {
            return Ok(k);
        }
        let k = self.intern(Obligation::Formula(f.clone()))?;
        if let Obligation::Formula(g) = &self.obligations[k as usize] {
            // keyed by the stored formula's address, and by this one's (kept alive below)
            let stored = g.addr();
            self.by_addr.insert(stored, k);
        }
        self.keep_alive.push(f.clone());
        self.by_addr.insert(f.addr(), k);
        Ok(k)
    }

    /// What a formula must meet from the next position on: `exists` for `true`.
    fn later(&mut self, f: &Formula) -> Result<Bdd> {
        match f.node() {
            Node::True => Ok(self.obligation(self.exists)),
            _ => self.state_of(f),
        }
    }

    /// E(f) of a formula: prog(f, v) over the atoms and the next obligations.
    fn expand_formula(&mut self, f: &Formula) -> Result<Bdd> {
        self.boolean(f, |t, g| {
            let k = t.intern_formula(g)?;
            t.expand(k)
        })
    }

    /// E(o) of obligation `k`, computed once.
    fn expand(&mut self, k: u32) -> Result<Bdd> {
        if let Some(e) = &self.expansions[k as usize] {
            return Ok(e.clone());
        }
        let itself = self.obligation(k);
        let e = match self.obligations[k as usize].clone() {
            Obligation::Window(r, b) => {
                let rest = self.expand_state(&r)?;
                let closes = self.expand_formula(&b)?;
                let mut acc = self.constant(false);
                for (class, next) in self.classes(&rest) {
                    let class = self.in_universe(&class);
                    let mut leaf =
                        if next.is_true() { closes.clone() } else { self.constant(false) };
                    if !next.is_false() {
                        let w = self.intern(Obligation::Window(next, b.clone()))?;
                        leaf = leaf.or(&self.obligation(w));
                    }
                    acc = acc.or(&class.and(&leaf));
                }
                acc
            }
            Obligation::Formula(f) => match f.node() {
                Node::Lit(l) => self.literal(self.bit[&l.atom], !l.negated),
                Node::Exists => self.constant(true),
                Node::Next(g) => self.later(g)?,
                Node::Eventually(g) => self.expand_formula(g)?.or(&itself),
                Node::Until(a, b) => {
                    let a = self.expand_formula(a)?;
                    self.expand_formula(b)?.or(&a.and(&itself))
                }
                Node::Then(a, b) => {
                    let start = self.state_of(a)?;
                    let rest = self.expand_state(&start)?;
                    let mut acc = itself.clone();
                    for (class, next) in self.classes(&rest) {
                        if next.is_false() {
                            continue;
                        }
                        let class = self.in_universe(&class);
                        let w = self.intern(Obligation::Window(next, b.clone()))?;
                        acc = acc.or(&class.and(&self.obligation(w)));
                    }
                    acc
                }
                Node::True | Node::False | Node::And(_) | Node::Or(_) | Node::Window(..) => {
                    unreachable!("not an obligation: {f:?}")
                }
            },
        };
        let e = self.simplify_successors(e);
        self.expansions[k as usize] = Some(e.clone());
        Ok(e)
    }

    /// A state's expansion: every obligation variable of `state` replaced by its expansion.
    fn expand_state(&mut self, state: &Bdd) -> Result<Bdd> {
        let mut image: Vec<Bdd> = Vec::with_capacity(state.size());
        for p in state.pointers() {
            let e = if p.is_zero() {
                self.constant(false)
            } else if p.is_one() {
                self.constant(true)
            } else {
                let k = (state.var_of(p).to_index() - self.atoms) as u32;
                let e = self.expand(k)?;
                let lo = &image[state.low_link_of(p).to_index()];
                let hi = &image[state.high_link_of(p).to_index()];
                // states are monotone in their obligations, so lo implies hi
                lo.or(&e.and(hi))
            };
            image.push(e);
        }
        Ok(image.pop().expect("a diagram has a root"))
    }

    /// The letter classes of an expansion, each with its successor state: the diagram cut
    /// where the atoms end. The cuts are taken in the order a walk from the root (high edge
    /// first) meets them; each cut's class is the atoms' part of the diagram with that cut as
    /// `true` and every other as `false`, built node by node over the nodes that reach the cut
    /// (found upwards from it), so the work follows the classes' own diagrams.
    fn classes(&self, expansion: &Bdd) -> Vec<(Letters, Bdd)> {
        let n = self.atoms;
        let is_atom = |p: BddPointer| !p.is_terminal() && expansion.var_of(p).to_index() < n;
        let root = expansion.root_pointer();
        if !is_atom(root) {
            return vec![(Letters::all(n), sub_diagram(expansion, root, MAX_VARIABLES))];
        }
        // children come before their parents in the diagram's layout
        let size = expansion.size();
        let mut cuts: Vec<BddPointer> = Vec::new();
        let mut is_cut = vec![false; size];
        let mut parents: Vec<Vec<u32>> = vec![Vec::new(); size];
        for p in expansion.pointers().rev() {
            if !is_atom(p) {
                continue;
            }
            for child in [expansion.high_link_of(p), expansion.low_link_of(p)] {
                parents[child.to_index()].push(p.to_index() as u32);
                if !is_atom(child) && !is_cut[child.to_index()] {
                    is_cut[child.to_index()] = true;
                    cuts.push(child);
                }
            }
        }
        let mut mark = vec![u32::MAX; size];
        let mut image = vec![ZERO; size];
        let mut above: Vec<u32> = Vec::new();
        let mut stack: Vec<u32> = Vec::new();
        cuts.iter()
            .enumerate()
            .map(|(c, &cut)| {
                let c = c as u32;
                mark[cut.to_index()] = c;
                image[cut.to_index()] = ONE;
                above.clear();
                stack.push(cut.to_index() as u32);
                while let Some(q) = stack.pop() {
                    for &p in &parents[q as usize] {
                        if mark[p as usize] != c {
                            mark[p as usize] = c;
                            above.push(p);
                            stack.push(p);
                        }
                    }
                }
                above.sort_unstable();
                let mut b = Builder::new(n as u16);
                for &p in &above {
                    let ptr = BddPointer::from_index(p as usize);
                    let image_of = |q: BddPointer| {
                        if mark[q.to_index()] == c {
                            image[q.to_index()]
                        } else {
                            ZERO
                        }
                    };
                    let lo = image_of(expansion.low_link_of(ptr));
                    let hi = image_of(expansion.high_link_of(ptr));
                    image[p as usize] = b.mk(expansion.var_of(ptr).to_index() as u16, lo, hi);
                }
                let class = Letters::from_bdd(b.finish(image[root.to_index()]));
                (class, sub_diagram(expansion, cut, MAX_VARIABLES))
            })
            .collect()
    }

    /// A letter class (over the atoms) as a diagram of the translation's variables.
    fn in_universe(&self, class: &Letters) -> Bdd {
        let bdd = class.bdd();
        let mut b = Builder::new(MAX_VARIABLES);
        let mut image: Vec<u32> = Vec::with_capacity(bdd.size());
        for p in bdd.pointers() {
            let node = if p.is_terminal() {
                if p.is_one() {
                    ONE
                } else {
                    ZERO
                }
            } else {
                let lo = image[bdd.low_link_of(p).to_index()];
                let hi = image[bdd.high_link_of(p).to_index()];
                b.mk(bdd.var_of(p).to_index() as u16, lo, hi)
            };
            image.push(node);
        }
        b.finish(*image.last().expect("a root"))
    }

    /// `exists` dropped where another obligation stands beside it: writing the state as
    /// `exists & a | b` (a, b monotone, without `exists`), every satisfying assignment of `a`
    /// other than the constant `true` sets some obligation, which needs the next position
    /// anyway, so the state is `a | b` = `a` unless `a` is `true`.
    fn drop_exists(&self, state: Bdd) -> Bdd {
        let var = BddVariable::from_index(self.atoms + self.exists as usize);
        if !state.support_set_contains(&var) {
            return state;
        }
        let with = state.var_restrict(var, true);
        if with.is_true() {
            return state;
        }
        sub_diagram(&with, with.root_pointer(), MAX_VARIABLES)
    }
}

/// `bdd` with the given variables fixed, laid out canonically.
fn restrict(bdd: &Bdd, values: &[(BddVariable, bool)]) -> Bdd {
    let r = bdd.restrict(values);
    sub_diagram(&r, r.root_pointer(), MAX_VARIABLES)
}
