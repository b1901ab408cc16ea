//! [`Symbolic`] DFAs (edges as labels of one BDD manager) and their minimisation: language
//! equivalence by partition refinement, then canonical breadth-first numbering.

use super::*;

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
