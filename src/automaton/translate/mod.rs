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
//!
//! All diagrams of a translation share one [`Manager`](super::bdd::Manager), so a state is a
//! node id, equal states are equal ids, and sub-diagrams shared between states are expanded
//! once.
//!
//! This module holds the translation loop, the obligations and their expansions; [`simplify`]
//! simplifies states, [`classes`] cuts expansions into letter classes.

use std::collections::HashMap;

use rustc_hash::FxHashMap;

use super::bdd::{Label, Manager, NodeMap, FALSE, TRUE};
use super::dfa::{Dfa, Symbolic};
use super::Limits;
use crate::error::{Error, ErrorKind, Result};
use crate::logic::{Atom, Formula, Node};

mod classes;
mod simplify;

use classes::Classes;

/// The most BDD variables of a translation (atoms and obligations together).
const MAX_VARIABLES: usize = u16::MAX as usize - 2;

/// Implications are looked for between the first this many obligations.
const MAX_IMPLICATION_CHECKS: usize = 2000;

/// The DFA of `formula` over letters of `atoms` (bit i is `atoms[i]`), not yet minimised,
/// within `limits`.
pub fn translate(formula: &Formula, atoms: &[Atom], limits: &Limits) -> Result<Dfa> {
    Ok(translate_symbolic(formula, atoms, limits)?.into_dfa())
}

/// [`translate`], with the edges' letters left as labels of the translator's manager.
pub(crate) fn translate_symbolic(
    formula: &Formula,
    atoms: &[Atom],
    limits: &Limits,
) -> Result<Symbolic> {
    super::limits::set_phase(super::limits::Phase::Translating);
    let mut t = Translator::new(atoms);
    let initial = t.state_of(formula)?;
    let mut ids: FxHashMap<u32, u32> = FxHashMap::default();
    let mut states = vec![initial];
    ids.insert(initial, 0);
    let mut out = Vec::new();
    // the state whose edges last went to each state, and where that edge is
    let mut slot: Vec<(u32, usize)> = Vec::new();
    // the state each cut (by number) simplifies to, once met: cuts recur in many states' lists
    let mut state_of_cut: Vec<u32> = Vec::new();
    let mut classes = Vec::new();
    let mut i = 0;
    while i < states.len() {
        limits.check(states.len(), states.len() - i)?;
        let expansion = t.expand_state(states[i])?;
        t.numbered_classes(expansion, &mut classes);
        let mut edges: Vec<(u32, Label)> = Vec::with_capacity(classes.len());
        for &(cut, class) in &classes {
            let cut = cut as usize;
            if state_of_cut.len() <= cut {
                state_of_cut.resize(cut + 1, u32::MAX);
            }
            let id = match state_of_cut[cut] {
                u32::MAX => {
                    let next = t.simplify(t.classes.cuts[cut]);
                    let next = t.drop_exists(next);
                    let id = match ids.get(&next) {
                        Some(&id) => id,
                        None => {
                            limits.check_states(states.len() + 1)?;
                            let id = states.len() as u32;
                            ids.insert(next, id);
                            states.push(next);
                            id
                        }
                    };
                    state_of_cut[cut] = id;
                    id
                }
                id => id,
            };
            // two cuts may simplify to one state: their classes are joined
            if slot.len() <= id as usize {
                slot.resize(states.len(), (u32::MAX, 0));
            }
            match slot[id as usize] {
                (from, k) if from == i as u32 => edges[k].1 = t.bdd.or_label(edges[k].1, class),
                _ => {
                    slot[id as usize] = (i as u32, edges.len());
                    edges.push((id, class));
                }
            }
        }
        edges.sort_unstable_by_key(|&(target, _)| target);
        out.push(edges);
        i += 1;
    }
    let accepting = states.iter().map(|&s| s == TRUE).collect();
    Ok(Symbolic { atoms: atoms.len(), bdd: t.bdd, out, accepting })
}

/// An obligation: a BDD variable of the translation.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Obligation {
    /// A literal or temporal formula (or `exists`).
    Formula(Formula),
    /// `window(r, b)`, r a state.
    Window(u32, Formula),
}

struct Translator {
    atoms: usize,
    bit: HashMap<Atom, usize>,
    bdd: Manager,
    obligations: Vec<Obligation>,
    ids: FxHashMap<Obligation, u32>,
    expansions: Vec<Option<u32>>,
    /// Each state node's expansion, for the nodes of states expanded so far.
    state_expansions: FxHashMap<u32, u32>,
    /// Each state's simplified form.
    simplified: FxHashMap<u32, u32>,
    exists: u32,
    /// Each obligation's [signature](Self::signature) (a window's: none, and a constant).
    signatures: Vec<(u128, bool)>,
    /// Signatures of formulas by their addresses (each kept alive in `keep_alive`).
    signature_memo: FxHashMap<usize, (u128, bool)>,
    /// Memo of the syntactic implication check, by the formulas' addresses (every formula it
    /// sees is kept alive by an obligation).
    implication_memo: FxHashMap<(usize, usize), bool>,
    /// Obligations by the address of their formula, before the structural lookup.
    by_addr: FxHashMap<usize, u32>,
    /// Formulas whose addresses key `by_addr`.
    keep_alive: Vec<Formula>,
    /// Scratch space of the walks over expansions.
    place: NodeMap,
    /// The memo of [`classes`](Self::classes).
    classes: Classes,
    /// Scratch space of [`simplify_successors`](Self::simplify_successors): the nodes in
    /// post-order, and their images.
    successors_scratch: (Vec<u32>, Vec<u32>),
}

impl Translator {
    fn new(atoms: &[Atom]) -> Translator {
        let mut t = Translator {
            atoms: atoms.len(),
            bit: atoms.iter().enumerate().map(|(i, &a)| (a, i)).collect(),
            bdd: Manager::new(),
            obligations: Vec::new(),
            ids: FxHashMap::default(),
            expansions: Vec::new(),
            state_expansions: FxHashMap::default(),
            simplified: FxHashMap::default(),
            exists: 0,
            signatures: Vec::new(),
            signature_memo: FxHashMap::default(),
            implication_memo: FxHashMap::default(),
            by_addr: FxHashMap::default(),
            keep_alive: Vec::new(),
            place: NodeMap::default(),
            classes: Classes::default(),
            successors_scratch: Default::default(),
        };
        t.exists = t.intern(Obligation::Formula(Formula::exists())).expect("room for one");
        t
    }

    fn intern(&mut self, o: Obligation) -> Result<u32> {
        if let Some(&k) = self.ids.get(&o) {
            return Ok(k);
        }
        let k = self.obligations.len() as u32;
        if self.atoms + k as usize >= MAX_VARIABLES {
            return Err(Error::new(
                ErrorKind::TooLarge,
                format!(
                    "the formula needs more than {} obligations to translate",
                    MAX_VARIABLES - self.atoms
                ),
            )
            .with_help("split the task into smaller tasks"));
        }
        self.obligations.push(o.clone());
        self.expansions.push(None);
        let signature = match &o {
            Obligation::Formula(f) => self.signature(f),
            Obligation::Window(..) => (0, true),
        };
        self.signatures.push(signature);
        self.ids.insert(o, k);
        Ok(k)
    }

    fn obligation(&mut self, k: u32) -> u32 {
        let v = self.var(k);
        self.bdd.literal(v, true)
    }

    /// A formula as a state: its Boolean structure over obligations.
    fn state_of(&mut self, f: &Formula) -> Result<u32> {
        self.boolean(f, |t, g| {
            let k = t.intern_formula(g)?;
            Ok(t.obligation(k))
        })
    }

    /// The Boolean structure of `f` (constants, `&`, `|`) over `leaf` of each other operand.
    fn boolean(
        &mut self,
        f: &Formula,
        leaf: fn(&mut Self, &Formula) -> Result<u32>,
    ) -> Result<u32> {
        Ok(match f.node() {
            Node::True => TRUE,
            Node::False => FALSE,
            Node::And(fs) => {
                let mut acc = TRUE;
                for g in fs {
                    let g = self.boolean(g, leaf)?;
                    acc = self.bdd.and(acc, g);
                }
                acc
            }
            Node::Or(fs) => {
                let mut acc = FALSE;
                for g in fs {
                    let g = self.boolean(g, leaf)?;
                    acc = self.bdd.or(acc, g);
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
    fn later(&mut self, f: &Formula) -> Result<u32> {
        match f.node() {
            Node::True => Ok(self.obligation(self.exists)),
            _ => self.state_of(f),
        }
    }

    /// E(f) of a formula: prog(f, v) over the atoms and the next obligations.
    fn expand_formula(&mut self, f: &Formula) -> Result<u32> {
        self.boolean(f, |t, g| {
            let k = t.intern_formula(g)?;
            t.expand(k)
        })
    }

    /// E(o) of obligation `k`, computed once.
    fn expand(&mut self, k: u32) -> Result<u32> {
        if let Some(e) = self.expansions[k as usize] {
            return Ok(e);
        }
        let itself = self.obligation(k);
        let e = match self.obligations[k as usize].clone() {
            Obligation::Window(r, b) => {
                let rest = self.expand_state(r)?;
                let closes = self.expand_formula(&b)?;
                let mut acc = FALSE;
                for (class, next) in self.classes(rest) {
                    let mut leaf = if next == TRUE { closes } else { FALSE };
                    if next != FALSE {
                        let w = self.intern(Obligation::Window(next, b.clone()))?;
                        let w = self.obligation(w);
                        leaf = self.bdd.or(leaf, w);
                    }
                    let term = self.bdd.and(class, leaf);
                    acc = self.bdd.or(acc, term);
                }
                acc
            }
            Obligation::Formula(f) => match f.node() {
                Node::Lit(l) => self.bdd.literal(self.bit[&l.atom] as u32, !l.negated),
                Node::Exists => TRUE,
                Node::Next(g) => self.later(g)?,
                Node::Eventually(g) => {
                    let g = self.expand_formula(g)?;
                    self.bdd.or(g, itself)
                }
                Node::Until(a, b) => {
                    let a = self.expand_formula(a)?;
                    let b = self.expand_formula(b)?;
                    let stay = self.bdd.and(a, itself);
                    self.bdd.or(b, stay)
                }
                Node::Then(a, b) => {
                    let start = self.state_of(a)?;
                    let rest = self.expand_state(start)?;
                    let mut acc = itself;
                    for (class, next) in self.classes(rest) {
                        if next == FALSE {
                            continue;
                        }
                        let w = self.intern(Obligation::Window(next, b.clone()))?;
                        let w = self.obligation(w);
                        let term = self.bdd.and(class, w);
                        acc = self.bdd.or(acc, term);
                    }
                    acc
                }
                Node::True | Node::False | Node::And(_) | Node::Or(_) | Node::Window(..) => {
                    unreachable!("not an obligation: {f:?}")
                }
            },
        };
        let e = self.simplify_successors(e);
        self.expansions[k as usize] = Some(e);
        Ok(e)
    }

    /// A state's expansion: every obligation variable of `state` replaced by its expansion,
    /// node by node (each node's expansion kept for the states that share it).
    fn expand_state(&mut self, state: u32) -> Result<u32> {
        let mut stack = vec![state];
        while let Some(&p) = stack.last() {
            super::limits::poll();
            if Manager::is_terminal(p) || self.state_expansions.contains_key(&p) {
                stack.pop();
                continue;
            }
            let (low, high) = (self.bdd.low(p), self.bdd.high(p));
            let depth = stack.len();
            for q in [low, high] {
                if !Manager::is_terminal(q) && !self.state_expansions.contains_key(&q) {
                    stack.push(q);
                }
            }
            if stack.len() > depth {
                continue;
            }
            stack.pop();
            let k = self.bdd.var(p) - self.atoms as u32;
            let e = self.expand(k)?;
            let image = |t: &Self, q: u32| if q <= TRUE { q } else { t.state_expansions[&q] };
            let (lo, hi) = (image(self, low), image(self, high));
            // states are monotone in their obligations, so lo implies hi
            let stay = self.bdd.and(e, hi);
            let r = self.bdd.or(lo, stay);
            self.state_expansions.insert(p, r);
        }
        Ok(if state <= TRUE { state } else { self.state_expansions[&state] })
    }

    /// `exists` dropped where another obligation stands beside it: writing the state as
    /// `exists & a | b` (a, b monotone, without `exists`), every satisfying assignment of `a`
    /// other than the constant `true` sets some obligation, which needs the next position
    /// anyway, so the state is `a | b` = `a` unless `a` is `true`.
    ///
    /// `exists` is the first obligation, so a state that depends on it tests it at its root.
    fn drop_exists(&mut self, state: u32) -> u32 {
        if Manager::is_terminal(state) || self.bdd.var(state) != self.var(self.exists) {
            return state;
        }
        let with = self.bdd.high(state);
        if with == TRUE {
            state
        } else {
            with
        }
    }
}
