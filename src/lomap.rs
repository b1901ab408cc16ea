//! Lomap automata (SPEC 5): the document that Lomap's own YAML loader reads, `Fsa.load(path)`
//! in Lomap's current source (a PyYAML constructor for the `!Fsa` tag), and the JSON mirror of
//! the same structure.
//!
//! What Lomap's loader does with the document, and so what tlc writes:
//!
//! - the mapping is tagged `!Fsa` (the tag makes `Fsa.load` build an `Fsa`; without it the
//!   document is a plain mapping, which tlc reads too);
//! - `name`, `props` (proposition → bit: 1, 2, 4, ..., in the task's atom order; Lomap's own
//!   order changes from run to run, so tlc fixes it), `multi` (false: a `networkx.DiGraph`),
//!   `init` (`{T0_init: 1}`), `final` (a set: `!!set` in YAML, a sorted array in JSON);
//! - `graph.nodes` is a mapping node → attributes (`{}`), which the loader passes to
//!   `add_nodes_from(nodes.items())`, and `graph.edges` a list of `[u, v, attrs]`;
//! - each edge carries `weight` 0, `input` (the set of bitmaps of the valuations that enable it,
//!   a bitmap being the sum of the bits of the true propositions: a `!!set`, so that Lomap's
//!   `add_trap_state` can subtract it from a set), `guard` in Spin syntax (`(C && !D) || (E)`,
//!   `(1)` for true) and the same `label`;
//! - Lomap evaluates a guard as Python once its propositions are replaced by sets, so every
//!   proposition is a Python identifier: atom names that are not (`(x < 3)`, `if`, or a word
//!   Lomap's guard rewriting uses itself, such as `self`) are written `p0`, `p1`, ... (by atom
//!   index, skipping names in use), and `tlc_atoms` (a field Lomap ignores) maps every
//!   proposition to the atom's text, so that `tlc import` gives the atoms back their names;
//! - states are named as in Spot's never claims: `T0_init` for the initial state, `accept_all`
//!   for the accepting one, `T0_S1`, `T0_S2`, ... (by state number), and `trap` for the rejecting
//!   sink, which never claims leave out; tlc keeps it, so the file describes the complete DFA.
//!
//! Reading accepts what Lomap itself writes (PyYAML's block or flow style, `!!set`, Python 2's
//! `!!python/tuple` and `!!python/unicode` tags, node names that are tuples or numbers), tlc's
//! own YAML and JSON, nodes as a mapping or a list, and sets as mappings or lists.
//!
//! Only [`enabling_bitmaps`] and [`nfa_from_bitmaps`] touch letters; the rest is structure.

use std::collections::HashMap;
use std::sync::Arc;

use serde_json::{json, Map, Value};

use crate::automaton::{Automaton, Cube, Guard, GuardSyntax, Letters, Nfa, MAX_ATOMS};
use crate::error::{Error, ErrorKind, Result};
use crate::span::Source;

/// The most propositions a Lomap file is written with: every edge lists its enabling bitmaps
/// one by one, up to 2^atoms of them.
pub const LOMAP_MAX_ATOMS: usize = 16;

/// The two spellings of a Lomap file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LomapFormat {
    /// The YAML document Lomap's loader reads (the default).
    Yaml,
    /// The same structure as JSON, sets as sorted arrays.
    Json,
}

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

/// Python's keywords, and the words Lomap's guard evaluation writes into a guard before it
/// evaluates it (`self.symbols_w_prop('A')`, `self.alphabet`, `set()`).
const NOT_A_PROPOSITION: &[&str] = &[
    "False",
    "None",
    "True",
    "and",
    "as",
    "assert",
    "async",
    "await",
    "break",
    "class",
    "continue",
    "def",
    "del",
    "elif",
    "else",
    "except",
    "finally",
    "for",
    "from",
    "global",
    "if",
    "import",
    "in",
    "is",
    "lambda",
    "nonlocal",
    "not",
    "or",
    "pass",
    "raise",
    "return",
    "try",
    "while",
    "with",
    "yield",
    "print",
    "exec",
    "self",
    "set",
    "alphabet",
    "symbols_w_prop",
    "symbols_wo_prop",
];

/// Whether Lomap can use `name` as a proposition: an ASCII Python identifier that is neither a
/// keyword nor a word of Lomap's guard rewriting.
pub fn is_lomap_proposition(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !NOT_A_PROPOSITION.contains(&name)
}

/// The proposition for each atom: its own name if Lomap can use it, else `p{i}` (with `_`
/// appended while that is taken).
pub fn proposition_names(names: &[String]) -> Vec<String> {
    let kept: std::collections::HashSet<&str> =
        names.iter().map(String::as_str).filter(|n| is_lomap_proposition(n)).collect();
    let mut used = std::collections::HashSet::new();
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut p = if is_lomap_proposition(n) { n.clone() } else { format!("p{i}") };
            while (p != *n && kept.contains(p.as_str())) || used.contains(&p) {
                p.push('_');
            }
            used.insert(p.clone());
            p
        })
        .collect()
}

/// The bitmaps of the valuations that satisfy `guard` over `atoms` propositions (atom i has
/// bit 2^i), sorted. One of the two places that enumerate letters.
pub fn enabling_bitmaps(guard: &Guard, atoms: usize) -> Vec<u64> {
    let all = if atoms == 0 { 0 } else { u64::MAX >> (64 - atoms) };
    let mut out = Vec::new();
    for cube in guard.cubes() {
        let (care, value) = (cube.care(), cube.value());
        let free = all & !care;
        // every subset of the free bits, added to the cube's fixed bits
        let mut sub = 0u64;
        loop {
            out.push(value | sub);
            if sub == free {
                break;
            }
            sub = (sub.wrapping_sub(free)) & free;
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The automaton as the Lomap structure (a JSON value; [`to_yaml`] spells it as YAML). More
/// than [`LOMAP_MAX_ATOMS`] atoms is an error.
pub fn to_lomap(name: &str, automaton: &Automaton, names: &[String]) -> Result<Value> {
    if names.len() > LOMAP_MAX_ATOMS {
        return Err(Error::new(
            ErrorKind::Usage,
            format!(
                "task `{name}` has {} atoms; a Lomap file lists every enabling valuation of \
                 every edge, and tlc writes one for at most {LOMAP_MAX_ATOMS} atoms",
                names.len()
            ),
        )
        .with_help("export HOA (`tlc hoa`) instead: its labels are formulas"));
    }
    let props = proposition_names(names);
    let prop_bits: Map<String, Value> =
        props.iter().enumerate().map(|(i, n)| (n.clone(), json!(1u64 << i))).collect();
    let atoms: Map<String, Value> =
        props.iter().zip(names).map(|(p, n)| (p.clone(), json!(n))).collect();
    let node_names: Vec<String> =
        (0..automaton.len() as u32).map(|q| state_name(automaton, q)).collect();
    let nodes: Map<String, Value> = node_names.iter().map(|n| (n.clone(), json!({}))).collect();
    let edges: Vec<Value> = automaton
        .edges()
        .iter()
        .map(|e| {
            let guard = spin_guard(&e.guard, &props);
            json!([node_names[e.from as usize], node_names[e.to as usize], {
                "weight": 0,
                "input": enabling_bitmaps(&e.guard, names.len()),
                "guard": guard,
                "label": guard,
            }])
        })
        .collect();
    let mut finals: Vec<&String> = (0..automaton.len())
        .filter(|&q| automaton.is_accepting(q as u32))
        .map(|q| &node_names[q])
        .collect();
    finals.sort();
    Ok(json!({
        "name": name,
        "props": prop_bits,
        "multi": false,
        "init": { "T0_init": 1 },
        "final": finals,
        "graph": { "nodes": nodes, "edges": edges },
        "tlc_atoms": atoms,
    }))
}

/// The Lomap structure as text in `format`.
pub fn write(value: &Value, format: LomapFormat) -> String {
    match format {
        LomapFormat::Json => {
            let mut text = serde_json::to_string_pretty(value).expect("JSON values serialize");
            text.push('\n');
            text
        }
        LomapFormat::Yaml => to_yaml(value),
    }
}

/// A YAML scalar: strings single-quoted (so that no name reads as a YAML 1.1 boolean or null),
/// numbers and Booleans plain.
fn yaml_scalar(v: &Value) -> String {
    match v {
        Value::String(s) => format!("'{}'", s.replace('\'', "''")),
        Value::Null => "null".to_string(),
        other => other.to_string(),
    }
}

/// A set of scalars, as PyYAML writes a Python set: `!!set` over a mapping to `null`.
fn yaml_set(out: &mut String, indent: &str, items: &[Value]) {
    if items.is_empty() {
        out.push_str(" !!set {}\n");
        return;
    }
    out.push_str(" !!set\n");
    for item in items {
        out.push_str(&format!("{indent}  {}: null\n", yaml_scalar(item)));
    }
}

/// A mapping of scalars, one key per line.
fn yaml_flat_map(out: &mut String, indent: &str, map: &Map<String, Value>) {
    if map.is_empty() {
        out.push_str(" {}\n");
        return;
    }
    out.push('\n');
    for (k, v) in map {
        let v = if v.as_object().is_some_and(Map::is_empty) { "{}".into() } else { yaml_scalar(v) };
        out.push_str(&format!("{indent}  {}: {v}\n", yaml_scalar(&json!(k))));
    }
}

/// The YAML document of a structure made by [`to_lomap`], in PyYAML's block style.
pub fn to_yaml(value: &Value) -> String {
    let empty = Map::new();
    let obj = value.as_object().unwrap_or(&empty);
    let field = |k: &str| obj.get(k).cloned().unwrap_or(Value::Null);
    let map_of = |v: &Value| v.as_object().cloned().unwrap_or_default();
    let mut out = String::from("!Fsa\n");
    out.push_str(&format!("name: {}\n", yaml_scalar(&field("name"))));
    out.push_str("props:");
    yaml_flat_map(&mut out, "", &map_of(&field("props")));
    out.push_str(&format!("multi: {}\n", yaml_scalar(&field("multi"))));
    out.push_str("init:");
    yaml_flat_map(&mut out, "", &map_of(&field("init")));
    out.push_str("final:");
    yaml_set(&mut out, "", field("final").as_array().map_or(&[][..], Vec::as_slice));
    let graph = field("graph");
    out.push_str("graph:\n  nodes:");
    yaml_flat_map(&mut out, "  ", &map_of(&graph["nodes"]));
    let edges = graph["edges"].as_array().cloned().unwrap_or_default();
    if edges.is_empty() {
        out.push_str("  edges: []\n");
    } else {
        out.push_str("  edges:\n");
    }
    for e in &edges {
        out.push_str(&format!("  - - {}\n", yaml_scalar(&e[0])));
        out.push_str(&format!("    - {}\n", yaml_scalar(&e[1])));
        out.push_str(&format!("    - weight: {}\n", yaml_scalar(&e[2]["weight"])));
        out.push_str("      input:");
        yaml_set(&mut out, "      ", e[2]["input"].as_array().map_or(&[][..], Vec::as_slice));
        out.push_str(&format!("      guard: {}\n", yaml_scalar(&e[2]["guard"])));
        out.push_str(&format!("      label: {}\n", yaml_scalar(&e[2]["label"])));
    }
    out.push_str("tlc_atoms:");
    yaml_flat_map(&mut out, "", &map_of(&field("tlc_atoms")));
    out
}

/// Whether a text is a Lomap file rather than an artifact: a YAML document (not JSON), or a
/// JSON object with `graph` and no `format` tag.
pub fn is_lomap(text: &str) -> bool {
    let t = text.trim_start();
    if !t.starts_with('{') {
        return t.starts_with("!Fsa")
            || t.starts_with("---")
            || t.starts_with("%YAML")
            || t.lines().any(|l| l.starts_with("graph:"));
    }
    serde_json::from_str::<Value>(t)
        .ok()
        .is_some_and(|v| v.get("graph").is_some() && v.get("format").is_none())
}

/// The most YAML nodes that aliases may add to a Lomap file beyond those written in it: the
/// loader copies an anchored node at each of its aliases, so nested aliases grow the document
/// exponentially (a few hundred bytes can stand for gigabytes, "billion laughs").
pub const MAX_ALIAS_NODES: u64 = 100_000;

/// Fails when the YAML's aliases would expand past [`MAX_ALIAS_NODES`] nodes. Counted on the
/// parser's events, in time linear in the text, before anything is copied; a text that does
/// not parse is left to the loader, which says where.
fn check_alias_expansion(text: &str) -> std::result::Result<(), String> {
    use yaml_rust2::parser::{Event, EventReceiver, Parser};
    #[derive(Default)]
    struct Count {
        /// Nodes as expanded so far (written ones and aliases' copies).
        nodes: u64,
        /// Nodes added by aliases.
        copied: u64,
        /// Each anchor's expanded size.
        size: std::collections::HashMap<usize, u64>,
        /// Open collections: (anchor, `nodes` at their start).
        open: Vec<(usize, u64)>,
    }
    impl EventReceiver for Count {
        fn on_event(&mut self, ev: Event) {
            match ev {
                Event::Scalar(_, _, anchor, _) => {
                    self.nodes += 1;
                    if anchor != 0 {
                        self.size.insert(anchor, 1);
                    }
                }
                Event::SequenceStart(anchor, _) | Event::MappingStart(anchor, _) => {
                    self.open.push((anchor, self.nodes));
                    self.nodes += 1;
                }
                Event::SequenceEnd | Event::MappingEnd => {
                    if let Some((anchor, start)) = self.open.pop() {
                        if anchor != 0 {
                            self.size.insert(anchor, self.nodes - start);
                        }
                    }
                }
                Event::Alias(anchor) => {
                    let n = self.size.get(&anchor).copied().unwrap_or(1);
                    self.nodes = self.nodes.saturating_add(n);
                    self.copied = self.copied.saturating_add(n);
                }
                _ => {}
            }
        }
    }
    let mut count = Count::default();
    // a syntax error is reported by the loader
    let _ = Parser::new_from_str(text).load(&mut count, true);
    if count.copied > MAX_ALIAS_NODES {
        return Err(format!(
            "the YAML's aliases (`*name`) expand to more than {MAX_ALIAS_NODES} nodes beyond \
             the {} written ones (nested aliases grow a document exponentially)",
            count.nodes.saturating_sub(count.copied).min(count.nodes)
        ));
    }
    Ok(())
}

/// A YAML node as a JSON value: mappings to objects (keys as their text), sets (mappings to
/// null) stay mappings, tuples become arrays.
fn yaml_to_json(y: &yaml_rust2::Yaml) -> Value {
    use yaml_rust2::Yaml;
    match y {
        // (an integer past i64, such as 2^63, is a YAML `Real` to yaml_rust2)
        Yaml::Real(r) => match r.parse::<u64>() {
            Ok(u) => json!(u),
            Err(_) => r.parse::<f64>().map_or(Value::Null, |f| json!(f)),
        },
        Yaml::Integer(i) => json!(i),
        Yaml::String(s) => json!(s),
        Yaml::Boolean(b) => json!(b),
        Yaml::Array(a) => Value::Array(a.iter().map(yaml_to_json).collect()),
        Yaml::Hash(h) => Value::Object(
            h.iter().map(|(k, v)| (node_text(&yaml_to_json(k)), yaml_to_json(v))).collect(),
        ),
        Yaml::Alias(_) | Yaml::Null | Yaml::BadValue => Value::Null,
    }
}

/// The text of a node name or key: a string as itself, a tuple as Python prints it.
fn node_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Array(items) => {
            let parts: Vec<String> = items.iter().map(node_text).collect();
            format!("({})", parts.join(", "))
        }
        other => other.to_string(),
    }
}

/// The members of a set written as a list, or as a mapping (a YAML `!!set`, or `{member: 1}`).
fn members(v: &Value) -> Option<Vec<Value>> {
    match v {
        Value::Array(a) => Some(a.clone()),
        Value::Object(m) => Some(m.keys().map(|k| json!(k)).collect()),
        _ => None,
    }
}

/// Reads a Lomap file (YAML or JSON): the atoms (ordered by their propositions' bits, named by
/// `tlc_atoms` where the file has it), and the automaton as an [`Nfa`] (Lomap's FSAs may be
/// nondeterministic or incomplete), with its initial states. `input` decides which valuations
/// enable an edge; a bitmap with bits no proposition has is an error.
pub fn from_lomap(source: &Arc<Source>) -> Result<(Vec<String>, Nfa)> {
    let bad = |path: &str, message: String| {
        Error::new(ErrorKind::BadArtifact, format!("{}: {path}: {message}", source.name()))
    };
    let text = source.text();
    let v: Value = if text.trim_start().starts_with('{') {
        serde_json::from_str(text).map_err(|e| bad("$", format!("malformed JSON: {e}")))?
    } else {
        check_alias_expansion(text).map_err(|m| bad("$", m))?;
        let docs = yaml_rust2::YamlLoader::load_from_str(text).map_err(|e| {
            let m = e.marker();
            bad(
                "$",
                format!(
                    "malformed YAML at line {}, column {}: {}",
                    m.line(),
                    m.col() + 1,
                    e.info()
                ),
            )
        })?;
        match docs.as_slice() {
            [doc] => yaml_to_json(doc),
            _ => return Err(bad("$", format!("{} YAML documents; expected one", docs.len()))),
        }
    };
    let props = v
        .get("props")
        .and_then(Value::as_object)
        .ok_or_else(|| bad("$.props", "missing: a mapping of proposition bits".into()))?;
    let mut by_bit: Vec<(u64, String)> = Vec::new();
    for (name, bit) in props {
        let path = format!("$.props.{name}");
        let b = match bit.as_u64() {
            Some(b) if b.is_power_of_two() => b,
            Some(b) => return Err(bad(&path, format!("`{b}` is not a power of two"))),
            // an integer that is not a u64: negative, or past 2^64 - 1
            None if bit.as_f64().is_some_and(|f| f.fract() == 0.0) => {
                return Err(bad(
                    &path,
                    format!(
                        "`{bit}` is out of range: a proposition's bit is a power of two from 1 \
                         to 2^63 (one bit of a 64-bit bitmap)"
                    ),
                ))
            }
            None => return Err(bad(&path, format!("`{bit}` is not a power of two"))),
        };
        by_bit.push((b, name.clone()));
    }
    by_bit.sort();
    if by_bit.windows(2).any(|w| w[0].0 == w[1].0) {
        return Err(bad("$.props", "two propositions share a bit".into()));
    }
    let atoms = v.get("tlc_atoms").and_then(Value::as_object);
    let names: Vec<String> = by_bit
        .iter()
        .map(|(_, p)| atoms.and_then(|a| a.get(p)).and_then(Value::as_str).unwrap_or(p).to_string())
        .collect();
    let graph = v.get("graph").ok_or_else(|| bad("$.graph", "missing".into()))?;
    let node_list: Vec<String> = match graph.get("nodes") {
        Some(Value::Object(m)) => m.keys().cloned().collect(),
        Some(Value::Array(a)) => a.iter().map(node_text).collect(),
        _ => {
            return Err(bad(
                "$.graph.nodes",
                "missing: a mapping of nodes to attributes (or a list of nodes)".into(),
            ))
        }
    };
    let mut index: HashMap<String, u32> = HashMap::new();
    for (i, name) in node_list.iter().enumerate() {
        if index.insert(name.clone(), i as u32).is_some() {
            return Err(bad(
                &format!("$.graph.nodes[{i}]"),
                format!("node `{name}` appears twice"),
            ));
        }
    }
    let node = |value: &Value, path: &str| -> Result<u32> {
        let name = node_text(value);
        index
            .get(&name)
            .copied()
            .ok_or_else(|| bad(path, format!("node `{name}` is not in $.graph.nodes")))
    };
    let init = v
        .get("init")
        .and_then(members)
        .ok_or_else(|| bad("$.init", "missing: a mapping {state: 1}".into()))?;
    let mut initial = Vec::new();
    for name in &init {
        initial.push(node(name, &format!("$.init.{}", node_text(name)))?);
    }
    if initial.is_empty() {
        return Err(bad("$.init", "no initial state".into()));
    }
    let mut accepting = vec![false; node_list.len()];
    let finals = v
        .get("final")
        .and_then(members)
        .ok_or_else(|| bad("$.final", "missing: a set of states".into()))?;
    for (i, f) in finals.iter().enumerate() {
        accepting[node(f, &format!("$.final[{i}]"))? as usize] = true;
    }
    let list = graph
        .get("edges")
        .and_then(Value::as_array)
        .ok_or_else(|| bad("$.graph.edges", "missing: a list of [u, v, attrs]".into()))?;
    let mut edges = Vec::new();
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
            .and_then(members)
            .ok_or_else(|| bad(&format!("{path}[2].input"), "missing: a set of bitmaps".into()))?;
        let mut bitmaps = Vec::new();
        for (j, b) in input.iter().enumerate() {
            let bitmap = b.as_u64().or_else(|| b.as_str().and_then(|s| s.parse().ok()));
            bitmaps.push(bitmap.ok_or_else(|| {
                bad(&format!("{path}[2].input[{j}]"), format!("`{b}` is not a bitmap"))
            })?);
        }
        edges.push((from, bitmaps, to, path));
    }
    let nfa = nfa_from_bitmaps(&by_bit, accepting, initial, &edges)
        .map_err(|(path, message)| bad(&path, message))?;
    Ok((names, nfa))
}

/// A Lomap file as [`crate::artifact::Artifact::imported`] takes it (`tlc import`, and
/// `import_lomap` in Python): one automaton named `lomap`, over the atoms of [`from_lomap`],
/// determinised (at most `max_states` states).
pub fn imported(
    source: &Arc<Source>,
    max_states: usize,
) -> Result<Vec<(String, Vec<String>, Automaton)>> {
    let (names, nfa) = from_lomap(source)?;
    Ok(vec![("lomap".to_string(), names, Automaton::new(&nfa.determinize(max_states)?))])
}

/// The imported automaton over letters: letter bit i is the i-th smallest proposition bit.
/// The other of the two places that touch letters. Errors are (JSON path, message).
fn nfa_from_bitmaps(
    by_bit: &[(u64, String)],
    accepting: Vec<bool>,
    initial: Vec<u32>,
    edges: &[(u32, Vec<u64>, u32, String)],
) -> std::result::Result<Nfa, (String, String)> {
    if by_bit.len() > MAX_ATOMS {
        return Err((
            "$.props".into(),
            format!("{} propositions; an automaton reads at most {MAX_ATOMS}", by_bit.len()),
        ));
    }
    let atoms = by_bit.len();
    let full = crate::automaton::full_mask(atoms);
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
    let mut out = Vec::new();
    for (from, bitmaps, to, path) in edges {
        let mut set = Letters::none(atoms);
        for (j, &b) in bitmaps.iter().enumerate() {
            let l = to_letter(b).ok_or_else(|| {
                (
                    format!("{path}[2].input[{j}]"),
                    format!("`{b}` is not a bitmap of the propositions"),
                )
            })?;
            set = set.or(&Cube::new(full, l).letters(atoms));
        }
        out.push((*from, set, *to));
    }
    Ok(Nfa { atoms: by_bit.len(), accepting, initial, edges: out })
}
