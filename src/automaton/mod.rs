//! Stage 3: tasks to minimal complete DFAs over valuations of their atoms (SPEC 3, 4).
//!
//! [`translate`] builds a DFA by formula progression; [`Dfa::minimize`] makes it minimal with
//! canonical numbering; [`Automaton`] adds what users read: one edge per (source, target) pair
//! with its guard as an irredundant sum of prime implicants, the accepting state, the trap,
//! the counts of `tlc stats`, and D^q. [`compile_task`] and [`compile_flat`] do this for a
//! task of a spec, the latter composing a hierarchy into one DFA over predicates.

mod bdd;
mod dfa;
mod guard;
mod letters;
mod limits;
mod run;
mod translate;

pub use dfa::{compose, too_many_states, Component, Dfa, Nfa, Successors, Wire};
pub use guard::{Cube, Guard, GuardSyntax, Guards, MAX_PRIMES};
pub use letters::{Input, Letters};
pub use limits::{cancelled, check_deadline, poll, set_deadline, set_phase, Limits, Phase};
pub use run::{omega_difference, shortest_difference, task_order, Alphabet, Lasso, Monitor};
pub use translate::translate;

use std::sync::OnceLock;

use bdd::Manager;
use letters::Export;

use crate::error::{Error, ErrorKind, Result};
use crate::logic::{Atom, PredId, Spec, TaskId};

/// The default bound on automaton states (`--max-states`).
pub const DEFAULT_MAX_STATES: usize = 100_000;

/// The most atoms one automaton may read: a letter is a 64-bit word, one bit per atom. Letter
/// sets are symbolic, so nothing else grows with the number of atoms.
pub const MAX_ATOMS: usize = 64;

/// Edge lists of this many bytes or more are written to in a second thread while the automaton
/// is minimised (see [`Automaton::minimal`]).
const PREFAULT_BYTES: usize = 64 << 20;

/// An edge of an [`Automaton`]: all letters that lead from `from` to `to`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edge {
    /// Source state.
    pub from: u32,
    /// Target state.
    pub to: u32,
    /// The letters, as an irredundant sum of prime implicants.
    pub guard: Guard,
}

/// The sizes `tlc stats` prints (SPEC 3's counting convention).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    /// States, the trap excluded.
    pub states: usize,
    /// Edges with a satisfiable guard, excluding edges into the trap and the accepting
    /// self-loop.
    pub edges: usize,
    /// All states.
    pub states_total: usize,
    /// All edges.
    pub edges_total: usize,
}

/// A minimal DFA with its edges, guards, accepting state and trap.
///
/// The guards are what it keeps of each edge's letters; the transition table with letter sets
/// ([`dfa`](Self::dfa)), which products and comparisons work on, is built from them when first
/// asked for, so compiling and writing an automaton never holds its edges' sets twice.
#[derive(Clone, Debug)]
pub struct Automaton {
    atoms: usize,
    accepting: Vec<bool>,
    /// By source, each source's by target.
    edges: Vec<Edge>,
    /// Where each state's edges start in `edges` (one more entry than states).
    first_edge: Vec<u32>,
    trap: Option<u32>,
    /// The table [`step`](Self::step) reads, made at its first call (compiling and writing an
    /// automaton never need it).
    stepping: OnceLock<Stepping>,
    dfa: OnceLock<Dfa>,
}

/// What [`Automaton::step`] reads.
#[derive(Clone, Debug)]
struct Stepping {
    /// Each state's cubes as (care, value, target), the guards' cubes in edge order: the
    /// first that a letter satisfies gives its successor (the guards are disjoint).
    cubes: Vec<(u64, u64, u32)>,
    /// Where each state's cubes start in `cubes` (one more entry than states).
    first_cube: Vec<u32>,
}

/// Automata are equal when their states, accepting flags, edges and guards are.
impl PartialEq for Automaton {
    fn eq(&self, other: &Automaton) -> bool {
        self.atoms == other.atoms && self.accepting == other.accepting && self.edges == other.edges
    }
}

impl Eq for Automaton {}

impl Automaton {
    /// The automaton of a DFA, minimised and canonically numbered first.
    pub fn new(dfa: &Dfa) -> Automaton {
        Automaton::minimal(dfa.to_symbolic())
    }

    /// The automaton of `dfa` minimised. For a large one, a second thread touches the pages
    /// of the edge list while the first minimises: writing a fresh page costs about as much
    /// as minimising its edges, and this way the two overlap.
    fn minimal(dfa: dfa::Symbolic) -> Automaton {
        limits::set_phase(limits::Phase::Minimising);
        let bound = dfa.edge_count();
        let mut edges: Vec<Edge> = Vec::with_capacity(bound);
        let minimal = if bound * std::mem::size_of::<Edge>() < PREFAULT_BYTES {
            dfa.minimize()
        } else {
            std::thread::scope(|scope| {
                let spare = edges.spare_capacity_mut();
                scope.spawn(move || {
                    let per_page = 4096 / std::mem::size_of::<Edge>();
                    for page in spare.chunks_mut(per_page) {
                        page[0] = std::mem::MaybeUninit::zeroed();
                    }
                });
                dfa.minimize()
            })
        };
        Automaton::of_minimal(minimal, edges)
    }

    /// The automaton of a minimal DFA, its edges pushed onto `edges` (empty, with room for
    /// them).
    fn of_minimal(minimal: dfa::Symbolic, mut edges: Vec<Edge>) -> Automaton {
        let dfa::Symbolic { atoms, bdd, out, accepting } = minimal;
        limits::set_phase(limits::Phase::Guards);
        let mut guards = Guards::with_manager(atoms, bdd);
        for (s, state_edges) in out.iter().enumerate() {
            for &(to, label) in state_edges {
                limits::poll();
                edges.push(Edge { from: s as u32, to, guard: guards.guard_of_label(label) });
            }
        }
        Automaton::assemble(atoms, accepting, edges, OnceLock::new())
    }

    /// The automaton of `edges`, grouped by source, each source's in the order their guards
    /// are tried.
    fn assemble(
        atoms: usize,
        accepting: Vec<bool>,
        edges: Vec<Edge>,
        dfa: OnceLock<Dfa>,
    ) -> Automaton {
        let n = accepting.len();
        let mut first_edge = vec![0u32; n + 1];
        for e in &edges {
            first_edge[e.from as usize + 1] += 1;
        }
        for s in 0..n {
            first_edge[s + 1] += first_edge[s];
        }
        let stepping = OnceLock::new();
        let mut a = Automaton { atoms, accepting, edges, first_edge, trap: None, stepping, dfa };
        // the first rejecting state whose only edge leads back to itself
        a.trap = (0..n as u32)
            .find(|&s| !a.is_accepting(s) && matches!(a.edges_of(s), [e] if e.to == s));
        a
    }

    /// An automaton from stored parts: `accepting.len()` states, state 0 initial, and edges whose
    /// guards are taken as given. Fails, saying why, unless there is at most one edge per
    /// (source, target) pair and the guards leaving each state are disjoint and cover every
    /// letter; `Err((edge index or None, message))`.
    pub fn from_edges(
        atoms: usize,
        accepting: Vec<bool>,
        edges: Vec<Edge>,
        names: &[String],
    ) -> std::result::Result<Automaton, (Option<usize>, String)> {
        let n = accepting.len();
        let mut out: Vec<Vec<(u32, Letters)>> = vec![Vec::new(); n];
        let mut seen: Vec<Letters> = vec![Letters::none(atoms); n];
        let mut pairs = std::collections::HashSet::new();
        let letter_text = |l: u64| Cube::new(full_mask(atoms), l).text(names);
        for (i, e) in edges.iter().enumerate() {
            if e.from as usize >= n || e.to as usize >= n {
                return Err((Some(i), format!("the automaton has {n} states, numbered from 0")));
            }
            if !pairs.insert((e.from, e.to)) {
                return Err((
                    Some(i),
                    format!("a second edge from state {} to state {}", e.from, e.to),
                ));
            }
            let letters = e.guard.letters(atoms);
            let from = e.from as usize;
            if let Some(l) = letters.and(&seen[from]).min_letter() {
                let other = out[from].iter().find(|(_, m)| m.contains(l)).expect("seen").0;
                return Err((
                    Some(i),
                    format!(
                        "not deterministic: on {}, state {} goes to both {other} and {}",
                        letter_text(l),
                        e.from,
                        e.to
                    ),
                ));
            }
            seen[from] = seen[from].or(&letters);
            out[from].push((e.to, letters));
        }
        let mut edges = edges;
        edges.sort_by_key(|e| e.from);
        if let Some((s, l)) =
            seen.iter().enumerate().find_map(|(s, l)| l.not().min_letter().map(|l| (s, l)))
        {
            return Err((
                None,
                format!("not complete: state {s} has no edge for {}", letter_text(l)),
            ));
        }
        let dfa = Dfa::new(atoms, out, accepting.clone());
        Ok(Automaton::assemble(atoms, accepting, edges, OnceLock::from(dfa)))
    }

    /// The transition table, each edge's letters the set of its guard.
    pub fn dfa(&self) -> &Dfa {
        self.dfa.get_or_init(|| {
            let mut bdd = Manager::new();
            let mut export = Export::default();
            let mut letters = |e: &Edge| {
                let f = e.guard.diagram(&mut bdd);
                (e.to, export.letters(self.atoms, &bdd, f))
            };
            let out = (0..self.len() as u32)
                .map(|s| self.edges_of(s).iter().map(&mut letters).collect())
                .collect();
            Dfa::new(self.atoms, out, self.accepting.clone())
        })
    }

    /// The edges, by source (then by target, but for an automaton stored with its edges in
    /// another order).
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The edges that leave `state`.
    pub fn edges_of(&self, state: u32) -> &[Edge] {
        let s = state as usize;
        &self.edges[self.first_edge[s] as usize..self.first_edge[s + 1] as usize]
    }

    /// The successor of `state` on `letter` (bit i is atom i), from the guards' cubes.
    #[inline]
    pub fn step(&self, state: u32, letter: u64) -> u32 {
        let Stepping { cubes, first_cube } = self.stepping.get_or_init(|| self.stepping());
        let (a, b) = (first_cube[state as usize], first_cube[state as usize + 1]);
        for &(care, value, to) in &cubes[a as usize..b as usize] {
            if letter & care == value {
                return to;
            }
        }
        unreachable!("the guards leaving a state cover every letter")
    }

    /// The table of [`step`](Self::step), from the guards.
    fn stepping(&self) -> Stepping {
        let n = self.len();
        let mut first_cube = vec![0u32; n + 1];
        for e in &self.edges {
            first_cube[e.from as usize + 1] += e.guard.cubes().len() as u32;
        }
        for s in 0..n {
            first_cube[s + 1] += first_cube[s];
        }
        let mut cubes = Vec::with_capacity(first_cube[n] as usize);
        for e in &self.edges {
            cubes.extend(e.guard.cubes().iter().map(|c| (c.care(), c.value(), e.to)));
        }
        Stepping { cubes, first_cube }
    }

    /// The number of states.
    pub fn len(&self) -> usize {
        self.accepting.len()
    }

    /// Always false: an automaton has its initial state.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether `state` is accepting.
    pub fn is_accepting(&self, state: u32) -> bool {
        self.accepting[state as usize]
    }

    /// The rejecting sink, if there is one.
    pub fn trap(&self) -> Option<u32> {
        self.trap
    }

    /// The counts of SPEC 3.
    pub fn stats(&self) -> Stats {
        let accepting_loop = |e: &Edge| e.from == e.to && self.is_accepting(e.from);
        Stats {
            states: self.len() - usize::from(self.trap.is_some()),
            edges: self
                .edges
                .iter()
                .filter(|e| Some(e.to) != self.trap && !accepting_loop(e))
                .count(),
            states_total: self.len(),
            edges_total: self.edges.len(),
        }
    }

    /// The letters that leave `state` for another state that is not the trap.
    pub fn progress_letters(&self, state: u32) -> Letters {
        let (bdd, f) = self.progress_diagram(state);
        Export::default().letters(self.atoms, &bdd, f)
    }

    /// D^q: the disjunction of the guards of the edges that leave `state` for another state
    /// that is not the trap, simplified like a guard.
    pub fn progress_guard(&self, state: u32) -> Guard {
        let (bdd, f) = self.progress_diagram(state);
        Guards::with_manager(self.atoms, bdd).guard_of(f)
    }

    /// [`progress_letters`](Self::progress_letters) as a diagram of a manager of its own.
    fn progress_diagram(&self, state: u32) -> (Manager, u32) {
        // the edges partition the alphabet: what does not stay or fall into the trap
        let mut bdd = Manager::new();
        let mut stays = bdd::FALSE;
        for e in self.edges_of(state).iter().filter(|e| e.to == state || Some(e.to) == self.trap) {
            let g = e.guard.diagram(&mut bdd);
            stays = bdd.or(stays, g);
        }
        let f = bdd.and_not(bdd::TRUE, stays);
        (bdd, f)
    }
}

/// The mask of `atoms` atoms.
pub fn full_mask(atoms: usize) -> u64 {
    if atoms >= 64 {
        u64::MAX
    } else {
        (1u64 << atoms) - 1
    }
}

/// A task's automaton with the atoms its letters read (bit i is `atoms[i]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskAutomaton {
    /// The atoms, in order: predicates by id, then tasks by id.
    pub atoms: Vec<Atom>,
    /// The automaton.
    pub automaton: Automaton,
}

impl TaskAutomaton {
    /// The atoms' names, as guards print them.
    pub fn atom_names(&self, spec: &Spec) -> Vec<String> {
        self.atoms.iter().map(|&a| spec.atom_text(a)).collect()
    }
}

fn check_atoms(spec: &Spec, task: TaskId, atoms: usize) -> Result<()> {
    if atoms > MAX_ATOMS {
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!(
                "task `{}` reads {atoms} atoms; an automaton reads at most {MAX_ATOMS} (one bit of a 64-bit letter each)",
                spec.task(task).name
            ),
        )
        .with_help("split the task into sub-tasks over fewer atoms each"));
    }
    Ok(())
}

/// The minimal DFA of one task over its own atoms (children of a hierarchical task are atoms).
pub fn compile_task(spec: &Spec, task: TaskId, max_states: usize) -> Result<TaskAutomaton> {
    let mut atoms = spec.task(task).atoms();
    atoms.sort();
    check_atoms(spec, task, atoms.len())?;
    let dfa =
        translate::translate_symbolic(&spec.task(task).formula, &atoms, &Limits::new(max_states))?;
    Ok(TaskAutomaton { atoms, automaton: Automaton::minimal(dfa) })
}

/// How a [`product`] accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Acceptance {
    /// Both components accept (the product of a conjunction).
    Both,
    /// Either component accepts (the product of a disjunction).
    Either,
}

/// The synchronous product of two automata (the paper's Definition 3): letters over the union
/// of their atoms (sorted), each component reading its own atoms, accepting as `acceptance`
/// says; reachable part only, then minimised.
pub fn product(
    a: &TaskAutomaton,
    b: &TaskAutomaton,
    acceptance: Acceptance,
    max_states: usize,
) -> Result<TaskAutomaton> {
    let mut atoms: Vec<Atom> = a.atoms.iter().chain(&b.atoms).copied().collect();
    atoms.sort();
    atoms.dedup();
    let wires = |t: &TaskAutomaton| -> Vec<Wire> {
        t.atoms
            .iter()
            .map(|x| Wire::Letter(atoms.binary_search(x).expect("in the union")))
            .collect()
    };
    let components = [
        Component { dfa: a.automaton.dfa(), inputs: wires(a) },
        Component { dfa: b.automaton.dfa(), inputs: wires(b) },
    ];
    let dfa = compose(
        &components,
        atoms.len(),
        |f| match acceptance {
            Acceptance::Both => f[0] && f[1],
            Acceptance::Either => f[0] || f[1],
        },
        &Limits::new(max_states),
    )?;
    Ok(TaskAutomaton { atoms, automaton: Automaton::new(&dfa) })
}

/// The flat equivalent of `task` (SPEC 4): the minimised synchronous composition of the task's
/// automaton and those of every task below it, one DFA over predicates (by id) that accepts
/// exactly the trajectories on which `task` accepts. For a flat task this is its own automaton.
pub fn compile_flat(spec: &Spec, task: TaskId, max_states: usize) -> Result<TaskAutomaton> {
    let order = spec.task_order(task);
    let mut automata: Vec<Option<TaskAutomaton>> = vec![None; spec.tasks().len()];
    for &t in &order {
        automata[t.index()] = Some(compile_task(spec, t, max_states)?);
    }
    let order: Vec<usize> = order.iter().map(|t| t.index()).collect();
    compose_hierarchy(&order, |t| automata[t].as_ref().expect("compiled"), max_states)
}

/// The flat equivalent of `tasks[root]`, from compiled automata (`Atom::Task(t)` names
/// `tasks[t]`): see [`compile_flat`].
pub fn flatten(tasks: &[TaskAutomaton], root: usize, max_states: usize) -> Result<TaskAutomaton> {
    compose_hierarchy(&task_order(tasks, root), |t| &tasks[t], max_states)
}

/// The composition of the tasks of `order` (children first, the root last).
fn compose_hierarchy<'a>(
    order: &[usize],
    automaton: impl Fn(usize) -> &'a TaskAutomaton,
    max_states: usize,
) -> Result<TaskAutomaton> {
    let mut preds: Vec<PredId> = order
        .iter()
        .flat_map(|&t| {
            automaton(t).atoms.iter().filter_map(|a| {
                if let Atom::Pred(p) = a {
                    Some(*p)
                } else {
                    None
                }
            })
        })
        .collect();
    preds.sort();
    preds.dedup();
    if preds.len() > MAX_ATOMS {
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!(
                "the flat composition reads {} predicates; an automaton reads at most {MAX_ATOMS} (one bit of a 64-bit letter each)",
                preds.len()
            ),
        )
        .with_help("train the hierarchy itself: each of its automata reads fewer atoms"));
    }
    let components: Vec<Component> = order
        .iter()
        .map(|&t| {
            let a = automaton(t);
            Component {
                dfa: a.automaton.dfa(),
                inputs: a
                    .atoms
                    .iter()
                    .map(|atom| match atom {
                        Atom::Pred(p) => {
                            Wire::Letter(preds.binary_search(p).expect("collected above"))
                        }
                        Atom::Task(c) => Wire::Accepting(
                            order.iter().position(|&t| t == c.index()).expect("children first"),
                        ),
                    })
                    .collect(),
            }
        })
        .collect();
    let dfa = compose(
        &components,
        preds.len(),
        |flags| flags[flags.len() - 1],
        &Limits::new(max_states),
    )?;
    Ok(TaskAutomaton {
        atoms: preds.into_iter().map(Atom::Pred).collect(),
        automaton: Automaton::new(&dfa),
    })
}
