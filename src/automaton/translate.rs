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

use std::collections::HashMap;

use rustc_hash::FxHashMap;

use super::bdd::{Label, Manager, NodeMap, FALSE, TRUE};
use super::dfa::{Dfa, Symbolic};
use super::Limits;
use crate::error::{Error, ErrorKind, Result};
use crate::logic::{Atom, Formula, Node};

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

/// The letter classes of every atoms' node that [`Translator::classes`] has met, kept for the
/// whole translation: a node's classes depend on the node alone, and the expansions of
/// different states share most of their nodes.
///
/// A node's list holds each cut below it (by number) with the class of letters that lead from
/// the node to that cut, in the order a walk from the node (high edge first) meets the cuts.
#[derive(Default)]
struct Classes {
    /// Each listed node's list, as an index into `spans` (a cut's list is itself, with the
    /// class `true`).
    listed: NodeMap,
    /// The lists' ranges in `entries`.
    spans: Vec<(u32, u32)>,
    /// (cut number, class) pairs of all lists.
    entries: Vec<(u32, u32)>,
    /// The cuts by number.
    cuts: Vec<u32>,
    /// Each cut's number, by node (`u32::MAX` for the nodes that are not numbered cuts).
    cut_of: Vec<u32>,
    /// Per cut number, the merge that last wrote it (see `merge`) and the class it wrote.
    slot: Vec<(u32, u32)>,
    /// Counts the merges, two a merge.
    stamp: u32,
    /// The nodes of the expansion at hand, children first.
    order: Vec<u32>,
    /// Per cut number, the walk over paths that last met it (by its `stamp`).
    met: Vec<u32>,
    /// The stack of the walk over paths: (node, the path's letters as a cube).
    paths: Vec<(u32, u64, u64)>,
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

    /// The literals of `f` (bit 2i + 1 for atom i negated, 2i for it positive) and whether a
    /// constant (`true`, `false`, `exists`) occurs in it.
    fn signature(&mut self, f: &Formula) -> (u128, bool) {
        if let Some(&s) = self.signature_memo.get(&f.addr()) {
            return s;
        }
        let s = match f.node() {
            Node::True | Node::False | Node::Exists => (0, true),
            Node::Lit(l) => (1 << (2 * self.bit[&l.atom] + usize::from(l.negated)), false),
            Node::And(fs) | Node::Or(fs) => fs.iter().fold((0, false), |(l, c), g| {
                let (gl, gc) = self.signature(g);
                (l | gl, c || gc)
            }),
            Node::Next(g) | Node::Eventually(g) => self.signature(g),
            Node::Until(a, b) | Node::Then(a, b) | Node::Window(a, b) => {
                let ((al, ac), (bl, bc)) = (self.signature(a), self.signature(b));
                (al | bl, ac || bc)
            }
        };
        self.keep_alive.push(f.clone());
        self.signature_memo.insert(f.addr(), s);
        s
    }

    /// Whether obligation `a` implies obligation `b` by [`syntactically_implies`]; checked
    /// between the first [`MAX_IMPLICATION_CHECKS`] obligations, other than `exists` and the
    /// windows (memoised by `syntactically_implies`).
    ///
    /// Every rule ends where a part of `a` equals a part of `b`, or at a constant, so two
    /// obligations without a common literal or a constant imply nothing of each other.
    ///
    /// [`syntactically_implies`]: Self::syntactically_implies
    fn obligation_implies(&mut self, a: u32, b: u32) -> bool {
        if a == b
            || a.max(b) as usize > MAX_IMPLICATION_CHECKS
            || a == self.exists
            || b == self.exists
        {
            return false;
        }
        let ((la, ca), (lb, cb)) = (self.signatures[a as usize], self.signatures[b as usize]);
        if la & lb == 0 && !ca && !cb {
            return false;
        }
        match (&self.obligations[a as usize], &self.obligations[b as usize]) {
            (Obligation::Formula(f), Obligation::Formula(g)) => {
                let (f, g) = (f.clone(), g.clone());
                self.syntactically_implies(&f, &g)
            }
            _ => false,
        }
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
    fn simplify(&mut self, state: u32) -> u32 {
        if let Some(&s) = self.simplified.get(&state) {
            return s;
        }
        let initial = self.obligations_of(state);
        let k = initial.len();
        // whether each pair of the state's obligations is implied, found when a rule first
        // needs it (the support only shrinks)
        let mut implied: Vec<Option<bool>> = vec![None; k * k];
        let mut support = initial.clone();
        // where each obligation of the support is in `initial`
        let mut at: Vec<usize> = (0..k).collect();
        let mut s = state;
        'again: loop {
            for x in 0..support.len() {
                for y in 0..support.len() {
                    let (a, b) = (support[x], support[y]);
                    let known = &mut implied[at[x] * k + at[y]];
                    if !*known.get_or_insert_with(|| self.obligation_implies(a, b)) {
                        continue;
                    }
                    let (va, vb) = (self.var(a), self.var(b));
                    // the pairs sorted by variable, as `restrict` wants them
                    let pair = |x: bool, y: bool| {
                        if va < vb {
                            [(va, x), (vb, y)]
                        } else {
                            [(vb, y), (va, x)]
                        }
                    };
                    let s01 = self.bdd.restrict(s, &pair(false, true));
                    let next = if self.bdd.restrict(s, &pair(true, true)) == s01 {
                        self.bdd.restrict(s, &[(va, false)])
                    } else if self.bdd.restrict(s, &pair(false, false)) == s01 {
                        self.bdd.restrict(s, &[(vb, true)])
                    } else {
                        continue;
                    };
                    // from here on the walk is the one `next` itself is simplified by
                    if let Some(&done) = self.simplified.get(&next) {
                        s = done;
                        break 'again;
                    }
                    s = next;
                    support = self.obligations_of(s);
                    let mut i = 0;
                    at.clear();
                    for &o in &support {
                        i += initial[i..].partition_point(|&p| p < o);
                        at.push(i);
                    }
                    continue 'again;
                }
            }
            break;
        }
        self.simplified.insert(state, s);
        s
    }

    /// The obligations a state depends on, in increasing order.
    fn obligations_of(&mut self, state: u32) -> Vec<u32> {
        let mut support = self.bdd.support(state);
        support.iter_mut().for_each(|v| *v -= self.atoms as u32);
        support
    }

    /// The BDD variable of obligation k.
    fn var(&self, k: u32) -> u32 {
        (self.atoms + k as usize) as u32
    }

    /// An expansion whose successor states are each [simplified](Self::simplify): the
    /// atoms' part of the diagram rebuilt over the simplified cuts, in one pass.
    fn simplify_successors(&mut self, expansion: u32) -> u32 {
        let n = self.atoms as u32;
        let mut place = std::mem::take(&mut self.place);
        let (mut order, mut image) = std::mem::take(&mut self.successors_scratch);
        self.bdd.post_order(expansion, |m, p| m.var(p) >= n, &mut place, &mut order);
        image.clear();
        for &p in &order {
            let (var, low, high) = (self.bdd.var(p), self.bdd.low(p), self.bdd.high(p));
            let node = if var >= n {
                self.simplify(p)
            } else {
                let image_of = |q: u32| image[place.get(q).expect("placed") as usize];
                let (low, high) = (image_of(low), image_of(high));
                self.bdd.mk(var, low, high)
            };
            image.push(node);
        }
        self.place = place;
        let root = *image.last().expect("the expansion comes last");
        self.successors_scratch = (order, image);
        root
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

    /// The letter classes of an expansion, each with its successor state: the diagram cut
    /// where the atoms end. The cuts are taken in the order a walk from the root (high edge
    /// first) meets them; each cut's class is the atoms' part of the diagram with that cut as
    /// `true` and every other as `false`. Each atoms' node's classes are built once, from its
    /// children's (see [`Classes`]), so the work follows the classes' diagrams, and the nodes
    /// that states share are paid for once.
    fn classes(&mut self, expansion: u32) -> Vec<(u32, u32)> {
        if self.bdd.var(expansion) >= self.atoms as u32 {
            return vec![(TRUE, expansion)];
        }
        let mut numbered = Vec::new();
        self.numbered_classes(expansion, &mut numbered);
        numbered
            .into_iter()
            .map(|(cut, class)| (self.bdd.diagram(class), self.classes.cuts[cut as usize]))
            .collect()
    }

    /// [`classes`](Self::classes) into `out`, as (cut number, class) pairs (see [`Classes`]).
    fn numbered_classes(&mut self, expansion: u32, out: &mut Vec<(u32, Label)>) {
        if self.classes.listed.get(expansion).is_none() && self.classes_by_paths(expansion, out) {
            return;
        }
        let n = self.atoms as u32;
        let c = &mut self.classes;
        // (an expansion that is itself a cut is the one leaf of its walk, and gets numbered)
        if c.listed.get(expansion).is_none() {
            let is_leaf = |m: &Manager, p: u32| m.var(p) >= n || c.listed.get(p).is_some();
            let mut order = std::mem::take(&mut c.order);
            self.bdd.post_order(expansion, is_leaf, &mut self.place, &mut order);
            for &p in &order {
                if c.listed.get(p).is_some() {
                    continue;
                }
                if self.bdd.var(p) >= n {
                    let _ = c.number(p);
                } else {
                    c.merge(&mut self.bdd, p);
                }
            }
            c.order = order;
        }
        out.clear();
        out.extend(
            c.entries[c.span(expansion)].iter().map(|&(cut, f)| (cut, Label::diagram_of(f))),
        );
    }

    /// [`numbered_classes`](Self::numbered_classes) by a walk over the paths from `expansion`
    /// to its cuts, high edge first, each path's letters a cube, when no two paths meet the
    /// same cut (the diagram above the cuts is a tree, as a conjunction of independent
    /// obligations makes it). Then nothing is kept for the nodes on the way, and no node is
    /// made for a class. Gives up, returning false, at the first cut met twice (where paths
    /// join, the lists of [`Classes`] share the work).
    fn classes_by_paths(&mut self, expansion: u32, out: &mut Vec<(u32, Label)>) -> bool {
        let n = self.atoms as u32;
        let c = &mut self.classes;
        out.clear();
        c.stamp += 2;
        let stamp = c.stamp;
        let mut stack = std::mem::take(&mut c.paths);
        stack.push((expansion, 0, 0));
        while let Some((p, care, value)) = stack.pop() {
            let (var, low, high) = (self.bdd.var(p), self.bdd.low(p), self.bdd.high(p));
            if var < n {
                let bit = 1u64 << var;
                stack.push((low, care | bit, value));
                stack.push((high, care | bit, value | bit));
                continue;
            }
            let cut = match c.cut_of.get(p as usize) {
                Some(&cut) if cut != u32::MAX => cut,
                _ => c.number(p),
            };
            if c.met[cut as usize] == stamp {
                stack.clear();
                c.paths = stack;
                out.clear();
                return false;
            }
            c.met[cut as usize] = stamp;
            out.push((cut, Label::cube(care, value)));
        }
        c.paths = stack;
        true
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

impl Classes {
    /// Lists node `p`, whose children are listed or numbered cuts: the cuts of its high child
    /// in their order, then those of its low child not already met.
    fn merge(&mut self, bdd: &mut Manager, p: u32) {
        let (var, low, high) = (bdd.var(p), bdd.low(p), bdd.high(p));
        self.stamp += 2;
        let (written, taken) = (self.stamp, self.stamp + 1);
        let (low, high) = (self.span(low), self.span(high));
        for k in low.clone() {
            let (cut, class) = self.entries[k];
            self.slot[cut as usize] = (written, class);
        }
        let start = self.entries.len() as u32;
        for k in high {
            let (cut, class) = self.entries[k];
            let slot = &mut self.slot[cut as usize];
            let from_low = if slot.0 == written {
                slot.0 = taken;
                slot.1
            } else {
                FALSE
            };
            let class = bdd.mk(var, from_low, class);
            self.entries.push((cut, class));
        }
        for k in low {
            let (cut, class) = self.entries[k];
            if self.slot[cut as usize].0 == written {
                let class = bdd.mk(var, class, FALSE);
                self.entries.push((cut, class));
            }
        }
        self.close(p, start);
    }

    /// Lists cut `p`, and gives its number: its one class, of every letter, leads to itself.
    fn number(&mut self, p: u32) -> u32 {
        let number = self.cuts.len() as u32;
        if self.cut_of.len() <= p as usize {
            self.cut_of.resize(p as usize + 1, u32::MAX);
        }
        self.cut_of[p as usize] = number;
        self.cuts.push(p);
        self.slot.push((0, FALSE));
        self.met.push(0);
        let start = self.entries.len() as u32;
        self.entries.push((number, TRUE));
        self.close(p, start);
        number
    }

    /// Makes the entries from `start` on the list of `p`.
    fn close(&mut self, p: u32, start: u32) {
        self.listed.insert(p, self.spans.len() as u32);
        self.spans.push((start, self.entries.len() as u32));
    }

    /// The range of `entries` that holds the list of `q`.
    fn span(&self, q: u32) -> std::ops::Range<usize> {
        let (from, to) = self.spans[self.listed.get(q).expect("listed") as usize];
        from as usize..to as usize
    }
}
