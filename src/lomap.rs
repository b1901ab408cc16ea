//! Lomap-style automata (SPEC 5): the mapping that Lomap's `Fsa` YAML writer emits,
//! `{name, props, multi, init, final, graph: {nodes, edges: [[u, v, attrs]]}}`, as JSON.
//!
//! - `props` maps each proposition to its bit, in the task's atom order (1, 2, 4, ...); Lomap's
//!   own order changes from run to run, so tlc fixes it.
//! - Each edge carries `weight` (0, as Lomap's FSAs do), `input` (the sorted bitmaps of the
//!   valuations that enable it, a bitmap being the sum of the bits of the true propositions),
//!   `guard` in Spin syntax (`(A && !B) || (C)`, `(1)` for true) and the same `label`.
//! - States are named as in Spot's never claims: `T0_init` for the initial state, `accept_all`
//!   for the accepting one, `T0_S1`, `T0_S2`, ... for the others (by state number), and `trap`
//!   for the rejecting sink, which never claims leave out; tlc keeps it, so the file describes
//!   the complete DFA.
//! - `init` is `{"T0_init": 1}` and `final` the sorted list of accepting states.

use std::collections::HashMap;
use std::sync::Arc;

use serde_json::{json, Value};

use crate::automaton::{Automaton, Cube, Guard, GuardSyntax, Letters, Nfa, MAX_ATOMS};
use crate::error::{Error, ErrorKind, Result};
use crate::span::Source;

/// The name of state `q`, never-claim style.
pub fn state_name(automaton: &Automaton, q: u32) -> String {
    if q == 0 {
        // the initial state keeps its name even if it accepts (only for `true`)
        "T0_init".to_string()
    } else if automaton.is_accepting(q) {
        "accept_all".to_string()
    } else if automaton.trap() == Some(q) {
        "trap".to_string()
    } else {
        format!("T0_S{q}")
    }
}

/// A guard in Spin syntax over the given proposition names.
pub fn spin_guard(guard: &Guard, names: &[String]) -> String {
    guard.write(names, &GuardSyntax::SPIN)
}

/// The most propositions of an automaton written for Lomap: its `input` lists every enabling
/// valuation of an edge by design, up to 2^props per edge.
pub const LOMAP_MAX_ATOMS: usize = 16;

/// The bitmaps of the valuations a guard enables, sorted (bit i is proposition i).
fn enabling_bitmaps(guard: &Guard, atoms: usize) -> Vec<u64> {
    let mut out: Vec<u64> = Vec::new();
    for c in guard.cubes() {
        let free: Vec<usize> = (0..atoms).filter(|i| c.care() >> i & 1 == 0).collect();
        for k in 0..1u64 << free.len() {
            let letter =
                free.iter().enumerate().fold(c.value(), |l, (j, &i)| l | (k >> j & 1) << i);
            out.push(letter);
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The automaton as a Lomap-style JSON value; an error past [`LOMAP_MAX_ATOMS`] propositions.
pub fn to_lomap(name: &str, automaton: &Automaton, names: &[String]) -> Result<Value> {
    if names.len() > LOMAP_MAX_ATOMS {
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!(
                "`{name}` reads {} propositions; a Lomap file lists every enabling valuation of each edge, so tlc writes at most {LOMAP_MAX_ATOMS}",
                names.len()
            ),
        )
        .with_help("export it as HOA (`tlc hoa`), whose labels are formulas"));
    }
    let props: serde_json::Map<String, Value> =
        names.iter().enumerate().map(|(i, n)| (n.clone(), json!(1u64 << i))).collect();
    let nodes: Vec<String> =
        (0..automaton.len() as u32).map(|q| state_name(automaton, q)).collect();
    let edges: Vec<Value> = automaton
        .edges()
        .iter()
        .map(|e| {
            let input = enabling_bitmaps(&e.guard, names.len());
            let guard = spin_guard(&e.guard, names);
            json!([nodes[e.from as usize], nodes[e.to as usize], {
                "weight": 0,
                "input": input,
                "guard": guard,
                "label": guard,
            }])
        })
        .collect();
    let mut finals: Vec<&String> = (0..automaton.len())
        .filter(|&q| automaton.is_accepting(q as u32))
        .map(|q| &nodes[q])
        .collect();
    finals.sort();
    Ok(json!({
        "name": name,
        "props": props,
        "multi": false,
        "init": { "T0_init": 1 },
        "final": finals,
        "graph": { "nodes": nodes, "edges": edges },
    }))
}

/// Reads a Lomap-style JSON automaton: the propositions (ordered by their bits), and the
/// automaton as an [`Nfa`] (Lomap's FSAs may be nondeterministic or incomplete), with its
/// initial state first. `input` decides which valuations enable an edge; a bitmap with bits no
/// proposition has is an error.
pub fn from_lomap(source: &Arc<Source>) -> Result<(Vec<String>, Nfa)> {
    let bad = |path: &str, message: String| {
        Error::new(ErrorKind::BadArtifact, format!("{}: {path}: {message}", source.name()))
    };
    let v: Value = serde_json::from_str(source.text())
        .map_err(|e| bad("$", format!("malformed JSON: {e}")))?;
    let props = v
        .get("props")
        .and_then(Value::as_object)
        .ok_or_else(|| bad("$.props", "missing: an object of proposition bits".into()))?;
    let mut by_bit: Vec<(u64, String)> = Vec::new();
    for (name, bit) in props {
        let b = bit
            .as_u64()
            .filter(|b| b.is_power_of_two())
            .ok_or_else(|| bad(&format!("$.props.{name}"), "not a power of two".into()))?;
        by_bit.push((b, name.clone()));
    }
    by_bit.sort();
    if by_bit.len() > MAX_ATOMS {
        return Err(bad(
            "$.props",
            format!("{} propositions; an automaton reads at most {MAX_ATOMS}", by_bit.len()),
        ));
    }
    let names: Vec<String> = by_bit.iter().map(|(_, n)| n.clone()).collect();
    // letter bit i <-> the i-th smallest proposition bit
    let to_letter = |bitmap: u64| -> Option<u64> {
        let mut letter = 0u64;
        let mut rest = bitmap;
        for (i, (b, _)) in by_bit.iter().enumerate() {
            if bitmap & b != 0 {
                letter |= 1 << i;
                rest &= !b;
            }
        }
        (rest == 0).then_some(letter)
    };
    let graph = v.get("graph").ok_or_else(|| bad("$.graph", "missing".into()))?;
    let nodes = graph
        .get("nodes")
        .and_then(Value::as_array)
        .ok_or_else(|| bad("$.graph.nodes", "missing: a list of node names".into()))?;
    let mut index: HashMap<String, u32> = HashMap::new();
    for (i, n) in nodes.iter().enumerate() {
        let name = n.as_str().map(str::to_string).unwrap_or_else(|| n.to_string());
        if index.insert(name.clone(), i as u32).is_some() {
            return Err(bad(
                &format!("$.graph.nodes[{i}]"),
                format!("node `{name}` appears twice"),
            ));
        }
    }
    let node = |value: &Value, path: &str| -> Result<u32> {
        let name = value.as_str().map(str::to_string).unwrap_or_else(|| value.to_string());
        index
            .get(&name)
            .copied()
            .ok_or_else(|| bad(path, format!("node `{name}` is not in $.graph.nodes")))
    };
    let init = v
        .get("init")
        .and_then(Value::as_object)
        .ok_or_else(|| bad("$.init", "missing: an object {state: 1}".into()))?;
    let mut initial = Vec::new();
    for name in init.keys() {
        initial.push(node(&Value::String(name.clone()), &format!("$.init.{name}"))?);
    }
    if initial.is_empty() {
        return Err(bad("$.init", "no initial state".into()));
    }
    let mut accepting = vec![false; nodes.len()];
    for (i, f) in v
        .get("final")
        .and_then(Value::as_array)
        .ok_or_else(|| bad("$.final", "missing: a list of states".into()))?
        .iter()
        .enumerate()
    {
        accepting[node(f, &format!("$.final[{i}]"))? as usize] = true;
    }
    let atoms = names.len();
    let full = crate::automaton::full_mask(atoms);
    let mut edges = Vec::new();
    let list = graph
        .get("edges")
        .and_then(Value::as_array)
        .ok_or_else(|| bad("$.graph.edges", "missing: a list of [u, v, attrs]".into()))?;
    for (i, e) in list.iter().enumerate() {
        let path = format!("$.graph.edges[{i}]");
        let parts = e
            .as_array()
            .filter(|p| p.len() == 3)
            .ok_or_else(|| bad(&path, "expected [u, v, attrs]".into()))?;
        let (from, to) =
            (node(&parts[0], &format!("{path}[0]"))?, node(&parts[1], &format!("{path}[1]"))?);
        let input = parts[2]
            .get("input")
            .and_then(Value::as_array)
            .ok_or_else(|| bad(&format!("{path}[2].input"), "missing: a list of bitmaps".into()))?;
        let mut set = Letters::none(atoms);
        for (j, b) in input.iter().enumerate() {
            let letter = b.as_u64().and_then(to_letter).ok_or_else(|| {
                bad(
                    &format!("{path}[2].input[{j}]"),
                    format!("`{b}` is not a bitmap of the propositions"),
                )
            })?;
            set = set.or(&Cube::new(full, letter).letters(atoms));
        }
        edges.push((from, set, to));
    }
    Ok((names, Nfa { atoms: by_bit.len(), accepting, initial, edges }))
}
