//! The automata of a HOA stream, as written: header items, states and edges in file order.
//!
//! Nothing here is normalised. Aliases stay aliases ([`Label::Alias`]), implicit labels stay
//! absent (`label: None`, see [`HoaAutomaton::edge_label`]), and state marks stay on their
//! state. Chains of `&` or `|` (`0&!1&2`) are read into balanced trees of [`Label::And`] /
//! [`Label::Or`], so that a long chain stays shallow; both operators are associative, so the
//! shape does not change the meaning.

use crate::automaton::Letters;
use crate::span::Span;

/// One automaton of a HOA stream.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HoaAutomaton {
    /// The format version of `HOA:`: `"v1"` or `"v1.1"`.
    pub version: String,
    /// `name:`, unescaped.
    pub name: Option<String>,
    /// `States:`, the number of states, if given.
    pub states: Option<u32>,
    /// Every `Start:` line in order; each is a conjunction of states (`Start: 0&1` is `[0, 1]`).
    pub start: Vec<Vec<u32>>,
    /// The names of `AP:`, unescaped; atomic proposition `i` is `aps[i]`.
    pub aps: Vec<String>,
    /// `acc-name:` and its parameters: `acc-name: generalized-Buchi 2` is
    /// `("generalized-Buchi", ["2"])`.
    pub acc_name: Option<(String, Vec<String>)>,
    /// The number of acceptance sets `m` of `Acceptance: m COND`; the sets are `0..m`.
    pub acceptance_sets: u32,
    /// The condition `COND` of `Acceptance: m COND`.
    pub acceptance: AccCond,
    /// The tokens of every `properties:` line, in order; a negated property (HOA v1.1) keeps its
    /// `!` (`"!complete"`).
    pub properties: Vec<String>,
    /// The `Alias:` lines in order, names without the `@`. An alias only uses aliases defined
    /// before it.
    pub aliases: Vec<(String, Label)>,
    /// The other header items in order (`tool:`, `controllable-AP:`, `spot-state-player:`, ...):
    /// the name without its colon, and the values as written, separated by single spaces
    /// (strings keep their quotes and escapes).
    pub other_headers: Vec<(String, String)>,
    /// The `State:` sections of the body, in file order.
    pub body: Vec<StateDef>,
    /// From `HOA:` to `--END--`.
    pub span: Span,
}

/// A `State:` line and the edges listed after it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateDef {
    /// The state number.
    pub id: u32,
    /// The optional name (`State: 0 "wait"`), unescaped.
    pub name: Option<String>,
    /// The state label (`State: [0&1] 2`), which applies to every outgoing edge.
    pub label: Option<Label>,
    /// The state's acceptance marks (`State: 0 {0 1}`), which apply to every outgoing edge.
    pub marks: Option<Vec<u32>>,
    /// The outgoing edges, in file order.
    pub edges: Vec<EdgeDef>,
    /// From `State:` to the end of the last edge.
    pub span: Span,
}

/// One edge: `[label]? targets {marks}?`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EdgeDef {
    /// The explicit label; `None` for the edges of a labeled state and for implicit labels.
    pub label: Option<Label>,
    /// The destination: one state, or a conjunction of states (`0&1&2`, universal branching).
    pub targets: Vec<u32>,
    /// The edge's acceptance marks (`{0 1}`).
    pub marks: Option<Vec<u32>>,
    /// The whole edge.
    pub span: Span,
}

/// A Boolean formula over atomic propositions: a `label-expr`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Label {
    /// `t`
    True,
    /// `f`
    False,
    /// An atomic proposition, by its index in `AP:`.
    Ap(u32),
    /// `@name`, without the `@`.
    Alias(String),
    /// `!l`
    Not(Box<Label>),
    /// `l & r`
    And(Box<Label>, Box<Label>),
    /// `l | r`
    Or(Box<Label>, Box<Label>),
}

/// An acceptance condition: an `acceptance-cond`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AccCond {
    /// `t`: every run is accepting.
    True,
    /// `f`: no run is accepting.
    False,
    /// `Inf(set)`, or `Inf(!set)` when `negated`.
    Inf {
        /// The acceptance set.
        set: u32,
        /// Whether the complement of the set is meant (`Inf(!n)`).
        negated: bool,
    },
    /// `Fin(set)`, or `Fin(!set)` when `negated`.
    Fin {
        /// The acceptance set.
        set: u32,
        /// Whether the complement of the set is meant (`Fin(!n)`).
        negated: bool,
    },
    /// `l & r`
    And(Box<AccCond>, Box<AccCond>),
    /// `l | r`
    Or(Box<AccCond>, Box<AccCond>),
}

/// When less than this much stack is left at a level of [`Label::eval`], a new segment is
/// allocated.
const STACK_RED_ZONE: usize = 64 * 1024;
/// The size of each new stack segment.
const STACK_GROWTH: usize = 1024 * 1024;

impl Label {
    /// Whether the label holds on `letter`, whose bit `i` is the value of atomic proposition `i`
    /// (propositions from 64 on are false). An alias is looked up in `aliases` (the last
    /// definition of that name wins); one that is not defined there is false. An alias is
    /// evaluated against the aliases defined before it only, so a cyclic list cannot loop, and
    /// each alias is evaluated at most once per call.
    ///
    /// ```
    /// use tlc::hoa::Label;
    /// let aliases = vec![("a".to_string(), Label::Ap(0))];
    /// let l = Label::And(Box::new(Label::Alias("a".into())), Box::new(Label::Not(Box::new(Label::Ap(1)))));
    /// assert!(l.eval(0b01, &aliases));
    /// assert!(!l.eval(0b11, &aliases));
    /// ```
    pub fn eval(&self, letter: u64, aliases: &[(String, Label)]) -> bool {
        let mut memo = Vec::new();
        self.eval_in(letter, aliases, aliases.len(), &mut memo)
    }

    /// [`Label::eval`] with only the first `visible` aliases in scope; `memo[j]` caches alias `j`.
    fn eval_in(
        &self,
        letter: u64,
        aliases: &[(String, Label)],
        visible: usize,
        memo: &mut Vec<Option<bool>>,
    ) -> bool {
        stacker::maybe_grow(STACK_RED_ZONE, STACK_GROWTH, || match self {
            Label::True => true,
            Label::False => false,
            Label::Ap(i) => *i < 64 && (letter >> i) & 1 == 1,
            Label::Alias(name) => {
                let scope = aliases.get(..visible).unwrap_or(aliases);
                let Some(j) = scope.iter().rposition(|(n, _)| n == name) else {
                    return false;
                };
                if memo.len() < aliases.len() {
                    memo.resize(aliases.len(), None);
                }
                if let Some(Some(value)) = memo.get(j) {
                    return *value;
                }
                let value = scope[j].1.eval_in(letter, aliases, j, memo);
                if let Some(slot) = memo.get_mut(j) {
                    *slot = Some(value);
                }
                value
            }
            Label::Not(l) => !l.eval_in(letter, aliases, visible, memo),
            Label::And(l, r) => {
                l.eval_in(letter, aliases, visible, memo)
                    && r.eval_in(letter, aliases, visible, memo)
            }
            Label::Or(l, r) => {
                l.eval_in(letter, aliases, visible, memo)
                    || r.eval_in(letter, aliases, visible, memo)
            }
        })
    }

    /// The letters over `atoms` atomic propositions on which the label holds (propositions
    /// from `atoms` on read false, aliases as [`Label::eval`] resolves them).
    pub fn letters(&self, atoms: usize, aliases: &[(String, Label)]) -> Letters {
        let mut memo = Vec::new();
        self.letters_in(atoms, aliases, aliases.len(), &mut memo)
    }

    fn letters_in(
        &self,
        atoms: usize,
        aliases: &[(String, Label)],
        visible: usize,
        memo: &mut Vec<Option<Letters>>,
    ) -> Letters {
        stacker::maybe_grow(STACK_RED_ZONE, STACK_GROWTH, || match self {
            Label::True => Letters::all(atoms),
            Label::False => Letters::none(atoms),
            Label::Ap(i) if (*i as usize) < atoms => Letters::literal(atoms, *i as usize, true),
            Label::Ap(_) => Letters::none(atoms),
            Label::Alias(name) => {
                let scope = aliases.get(..visible).unwrap_or(aliases);
                let Some(j) = scope.iter().rposition(|(n, _)| n == name) else {
                    return Letters::none(atoms);
                };
                if memo.len() < aliases.len() {
                    memo.resize(aliases.len(), None);
                }
                if let Some(Some(value)) = memo.get(j) {
                    return value.clone();
                }
                let value = scope[j].1.letters_in(atoms, aliases, j, memo);
                if let Some(slot) = memo.get_mut(j) {
                    *slot = Some(value.clone());
                }
                value
            }
            Label::Not(l) => l.letters_in(atoms, aliases, visible, memo).not(),
            Label::And(l, r) => {
                let l = l.letters_in(atoms, aliases, visible, memo);
                l.and(&r.letters_in(atoms, aliases, visible, memo))
            }
            Label::Or(l, r) => {
                let l = l.letters_in(atoms, aliases, visible, memo);
                l.or(&r.letters_in(atoms, aliases, visible, memo))
            }
        })
    }

    /// The label that holds on `letter` only, over `ap_count` atomic propositions: the
    /// conjunction of `i` or `!i` for every proposition `i` (bit `i` of `letter`), or `t` when
    /// there are no propositions. This is the implicit label of the `letter`-th edge of a state
    /// (HOA: "the atomic proposition j is in the set if the j-th least significant bit of i is
    /// set"); propositions from 64 on are negated.
    ///
    /// ```
    /// use tlc::hoa::Label;
    /// let l = Label::letter(2, 2); // !0 & 1
    /// assert!(l.eval(0b10, &[]));
    /// assert!(!l.eval(0b11, &[]) && !l.eval(0b00, &[]) && !l.eval(0b01, &[]));
    /// ```
    pub fn letter(letter: u64, ap_count: u32) -> Label {
        let literal = |i: u32| {
            if i < 64 && (letter >> i) & 1 == 1 {
                Label::Ap(i)
            } else {
                Label::Not(Box::new(Label::Ap(i)))
            }
        };
        let mut literals = (0..ap_count).map(literal);
        match literals.next() {
            None => Label::True,
            Some(first) => {
                balanced(first, literals.collect(), |l, r| Label::And(Box::new(l), Box::new(r)))
            }
        }
    }
}

impl HoaAutomaton {
    /// The label under which edge `k` of `state` is taken: its explicit label, else the state's
    /// label, else the implicit label of the `k`-th edge ([`Label::letter`] over the `AP:`
    /// count).
    pub fn edge_label(&self, state: &StateDef, k: usize) -> Label {
        let explicit = state.edges.get(k).and_then(|e| e.label.as_ref());
        match explicit.or(state.label.as_ref()) {
            Some(label) => label.clone(),
            None => {
                let ap_count = u32::try_from(self.aps.len()).unwrap_or(u32::MAX);
                Label::letter(u64::try_from(k).unwrap_or(u64::MAX), ap_count)
            }
        }
    }
}

/// Joins `first` and `rest` (in order) into a balanced tree with `join`, pairing neighbours
/// layer by layer: `a b c` gives `(a b) c`, `a b c d` gives `(a b) (c d)`. The depth is
/// logarithmic in the number of items.
pub(crate) fn balanced<T>(first: T, rest: Vec<T>, join: impl Fn(T, T) -> T) -> T {
    let (mut head, mut tail) = (first, rest);
    loop {
        let mut items = tail.into_iter();
        let Some(second) = items.next() else {
            return head;
        };
        head = join(head, second);
        let mut next = Vec::with_capacity(items.len().div_ceil(2));
        while let Some(a) = items.next() {
            next.push(match items.next() {
                Some(b) => join(a, b),
                None => a,
            });
        }
        tail = next;
    }
}
