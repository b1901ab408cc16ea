//! The synchronous composition of several DFAs (products and hierarchies): each component
//! reads letters or the acceptance of earlier components, and only reachable tuples are built.

use super::*;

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
