//! The dense guards of the rewards: D^q of a flat root's states and D^{q_C} of a
//! hierarchy's automaton-state tuples as ρ reads them, computed once per tuple and shared by
//! an MDP's clones; and what the rewards and failure need of each automaton (distance to
//! acceptance, whether acceptance is still reachable).

use std::sync::{Arc, Mutex, MutexGuard, OnceLock, PoisonError};

use rustc_hash::FxHashMap;

use super::{Literal, Mdp};
use crate::automaton::{Component, Guard, Letters, Successors, TaskAutomaton, Wire};
use crate::logic::{Atom, PredId};
use crate::runtime::env::Env;

/// A guard over predicates as ρ reads it: its cubes, each a run of literals, a literal
/// being its index in a [signed row](Values::rho) (2p for predicate p, 2p + 1 for its
/// negation).
#[derive(Clone, Debug)]
pub(super) struct DenseGuard {
    /// Where each cube's literals end in `literals`.
    ends: Vec<u32>,
    literals: Vec<u32>,
    /// Whether every cube is one literal (a disjunction of literals, as guards that leave a
    /// state on any of several regions are).
    singles: bool,
}

/// No literal (a `true` cube's).
const NO_LITERAL: u32 = u32::MAX;

impl DenseGuard {
    /// `guard` over atoms, atom i being predicate `pred(i)`.
    pub(super) fn new(guard: &Guard, pred: impl Fn(usize) -> PredId) -> DenseGuard {
        let mut literals = Vec::new();
        let ends = guard
            .cubes()
            .iter()
            .map(|cube| {
                literals.extend(
                    cube.literals().map(|(bit, positive)| pred(bit).0 * 2 + u32::from(!positive)),
                );
                literals.len() as u32
            })
            .collect::<Vec<u32>>();
        let singles = ends.iter().zip(1..).all(|(&end, i)| end == i);
        DenseGuard { ends, literals, singles }
    }

    /// The robustness of the guard, the max over its cubes of the min over their literals
    /// (`true` is ρ_max, `false` is −ρ_max), and the literal that attains it, the first of
    /// equals; `None` when no literal does. `signed` is a signed row of ρ.
    #[inline(always)]
    pub(super) fn rho(&self, signed: &[f64], rho_max: f64) -> (f64, Option<Literal>) {
        // selects, not branches: which literal is least changes from step to step
        let min_of = |literals: &[u32]| {
            let (mut min, mut at) = (rho_max, NO_LITERAL);
            for &l in literals {
                let r = signed[l as usize];
                let less = r < min;
                min = if less { r } else { min };
                at = if less { l } else { at };
            }
            (min, at)
        };
        let best = if self.singles {
            max_of(self.literals.iter().map(|l| min_of(std::slice::from_ref(l))))
        } else {
            let mut start = 0;
            max_of(self.ends.iter().map(|&end| {
                let cube = &self.literals[start..end as usize];
                start = end as usize;
                min_of(cube)
            }))
        };
        match best {
            None => (-rho_max, None),
            Some((value, NO_LITERAL)) => (value, None),
            Some((value, at)) => (value, Some((PredId(at / 2), at % 2 == 0))),
        }
    }
}

/// The greatest of the cubes' (min, literal), the first of equals, by selects.
#[inline(always)]
fn max_of(mut cubes: impl Iterator<Item = (f64, u32)>) -> Option<(f64, u32)> {
    let mut best = cubes.next()?;
    for (min, at) in cubes {
        let more = min > best.0;
        best.0 = if more { min } else { best.0 };
        best.1 = if more { at } else { best.1 };
    }
    Some(best)
}

/// The dense guards D^{q_C} by automaton-state tuple, each computed the first time a tuple is
/// met. They depend only on the artifact and the root, so the clones of an MDP share them.
#[derive(Debug)]
pub(super) struct DenseGuards {
    /// By the tuple's mixed-radix index, when there are at most [`MAX_DENSE_TABLE`] tuples
    /// (else empty).
    pub(super) table: Vec<OnceLock<DenseGuard>>,
    /// By the same index, when there are more.
    pub(super) map: Mutex<FxHashMap<u64, Arc<DenseGuard>>>,
}

/// The guard of `m`; the maps behind it are never left half-written, so a panic elsewhere
/// does not spoil them.
pub(super) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl<E: Env> Mdp<E> {
    /// D^{q_C}: the letters of the predicates beneath C on which the sub-hierarchy below C
    /// (C and every task under it, stepped bottom-up as in a real step) leaves `states`
    /// without any task of C entering its trap.
    pub(super) fn dense_guard(&self, states: &[u32]) -> DenseGuard {
        let last = self.order.len() - 1;
        let root = &self.tasks[self.order[last]];
        let q = states[last];
        let mut below = vec![false; self.tasks.len()];
        let mut children: Vec<usize> = Vec::new();
        for e in root.automaton.edges() {
            if e.from != q || e.to == q || root.automaton.trap() == Some(e.to) {
                continue;
            }
            for cube in e.guard.cubes() {
                for (bit, _) in cube.literals() {
                    if let Atom::Task(c) = root.atoms[bit] {
                        children.push(c.index());
                        below[c.index()] = true;
                    }
                }
            }
        }
        for &t in self.order[..last].iter().rev() {
            if below[t] {
                for a in &self.tasks[t].atoms {
                    if let Atom::Task(c) = a {
                        below[c.index()] = true;
                    }
                }
            }
        }
        let members: Vec<usize> = (0..last).filter(|&i| below[self.order[i]]).collect();
        let mut preds: Vec<PredId> = members
            .iter()
            .flat_map(|&i| self.tasks[self.order[i]].atoms.iter())
            .filter_map(|a| match a {
                Atom::Pred(p) => Some(*p),
                Atom::Task(_) => None,
            })
            .collect();
        preds.sort_unstable();
        preds.dedup();
        // the sub-hierarchy's components, each reading predicates or earlier members
        let slot = |t: usize| members.iter().position(|&i| self.order[i] == t);
        let components: Vec<Component> = members
            .iter()
            .map(|&i| {
                let task = &self.tasks[self.order[i]];
                Component {
                    dfa: task.automaton.dfa(),
                    inputs: task
                        .atoms
                        .iter()
                        .map(|a| match a {
                            Atom::Pred(p) => {
                                Wire::Letter(preds.binary_search(p).expect("collected"))
                            }
                            Atom::Task(c) => Wire::Accepting(slot(c.index()).expect("below C")),
                        })
                        .collect(),
                }
            })
            .collect();
        let current: Vec<u32> = members.iter().map(|&i| states[i]).collect();
        let mut accepts = Letters::none(preds.len());
        for (letters, next) in Successors::new(&components, preds.len()).of(&current) {
            let trapped = children.iter().any(|&c| {
                let k = slot(c).expect("children are members");
                self.tasks[c].automaton.trap() == Some(next[k])
            });
            if !trapped && next != current {
                accepts = accepts.or(&letters);
            }
        }
        DenseGuard::new(&Guard::from_letters(&accepts), |bit| preds[bit])
    }
}

/// Whether `task` in state `q` can reach an accepting state on letters whose bits in `known`
/// are `value` (breadth-first over its automaton's edges that hold such letters).
pub(super) fn can_accept(task: &TaskAutomaton, q: u32, known: u64, value: u64) -> bool {
    let a = &task.automaton;
    let allowed = Letters::cube(task.atoms.len(), known, value);
    let mut seen = vec![false; a.len()];
    let mut queue = std::collections::VecDeque::from([q]);
    seen[q as usize] = true;
    while let Some(p) = queue.pop_front() {
        if a.is_accepting(p) {
            return true;
        }
        for (to, letters) in a.dfa().edges(p) {
            if !seen[*to as usize] && letters.intersects(&allowed) {
                seen[*to as usize] = true;
                queue.push_back(*to);
            }
        }
    }
    false
}

/// Each state's distance to acceptance: the fewest steps on which at most one atom holds
/// (regions of a workspace are usually disjoint, so progress comes one atom at a time), by
/// breadth-first search backwards; states that cannot accept that way (the trap among them)
/// get 0.
pub(super) fn distances(task: &TaskAutomaton) -> Vec<u32> {
    let a = &task.automaton;
    let n = a.len();
    let letters: Vec<u64> =
        std::iter::once(0).chain((0..task.atoms.len()).map(|i| 1 << i)).collect();
    let mut preds: Vec<Vec<u32>> = vec![Vec::new(); n];
    for q in 0..n as u32 {
        for &l in &letters {
            let to = a.step(q, l);
            if to != q {
                preds[to as usize].push(q);
            }
        }
    }
    let mut d = vec![u32::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for q in 0..n as u32 {
        if a.is_accepting(q) {
            d[q as usize] = 0;
            queue.push_back(q);
        }
    }
    while let Some(q) = queue.pop_front() {
        for &p in &preds[q as usize] {
            if d[p as usize] == u32::MAX {
                d[p as usize] = d[q as usize] + 1;
                queue.push_back(p);
            }
        }
    }
    d.iter().map(|&x| if x == u32::MAX { 0 } else { x }).collect()
}
