//! Complete DFAs with symbolic edges, minimisation with canonical numbering, the synchronous
//! composition of several DFAs (products and hierarchies), and the determinisation of imports.
//!
//! Every edge carries a [`Letters`] diagram, so no operation here enumerates the 2^atoms
//! letters: the cost follows the states and edges. The translation's DFA comes as a
//! [`Symbolic`] one instead, its edges [`Label`]s of the translator's own manager (a cube as
//! two words, or a diagram), and is minimised on those; the minimal DFA's guards
//! are computed on them too, so a compiled automaton's letter sets are never copied out edge
//! by edge, and an edge whose letters are a cube costs no node at all.
//!
//! This module holds the [`Dfa`] type and its operations; [`compose`] the synchronous
//! composition, [`nfa`] determinisation, [`minimize`] the symbolic DFAs and minimisation.

use std::collections::VecDeque;

use rustc_hash::FxHashMap;

use super::bdd::{Label, Manager};
use super::letters::{Export, Input, Letters};
use super::Limits;
use crate::error::{Error, ErrorKind, Result};

mod compose;
mod minimize;
mod nfa;

pub use compose::{compose, Component, Successors, Wire};
pub(crate) use minimize::Symbolic;
pub use nfa::Nfa;

/// A complete deterministic automaton over valuations of its atoms (bit i of a letter is atom
/// i). State 0 is initial. It accepts a word when the state after its last letter is accepting.
///
/// Each state has one edge per target: the edges' letter sets are non-empty, pairwise disjoint,
/// and cover every letter; they are ordered by target.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dfa {
    atoms: usize,
    out: Vec<Vec<(u32, Letters)>>,
    accepting: Vec<bool>,
}

impl Dfa {
    /// A DFA from each state's edges (target, letters) and the accepting flags. Edges to the
    /// same target are merged, empty ones dropped, and each state's edges sorted by target.
    ///
    /// # Panics
    /// If a target is missing, or (in debug builds) a state's edges overlap or miss a letter.
    pub fn new(atoms: usize, out: Vec<Vec<(u32, Letters)>>, accepting: Vec<bool>) -> Dfa {
        assert_eq!(out.len(), accepting.len(), "edges for every state");
        assert!(!accepting.is_empty(), "a DFA has an initial state");
        let n = accepting.len() as u32;
        let out: Vec<Vec<(u32, Letters)>> = out
            .into_iter()
            .map(|edges| {
                assert!(edges.iter().all(|&(t, _)| t < n), "targets exist");
                let mut merged = merge_classes(
                    edges.into_iter().filter(|(_, l)| !l.is_empty()).map(|(t, l)| (l, t)).collect(),
                );
                merged.sort_unstable_by_key(|&(_, t)| t);
                merged.into_iter().map(|(l, t)| (t, l)).collect()
            })
            .collect();
        let dfa = Dfa { atoms, out, accepting };
        debug_assert!(dfa.check().is_ok(), "{:?}", dfa.check());
        dfa
    }

    /// A DFA from an explicit transition table over few atoms (`delta[state * 2^atoms +
    /// letter]`), for tests and small hand-made automata.
    ///
    /// # Panics
    /// If `atoms` is above 16, or the table does not have one entry per state and letter.
    pub fn from_table(atoms: usize, delta: &[u32], accepting: Vec<bool>) -> Dfa {
        assert!(atoms <= 16, "an explicit table of 2^atoms letters");
        let letters = 1usize << atoms;
        assert_eq!(delta.len(), accepting.len() * letters, "one transition per state and letter");
        let full = super::full_mask(atoms);
        let out = (0..accepting.len())
            .map(|s| {
                (0..letters)
                    .map(|l| (delta[s * letters + l], Letters::cube(atoms, full, l as u64)))
                    .collect()
            })
            .collect();
        Dfa::new(atoms, out, accepting)
    }

    /// Whether each state's edges are disjoint and complete.
    fn check(&self) -> std::result::Result<(), String> {
        for (s, edges) in self.out.iter().enumerate() {
            let mut seen = Letters::none(self.atoms);
            for (_, l) in edges {
                if seen.intersects(l) {
                    return Err(format!("state {s}: overlapping edges"));
                }
                seen = seen.or(l);
            }
            if !seen.is_all() {
                return Err(format!("state {s}: incomplete"));
            }
        }
        Ok(())
    }

    /// The number of atoms.
    pub fn atoms(&self) -> usize {
        self.atoms
    }

    /// The number of states.
    pub fn len(&self) -> usize {
        self.accepting.len()
    }

    /// Always false: a DFA has its initial state.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The edges leaving `state`: (target, letters), by target.
    pub fn edges(&self, state: u32) -> &[(u32, Letters)] {
        &self.out[state as usize]
    }

    /// The number of edges.
    pub fn edge_count(&self) -> usize {
        self.out.iter().map(Vec::len).sum()
    }

    /// The successor of `state` on `letter`.
    pub fn step(&self, state: u32, letter: u64) -> u32 {
        self.out[state as usize]
            .iter()
            .find(|(_, l)| l.contains(letter))
            .map(|&(t, _)| t)
            .expect("complete")
    }

    /// Whether `state` is accepting.
    pub fn is_accepting(&self, state: u32) -> bool {
        self.accepting[state as usize]
    }

    /// The state after reading `word` from the initial state.
    pub fn run(&self, word: impl IntoIterator<Item = u64>) -> u32 {
        word.into_iter().fold(0, |s, l| self.step(s, l))
    }

    /// The same automaton over `atoms` atoms, where atom i of `self` reads atom `map[i]`.
    pub fn rename(&self, atoms: usize, map: &[usize]) -> Dfa {
        let out = self
            .out
            .iter()
            .map(|edges| {
                edges
                    .iter()
                    .map(|(t, l)| (*t, l.substitute(atoms, |i| Input::Atom(map[i]))))
                    .collect()
            })
            .collect();
        Dfa { atoms, out, accepting: self.accepting.clone() }
    }

    /// The minimal DFA of the same language over non-empty words (trajectories are never
    /// empty): reachable states only, no two equivalent, numbered breadth-first from the
    /// initial state, successors taken in the order of the smallest letter that leads to them.
    /// The initial state accepts nothing by itself: if the input's does (it accepts the empty
    /// word), a non-accepting copy of it becomes the initial state, so that two DFAs with the
    /// same non-empty words give the same result.
    ///
    /// Equivalent states are found by Hopcroft's partition refinement lifted to symbolic
    /// edges: a splitter B separates the states of a block by the set of letters that lead
    /// from each into B, and of the pieces of a split block only all but the largest become
    /// splitters (the last one's sets follow from the others'), so each state is in a splitter
    /// O(log n) times: O(m log n) operations on letter sets for m edges.
    pub fn minimize(&self) -> Dfa {
        self.minimize_symbolic().into_dfa()
    }

    /// [`minimize`](Self::minimize), with the result's edge letters as labels of one manager.
    pub(crate) fn minimize_symbolic(&self) -> Symbolic {
        self.to_symbolic().minimize()
    }

    /// The same automaton with its edge letters as labels of a manager of its own.
    pub(crate) fn to_symbolic(&self) -> Symbolic {
        let mut bdd = Manager::new();
        let out = self
            .out
            .iter()
            .map(|edges| {
                edges
                    .iter()
                    .map(|(t, l)| {
                        let f = l.to_manager(&mut bdd);
                        (*t, Label::diagram_of(f))
                    })
                    .collect()
            })
            .collect();
        Symbolic { atoms: self.atoms, bdd, out, accepting: self.accepting.clone() }
    }

    /// Whether some two reachable states accept the same language (a minimal DFA has none).
    pub fn has_equivalent_states(&self) -> bool {
        self.minimize().len() < reachable_from(&self.out, 0).len()
    }
}

/// The error for a construction that passes `limit` states.
pub fn too_many_states(limit: usize) -> Error {
    Error::new(ErrorKind::TooLarge, format!("the automaton has more than {limit} states"))
        .with_help("raise the bound with --max-states N, or split the task into smaller tasks")
}
/// The states reachable from `start` along `out`'s edges (target, label), breadth-first.
fn reachable_from<L>(out: &[Vec<(u32, L)>], start: u32) -> Vec<u32> {
    let mut seen = vec![false; out.len()];
    seen[start as usize] = true;
    let mut order = Vec::with_capacity(out.len());
    order.push(start);
    let mut i = 0;
    while i < order.len() {
        for (t, _) in &out[order[i] as usize] {
            if !seen[*t as usize] {
                seen[*t as usize] = true;
                order.push(*t);
            }
        }
        i += 1;
    }
    order
}

/// Classes with the same key merged (their letters joined), in order of first appearance.
fn merge_classes<K: Eq + std::hash::Hash + Clone>(classes: Vec<(Letters, K)>) -> Vec<(Letters, K)> {
    let mut index: FxHashMap<K, usize> = FxHashMap::default();
    let mut out: Vec<(Letters, K)> = Vec::with_capacity(classes.len());
    for (l, k) in classes {
        match index.get(&k) {
            Some(&i) => out[i].0 = out[i].0.or(&l),
            None => {
                index.insert(k.clone(), out.len());
                out.push((l, k));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(atoms: usize, delta: &[u32], accepting: Vec<bool>) -> Dfa {
        let letters = 1usize << atoms;
        let out = (0..accepting.len())
            .map(|s| {
                (0..letters)
                    .map(|l| {
                        (delta[s * letters + l], Letters::cube(atoms, (1 << atoms) - 1, l as u64))
                    })
                    .collect()
            })
            .collect();
        Dfa::new(atoms, out, accepting)
    }

    #[test]
    fn minimize_merges_equivalent_states_and_numbers_breadth_first() {
        // one atom; states 1 and 2 both accept everything from there on
        let dfa = table(1, &[0, 1, 2, 2, 1, 1], vec![false, true, true]);
        let min = dfa.minimize();
        assert_eq!(min, table(1, &[0, 1, 1, 1], vec![false, true]));
        assert!(dfa.has_equivalent_states());
        assert!(!min.has_equivalent_states());
    }

    #[test]
    fn a_long_chain_minimises_to_two_states() {
        // states 0..n-1 all move on to the next; the last accepts and loops: the language
        // is "at least n letters", so nothing merges, then with every state accepting it does
        let n = 2000;
        let all = Letters::all(1);
        let out: Vec<Vec<(u32, Letters)>> =
            (0..n).map(|s| vec![((s + 1).min(n - 1), all.clone())]).collect();
        let mut accepting = vec![false; n as usize];
        accepting[n as usize - 1] = true;
        assert_eq!(Dfa::new(1, out.clone(), accepting).minimize().len(), n as usize);
        let mut accepting = vec![true; n as usize];
        accepting[0] = false;
        assert_eq!(Dfa::new(1, out, accepting).minimize().len(), 2);
    }
}
