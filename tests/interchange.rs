//! Interchange: HOA output and Lomap round trips (the clients' own reading rules are in
//! `tests/clients.rs`).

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
    (back_names, Automaton::new(&nfa.determinize(DEFAULT_MAX_STATES).unwrap()))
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
    assert_eq!(
        v["graph"]["nodes"],
        serde_json::json!({"T0_init": {}, "T0_S1": {}, "accept_all": {}})
    );
    assert_eq!(v["tlc_atoms"], serde_json::json!({"C": "C", "D": "D"}));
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
