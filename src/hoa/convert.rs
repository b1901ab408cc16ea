//! HOA automata to tlc's DFAs (SPEC 5), under one of two readings:
//!
//! - **finite** (Spot's `--to-finite` convention): `Acceptance: 1 Inf(0)` with state marks; a
//!   finite word is accepted when some run on it ends in a marked state; missing transitions
//!   reject; several start states and nondeterminism are determinised by subset construction.
//! - **Büchi**: a deterministic Büchi or generalised-Büchi automaton (`Inf(0)&...&Inf(m-1)`,
//!   state or transition marks) of a co-safe language L. A state is *universal* when every
//!   infinite word is accepted from it (no reachable missing transition, and no reachable
//!   cycle that avoids an acceptance set); L is co-safe when no accepting lasso avoids the
//!   universal states; the DFA of L's good prefixes then has the universal states as its final
//!   states. A language that is not co-safe is refused.
//!
//! [`Reading::Auto`] reads an automaton of Spot's `--to-finite` shape (one set, state marks),
//! which is also what tlc writes, as finite, and any other (generalised) Büchi automaton as
//! Büchi. The readings differ only on prefixes after which every continuation is accepted but
//! one more state must still come (strong `X`): the finite reading keeps tlc's semantics there.
//! Other acceptance
//! conditions (co-Büchi, parity, Rabin, Streett, generic `Fin`) and universal branching are
//! refused by name.

use super::{AccCond, HoaAutomaton};
use crate::automaton::{Dfa, Letters, Nfa, MAX_ATOMS};
use crate::error::{Error, ErrorKind, Result};

/// How to read an automaton's acceptance over finite words.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    /// Spot's `--to-finite` convention.
    Finite,
    /// A deterministic (generalised) Büchi automaton of a co-safe language.
    Buchi,
    /// Büchi when it applies, finite otherwise.
    Auto,
}

fn refuse(aut: &HoaAutomaton, what: String) -> Error {
    let name = aut.name.as_deref().map(|n| format!(" `{n}`")).unwrap_or_default();
    Error::new(ErrorKind::BadHoa, format!("automaton{name}: {what}"))
}

/// The name of an acceptance condition, for messages.
fn acceptance_name(aut: &HoaAutomaton) -> String {
    match &aut.acc_name {
        Some((name, args)) if args.is_empty() => name.clone(),
        Some((name, args)) => format!("{name} {}", args.join(" ")),
        None => format!("{} {}", aut.acceptance_sets, cond_text(&aut.acceptance)),
    }
}

fn cond_text(c: &AccCond) -> String {
    match c {
        AccCond::True => "t".into(),
        AccCond::False => "f".into(),
        AccCond::Inf { set, negated } => format!("Inf({}{set})", if *negated { "!" } else { "" }),
        AccCond::Fin { set, negated } => format!("Fin({}{set})", if *negated { "!" } else { "" }),
        AccCond::And(a, b) => format!("({} & {})", cond_text(a), cond_text(b)),
        AccCond::Or(a, b) => format!("({} | {})", cond_text(a), cond_text(b)),
    }
}

/// The sets of a conjunction of `Inf(i)` (generalised Büchi), `Some([])` for `t`.
fn inf_sets(c: &AccCond) -> Option<Vec<u32>> {
    match c {
        AccCond::True => Some(Vec::new()),
        AccCond::Inf { set, negated: false } => Some(vec![*set]),
        AccCond::And(a, b) => {
            let mut s = inf_sets(a)?;
            s.extend(inf_sets(b)?);
            Some(s)
        }
        _ => None,
    }
}

/// A HOA automaton with symbolic edges: (source, letters, target, marks).
struct Explicit {
    atoms: usize,
    states: usize,
    start: Vec<u32>,
    state_marks: Vec<Vec<u32>>,
    edges: Vec<(u32, Letters, u32, Vec<u32>)>,
}

fn explicit(aut: &HoaAutomaton, max_states: usize) -> Result<Explicit> {
    let atoms = aut.aps.len();
    if atoms > MAX_ATOMS {
        return Err(refuse(
            aut,
            format!("{atoms} atomic propositions; tlc reads at most {MAX_ATOMS} (one bit of a 64-bit letter each)"),
        ));
    }
    let states = aut.states.map(|n| n as usize).unwrap_or(0).max(
        aut.body
            .iter()
            .map(|s| s.id as usize + 1)
            .chain(aut.start.iter().flatten().map(|&q| q as usize + 1))
            .max()
            .unwrap_or(0),
    );
    // the declared count (or the highest state number) against the bound, before anything
    // of that size is allocated (issue 26: `States: 2000000000` over two states)
    if states > max_states {
        let declared = match aut.states {
            Some(n) if n as usize == states => format!("declares {states} states (`States:`)"),
            _ => format!("numbers a state {}", states - 1),
        };
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!(
                "automaton{}: {declared}, more than the bound of {max_states} states",
                aut.name.as_deref().map(|n| format!(" `{n}`")).unwrap_or_default()
            ),
        )
        .with_help(
            "raise the bound with --max-states N, if the file really has that many states",
        ));
    }
    if aut.start.iter().any(|s| s.len() > 1)
        || aut.body.iter().any(|s| s.edges.iter().any(|e| e.targets.len() > 1))
    {
        return Err(refuse(
            aut,
            "universal branching (an alternating automaton) is not supported".into(),
        ));
    }
    if aut.start.is_empty() || states == 0 {
        return Err(refuse(aut, "no start state".into()));
    }
    let start = aut.start.iter().map(|s| s[0]).collect();
    let mut state_marks = vec![Vec::new(); states];
    let mut edges = Vec::new();
    for s in &aut.body {
        if let Some(m) = &s.marks {
            state_marks[s.id as usize] = m.clone();
        }
        for (k, e) in s.edges.iter().enumerate() {
            let letters = aut.edge_label(s, k).letters(atoms, &aut.aliases);
            edges.push((s.id, letters, e.targets[0], e.marks.clone().unwrap_or_default()));
        }
    }
    Ok(Explicit { atoms, states, start, state_marks, edges })
}

/// The reading [`Reading::Auto`] resolves to for `aut` (the others resolve to themselves).
pub fn resolve(aut: &HoaAutomaton, reading: Reading) -> Reading {
    match reading {
        Reading::Auto if finite_shape(aut) => Reading::Finite,
        Reading::Auto => Reading::Buchi,
        other => other,
    }
}

fn finite_shape(aut: &HoaAutomaton) -> bool {
    aut.acceptance_sets == 1
        && matches!(aut.acceptance, AccCond::Inf { set: 0, negated: false })
        && aut
            .body
            .iter()
            .all(|s| s.edges.iter().all(|e| e.marks.as_ref().is_none_or(Vec::is_empty)))
}

/// The automaton's language over finite, non-empty words as a DFA over its APs (bit i is AP i).
pub fn to_dfa(aut: &HoaAutomaton, reading: Reading, max_states: usize) -> Result<Dfa> {
    let x = explicit(aut, max_states)?;
    let sets = inf_sets(&aut.acceptance);
    let finite_shape = finite_shape(aut);
    let deterministic = x.start.len() == 1 && {
        let mut seen = vec![Letters::none(x.atoms); x.states];
        x.edges.iter().all(|(f, l, _, _)| {
            let s = &mut seen[*f as usize];
            let disjoint = !s.intersects(l);
            *s = s.or(l);
            disjoint
        })
    };
    match reading {
        Reading::Finite => {
            if !finite_shape {
                return Err(refuse(aut, format!(
                    "the finite reading needs Spot's --to-finite shape (`Acceptance: 1 Inf(0)` with state marks), not `{}`",
                    acceptance_name(aut)
                )));
            }
            finite(&x, max_states)
        }
        Reading::Buchi | Reading::Auto => {
            if reading == Reading::Auto && finite_shape {
                return finite(&x, max_states);
            }
            let buchi = match (&sets, deterministic) {
                (Some(sets), true) => Some(buchi(aut, &x, sets)),
                _ => None,
            };
            match buchi {
                Some(result) => result,
                None if sets.is_some() => Err(refuse(aut, "a nondeterministic Büchi automaton: tlc converts deterministic ones".into())),
                None => Err(refuse(aut, format!(
                    "acceptance `{}` is not supported: tlc converts finite-word automata and (generalised) Büchi automata of co-safe languages",
                    acceptance_name(aut)
                ))),
            }
        }
    }
}

fn finite(x: &Explicit, max_states: usize) -> Result<Dfa> {
    let accepting = (0..x.states).map(|q| x.state_marks[q].contains(&0)).collect();
    let nfa = Nfa {
        atoms: x.atoms,
        accepting,
        initial: x.start.clone(),
        edges: x.edges.iter().map(|(f, s, t, _)| (*f, s.clone(), *t)).collect(),
    };
    nfa.determinize(max_states)
}

/// The strongly connected components of a graph (Tarjan's algorithm, iteratively): each
/// state's component number, and whether the component has a cycle (more than one state, or a
/// self-loop).
fn components(states: usize, edges: &[(u32, u32)]) -> (Vec<u32>, Vec<bool>) {
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); states];
    for &(f, t) in edges {
        succ[f as usize].push(t);
    }
    const NONE: u32 = u32::MAX;
    let mut index = vec![NONE; states];
    let mut low = vec![0u32; states];
    let mut on_stack = vec![false; states];
    let mut stack: Vec<u32> = Vec::new();
    let mut component = vec![NONE; states];
    let mut cyclic: Vec<bool> = Vec::new();
    let mut next_index = 0u32;
    for root in 0..states as u32 {
        if index[root as usize] != NONE {
            continue;
        }
        let mut call: Vec<(u32, usize)> = vec![(root, 0)];
        index[root as usize] = next_index;
        low[root as usize] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root as usize] = true;
        while let Some(&mut (v, ref mut k)) = call.last_mut() {
            if let Some(&w) = succ[v as usize].get(*k) {
                *k += 1;
                if index[w as usize] == NONE {
                    index[w as usize] = next_index;
                    low[w as usize] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w as usize] = true;
                    call.push((w, 0));
                } else if on_stack[w as usize] {
                    low[v as usize] = low[v as usize].min(index[w as usize]);
                }
                continue;
            }
            call.pop();
            if let Some(&(parent, _)) = call.last() {
                low[parent as usize] = low[parent as usize].min(low[v as usize]);
            }
            if low[v as usize] == index[v as usize] {
                let c = cyclic.len() as u32;
                let mut size = 0;
                loop {
                    let w = stack.pop().expect("v is on the stack");
                    on_stack[w as usize] = false;
                    component[w as usize] = c;
                    size += 1;
                    if w == v {
                        break;
                    }
                }
                cyclic.push(size > 1 || succ[v as usize].contains(&v));
            }
        }
    }
    (component, cyclic)
}

fn buchi(aut: &HoaAutomaton, x: &Explicit, sets: &[u32]) -> Result<Dfa> {
    let n = x.states;
    let in_set = |e: &(u32, Letters, u32, Vec<u32>), i: u32| -> bool {
        x.state_marks[e.0 as usize].contains(&i) || e.3.contains(&i)
    };
    // bad: incomplete states, and states on a cycle that avoids some acceptance set
    let mut covered = vec![Letters::none(x.atoms); n];
    for (f, l, _, _) in &x.edges {
        covered[*f as usize] = covered[*f as usize].or(l);
    }
    let mut bad: Vec<bool> = covered.iter().map(|c| !c.is_all()).collect();
    let graph = |avoid: Option<u32>| -> Vec<(u32, u32)> {
        x.edges.iter().filter(|e| avoid.is_none_or(|i| !in_set(e, i))).map(|e| (e.0, e.2)).collect()
    };
    for &i in sets {
        let (component, cyclic) = components(n, &graph(Some(i)));
        for q in 0..n {
            bad[q] |= cyclic[component[q] as usize];
        }
    }
    // universal: no bad state reachable (backwards from the bad states)
    let all = graph(None);
    let mut pred: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &(f, t) in &all {
        pred[t as usize].push(f);
    }
    let mut reaches_bad = bad.clone();
    let mut stack: Vec<u32> = (0..n as u32).filter(|&q| bad[q as usize]).collect();
    while let Some(q) = stack.pop() {
        for &p in &pred[q as usize] {
            if !reaches_bad[p as usize] {
                reaches_bad[p as usize] = true;
                stack.push(p);
            }
        }
    }
    let universal: Vec<bool> = reaches_bad.iter().map(|&r| !r).collect();
    // co-safe: no accepting cycle among non-universal states (every set met on one cycle)
    let inner: Vec<(u32, u32)> = all
        .iter()
        .copied()
        .filter(|&(f, t)| !universal[f as usize] && !universal[t as usize])
        .collect();
    let (component, cyclic) = components(n, &inner);
    let mut meets: Vec<Vec<u32>> = vec![Vec::new(); cyclic.len()];
    for e in &x.edges {
        let (f, t) = (e.0 as usize, e.2 as usize);
        if universal[f] || universal[t] || component[f] != component[t] {
            continue;
        }
        for &i in sets {
            if in_set(e, i) && !meets[component[f] as usize].contains(&i) {
                meets[component[f] as usize].push(i);
            }
        }
    }
    for (c, met) in meets.iter().enumerate() {
        if cyclic[c] && sets.iter().all(|i| met.contains(i)) {
            return Err(refuse(aut, "its language is not co-safe: an accepting cycle never reaches a state from which every continuation is accepted".into()));
        }
    }
    // the good-prefix DFA: universal states final and absorbing, missing transitions reject
    let sink = n as u32;
    let start = x.start[0];
    // renumber so that the start state is 0
    let index = |q: u32| -> u32 {
        if q == start {
            0
        } else if q < start {
            q + 1
        } else {
            q
        }
    };
    let mut out: Vec<Vec<(u32, Letters)>> = vec![Vec::new(); n + 1];
    for (f, l, t, _) in &x.edges {
        if !universal[*f as usize] {
            out[index(*f) as usize].push((index(*t), l.clone()));
        }
    }
    for q in 0..=n as u32 {
        let row = &mut out[index(q) as usize];
        if q == sink || universal[q as usize] {
            row.push((index(q), Letters::all(x.atoms)));
            continue;
        }
        let missing = covered[q as usize].not();
        if !missing.is_empty() {
            row.push((index(sink), missing));
        }
    }
    let mut accepting = vec![false; n + 1];
    for q in 0..n as u32 {
        accepting[index(q) as usize] = universal[q as usize];
    }
    Ok(Dfa::new(x.atoms, out, accepting))
}
