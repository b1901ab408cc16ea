//! Nondeterministic automata with symbolic edges (what HOA and Lomap imports read), and their
//! determinisation by subset construction.

use super::*;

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
