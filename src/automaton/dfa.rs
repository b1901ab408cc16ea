//! Complete DFAs with symbolic edges, minimisation with canonical numbering, the synchronous
//! composition of several DFAs (products and hierarchies), and the determinisation of imports.
//!
//! Every edge carries a [`Letters`] diagram, so no operation here enumerates the 2^atoms
//! letters: the cost follows the states and edges. The translation's DFA comes as a
//! [`Symbolic`] one instead, its edges [`Label`]s of the translator's own manager (a cube as
//! two words, or a diagram), and is minimised on those; the minimal DFA's guards
//! are computed on them too, so a compiled automaton's letter sets are never copied out edge
//! by edge, and an edge whose letters are a cube costs no node at all.

use std::collections::VecDeque;

use rustc_hash::FxHashMap;

use super::bdd::{Label, Manager};
use super::letters::{Export, Input, Letters};
use super::Limits;
use crate::error::{Error, ErrorKind, Result};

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

/// Where a component of a [`compose`] reads one of its atoms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wire {
    /// Bit `i` of the composite's letter.
    Letter(usize),
    /// Whether component `j` (an earlier one) is accepting after its move on this letter.
    Accepting(usize),
}

/// One DFA of a composition and where each of its atoms comes from.
#[derive(Clone, Debug)]
pub struct Component<'a> {
    /// The DFA.
    pub dfa: &'a Dfa,
    /// One wire per atom of the DFA.
    pub inputs: Vec<Wire>,
}

/// The successors of a tuple of component states in a composition: the letters over `atoms`
/// atoms that lead to each tuple of next states (non-empty, disjoint, covering every letter).
pub struct Successors<'a> {
    components: &'a [Component<'a>],
    atoms: usize,
    /// (component, state, acceptance flags of the wires it reads) → its edges over the
    /// composite's atoms.
    renamed: FxHashMap<(usize, u32, u64), Vec<(u32, Letters)>>,
}

impl<'a> Successors<'a> {
    /// The successor function of `components` over letters of `atoms` atoms.
    pub fn new(components: &'a [Component<'a>], atoms: usize) -> Successors<'a> {
        for (i, c) in components.iter().enumerate() {
            assert_eq!(c.inputs.len(), c.dfa.atoms(), "one wire per atom");
            assert!(c.inputs.iter().all(|w| match *w {
                Wire::Letter(b) => b < atoms,
                Wire::Accepting(j) => j < i,
            }));
        }
        Successors { components, atoms, renamed: FxHashMap::default() }
    }

    /// The classes of letters leaving `states`, each with the next states.
    pub fn of(&mut self, states: &[u32]) -> Vec<(Letters, Vec<u32>)> {
        let mut classes: Vec<(Letters, Vec<u32>)> = vec![(Letters::all(self.atoms), Vec::new())];
        for (i, c) in self.components.iter().enumerate() {
            let mut next: Vec<(Letters, Vec<u32>)> = Vec::new();
            let mut index: FxHashMap<Vec<u32>, usize> = FxHashMap::default();
            for (letters, tuple) in &classes {
                let flags = c.inputs.iter().enumerate().fold(0u64, |m, (bit, w)| match *w {
                    Wire::Accepting(j) if self.components[j].dfa.is_accepting(tuple[j]) => {
                        m | 1 << bit
                    }
                    _ => m,
                });
                let atoms = self.atoms;
                let edges = self.renamed.entry((i, states[i], flags)).or_insert_with(|| {
                    c.dfa
                        .edges(states[i])
                        .iter()
                        .map(|(t, l)| {
                            let l = l.substitute(atoms, |bit| match c.inputs[bit] {
                                Wire::Letter(b) => Input::Atom(b),
                                Wire::Accepting(_) => Input::Const(flags >> bit & 1 == 1),
                            });
                            (*t, l)
                        })
                        .filter(|(_, l)| !l.is_empty())
                        .collect()
                });
                for (t, l) in edges.iter() {
                    let both = letters.and(l);
                    if both.is_empty() {
                        continue;
                    }
                    let mut key = tuple.clone();
                    key.push(*t);
                    match index.get(&key) {
                        Some(&k) => next[k].0 = next[k].0.or(&both),
                        None => {
                            index.insert(key.clone(), next.len());
                            next.push((both, key));
                        }
                    }
                }
            }
            classes = next;
        }
        classes
    }
}

/// The synchronous composition of `components` over letters of `atoms` atoms: on each letter,
/// every component moves in order (so a component can read the acceptance of earlier ones
/// after their move); a composite state accepts when `accept` says so of the components'
/// acceptance flags. Only reachable composite states are built, within `limits`. The result is
/// not minimised.
pub fn compose(
    components: &[Component<'_>],
    atoms: usize,
    accept: impl Fn(&[bool]) -> bool,
    limits: &Limits,
) -> Result<Dfa> {
    crate::automaton::set_phase(crate::automaton::Phase::Minimising);
    let mut successors = Successors::new(components, atoms);
    let mut ids: FxHashMap<Vec<u32>, u32> = FxHashMap::default();
    let mut states: Vec<Vec<u32>> = vec![vec![0; components.len()]];
    ids.insert(states[0].clone(), 0);
    let mut out = Vec::new();
    let mut accepting = Vec::new();
    let mut i = 0;
    while i < states.len() {
        limits.check(states.len(), states.len() - i)?;
        let current = states[i].clone();
        let flags: Vec<bool> =
            components.iter().zip(&current).map(|(c, &s)| c.dfa.is_accepting(s)).collect();
        accepting.push(accept(&flags));
        let mut edges = Vec::new();
        for (letters, next) in successors.of(&current) {
            let id = match ids.get(&next) {
                Some(&id) => id,
                None => {
                    let fresh = states.len() as u32;
                    limits.check_states(states.len() + 1)?;
                    ids.insert(next.clone(), fresh);
                    states.push(next);
                    fresh
                }
            };
            edges.push((id, letters));
        }
        out.push(edges);
        i += 1;
    }
    Ok(Dfa::new(atoms, out, accepting))
}

/// The error for a construction that passes `limit` states.
pub fn too_many_states(limit: usize) -> Error {
    Error::new(ErrorKind::TooLarge, format!("the automaton has more than {limit} states"))
        .with_help("raise the bound with --max-states N, or split the task into smaller tasks")
}

/// A nondeterministic automaton with symbolic edges: what imports (HOA, Lomap) read before
/// determinisation. Missing transitions reject.
#[derive(Clone, Debug, Default)]
pub struct Nfa {
    /// The number of atoms.
    pub atoms: usize,
    /// Accepting flags, one per state.
    pub accepting: Vec<bool>,
    /// Initial states.
    pub initial: Vec<u32>,
    /// Transitions: (source, letters, target).
    pub edges: Vec<(u32, Letters, u32)>,
}

impl Nfa {
    /// The equivalent complete DFA by subset construction (the empty set is the rejecting
    /// sink), not minimised, within `limits`. The letters leaving a subset are split into the
    /// classes that lead to the same subset, so nothing is enumerated.
    pub fn determinize(&self, max_states: usize) -> Result<Dfa> {
        let limits = &Limits::new(max_states);
        let mut out_of: Vec<Vec<usize>> = vec![Vec::new(); self.accepting.len()];
        for (i, (from, _, _)) in self.edges.iter().enumerate() {
            out_of[*from as usize].push(i);
        }
        let start: Vec<u32> = {
            let mut s = self.initial.clone();
            s.sort_unstable();
            s.dedup();
            s
        };
        let mut ids: FxHashMap<Vec<u32>, u32> = FxHashMap::default();
        let mut sets = vec![start.clone()];
        ids.insert(start, 0);
        let mut out = Vec::new();
        let mut i = 0;
        while i < sets.len() {
            limits.check(sets.len(), sets.len() - i)?;
            let set = sets[i].clone();
            let mut classes: Vec<(Letters, Vec<u32>)> =
                vec![(Letters::all(self.atoms), Vec::new())];
            for &q in &set {
                for &e in &out_of[q as usize] {
                    let (_, g, t) = &self.edges[e];
                    let mut next: Vec<(Letters, Vec<u32>)> = Vec::with_capacity(classes.len() * 2);
                    for (l, targets) in classes {
                        let inside = l.and(g);
                        if inside.is_empty() {
                            next.push((l, targets));
                            continue;
                        }
                        let outside = l.minus(g);
                        let mut with = targets.clone();
                        if let Err(k) = with.binary_search(t) {
                            with.insert(k, *t);
                        }
                        next.push((inside, with));
                        if !outside.is_empty() {
                            next.push((outside, targets));
                        }
                    }
                    classes = merge_classes(next);
                }
            }
            let mut edges = Vec::with_capacity(classes.len());
            for (l, target) in classes {
                let id = match ids.get(&target) {
                    Some(&id) => id,
                    None => {
                        limits.check_states(sets.len() + 1)?;
                        let id = sets.len() as u32;
                        ids.insert(target.clone(), id);
                        sets.push(target);
                        id
                    }
                };
                edges.push((id, l));
            }
            out.push(edges);
            i += 1;
        }
        let accepting =
            sets.iter().map(|s| s.iter().any(|&q| self.accepting[q as usize])).collect();
        Ok(Dfa::new(self.atoms, out, accepting))
    }
}

/// A complete DFA whose edges' letters are labels of one manager (the translator's, or one
/// made for minimisation): each state's edges (target, letters) are ordered by target, with
/// non-empty, pairwise disjoint letters that cover every letter.
pub(crate) struct Symbolic {
    pub(crate) atoms: usize,
    pub(crate) bdd: Manager,
    pub(crate) out: Vec<Vec<(u32, Label)>>,
    pub(crate) accepting: Vec<bool>,
}

impl Symbolic {
    /// The same automaton with [`Letters`] edges.
    pub(crate) fn into_dfa(mut self) -> Dfa {
        let mut export = Export::default();
        let bdd = &mut self.bdd;
        let out = self
            .out
            .iter()
            .map(|edges| {
                edges
                    .iter()
                    .map(|&(t, l)| {
                        let f = bdd.diagram(l);
                        (t, export.letters(self.atoms, bdd, f))
                    })
                    .collect()
            })
            .collect();
        Dfa { atoms: self.atoms, out, accepting: self.accepting }
    }

    /// The minimal DFA, as [`Dfa::minimize`] describes it, its edges' letters diagrams of this
    /// manager.
    pub(crate) fn minimize(mut self) -> Symbolic {
        if self.accepting[0] {
            // a non-accepting copy of the initial state becomes the initial state
            self.out.push(self.out[0].clone());
            self.accepting.push(false);
            let start = self.out.len() as u32 - 1;
            return self.minimize_from(start);
        }
        self.minimize_from(0)
    }

    fn len(&self) -> usize {
        self.accepting.len()
    }

    /// The number of edges.
    pub(crate) fn edge_count(&self) -> usize {
        self.out.iter().map(Vec::len).sum()
    }

    fn minimize_from(mut self, start: u32) -> Symbolic {
        const NONE: u32 = u32::MAX;
        let reachable = reachable_from(&self.out, start);
        let block_of = self.equivalence(&reachable);
        let bdd = &mut self.bdd;
        // a member of each block, and each block's number once numbered; blocks are numbered
        // breadth-first from the initial state's
        let mut member = vec![NONE; self.accepting.len()];
        let mut blocks = 0;
        for &s in &reachable {
            let b = block_of[s as usize] as usize;
            if member[b] == NONE {
                member[b] = s;
                blocks += 1;
            }
        }
        // when every block is one state, no two edges of a state go into one block
        let singletons = blocks == reachable.len();
        let mut number = vec![NONE; self.accepting.len()];
        let mut representative = Vec::with_capacity(reachable.len());
        representative.push(start);
        number[block_of[start as usize] as usize] = 0;
        let mut out = Vec::with_capacity(reachable.len());
        // where each block's edge is in `by_block`: (state, index), valid for that state only
        let mut slot = vec![(NONE, 0usize); self.accepting.len()];
        let mut by_block: Vec<(u32, Label)> = Vec::new();
        let mut keyed: Vec<(u64, u32)> = Vec::new();
        let mut order: Vec<u64> = Vec::new();
        let mut i = 0;
        while i < representative.len() {
            crate::automaton::poll();
            let s = representative[i];
            // the edges into each block joined: (block, label)
            by_block.clear();
            let edges = self.out[s as usize].iter();
            if singletons {
                by_block.extend(edges.map(|&(t, l)| (block_of[t as usize], l)));
            } else {
                for &(t, l) in edges {
                    let b = block_of[t as usize];
                    match slot[b as usize] {
                        (from, j) if from == s => by_block[j].1 = bdd.or_label(by_block[j].1, l),
                        _ => {
                            slot[b as usize] = (s, by_block.len());
                            by_block.push((b, l));
                        }
                    }
                }
            }
            // the blocks met here first are numbered in the order of their smallest letters
            keyed.clear();
            for &(b, l) in &by_block {
                if number[b as usize] == NONE {
                    keyed.push((bdd.min_letter_of(l).expect("edges are not empty"), b));
                }
            }
            keyed.sort_unstable_by_key(|&(m, _)| m);
            for &(_, b) in &keyed {
                number[b as usize] = representative.len() as u32;
                representative.push(member[b as usize]);
            }
            // (sorted as words, target above index: cheaper than moving the edges about)
            order.clear();
            order.extend(
                by_block
                    .iter()
                    .enumerate()
                    .map(|(k, &(b, _))| u64::from(number[b as usize]) << 32 | k as u64),
            );
            order.sort_unstable();
            // (into the state's own list, which is no longer read: no new memory to touch)
            let mut edges = std::mem::take(&mut self.out[s as usize]);
            edges.clear();
            edges.extend(order.iter().map(|&k| ((k >> 32) as u32, by_block[k as u32 as usize].1)));
            out.push(edges);
            i += 1;
        }
        let accepting = representative.iter().map(|&s| self.accepting[s as usize]).collect();
        Symbolic { atoms: self.atoms, bdd: self.bdd, out, accepting }
    }

    /// The block of each state (`u32::MAX` for the unreachable) under language equivalence,
    /// among the `reachable` states.
    fn equivalence(&mut self, reachable: &[u32]) -> Vec<u32> {
        let n = self.len();
        let bdd = &mut self.bdd;
        let mut block_of = vec![u32::MAX; n];
        let mut blocks: Vec<Vec<u32>> = Vec::new();
        let mut position = vec![0usize; n];
        for accepting in [false, true] {
            let members: Vec<u32> = reachable
                .iter()
                .copied()
                .filter(|&s| self.accepting[s as usize] == accepting)
                .collect();
            if members.is_empty() {
                continue;
            }
            let b = blocks.len() as u32;
            for (k, &s) in members.iter().enumerate() {
                block_of[s as usize] = b;
                position[s as usize] = k;
            }
            blocks.push(members);
        }
        // each state's incoming edges as (source, index among its edges), as one flat list
        // (`start`, `incoming`); made after the first round, which finds its predecessors by
        // one pass over the edges instead, and often leaves every block one state
        let (mut start, mut incoming): (Vec<u32>, Vec<(u32, u32)>) = (Vec::new(), Vec::new());
        // The automaton is complete, so the letters from any state into all states are every
        // letter, and splitting by one of the two first blocks splits by the other too: only
        // the smaller goes into the work list (and later, all pieces of a split block but
        // the largest, when the block itself is not waiting).
        let mut in_work = vec![false; blocks.len()];
        let mut work: VecDeque<u32> = VecDeque::new();
        if blocks.len() == 2 {
            let smaller = u32::from(blocks[1].len() < blocks[0].len());
            in_work[smaller as usize] = true;
            work.push_back(smaller);
        }
        // the letters from each predecessor into the splitter: (round, letters), valid in that
        // round only; and the predecessors met in the round
        let mut into = vec![(u32::MAX, Label::FALSE); n];
        let mut predecessors: Vec<u32> = Vec::new();
        let mut triples: Vec<(u32, Label, u32)> = Vec::new();
        // a touched block's groups of equal letters: (first state, range in `triples`)
        let mut groups: Vec<(u32, usize, usize)> = Vec::new();
        let mut round = 0u32;
        while let Some(splitter) = work.pop_front() {
            crate::automaton::poll();
            if blocks.len() == reachable.len() {
                break; // every block is one state: nothing is left to split
            }
            in_work[splitter as usize] = false;
            predecessors.clear();
            let mut meet = |s: u32, l: Label| {
                let entry = &mut into[s as usize];
                if entry.0 == round {
                    entry.1 = bdd.or_label(entry.1, l);
                } else {
                    *entry = (round, l);
                    predecessors.push(s);
                }
            };
            if round == 0 {
                for &s in reachable {
                    for &(t, l) in &self.out[s as usize] {
                        if block_of[t as usize] == splitter {
                            meet(s, l);
                        }
                    }
                }
            } else {
                if start.is_empty() {
                    (start, incoming) = incoming_edges(&self.out, reachable);
                }
                for &t in &blocks[splitter as usize] {
                    let (from, to) = (start[t as usize] as usize, start[t as usize + 1] as usize);
                    for &(s, k) in &incoming[from..to] {
                        meet(s, self.out[s as usize][k as usize].1);
                    }
                }
            }
            round += 1;
            // the predecessors by block, then by their letters, then in order
            triples.clear();
            // (letters compared as canonical labels, equal exactly when the sets are)
            triples.extend(
                predecessors
                    .iter()
                    .map(|&s| (block_of[s as usize], bdd.canonical(into[s as usize].1), s)),
            );
            triples.sort_unstable();
            let mut first = 0;
            while first < triples.len() {
                let b = triples[first].0;
                let end = first + triples[first..].iter().take_while(|&&(c, ..)| c == b).count();
                let size = blocks[b as usize].len();
                groups.clear();
                let mut g = first;
                while g < end {
                    let l = triples[g].1;
                    let g_end = g + triples[g..end].iter().take_while(|&&(_, m, _)| m == l).count();
                    groups.push((triples[g].2, g, g_end));
                    g = g_end;
                }
                first = end;
                if groups.len() == 1 && groups[0].2 - groups[0].1 == size {
                    continue; // every state of the block has the same letters into the splitter
                }
                groups.sort_unstable();
                // the states that stay in b: the rest, or else the first group
                let stays_rest = groups.iter().map(|&(_, a, e)| e - a).sum::<usize>() < size;
                let moving = if stays_rest { &groups[..] } else { &groups[1..] };
                let mut pieces = vec![b];
                for &(_, from, to) in moving {
                    let nb = blocks.len() as u32;
                    let g: Vec<u32> = triples[from..to].iter().map(|&(.., s)| s).collect();
                    for &s in &g {
                        let members = &mut blocks[b as usize];
                        let k = position[s as usize];
                        members.swap_remove(k);
                        if k < members.len() {
                            position[members[k] as usize] = k;
                        }
                    }
                    for (k, &s) in g.iter().enumerate() {
                        block_of[s as usize] = nb;
                        position[s as usize] = k;
                    }
                    blocks.push(g);
                    in_work.push(false);
                    pieces.push(nb);
                }
                if in_work[b as usize] {
                    for &p in &pieces[1..] {
                        in_work[p as usize] = true;
                        work.push_back(p);
                    }
                } else {
                    let largest = *pieces
                        .iter()
                        .max_by_key(|&&p| (blocks[p as usize].len(), std::cmp::Reverse(p)))
                        .expect("pieces");
                    for &p in &pieces {
                        if p != largest {
                            in_work[p as usize] = true;
                            work.push_back(p);
                        }
                    }
                }
            }
        }
        block_of
    }
}

/// The edges into each state of `out`'s, from the `reachable` states, as (source, index among
/// its edges): those into state t are `incoming[start[t]..start[t + 1]]`.
fn incoming_edges<L>(out: &[Vec<(u32, L)>], reachable: &[u32]) -> (Vec<u32>, Vec<(u32, u32)>) {
    let n = out.len();
    let mut start = vec![0u32; n + 1];
    for &s in reachable {
        for (t, _) in &out[s as usize] {
            start[*t as usize + 1] += 1;
        }
    }
    for k in 1..=n {
        start[k] += start[k - 1];
    }
    let mut fill = start.clone();
    let mut incoming = vec![(0u32, 0u32); start[n] as usize];
    for &s in reachable {
        for (k, &(t, _)) in out[s as usize].iter().enumerate() {
            incoming[fill[t as usize] as usize] = (s, k as u32);
            fill[t as usize] += 1;
        }
    }
    (start, incoming)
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
