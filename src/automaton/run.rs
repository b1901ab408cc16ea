//! Running automata on trajectories, and comparing automata by language.

use std::collections::{HashMap, VecDeque};

use super::{Dfa, TaskAutomaton};
use crate::error::Result;
use crate::eval::{bind_columns, Trace};
use crate::logic::{Atom, PredId, Predicate};

/// The automata of a task and of every task below it, stepping together: on each state of a
/// trajectory every leaf moves on the predicates of that state, then every parent on its
/// children's acceptance after their move (SPEC 4, 7). The first state is read like the others.
#[derive(Clone, Debug)]
pub struct Monitor<'a> {
    /// Task indices in order, children before parents; the monitored task is last.
    order: Vec<usize>,
    tasks: &'a [TaskAutomaton],
    states: Vec<u32>,
}

impl<'a> Monitor<'a> {
    /// A monitor of `tasks[root]`; a task atom `Atom::Task(t)` names `tasks[t]`.
    pub fn new(tasks: &'a [TaskAutomaton], root: usize) -> Monitor<'a> {
        let order = task_order(tasks, root);
        let states = vec![0; order.len()];
        Monitor { order, tasks, states }
    }

    /// Back to the initial states.
    pub fn reset(&mut self) {
        self.states.iter_mut().for_each(|s| *s = 0);
    }

    /// The automaton states, one per task, children before parents, the monitored task last.
    pub fn states(&self) -> &[u32] {
        &self.states
    }

    /// Sets the automaton states, in the order of [`states`](Self::states).
    pub fn set_states(&mut self, states: &[u32]) {
        self.states.copy_from_slice(states);
    }

    /// Reads one state of the trajectory, given the truth of each predicate in it; returns
    /// whether the monitored task's automaton accepts now.
    pub fn step(&mut self, pred: impl Fn(PredId) -> bool) -> bool {
        for i in 0..self.order.len() {
            let task = &self.tasks[self.order[i]];
            let mut letter = 0u64;
            for (bit, atom) in task.atoms.iter().enumerate() {
                let on = match *atom {
                    Atom::Pred(p) => pred(p),
                    Atom::Task(c) => {
                        let j = self
                            .order
                            .iter()
                            .position(|&o| o == c.index())
                            .expect("children first");
                        self.tasks[c.index()].automaton.is_accepting(self.states[j])
                    }
                };
                letter |= u64::from(on) << bit;
            }
            self.states[i] = task.automaton.step(self.states[i], letter);
        }
        self.is_accepting()
    }

    /// Whether the monitored task's automaton is accepting.
    pub fn is_accepting(&self) -> bool {
        let last = self.order.len() - 1;
        self.tasks[self.order[last]].automaton.is_accepting(self.states[last])
    }

    /// Whether the monitored task accepts after each prefix s_0 … s_t of `trace`, whose columns
    /// are bound by the names `vars` (the vars the predicates read, by id).
    pub fn run(
        &mut self,
        preds: &[Predicate],
        vars: &[String],
        trace: &Trace,
    ) -> Result<Vec<bool>> {
        let cols = bind_columns(vars, trace)?;
        self.reset();
        Ok((0..trace.len())
            .map(|t| self.step(|p| preds[p.index()].eval(&|v| trace.value(t, cols[v.index()])).0))
            .collect())
    }
}

/// `root` and every task it reads, children before parents, each once (`Atom::Task(t)` names
/// `tasks[t]`).
pub fn task_order(tasks: &[TaskAutomaton], root: usize) -> Vec<usize> {
    fn visit(tasks: &[TaskAutomaton], t: usize, out: &mut Vec<usize>) {
        if out.contains(&t) {
            return;
        }
        for a in &tasks[t].atoms {
            if let Atom::Task(c) = a {
                visit(tasks, c.index(), out);
            }
        }
        out.push(t);
    }
    let mut out = Vec::new();
    visit(tasks, root, &mut out);
    out
}

/// The letters over the sorted union of two automata's atom names, and how each automaton's
/// atoms map into it.
#[derive(Clone, Debug)]
pub struct Alphabet {
    /// The union of the names, sorted; bit i of a letter is `names[i]`.
    pub names: Vec<String>,
    sides: [Vec<usize>; 2],
}

impl Alphabet {
    /// The alphabet of automata over `a` and `b`.
    pub fn new(a: &[String], b: &[String]) -> Alphabet {
        let mut names: Vec<String> = a.iter().chain(b).cloned().collect();
        names.sort();
        names.dedup();
        let bits = |own: &[String]| {
            own.iter().map(|n| names.binary_search(n).expect("in the union")).collect()
        };
        let sides = [bits(a), bits(b)];
        Alphabet { names, sides }
    }

    /// Side `side`'s automaton (0 for a, 1 for b) over the union.
    pub fn lift(&self, side: usize, dfa: &Dfa) -> Dfa {
        dfa.rename(self.names.len(), &self.sides[side])
    }

    /// `letter` as side `side` (0 for a, 1 for b) reads it.
    pub fn restrict(&self, side: usize, letter: u64) -> u64 {
        self.sides[side].iter().enumerate().map(|(i, &b)| (letter >> b & 1) << i).sum()
    }

    /// A letter as text: `a & !b`.
    pub fn text(&self, letter: u64) -> String {
        super::Cube::new(super::full_mask(self.names.len()), letter).text(&self.names)
    }
}

type Pair = (u32, u32);

/// The pairs a pair of states moves to, each with the smallest letter that leads there, in
/// order of that letter.
fn pair_successors(a: &Dfa, b: &Dfa, p: Pair) -> Vec<(u64, Pair)> {
    let mut out: Vec<(u64, Pair)> = Vec::new();
    for (ta, la) in a.edges(p.0) {
        for (tb, lb) in b.edges(p.1) {
            if let Some(l) = la.and(lb).min_letter() {
                out.push((l, (*ta, *tb)));
            }
        }
    }
    out.sort_unstable();
    out
}

/// A shortest word on which two automata disagree, or `None` when they accept the same
/// language. Atoms are matched by name; each letter of the word is over `names`, the sorted
/// union of both atom lists. Words are non-empty (trajectories have at least one state). Of
/// the shortest words, the one whose letters are smallest step by step (as numbers) is given.
pub fn shortest_difference(
    a: &Dfa,
    a_names: &[String],
    b: &Dfa,
    b_names: &[String],
) -> (Vec<String>, Option<Vec<u64>>) {
    let alphabet = Alphabet::new(a_names, b_names);
    let (a, b) = (alphabet.lift(0, a), alphabet.lift(1, b));
    let names = alphabet.names.clone();
    // Pairs reached by non-empty words, each with the pair and letter it was first reached from
    // (`None`: from the initial pair, which the empty word alone does not count for).
    let mut parent: HashMap<Pair, (Option<Pair>, u64)> = HashMap::new();
    let mut queue: VecDeque<(Pair, bool)> = VecDeque::from([((0, 0), true)]);
    while let Some((pair, initial)) = queue.pop_front() {
        let came_from = if initial { None } else { Some(pair) };
        for (l, next) in pair_successors(&a, &b, pair) {
            if parent.contains_key(&next) {
                continue;
            }
            parent.insert(next, (came_from, l));
            if a.is_accepting(next.0) != b.is_accepting(next.1) {
                let mut word = vec![l];
                let mut at = came_from;
                while let Some(p) = at {
                    let (prev, letter) = parent[&p];
                    word.push(letter);
                    at = prev;
                }
                word.reverse();
                return (names, Some(word));
            }
            queue.push_back((next, false));
        }
    }
    (names, None)
}

/// An infinite word `prefix · cycle^ω`, as (prefix, cycle).
pub type Lasso = (Vec<u64>, Vec<u64>);

/// A word on which two automata differ as automata over infinite words, each read as a
/// deterministic Büchi automaton whose accepting states are absorbing (tlc's automata, and the
/// good-prefix automata of co-safe Büchi automata): an infinite word is accepted when it
/// reaches an accepting state. The witness is a lasso `(prefix, cycle)`, `prefix · cycle^ω`,
/// over the sorted union of the atom names (returned first); `None` when the ω-languages are
/// equal. Both automata's accepting states must be absorbing.
pub fn omega_difference(
    a: &Dfa,
    a_names: &[String],
    b: &Dfa,
    b_names: &[String],
) -> (Vec<String>, Option<Lasso>) {
    let alphabet = Alphabet::new(a_names, b_names);
    let (a, b) = (alphabet.lift(0, a), alphabet.lift(1, b));
    let names = alphabet.names.clone();
    let successors = |p: Pair| pair_successors(&a, &b, p);
    // breadth-first over pairs from the initial pair, with the word that reaches each
    let mut parent: HashMap<Pair, Option<(Pair, u64)>> = HashMap::from([((0, 0), None)]);
    let mut queue = VecDeque::from([(0u32, 0u32)]);
    let path = |parent: &HashMap<Pair, Option<(Pair, u64)>>, mut at: Pair| {
        let mut word = Vec::new();
        while let Some(Some((prev, l))) = parent.get(&at) {
            word.push(*l);
            at = *prev;
        }
        word.reverse();
        word
    };
    while let Some(p) = queue.pop_front() {
        let (fa, fb) = (a.is_accepting(p.0), b.is_accepting(p.1));
        if fa != fb {
            // One side has accepted for good; they differ iff the other can avoid acceptance
            // forever from here: a cycle of pairs whose other side does not accept.
            let avoids = |q: Pair| if fa { !b.is_accepting(q.1) } else { !a.is_accepting(q.0) };
            if let Some((to_x, cycle)) = avoiding_cycle(p, &successors, &avoids) {
                let mut prefix = path(&parent, p);
                prefix.extend(to_x);
                return (names, Some((prefix, cycle)));
            }
        }
        for (l, y) in successors(p) {
            if let std::collections::hash_map::Entry::Vacant(e) = parent.entry(y) {
                e.insert(Some((p, l)));
                queue.push_back(y);
            }
        }
    }
    (names, None)
}

/// From `p`, a word to some pair x and a non-empty word from x back to x, staying among pairs
/// where `keep` holds (`p` included).
fn avoiding_cycle(
    p: Pair,
    successors: &impl Fn(Pair) -> Vec<(u64, Pair)>,
    keep: &impl Fn(Pair) -> bool,
) -> Option<(Vec<u64>, Vec<u64>)> {
    // words from `from` to every pair it reaches, breadth-first, within `keep`
    let reach = |from: Pair| -> HashMap<Pair, Vec<u64>> {
        let mut words: HashMap<Pair, Vec<u64>> = HashMap::new();
        let mut queue = VecDeque::from([(from, Vec::new())]);
        while let Some((x, w)) = queue.pop_front() {
            for (l, y) in successors(x) {
                if !keep(y) || words.contains_key(&y) {
                    continue;
                }
                let mut wy = w.clone();
                wy.push(l);
                words.insert(y, wy.clone());
                queue.push_back((y, wy));
            }
        }
        words
    };
    let mut from_p = reach(p);
    from_p.insert(p, Vec::new());
    let mut pairs: Vec<(Pair, Vec<u64>)> = from_p.into_iter().collect();
    pairs.sort_by(|a, b| a.1.len().cmp(&b.1.len()).then(a.1.cmp(&b.1)));
    for (x, to_x) in pairs {
        if let Some(cycle) = reach(x).remove(&x) {
            return Some((to_x, cycle));
        }
    }
    None
}
