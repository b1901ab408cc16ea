//! Interchange: HOA output, Lomap-style round trips, and `tlc equiv`.

use std::path::Path;

use proptest::prelude::*;
use tlc::artifact::Artifact;
use tlc::automaton::{Automaton, DEFAULT_MAX_STATES};
use tlc::span::Source;

mod common;

fn compile(file: &str) -> Artifact {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs").join(file);
    let spec =
        tlc::load_spec(&Source::new(file, std::fs::read_to_string(path).unwrap()), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), true, DEFAULT_MAX_STATES).unwrap()
}

/// Lomap out and back in: determinised and minimised, the very same automaton.
fn lomap_round_trip(name: &str, a: &Automaton, names: &[String]) -> (Vec<String>, Automaton) {
    let text = serde_json::to_string(&tlc::lomap::to_lomap(name, a, names).unwrap()).unwrap();
    let (back_names, nfa) = tlc::lomap::from_lomap(&Source::new("x.json", text)).unwrap();
    (
        back_names,
        Automaton::new(&nfa.determinize(&tlc::automaton::Limits::new(DEFAULT_MAX_STATES)).unwrap()),
    )
}

#[test]
fn lomap_round_trips_the_fixtures() {
    for file in ["grid.tl", "particle.tl"] {
        let art = compile(file);
        for t in &art.tasks {
            let (names, back) = lomap_round_trip(&t.name, &t.automaton.automaton, &t.atom_names);
            assert_eq!(names, t.atom_names, "{file} {}", t.name);
            assert_eq!(&back, &t.automaton.automaton, "{file} {}", t.name);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn lomap_round_trips_random_formulas(text in common::formula()) {
        let spec = tlc::load_formula(&Source::new("<formula>", text.as_str())).unwrap();
        let art = Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap();
        let t = &art.tasks[0];
        let (names, back) = lomap_round_trip("main", &t.automaton.automaton, &t.atom_names);
        prop_assert_eq!(names, t.atom_names.clone());
        prop_assert_eq!(&back, &t.automaton.automaton, "{}", text);
    }
}

#[test]
fn lomap_layout() {
    let art = compile("grid.tl");
    let phi2 = &art.tasks[1];
    let v = tlc::lomap::to_lomap("phi2", &phi2.automaton.automaton, &phi2.atom_names).unwrap();
    assert_eq!(v["props"], serde_json::json!({"C": 1, "D": 2}));
    assert_eq!(v["init"], serde_json::json!({"T0_init": 1}));
    assert_eq!(v["final"], serde_json::json!(["accept_all"]));
    assert_eq!(v["multi"], false);
    assert_eq!(v["graph"]["nodes"], serde_json::json!(["T0_init", "T0_S1", "accept_all"]));
    assert_eq!(
        v["graph"]["edges"][1],
        serde_json::json!(["T0_init", "T0_S1", {"weight": 0, "input": [1], "guard": "(C && !D)", "label": "(C && !D)"}])
    );
    assert_eq!(v["graph"]["edges"][5][2]["guard"], "(1)");
}

#[test]
fn hoa_output_of_a_sequence() {
    let art = compile("grid.tl");
    let phi2 = &art.tasks[1];
    let text = tlc::hoa::to_hoa("phi2: F (C & F D)", &phi2.automaton.automaton, &phi2.atom_names);
    let expected = r#"HOA: v1
name: "phi2: F (C & F D)"
States: 3
Start: 0
AP: 2 "C" "D"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc complete
properties: deterministic terminal
--BODY--
State: 0
[!0] 0
[0&!1] 1
[0&1] 2
State: 1
[!1] 1
[1] 2
State: 2 {0}
[t] 2
--END--
"#;
    assert_eq!(text, expected);
    assert_eq!(tlc::hoa::quote("a \"b\" \\c"), r#""a \"b\" \\c""#);
}

/// The reward_machines project's `evaluate_dnf`, as that project defines it: `|`, then `&`,
/// then `!`, then `True`/`False`, then membership of a one-character name in the true ones.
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
fn single_letter_atoms_keep_their_names() {
    let names: Vec<String> = ["C", "D"].iter().map(|s| s.to_string()).collect();
    assert_eq!(tlc::reward_machine::letters(&names), (names.clone(), false));
    let long: Vec<String> = ["r11", "b"].iter().map(|s| s.to_string()).collect();
    assert_eq!(tlc::reward_machine::letters(&long).0, ["a", "b"]);
}

#[test]
fn reward_machines_read_as_the_automaton() {
    let art = compile("particle.tl");
    for t in &art.tasks {
        let a = &t.automaton.automaton;
        let text = tlc::reward_machine::to_reward_machine(a, &t.atom_names).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let strip = |l: &str| l.split('#').next().unwrap().trim().to_string();
        assert_eq!(strip(lines[0]), "0");
        let terminal: Vec<u32> = strip(lines[1])
            .trim_matches(['[', ']'])
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| s.trim().parse().unwrap())
            .collect();
        let (letters, mapped) = tlc::reward_machine::letters(&t.atom_names);
        assert!(mapped, "the particle task's atoms have names longer than one character");
        let edges: Vec<(u32, u32, String, u32)> = lines[2..]
            .iter()
            .map(|l| {
                let inner = l.strip_prefix('(').unwrap().strip_suffix("))").unwrap();
                let parts: Vec<&str> = inner.splitn(3, ',').collect();
                let (dnf, reward) = parts[2].rsplit_once(",ConstantRewardFunction(").unwrap();
                (
                    parts[0].parse().unwrap(),
                    parts[1].parse().unwrap(),
                    dnf.trim_matches('\'').to_string(),
                    reward.parse().unwrap(),
                )
            })
            .collect();
        for q in (0..a.len() as u32).filter(|q| !terminal.contains(q)) {
            for l in 0..1u64 << a.dfa().atoms() {
                let props: String = (0..letters.len())
                    .filter(|i| l >> i & 1 == 1)
                    .map(|i| letters[i].clone())
                    .collect();
                let hits: Vec<_> =
                    edges.iter().filter(|e| e.0 == q && evaluate_dnf(&e.2, &props)).collect();
                assert_eq!(hits.len(), 1, "{}: state {q}, letter {l}", t.name);
                assert_eq!(hits[0].1, a.dfa().step(q, l));
                assert_eq!(hits[0].3, u32::from(a.is_accepting(hits[0].1)));
            }
        }
        assert!(edges.iter().all(|e| !terminal.contains(&e.0)));
    }
}
