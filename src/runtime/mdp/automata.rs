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
    /// Inputs: runs of predicates, and of children (by position), read as runs of bits.
    preds: Vec<Run>,
    children: Vec<Run>,
}

/// Where an automaton's states and inputs are.
#[derive(Clone, Copy, Debug)]
struct Node {
    first_state: u32,
    preds: (u32, u32),
    children: (u32, u32),
}

/// Flags `first..first + len` (predicates' verdicts, children's acceptance) read as bits
/// `bit..bit + len` of a letter (`len` ≤ 64): an automaton's atoms are mostly consecutive
/// predicates and consecutive children, so a letter is mostly a shift of the flags.
#[derive(Clone, Copy, Debug)]
struct Run {
    first: u32,
    bit: u32,
    len: u32,
    /// How it is read, from the above (see [`Run::new`]).
    word: u32,
    shift: u32,
    straddles: bool,
    mask: u64,
}

impl Run {
    fn new(first: u32, bit: u32, len: u32) -> Run {
        let shift = first % 64;
        let mask = if len == 64 { u64::MAX } else { (1 << len) - 1 };
        Run { first, bit, len, word: first / 64, shift, straddles: shift + len > 64, mask }
    }
}

/// Flags by index, bit i of word i / 64 flag i.
#[derive(Clone, Debug)]
pub struct Bits(Vec<u64>);

impl Bits {
    /// `len` flags, all off.
    pub fn new(len: usize) -> Bits {
        Bits(vec![0; len.div_ceil(64)])
    }

    /// Flag i.
    #[inline]
    pub fn get(&self, i: usize) -> bool {
        self.0[i / 64] >> (i % 64) & 1 == 1
    }

    /// Sets flag i to `on`.
    #[inline]
    pub fn set(&mut self, i: usize, on: bool) {
        let word = &mut self.0[i / 64];
        *word = *word & !(1 << (i % 64)) | u64::from(on) << (i % 64);
    }

    /// Turns flag i on if `on` (leaves it as it is otherwise).
    #[inline]
    pub fn or(&mut self, i: usize, on: bool) {
        self.0[i / 64] |= u64::from(on) << (i % 64);
    }

    /// Turns on the flags of word `word` (flags 64·word…) that `bits` has on.
    #[inline]
    pub fn or_word(&mut self, word: usize, bits: u64) {
        if let Some(w) = self.0.get_mut(word) {
            *w |= bits;
        }
    }

    /// Turns every flag off.
    #[inline]
    pub fn clear(&mut self) {
        match self.0.as_mut_slice() {
            [word] => *word = 0, // no call to clear one word
            words => words.fill(0),
        }
    }

    /// The flags of `run`, in place in a letter.
    #[inline]
    fn read(&self, run: Run) -> u64 {
        let word = run.word as usize;
        let mut bits = self.0[word] >> run.shift;
        if run.straddles {
            bits |= self.0[word + 1] << (64 - run.shift);
        }
        (bits & run.mask) << run.bit
    }
}

/// Appends flag `first` at letter bit `bit` to the runs since `since`, extending the last.
fn extend(runs: &mut Vec<Run>, since: usize, first: u32, bit: u32) {
    match runs[since..].last_mut() {
        Some(r) if r.first + r.len == first && r.bit + r.len == bit => {
            *r = Run::new(r.first, r.bit, r.len + 1)
        }
        _ => runs.push(Run::new(first, bit, 1)),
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
                match *atom {
                    Atom::Pred(p) => extend(&mut this.preds, preds as usize, p.0, bit as u32),
                    Atom::Task(c) => {
                        let at = position[c.index()] as u32;
                        extend(&mut this.children, children as usize, at, bit as u32)
                    }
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
    /// from the predicates' verdicts.
    #[inline(always)]
    pub fn predicate_letters(&self, holds: &Bits, out: &mut [u64]) {
        if let ([letter], [run]) = (&mut *out, self.preds.as_slice()) {
            // one automaton over one run of predicates (a flat task over consecutive ones)
            *letter = holds.read(*run);
            return;
        }
        for (node, letter) in self.nodes.iter().zip(out) {
            let runs = &self.preds[node.preds.0 as usize..node.preds.1 as usize];
            *letter = runs.iter().fold(0, |l, &run| l | holds.read(run));
        }
    }

    /// Whether automaton `i` accepts in state `q`.
    #[inline]
    pub fn is_accepting(&self, i: usize, q: u32) -> bool {
        self.states[(self.nodes[i].first_state + q) as usize].accepting
    }

    /// Sets flag i of `accepts` to whether automaton i accepts in `states[i]`.
    pub fn acceptance(&self, states: &[u32], accepts: &mut Bits) {
        for (i, &q) in states.iter().enumerate() {
            accepts.set(i, self.is_accepting(i, q));
        }
    }

    /// The successor of state `q` of automaton `first_state`'s on `letter`.
    #[inline(always)]
    fn successor(&self, first_state: u32, q: u32, letter: u64) -> u32 {
        let (a, b) = self.states[(first_state + q) as usize].cubes;
        let Some(&(_, _, target)) = self.cubes[a as usize..b as usize]
            .iter()
            .find(|&&(care, value, _)| letter & care == value)
        else {
            unreachable!("the guards leaving a state cover every letter")
        };
        target
    }

    /// Moves every automaton bottom-up from `from` into `to`: automaton i reads
    /// `predicate_letters[i]` and its children's acceptance after their move. `accepts` keeps
    /// each automaton's acceptance in its state. Returns whether any state changed.
    #[inline(always)]
    pub fn step(
        &self,
        from: &[u32],
        to: &mut [u32],
        accepts: &mut Bits,
        predicate_letters: &[u64],
    ) -> bool {
        if let ([q], [next], [_]) = (from, &mut *to, self.nodes.as_slice()) {
            // one automaton (a flat task): no children, and much less to set up
            *next = self.successor(0, *q, predicate_letters[0]);
            if *next == *q {
                return false;
            }
            accepts.set(0, self.states[*next as usize].accepting);
            return true;
        }
        let mut changed = false;
        let automata = self.nodes.iter().zip(from).zip(to.iter_mut()).zip(predicate_letters);
        for (i, (((node, &q), next), &letter)) in automata.enumerate() {
            let mut letter = letter;
            for &run in &self.children[node.children.0 as usize..node.children.1 as usize] {
                letter |= accepts.read(run);
            }
            let target = self.successor(node.first_state, q, letter);
            *next = target;
            if target != q {
                accepts.set(i, self.states[(node.first_state + target) as usize].accepting);
                changed = true;
            }
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// A run reads the flags it names, in place, across word boundaries too.
        #[test]
        fn runs_read_their_flags(
            flags in prop::collection::vec(any::<bool>(), 1..200),
            first in 0usize..200,
            len in 1u32..=64,
            bit in 0u32..64,
        ) {
            let first = first % flags.len();
            let len = len.min((flags.len() - first) as u32).min(64 - bit);
            prop_assume!(len > 0);
            let mut bits = Bits::new(flags.len());
            for (i, &f) in flags.iter().enumerate() {
                bits.set(i, !f);
                bits.set(i, f);
                prop_assert_eq!(bits.get(i), f);
            }
            let run = Run::new(first as u32, bit, len);
            let want = (0..len).fold(0u64, |l, k| l | u64::from(flags[first + k as usize]) << (bit + k));
            prop_assert_eq!(bits.read(run), want);
        }
    }
}
