//! tlc's files as their clients read them. The clients cannot run here (Lomap's current source
//! is not installable, its 0.1.1 release is Python 2 only and has no FSA reader; reward_machines
//! needs its own environment), so this file re-implements, in its own words, the reading and
//! stepping rules of
//!
//! - Lomap (`lomap/classes/__init__.py`, `automata.py`): the PyYAML constructor for `!Fsa`
//!   (`name`, `props`, `multi`, `init`, `final` made a set, `graph.nodes` a mapping whose
//!   `.items()` become nodes, `graph.edges` a list of `[u, v, attrs]` added to a `DiGraph`, a
//!   repeated pair overwriting the first), `next_states` (the bitmap of the true propositions,
//!   tested with `in` against each out-edge's `input`), `add_trap_state` (for each node, the
//!   alphabet minus every out-edge's `input`, a set difference that fails on a list; a `trap`
//!   node with a `(1)` self-loop and an edge to it carrying what is left), and
//!   `get_guard_bitmap` (each proposition replaced by the set of symbols that contain it,
//!   `!p` by its complement, `(1)` by the alphabet, `&&`/`||` by set intersection/union, then
//!   evaluated as Python, which fails on any other name or operator);
//! - reward_machines (`reward_machines/reward_machine.py`, `reward_machine_utils.py`): the file
//!   read line by line with `eval`, lines out of terminal states skipped, every terminal target
//!   sent to `-1`, one entry per (u1, u2) pair, a step taking the first line whose DNF holds
//!   (`evaluate_dnf`: split on `|`, then `&`, then `!`, `True`/`False`, membership of a name in
//!   the string of true propositions), and falling off to `-1` when none does; `-1` is done; the
//!   reward is looked up by (u1, u2), so falling off pays what the line from u1 into a terminal
//!   state pays (0 only where u1 has no such line).
//!
//! Over corpus formulas (when `../shared` is there), random formulas, the fixture specs' tasks
//! and the edge cases (`true`, empty languages), every word's verdict must agree with tlc's:
//! the automaton's, which for the corpus and the edge cases is also checked against the
//! evaluator of `tlc check -e` on the word as a trajectory.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use tlc::artifact::Artifact;
use tlc::automaton::{shortest_difference, Automaton, DEFAULT_MAX_STATES};
use tlc::span::Source;

mod common;

/// One automaton to export: a label, its atoms and the automaton, and for a bare formula over
/// free propositions its spec, to judge words as `tlc check` does.
struct Case {
    label: String,
    names: Vec<String>,
    automaton: Automaton,
    spec: Option<tlc::logic::Spec>,
}

fn compiled(label: String, spec: &tlc::logic::Spec, flat: bool) -> Vec<Case> {
    let art = Artifact::compile(spec, &[], spec.root().unwrap(), flat, DEFAULT_MAX_STATES).unwrap();
    art.tasks
        .iter()
        .map(|t| Case {
            label: format!("{label}#{}", t.name),
            names: t.atom_names.clone(),
            automaton: t.automaton.automaton.clone(),
            spec: None,
        })
        .collect()
}

/// `../shared/oracle/spot/corpus/formulas.tsv`, or `None` with a one-line notice when
/// `../shared` is absent (a failure instead when `TLC_REQUIRE_SHARED=1`).
fn corpus() -> Option<String> {
    let shared = common::shared_dir()?;
    Some(std::fs::read_to_string(shared.join("oracle/spot/corpus/formulas.tsv")).unwrap())
}

/// Corpus formulas, random formulas, every task of the fixture specs (and their flat
/// compositions), and the edge cases; built once for all the tests of this file.
fn cases() -> &'static [Case] {
    static CASES: std::sync::OnceLock<Vec<Case>> = std::sync::OnceLock::new();
    CASES.get_or_init(build_cases)
}

fn build_cases() -> Vec<Case> {
    let mut out = Vec::new();
    let formula = |label: String, text: &str| {
        let spec = tlc::load_formula(&Source::new("<formula>", text)).unwrap();
        compiled(label, &spec, false)
    };
    // over free propositions only: judged by `tlc check`'s evaluator too
    let free = |label: String, text: &str| {
        let spec = tlc::load_formula(&Source::new("<formula>", text)).unwrap();
        let mut cases = compiled(label, &spec, false);
        cases[0].spec = Some(spec);
        cases
    };
    if let Some(tsv) = corpus() {
        for line in tsv.lines().filter(|l| !l.trim().is_empty()) {
            let cols: Vec<&str> = line.split('\t').collect();
            out.extend(free(format!("corpus {}", cols[0]), cols[2]));
        }
    }
    let mut runner = TestRunner::deterministic();
    for i in 0..120 {
        let text = common::formula().new_tree(&mut runner).unwrap().current();
        out.extend(formula(format!("random {i}: {text}"), &text));
    }
    for file in ["grid.tl", "grid_flat.tl", "particle.tl", "particle_flat.tl"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs").join(file);
        let spec = tlc::load_spec(&Source::new(file, std::fs::read_to_string(path).unwrap()), &[])
            .unwrap();
        out.extend(compiled(file.to_string(), &spec, true));
    }
    for text in ["true", "false", "X false", "F true", "a", "!a", "a & X false", "X X b"] {
        out.extend(free(format!("edge `{text}`"), text));
    }
    out
}

/// tlc's verdict on a word of letters (bit i: atom i is true): the one place this file reads
/// the automaton letter by letter.
fn tlc_accepts(a: &Automaton, word: &[u32]) -> bool {
    a.dfa().is_accepting(a.dfa().run(word.iter().map(|&l| u64::from(l))))
}

/// The verdict of `tlc check -e FORMULA` on the word as a trajectory: a free proposition's
/// column is 1 where it holds and -1 where it does not (a proposition the automaton does not
/// read, as in `a & X false`, is -1 throughout), plus one column no formula reads, so that a
/// formula without propositions still has a trajectory of the word's length.
fn tlc_check(spec: &tlc::logic::Spec, names: &[String], word: &[u32]) -> bool {
    let mut columns: Vec<String> = spec.vars().iter().map(|v| v.name.clone()).collect();
    let rows: Vec<Vec<f64>> = word
        .iter()
        .map(|l| {
            let mut row: Vec<f64> = columns
                .iter()
                .map(|c| match names.iter().position(|n| n == c) {
                    Some(i) if l >> i & 1 == 1 => 1.0,
                    _ => -1.0,
                })
                .collect();
            row.push(0.0);
            row
        })
        .collect();
    columns.push("_unread".to_string());
    let trace = tlc::eval::Trace::new(columns, &rows);
    let settings = tlc::eval::Settings::default();
    tlc::eval::evaluate(spec, spec.root().unwrap(), &trace, settings).unwrap().satisfied
}

/// tlc's verdict, checked against `tlc check`'s evaluator where the case has a spec.
fn verdict(case: &Case, word: &[u32]) -> bool {
    let accepts = tlc_accepts(&case.automaton, word);
    if let Some(spec) = &case.spec {
        assert_eq!(tlc_check(spec, &case.names, word), accepts, "{}: {word:?}", case.label);
    }
    accepts
}

fn random_words(rng: &mut StdRng, atoms: usize, count: usize) -> Vec<Vec<u32>> {
    (0..count)
        .map(|_| {
            let len = rng.gen_range(1..=8);
            (0..len).map(|_| rng.gen_range(0..(1u32 << atoms))).collect()
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// A YAML document as PyYAML's loader builds Python values from it.

/// The Python values PyYAML makes of Lomap's documents.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Py {
    None,
    Bool(bool),
    Int(i64),
    Str(String),
    Tuple(Vec<Py>),
    List(Vec<Py>),
    Set(BTreeSet<Py>),
    Dict(Vec<(Py, Py)>),
    /// A mapping tagged `!Fsa`: what Lomap's registered constructor receives.
    Fsa(Vec<(Py, Py)>),
}

impl Py {
    fn get(&self, key: &str) -> Option<&Py> {
        match self {
            Py::Dict(items) | Py::Fsa(items) => {
                items.iter().find(|(k, _)| *k == Py::Str(key.into())).map(|(_, v)| v)
            }
            _ => None,
        }
    }
}

/// PyYAML's (YAML 1.1) reading of a plain scalar.
fn plain_scalar(s: &str) -> Py {
    match s {
        "" | "~" | "null" | "Null" | "NULL" => Py::None,
        "true" | "True" | "TRUE" | "yes" | "Yes" | "YES" | "on" | "On" | "ON" => Py::Bool(true),
        "false" | "False" | "FALSE" | "no" | "No" | "NO" | "off" | "Off" | "OFF" => Py::Bool(false),
        _ => s.parse::<i64>().map_or_else(|_| Py::Str(s.to_string()), Py::Int),
    }
}

/// Builds Python values from the parser's events, keeping the tags that PyYAML acts on:
/// `!!set` (a set of the mapping's keys), `!!python/tuple`, and Lomap's `!Fsa`.
fn load_python(text: &str) -> Result<Py, String> {
    use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
    use yaml_rust2::scanner::{Marker, TScalarStyle};
    enum Frame {
        Seq(Option<String>, Vec<Py>),
        Map(Option<String>, Vec<Py>),
    }
    struct Builder {
        stack: Vec<Frame>,
        done: Vec<Py>,
        error: Option<String>,
    }
    impl Builder {
        fn push(&mut self, v: Py) {
            match self.stack.last_mut() {
                Some(Frame::Seq(_, items)) | Some(Frame::Map(_, items)) => items.push(v),
                None => self.done.push(v),
            }
        }
    }
    fn tag_text(tag: &Option<yaml_rust2::parser::Tag>) -> Option<String> {
        tag.as_ref().map(|t| format!("{}{}", t.handle, t.suffix))
    }
    impl MarkedEventReceiver for Builder {
        fn on_event(&mut self, ev: Event, _mark: Marker) {
            match ev {
                Event::SequenceStart(_, tag) => self.stack.push(Frame::Seq(tag_text(&tag), vec![])),
                Event::MappingStart(_, tag) => self.stack.push(Frame::Map(tag_text(&tag), vec![])),
                Event::SequenceEnd => {
                    let Some(Frame::Seq(tag, items)) = self.stack.pop() else { unreachable!() };
                    let v = match tag.as_deref() {
                        Some("tag:yaml.org,2002:python/tuple") => Py::Tuple(items),
                        None => Py::List(items),
                        Some(t) => {
                            self.error = Some(format!("could not determine a constructor for {t}"));
                            Py::None
                        }
                    };
                    self.push(v);
                }
                Event::MappingEnd => {
                    let Some(Frame::Map(tag, items)) = self.stack.pop() else { unreachable!() };
                    let mut pairs = Vec::new();
                    let mut it = items.into_iter();
                    while let (Some(k), Some(v)) = (it.next(), it.next()) {
                        pairs.push((k, v));
                    }
                    let v = match tag.as_deref() {
                        Some("tag:yaml.org,2002:set") => {
                            Py::Set(pairs.into_iter().map(|(k, _)| k).collect())
                        }
                        Some("!Fsa") => Py::Fsa(pairs),
                        None => Py::Dict(pairs),
                        Some(t) => {
                            self.error = Some(format!("could not determine a constructor for {t}"));
                            Py::None
                        }
                    };
                    self.push(v);
                }
                Event::Scalar(v, style, _, tag) => {
                    let value = match (tag_text(&tag).as_deref(), style) {
                        (Some("tag:yaml.org,2002:python/unicode"), _)
                        | (Some("tag:yaml.org,2002:str"), _) => Py::Str(v),
                        (None, TScalarStyle::Plain) => plain_scalar(&v),
                        (None, _) => Py::Str(v),
                        (Some(t), _) => {
                            self.error = Some(format!("could not determine a constructor for {t}"));
                            Py::None
                        }
                    };
                    self.push(value);
                }
                _ => {}
            }
        }
    }
    let mut b = Builder { stack: vec![], done: vec![], error: None };
    Parser::new_from_str(text).load(&mut b, true).map_err(|e| e.to_string())?;
    if let Some(e) = b.error {
        return Err(e);
    }
    b.done.pop().ok_or_else(|| "empty document".into())
}

// ---------------------------------------------------------------------------------------------
// Lomap's `Fsa`, as its constructor, `next_states`, `add_trap_state` and `get_guard_bitmap` use it.

/// A graph's edges: (u, v) → attrs.
type Edges = Vec<((Py, Py), Vec<(Py, Py)>)>;

struct LomapFsa {
    props: BTreeMap<String, u64>,
    init: Vec<Py>,
    final_: BTreeSet<Py>,
    nodes: Vec<Py>,
    /// (u, v) → attrs, in insertion order (a `DiGraph`: a repeated pair overwrites).
    edges: Edges,
}

fn attr<'a>(attrs: &'a [(Py, Py)], key: &str) -> Option<&'a Py> {
    attrs.iter().find(|(k, _)| *k == Py::Str(key.into())).map(|(_, v)| v)
}

impl LomapFsa {
    /// What `Fsa.load(path)` builds, or the Python error it raises.
    fn load(text: &str) -> Result<LomapFsa, String> {
        let data = load_python(text)?;
        if !matches!(data, Py::Fsa(_)) {
            return Err("the document is not tagged !Fsa: yaml.load gives a dict".into());
        }
        let mut props = BTreeMap::new();
        match data.get("props") {
            Some(Py::Dict(items)) => {
                for (k, v) in items {
                    let (Py::Str(k), Py::Int(b)) = (k, v) else {
                        return Err(format!("props: {k:?}: {v:?}"));
                    };
                    props.insert(k.clone(), *b as u64);
                }
            }
            other => return Err(format!("props is {other:?}")),
        }
        let init = match data.get("init") {
            Some(Py::Dict(items)) => items.iter().map(|(k, _)| k.clone()).collect(),
            other => return Err(format!("init: dict() of {other:?}")),
        };
        let final_ = match data.get("final") {
            Some(Py::Set(s)) => s.clone(),
            Some(Py::List(l)) => l.iter().cloned().collect(),
            other => return Err(format!("final: set() of {other:?}")),
        };
        let graph = data.get("graph").ok_or("KeyError: 'graph'")?;
        let nodes = match graph.get("nodes") {
            Some(Py::Dict(items)) => items.iter().map(|(k, _)| k.clone()).collect(),
            Some(Py::List(_)) => return Err("'list' object has no attribute 'items'".into()),
            None => vec![],
            other => return Err(format!("nodes: {other:?}")),
        };
        let mut edges: Edges = Vec::new();
        let Some(Py::List(list)) = graph.get("edges") else { return Err("edges".into()) };
        for e in list {
            let Py::List(parts) = e else { return Err(format!("edge {e:?}")) };
            let [u, v, Py::Dict(attrs)] = parts.as_slice() else {
                return Err(format!("edge {parts:?}"));
            };
            let key = (u.clone(), v.clone());
            match edges.iter_mut().find(|(k, _)| *k == key) {
                Some((_, old)) => *old = attrs.clone(),
                None => edges.push((key, attrs.clone())),
            }
        }
        Ok(LomapFsa { props, init, final_, nodes, edges })
    }

    fn alphabet(&self) -> BTreeSet<Py> {
        (0..1i64 << self.props.len()).map(Py::Int).collect()
    }

    /// `next_states(q, props)`.
    fn next_states(&self, q: &Py, true_props: &[&str]) -> Vec<Py> {
        let bitmap = true_props
            .iter()
            .map(|p| self.props.get(*p).copied().unwrap_or(0))
            .fold(0, |a, b| a | b);
        let symbol = Py::Int(bitmap as i64);
        self.edges
            .iter()
            .filter(|((u, _), attrs)| {
                *u == *q
                    && match attr(attrs, "input") {
                        Some(Py::Set(s)) => s.contains(&symbol),
                        Some(Py::List(l)) => l.contains(&symbol),
                        _ => false,
                    }
            })
            .map(|((_, v), _)| v.clone())
            .collect()
    }

    /// Runs the word from the initial states; accepts when a final state is reached at the end.
    fn accepts(&self, word: &[Vec<&str>]) -> bool {
        let mut current: BTreeSet<Py> = self.init.iter().cloned().collect();
        for letter in word {
            current = current.iter().flat_map(|q| self.next_states(q, letter)).collect();
        }
        current.iter().any(|q| self.final_.contains(q))
    }

    /// `add_trap_state()`: whether a trap was added, or the TypeError it raises.
    fn add_trap_state(&mut self) -> Result<bool, String> {
        let alphabet = self.alphabet();
        let mut added = false;
        let trap = Py::Str("trap".into());
        for s in self.nodes.clone() {
            let mut rem = alphabet.clone();
            for ((u, _), attrs) in &self.edges {
                if *u != s {
                    continue;
                }
                match attr(attrs, "input") {
                    Some(Py::Set(input)) => rem = rem.difference(input).cloned().collect(),
                    _ => return Err("unsupported operand type(s) for -=: 'set' and 'list'".into()),
                }
            }
            if !rem.is_empty() {
                if !added {
                    self.nodes.push(trap.clone());
                    self.edges.push((
                        (trap.clone(), trap.clone()),
                        vec![(Py::Str("input".into()), Py::Set(alphabet.clone()))],
                    ));
                    added = true;
                }
                self.edges.push(((s, trap.clone()), vec![(Py::Str("input".into()), Py::Set(rem))]));
            }
        }
        Ok(added)
    }

    /// `get_guard_bitmap(guard)`, or the Python error its `eval` raises.
    fn guard_bitmap(&self, guard: &str) -> Result<BTreeSet<i64>, String> {
        let all: BTreeSet<i64> = (0..1i64 << self.props.len()).collect();
        let mut tokens = Vec::new();
        let mut rest = guard.trim();
        while !rest.is_empty() {
            let (tok, len) = if rest.starts_with("(1)") {
                ("(1)".to_string(), 3)
            } else if rest.starts_with("(0)") {
                ("(0)".to_string(), 3)
            } else if rest.starts_with("&&") || rest.starts_with("||") {
                (rest[..2].to_string(), 2)
            } else if rest.starts_with(['(', ')', '!']) {
                (rest[..1].to_string(), 1)
            } else {
                let len = rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                if len == 0 {
                    return Err(format!("SyntaxError at `{rest}`"));
                }
                (rest[..len].to_string(), len)
            };
            tokens.push(tok);
            rest = rest[len..].trim_start();
        }
        struct P<'a> {
            t: &'a [String],
            i: usize,
            fsa: &'a LomapFsa,
            all: &'a BTreeSet<i64>,
        }
        impl P<'_> {
            fn or(&mut self) -> Result<BTreeSet<i64>, String> {
                let mut v = self.and()?;
                while self.t.get(self.i).is_some_and(|t| t == "||") {
                    self.i += 1;
                    v = v.union(&self.and()?).copied().collect();
                }
                Ok(v)
            }
            fn and(&mut self) -> Result<BTreeSet<i64>, String> {
                let mut v = self.atom()?;
                while self.t.get(self.i).is_some_and(|t| t == "&&") {
                    self.i += 1;
                    v = v.intersection(&self.atom()?).copied().collect();
                }
                Ok(v)
            }
            fn prop(&self, name: &str) -> Result<BTreeSet<i64>, String> {
                let bit = *self.fsa.props.get(name).ok_or(format!("NameError: {name}"))? as i64;
                Ok(self.all.iter().copied().filter(|s| s & bit != 0).collect())
            }
            fn atom(&mut self) -> Result<BTreeSet<i64>, String> {
                let t = self.t.get(self.i).ok_or("SyntaxError: unexpected end")?.clone();
                self.i += 1;
                match t.as_str() {
                    "(1)" => Ok(self.all.clone()),
                    "(0)" => Ok(BTreeSet::new()),
                    "(" => {
                        let v = self.or()?;
                        if self.t.get(self.i).map(String::as_str) != Some(")") {
                            return Err("SyntaxError: expected )".into());
                        }
                        self.i += 1;
                        Ok(v)
                    }
                    // Lomap rewrites `!` only in front of a proposition
                    "!" => {
                        let name = self.t.get(self.i).ok_or("SyntaxError: `!`")?.clone();
                        self.i += 1;
                        let with = self.prop(&name)?;
                        Ok(self.all.difference(&with).copied().collect())
                    }
                    name => self.prop(name),
                }
            }
        }
        let mut p = P { t: &tokens, i: 0, fsa: self, all: &all };
        let v = p.or()?;
        if p.i != tokens.len() {
            return Err(format!("SyntaxError in `{guard}`"));
        }
        Ok(v)
    }
}

/// The true propositions of a letter, by the names a client uses.
fn true_names(letter: u32, names: &[String]) -> Vec<&str> {
    (0..names.len()).filter(|i| letter >> i & 1 == 1).map(|i| names[i].as_str()).collect()
}

#[test]
fn lomap_loads_every_tlc_lomap_file_and_agrees_on_every_word() {
    let mut rng = StdRng::seed_from_u64(12);
    let (mut files, mut words, mut trapped) = (0, 0, 0);
    for case in cases() {
        let value = tlc::lomap::to_lomap(&case.label, &case.automaton, &case.names).unwrap();
        let text = tlc::lomap::write(&value, tlc::lomap::LomapFormat::Yaml);
        let mut fsa =
            LomapFsa::load(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", case.label));
        files += 1;
        let props = tlc::lomap::proposition_names(&case.names);
        assert_eq!(
            fsa.props.keys().cloned().collect::<BTreeSet<_>>(),
            props.iter().cloned().collect()
        );
        // each edge's guard, evaluated as Lomap evaluates guards, enables exactly its input
        for (_, attrs) in &fsa.edges {
            let Some(Py::Str(guard)) = attr(attrs, "guard") else {
                panic!("{}: guard", case.label)
            };
            let Some(Py::Set(input)) = attr(attrs, "input") else {
                panic!("{}: input", case.label)
            };
            let from_guard =
                fsa.guard_bitmap(guard).unwrap_or_else(|e| panic!("{}: {e}", case.label));
            let input: BTreeSet<i64> =
                input.iter().map(|p| if let Py::Int(i) = p { *i } else { -1 }).collect();
            assert_eq!(from_guard, input, "{}: guard `{guard}`", case.label);
        }
        let ws = random_words(&mut rng, case.names.len(), 20);
        for w in &ws {
            let letters: Vec<Vec<&str>> = w.iter().map(|&l| true_names(l, &props)).collect();
            assert_eq!(fsa.accepts(&letters), verdict(case, w), "{}: {w:?}", case.label);
            words += 1;
        }
        // tlc's FSA is complete: add_trap_state finds nothing to add
        assert_eq!(fsa.add_trap_state(), Ok(false), "{}", case.label);
        // without tlc's trap (as Lomap's own FSAs come), add_trap_state completes it again
        let trap = Py::Str("trap".into());
        if fsa.nodes.contains(&trap) {
            fsa.nodes.retain(|n| *n != trap);
            fsa.edges.retain(|((u, v), _)| *u != trap && *v != trap);
            assert_eq!(fsa.add_trap_state(), Ok(true), "{}", case.label);
            for w in &ws {
                let letters: Vec<Vec<&str>> = w.iter().map(|&l| true_names(l, &props)).collect();
                assert_eq!(fsa.accepts(&letters), verdict(case, w), "{}", case.label);
            }
            trapped += 1;
        }
    }
    eprintln!("Lomap: {files} of {files} files load, {words} of {words} words agree, add_trap_state restored {trapped} traps");
}

#[test]
fn lomap_files_read_back_and_the_json_mirror_is_the_same_structure() {
    for case in cases() {
        let value = tlc::lomap::to_lomap(&case.label, &case.automaton, &case.names).unwrap();
        for format in [tlc::lomap::LomapFormat::Yaml, tlc::lomap::LomapFormat::Json] {
            let text = tlc::lomap::write(&value, format);
            let (names, nfa) = tlc::lomap::from_lomap(&Source::new("x", text.as_str()))
                .unwrap_or_else(|e| panic!("{}: {}", case.label, e.render()));
            assert_eq!(names, case.names, "{}", case.label);
            let back = Automaton::new(&nfa.determinize(DEFAULT_MAX_STATES).unwrap());
            assert_eq!(back, case.automaton, "{} ({format:?})", case.label);
        }
    }
}

/// A Python value as PyYAML's dumper writes it, block style, keys sorted (its defaults).
fn pyyaml_dump(v: &Py, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    let scalar = |v: &Py| match v {
        Py::None => "null".to_string(),
        Py::Bool(b) => if *b { "true" } else { "false" }.to_string(),
        Py::Int(i) => i.to_string(),
        // names like `T0_init`, `(a && !b)` are plain; quote what would read otherwise
        Py::Str(s)
            if plain_scalar(s) == Py::Str(s.clone())
                && !s.contains(": ")
                && !s.starts_with(['!', '&', '*', '[', '{', '\'']) =>
        {
            s.clone()
        }
        Py::Str(s) => format!("'{}'", s.replace('\'', "''")),
        other => panic!("not a scalar: {other:?}"),
    };
    match v {
        Py::Set(s) if s.is_empty() => out.push_str(" !!set {}\n"),
        Py::Dict(items) if items.is_empty() => out.push_str(" {}\n"),
        Py::List(items) if items.is_empty() => out.push_str(" []\n"),
        Py::Dict(items) | Py::Fsa(items) => {
            let mut items = items.clone();
            items.sort();
            out.push('\n');
            for (k, val) in items {
                out.push_str(&format!("{pad}{}:", scalar(&k)));
                pyyaml_dump(&val, indent + 2, out);
            }
        }
        Py::Set(s) => {
            out.push_str(" !!set\n");
            for k in s {
                out.push_str(&format!("{pad}{}: null\n", scalar(k)));
            }
        }
        Py::List(items) => {
            out.push('\n');
            for item in items {
                out.push_str(&format!("{pad}-"));
                pyyaml_dump(item, indent + 2, out);
            }
        }
        other => out.push_str(&format!(" {}\n", scalar(other))),
    }
}

/// The FSA that Lomap itself would save for `case`: its own state names (never-claim style,
/// in another numbering), its own proposition order and bits, and no trap state (Lomap's FSAs
/// from Spot's never claims leave it out), written by PyYAML.
fn lomap_written(case: &Case, rng: &mut StdRng) -> String {
    let a = &case.automaton;
    let mut order: Vec<usize> = (0..case.names.len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.gen_range(0..=i));
    }
    // proposition of atom i gets bit 2^order[i]
    let name = |q: u32| -> Py {
        if q == 0 {
            Py::Str("T0_init".into())
        } else if a.is_accepting(q) {
            Py::Str(format!("accept_S{}", q + 10))
        } else {
            Py::Str(format!("T0_S{}", q + 10))
        }
    };
    // the trap is left out, unless it is the initial state (an empty language)
    let trap = a.trap().filter(|&t| t != 0);
    let props = Py::Dict(
        case.names
            .iter()
            .enumerate()
            .map(|(i, n)| (Py::Str(n.clone()), Py::Int(1 << order[i])))
            .collect(),
    );
    let nodes = Py::Dict(
        (0..a.len() as u32)
            .filter(|&q| Some(q) != trap)
            .map(|q| (name(q), Py::Dict(vec![])))
            .collect(),
    );
    let mut edges = Vec::new();
    for e in a.edges() {
        if Some(e.to) == trap || Some(e.from) == trap {
            continue;
        }
        let input: BTreeSet<Py> = tlc::lomap::enabling_bitmaps(&e.guard, case.names.len())
            .into_iter()
            .map(|b| {
                let mut m = 0i64;
                for (i, &o) in order.iter().enumerate() {
                    if b >> i & 1 == 1 {
                        m |= 1 << o;
                    }
                }
                Py::Int(m)
            })
            .collect();
        edges.push(Py::List(vec![
            name(e.from),
            name(e.to),
            Py::Dict(vec![
                (Py::Str("weight".into()), Py::Int(0)),
                (Py::Str("input".into()), Py::Set(input)),
                (Py::Str("guard".into()), Py::Str("(guard)".into())),
                (Py::Str("label".into()), Py::Str("(guard)".into())),
            ]),
        ]));
    }
    let finals: BTreeSet<Py> =
        (0..a.len() as u32).filter(|&q| a.is_accepting(q)).map(name).collect();
    let doc = Py::Fsa(vec![
        (Py::Str("name".into()), Py::Str(format!("FSA corresponding to formula: {}", case.label))),
        (Py::Str("props".into()), props),
        (Py::Str("multi".into()), Py::Bool(false)),
        (Py::Str("init".into()), Py::Dict(vec![(name(0), Py::Int(1))])),
        (Py::Str("final".into()), Py::Set(finals)),
        (
            Py::Str("graph".into()),
            Py::Dict(vec![
                (Py::Str("edges".into()), Py::List(edges)),
                (Py::Str("nodes".into()), nodes),
            ]),
        ),
    ]);
    let mut out = String::from("!Fsa");
    pyyaml_dump(&doc, 0, &mut out);
    out
}

#[test]
fn tlc_imports_fsas_that_lomap_wrote_and_they_are_equivalent() {
    let mut rng = StdRng::seed_from_u64(7);
    let (mut files, mut equivalent) = (0, 0);
    for case in cases() {
        let text = lomap_written(case, &mut rng);
        // Lomap itself reads it back
        let fsa = LomapFsa::load(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", case.label));
        assert_eq!(fsa.props.len(), case.names.len());
        let (names, nfa) = tlc::lomap::from_lomap(&Source::new("lomap.yaml", text.as_str()))
            .unwrap_or_else(|e| panic!("{}: {}\n{text}", case.label, e.render()));
        files += 1;
        let dfa = nfa.determinize(DEFAULT_MAX_STATES).unwrap();
        let (_, word) = shortest_difference(&dfa, &names, case.automaton.dfa(), &case.names);
        assert_eq!(word, None, "{}: not equivalent\n{text}", case.label);
        equivalent += 1;
    }
    eprintln!("tlc import: {equivalent} of {files} Lomap-written FSAs equivalent");
}

/// What PyYAML writes for an `Fsa` saved by Lomap under Python 2 (flow style for leaf
/// collections, the default then), with a tuple-named node and a `!!python/unicode` name.
const PYTHON2_STYLE: &str = "!Fsa
final: !!set {accept_all: null}
graph:
  edges:
  - - T0_init
    - accept_all
    - {guard: (a), input: !!set {1: null, 3: null}, label: (a), weight: 0}
  - - T0_init
    - !!python/tuple [q, 1]
    - {guard: (!a), input: !!set {0: null, 2: null}, label: (!a), weight: 0}
  - - !!python/tuple [q, 1]
    - accept_all
    - {guard: (b), input: !!set {2: null, 3: null}, label: (b), weight: 0}
  - - accept_all
    - accept_all
    - {guard: (1), input: !!set {0: null, 1: null, 2: null, 3: null}, label: (1), weight: 0}
  nodes:
    T0_init: {}
    accept_all: {}
    ? !!python/tuple [q, 1]
    : {}
init: {T0_init: 1}
multi: false
name: !!python/unicode 'FSA corresponding to formula: F a | X b'
props: {a: 1, b: 2}
";

#[test]
fn python2_era_lomap_yaml_reads() {
    let fsa = LomapFsa::load(PYTHON2_STYLE).unwrap();
    assert_eq!(fsa.nodes.len(), 3);
    let (names, nfa) = tlc::lomap::from_lomap(&Source::new("old.yaml", PYTHON2_STYLE)).unwrap();
    assert_eq!(names, ["a", "b"]);
    let spec = tlc::load_formula(&Source::new("f", "a | X b")).unwrap();
    let case = &compiled("a | X b".into(), &spec, false)[0];
    let (_, word) = shortest_difference(
        &nfa.determinize(DEFAULT_MAX_STATES).unwrap(),
        &names,
        case.automaton.dfa(),
        &case.names,
    );
    assert_eq!(word, None);
    // nodes as a list (tlc's earlier JSON) still read
    let old = r#"{"name": "x", "props": {"a": 1}, "multi": false, "init": {"0": 1}, "final": ["1"],
        "graph": {"nodes": ["0", "1"], "edges": [["0", "1", {"input": [1]}], ["1", "1", {"input": [0, 1]}]]}}"#;
    let (names, _) = tlc::lomap::from_lomap(&Source::new("old.json", old)).unwrap();
    assert_eq!(names, ["a"]);
}

#[test]
fn lomap_propositions_are_python_identifiers_with_the_atoms_recorded() {
    let names: Vec<String> = ["(abs(x - 1) + abs(y - 1) < 1.5)", "p0", "if", "B", "self"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(tlc::lomap::proposition_names(&names), ["p0_", "p0", "p2", "B", "p4"]);
    let spec = tlc::load_formula(&Source::new("f", "F (x < 3) & F b")).unwrap();
    let case = &compiled("f".into(), &spec, false)[0];
    let value = tlc::lomap::to_lomap("f", &case.automaton, &case.names).unwrap();
    let text = tlc::lomap::write(&value, tlc::lomap::LomapFormat::Yaml);
    assert!(text.starts_with("!Fsa\n"), "{text}");
    assert!(text.contains("tlc_atoms:\n  'b': 'b'\n  'p0': '(x < 3)'\n"), "{text}");
    // the limit is checked on the atom names, before any letter is listed (tlc's automata
    // read at most 12 atoms today; the limit is for the symbolic alphabets to come)
    let many: Vec<String> = (0..17).map(|i| format!("a{i}")).collect();
    let err = tlc::lomap::to_lomap("f", &case.automaton, &many).unwrap_err();
    assert!(err.message().contains("at most 16 atoms"), "{}", err.render());
}

// ---------------------------------------------------------------------------------------------
// reward_machines' `RewardMachine`.

/// What `RewardMachine(file)` holds: the initial state, and for each non-terminal state its
/// lines in file order (target, DNF, reward), one per target, terminal targets as -1.
struct RewardMachine {
    u0: i64,
    delta: BTreeMap<i64, Vec<(i64, String, i64)>>,
}

/// Python's `eval` of the few forms these files use: an int, a list of ints, or a tuple
/// `(int, int, 'str', ConstantRewardFunction(int))`, with a `# comment` after.
fn eval_line(line: &str) -> Result<Vec<String>, String> {
    let code = line.split('#').next().unwrap().trim();
    if code.is_empty() {
        return Err("SyntaxError: unexpected EOF while parsing".into());
    }
    Ok(vec![code.to_string()])
}

impl RewardMachine {
    fn load(text: &str) -> Result<RewardMachine, String> {
        let lines: Vec<&str> = text.lines().map(str::trim_end).collect();
        let int = |s: &str| s.trim().parse::<i64>().map_err(|e| format!("`{s}`: {e}"));
        let u0 = int(&eval_line(lines.first().ok_or("IndexError")?)?[0])?;
        let list = eval_line(lines.get(1).ok_or("IndexError")?)?[0].clone();
        let inner = list.strip_prefix('[').and_then(|l| l.strip_suffix(']')).ok_or("list")?;
        let terminal: Vec<i64> =
            inner.split(',').filter(|s| !s.trim().is_empty()).map(int).collect::<Result<_, _>>()?;
        let mut delta: BTreeMap<i64, Vec<(i64, String, i64)>> = BTreeMap::new();
        for line in &lines[2..] {
            let code = eval_line(line)?[0].clone();
            let inner = code.strip_prefix('(').and_then(|c| c.strip_suffix(')')).ok_or("tuple")?;
            let mut parts = inner.splitn(3, ',');
            let u1 = int(parts.next().ok_or("u1")?)?;
            let mut u2 = int(parts.next().ok_or("u2")?)?;
            let rest = parts.next().ok_or("dnf")?.trim();
            let rest = rest.strip_prefix('\'').ok_or("quote")?;
            let (dnf, rest) = rest.split_once('\'').ok_or("quote")?;
            let reward = rest
                .trim()
                .strip_prefix(",ConstantRewardFunction(")
                .and_then(|r| r.strip_suffix(')'))
                .ok_or(format!("reward in `{rest}`"))?;
            let reward = int(reward)?;
            if terminal.contains(&u1) {
                continue;
            }
            if terminal.contains(&u2) {
                u2 = -1;
            }
            let out = delta.entry(u1).or_default();
            match out.iter_mut().find(|(t, _, _)| *t == u2) {
                Some(entry) => *entry = (u2, dnf.to_string(), reward),
                None => out.push((u2, dnf.to_string(), reward)),
            }
        }
        Ok(RewardMachine { u0, delta })
    }

    /// `step(u1, true_props)`: (u2, reward, done), or the KeyError it raises. The target is the
    /// first line whose DNF holds, else -1 (falling off); the reward is the one stored for
    /// (u1, u2), whichever way u2 was reached, else 0.
    fn step(&self, u1: i64, true_props: &str) -> Result<(i64, i64, bool), String> {
        assert_ne!(u1, -1, "the RM was set to a terminal state!");
        let lines = self.delta.get(&u1).ok_or(format!("KeyError: {u1}"))?;
        let u2 = lines
            .iter()
            .find(|(_, dnf, _)| evaluate_dnf(dnf, true_props))
            .map_or(-1, |(u2, _, _)| *u2);
        let reward = lines.iter().find(|(t, _, _)| *t == u2).map_or(0, |(_, _, r)| *r);
        Ok((u2, reward, u2 == -1))
    }

    /// The verdict on a word: accepted iff the episode ends with reward 1.
    fn accepts(&self, word: &[String]) -> Result<bool, String> {
        let mut u = self.u0;
        for props in word {
            let (u2, reward, done) = self.step(u, props)?;
            if done {
                return Ok(reward == 1);
            }
            assert_eq!(reward, 0, "a reward before the end");
            u = u2;
        }
        Ok(false)
    }
}

/// `evaluate_dnf`, as that project defines it: `|`, then `&`, then `!`, then `True`/`False`,
/// then membership of the name in the string of true propositions.
fn evaluate_dnf(formula: &str, true_props: &str) -> bool {
    if formula.contains('|') {
        return formula.split('|').any(|f| evaluate_dnf(f, true_props));
    }
    if formula.contains('&') {
        return formula.split('&').all(|f| evaluate_dnf(f, true_props));
    }
    if let Some(rest) = formula.strip_prefix('!') {
        return !evaluate_dnf(rest, true_props);
    }
    match formula {
        "True" => true,
        "False" => false,
        _ => true_props.contains(formula),
    }
}

#[test]
fn reward_machines_agree_with_tlc_on_every_word() {
    let mut rng = StdRng::seed_from_u64(3);
    let (mut files, mut words, mut special) = (0, 0, 0);
    for case in cases() {
        let text = tlc::reward_machine::to_reward_machine(&case.automaton, &case.names).unwrap();
        let rm =
            RewardMachine::load(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", case.label));
        files += 1;
        // every state the class keeps has a line out and its targets are known, so that
        // `add_reward_shaping` (value iteration) runs
        for lines in rm.delta.values() {
            assert!(!lines.is_empty());
            assert!(lines.iter().all(|(t, _, _)| *t == -1 || rm.delta.contains_key(t)), "{text}");
        }
        let a = &case.automaton;
        if a.is_accepting(0) || a.trap() == Some(0) {
            special += 1;
        }
        let (short, _) = tlc::reward_machine::letters(&case.names).unwrap();
        for w in random_words(&mut rng, case.names.len(), 20) {
            let props: Vec<String> = w.iter().map(|&l| true_names(l, &short).concat()).collect();
            let got = rm.accepts(&props).unwrap_or_else(|e| panic!("{}: {e}\n{text}", case.label));
            assert_eq!(got, verdict(case, &w), "{}: {w:?}\n{text}", case.label);
            words += 1;
        }
    }
    assert!(special >= 4, "the edge cases are covered");
    eprintln!("reward_machines: {files} files load, {words} of {words} words agree ({special} initially accepting or empty)");
}

#[test]
fn reward_machine_layout() {
    let spec = tlc::load_formula(&Source::new("f", "F (c & F d)")).unwrap();
    let case = &compiled("f".into(), &spec, false)[0];
    let text = tlc::reward_machine::to_reward_machine(&case.automaton, &case.names).unwrap();
    assert_eq!(
        text,
        "0 # initial state\n\
         [2] # terminal states: the accepting one\n\
         (0,0,'!c',ConstantRewardFunction(0))\n\
         (0,1,'c&!d',ConstantRewardFunction(0))\n\
         (0,2,'c&d',ConstantRewardFunction(1))\n\
         (1,1,'!d',ConstantRewardFunction(0))\n\
         (1,2,'d',ConstantRewardFunction(1))\n"
    );
    // the trap is a sink paid 0, not left out: falling off from state 0, which has a line into
    // the accepting state, would be paid that line's 1
    let spec = tlc::load_formula(&Source::new("f", "a & X b")).unwrap();
    let case = &compiled("f".into(), &spec, false)[0];
    let text = tlc::reward_machine::to_reward_machine(&case.automaton, &case.names).unwrap();
    let trap = case.automaton.trap().unwrap();
    assert!(text.starts_with(&format!("0 # initial state; trap: {trap}\n")), "{text}");
    assert!(
        text.contains(&format!("({trap},{trap},'True',ConstantRewardFunction(0))\n")),
        "{text}"
    );
    let rm = RewardMachine::load(&text).unwrap();
    assert_eq!(rm.accepts(&["a".into(), "".into(), "b".into()]), Ok(false));
    let spec = tlc::load_formula(&Source::new("f", "X false")).unwrap();
    let case = &compiled("f".into(), &spec, false)[0];
    let text = tlc::reward_machine::to_reward_machine(&case.automaton, &case.names).unwrap();
    assert_eq!(
        text,
        "0 # initial state; trap: 0\n[] # terminal states: none, the language is empty\n\
         (0,0,'True',ConstantRewardFunction(0))\n"
    );
    // tlc's `true` does not start in an accepting state (a trajectory has at least one state):
    // its one line enters the terminal state on the first step
    let spec = tlc::load_formula(&Source::new("f", "true")).unwrap();
    let case = &compiled("f".into(), &spec, false)[0];
    let text = tlc::reward_machine::to_reward_machine(&case.automaton, &case.names).unwrap();
    assert!(text.ends_with("\n(0,1,'True',ConstantRewardFunction(1))\n"), "{text}");
    let names = vec!["a".to_string()];
    // an artifact whose initial state accepts
    let top = tlc::automaton::Guard::from_cubes(vec![tlc::automaton::Cube::top()]);
    let edge = tlc::automaton::Edge { from: 0, to: 0, guard: top };
    let all = Automaton::from_edges(1, vec![true], vec![edge], &names).unwrap();
    let text = tlc::reward_machine::to_reward_machine(&all, &names).unwrap();
    assert_eq!(
        text,
        "0 # initial state\n[1] # terminal states (the initial state accepts: any first step \
         does)\n(0,1,'True',ConstantRewardFunction(1))\n"
    );
    let rm = RewardMachine::load(&text).unwrap();
    assert_eq!(rm.accepts(&["".to_string()]), Ok(true));
    assert!(tlc_accepts(&all, &[0]));
    // a finite-word DFA whose accepting state is left again cannot be a reward machine
    let leaves =
        Automaton::new(&tlc::automaton::Dfa::from_table(1, &[1, 1, 0, 0], vec![false, true]));
    let err = tlc::reward_machine::to_reward_machine(&leaves, &names).unwrap_err();
    assert!(err.message().contains("absorbing"), "{}", err.render());
    let names: Vec<String> = ["C", "D"].iter().map(|s| s.to_string()).collect();
    assert_eq!(tlc::reward_machine::letters(&names).unwrap(), (names.clone(), false));
    let long: Vec<String> = ["r11", "b"].iter().map(|s| s.to_string()).collect();
    assert_eq!(tlc::reward_machine::letters(&long).unwrap().0, ["a", "b"]);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 1500, ..Default::default() })]

    /// tlc's Lomap files, YAML or JSON, with random edits: read, or refused with an error that
    /// renders, never a panic.
    #[test]
    fn the_lomap_reader_never_panics(
        case in 0usize..40,
        json in proptest::bool::ANY,
        edits in proptest::collection::vec((0.0f64..1.0, 0usize..6, proptest::sample::select(vec![
            "", ":", "- ", "!!set", "{", "}", "[", "]", "'", "\n  ", "\n", "null", "-1", "1.5",
            "99999999999999999999", "4096", "\"", ",", "? ", "&a", "*a", "!!python/tuple [q, 1]",
        ])), 0..6),
    ) {
        let case = &cases()[case % cases().len()];
        let value = tlc::lomap::to_lomap(&case.label, &case.automaton, &case.names).unwrap();
        let format = if json { tlc::lomap::LomapFormat::Json } else { tlc::lomap::LomapFormat::Yaml };
        let mut text = tlc::lomap::write(&value, format);
        for (at, cut, insert) in edits {
            let i = ((text.len() as f64) * at) as usize;
            let j = (i + cut).min(text.len());
            if text.is_char_boundary(i) && text.is_char_boundary(j) {
                text.replace_range(i..j, insert);
            }
        }
        match tlc::lomap::from_lomap(&Source::new("fuzz.yaml", text.as_str())) {
            Ok((_, nfa)) => {
                if let Err(e) = nfa.determinize(2000) {
                    let _ = e.render();
                }
            }
            Err(e) => {
                let _ = e.render();
            }
        }
    }
}
