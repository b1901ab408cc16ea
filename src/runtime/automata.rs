//! The automata of an augmented MDP as one table, as a step reads them: each automaton's
//! inputs resolved to predicate indices and child positions, and each state's successors as
//! cubes, the self-loop's first (most steps stay where they are; the guards of a state are
//! disjoint, so the order changes no successor). Its size is the automata's cubes: no table
//! over letters.

use crate::automaton::TaskAutomaton;
use crate::logic::Atom;

/// The automata of a hierarchy, by position in its bottom-up order (children first).
#[derive(Clone, Debug)]
pub struct Automata {
    nodes: Vec<Node>,
    /// By state of all automata (automaton i's state q at `nodes[i].first_state + q`).
    states: Vec<State>,
    /// (care, value, target): the first cube of a state that a letter satisfies gives the
    /// successor.
    cubes: Vec<(u64, u64, u32)>,
    /// Inputs: runs of predicates read as runs of bits, and (child position, bit).
    preds: Vec<Run>,
    children: Vec<(u32, u32)>,
}

/// Where an automaton's states and inputs are.
#[derive(Clone, Copy, Debug)]
struct Node {
    first_state: u32,
    preds: (u32, u32),
    children: (u32, u32),
}

/// Predicates `first..first + len` read as bits `bit..bit + len` of a letter (`len` ≤ 64):
/// an automaton's predicate atoms are mostly consecutive predicates, so a letter is mostly a
/// shift of the predicates' verdicts.
#[derive(Clone, Copy, Debug)]
struct Run {
    first: u32,
    bit: u32,
    len: u32,
}

impl Run {
    /// The run's bits of `holds` (bit p of word p / 64 is predicate p), in place in a letter.
    #[inline]
    fn read(self, holds: &[u64]) -> u64 {
        let (word, shift) = ((self.first / 64) as usize, self.first % 64);
        let mut bits = holds[word] >> shift;
        if shift + self.len > 64 {
            bits |= holds[word + 1] << (64 - shift);
        }
        let mask = if self.len == 64 { u64::MAX } else { (1 << self.len) - 1 };
        (bits & mask) << self.bit
    }
}

/// A state's cubes and whether it accepts.
#[derive(Clone, Copy, Debug)]
struct State {
    cubes: (u32, u32),
    accepting: bool,
}

impl Automata {
    /// The automata `order` of `tasks` (children before parents); `position[t]` is task t's
    /// place in `order`.
    pub fn new(tasks: &[TaskAutomaton], order: &[usize], position: &[usize]) -> Automata {
        let mut this = Automata {
            nodes: Vec::with_capacity(order.len()),
            states: Vec::new(),
            cubes: Vec::new(),
            preds: Vec::new(),
            children: Vec::new(),
        };
        for &t in order {
            let task = &tasks[t];
            let (preds, children) = (this.preds.len() as u32, this.children.len() as u32);
            for (bit, atom) in task.atoms.iter().enumerate() {
                let bit = bit as u32;
                match *atom {
                    Atom::Pred(p) => {
                        let run = this.preds[preds as usize..].last_mut();
                        match run {
                            Some(r) if r.first + r.len == p.0 && r.bit + r.len == bit => r.len += 1,
                            _ => this.preds.push(Run { first: p.0, bit, len: 1 }),
                        }
                    }
                    Atom::Task(c) => this.children.push((position[c.index()] as u32, bit)),
                }
            }
            this.nodes.push(Node {
                first_state: this.states.len() as u32,
                preds: (preds, this.preds.len() as u32),
                children: (children, this.children.len() as u32),
            });
            let a = &task.automaton;
            for q in 0..a.len() as u32 {
                let first = this.cubes.len() as u32;
                let edges = a.edges_of(q);
                let stays = edges.iter().filter(|e| e.to == q);
                for e in stays.chain(edges.iter().filter(|e| e.to != q)) {
                    this.cubes.extend(e.guard.cubes().iter().map(|c| (c.care(), c.value(), e.to)));
                }
                let cubes = (first, this.cubes.len() as u32);
                this.states.push(State { cubes, accepting: a.is_accepting(q) });
            }
        }
        this
    }

    /// Each automaton's letter over its predicate atoms (its task atoms' bits 0), by position,
    /// from the predicates' verdicts (bit p of word p / 64 is predicate p).
    #[inline]
    pub fn predicate_letters(&self, holds: &[u64], out: &mut [u64]) {
        for (node, letter) in self.nodes.iter().zip(out) {
            let runs = &self.preds[node.preds.0 as usize..node.preds.1 as usize];
            *letter = runs.iter().fold(0, |l, run| l | run.read(holds));
        }
    }

    /// Whether automaton `i` accepts in state `q`.
    #[inline]
    pub fn is_accepting(&self, i: usize, q: u32) -> bool {
        self.states[(self.nodes[i].first_state + q) as usize].accepting
    }

    /// Moves every automaton bottom-up from `from` into `to`: automaton i reads
    /// `predicate_letters[i]` and its children's acceptance after their move. `accepts` keeps
    /// each automaton's acceptance in its state. Returns whether any state changed.
    #[inline(always)]
    pub fn step(
        &self,
        from: &[u32],
        to: &mut [u32],
        accepts: &mut [bool],
        predicate_letters: &[u64],
    ) -> bool {
        let mut changed = false;
        for (i, node) in self.nodes.iter().enumerate() {
            let q = from[i];
            let mut letter = predicate_letters[i];
            for &(j, bit) in &self.children[node.children.0 as usize..node.children.1 as usize] {
                letter |= u64::from(accepts[j as usize]) << bit;
            }
            let (a, b) = self.states[(node.first_state + q) as usize].cubes;
            let Some(&(_, _, target)) = self.cubes[a as usize..b as usize]
                .iter()
                .find(|&&(care, value, _)| letter & care == value)
            else {
                unreachable!("the guards leaving a state cover every letter")
            };
            to[i] = target;
            if target != q {
                accepts[i] = self.states[(node.first_state + target) as usize].accepting;
                changed = true;
            }
        }
        changed
    }
}
