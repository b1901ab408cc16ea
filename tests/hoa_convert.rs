//! HOA automata as tlc DFAs: Spot's automata for the corpus and the paper (read in place from
//! `../shared/oracle/spot/`) against tlc's own, every oracle file either converted or refused
//! by name, and import ∘ emit = identity.
//!
//! Counting: Spot leaves the rejecting sink implicit, so Spot's DFA size is its `States:`;
//! tlc's is `states` of `tlc stats` (the trap left out), and must be no larger than Spot's DFA
//! (`NNN.finite.hoa`).

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use tlc::artifact::Artifact;
use tlc::automaton::{omega_difference, shortest_difference, Automaton, DEFAULT_MAX_STATES};
use tlc::hoa::{parse_hoa, to_dfa, to_hoa, HoaAutomaton, Reading};
use tlc::span::Source;

mod common;

/// Spot's automata, or `None` (the test skips) when `../shared` is not beside the repository.
fn oracle() -> Option<PathBuf> {
    common::shared_dir().map(|d| d.join("oracle/spot"))
}

fn read(path: &Path) -> Vec<HoaAutomaton> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse_hoa(&Source::new(path.display().to_string(), text))
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

fn tlc_task(formula: &str) -> (Vec<String>, Automaton) {
    let spec = tlc::load_formula(&Source::new("<formula>", formula)).unwrap();
    let art =
        Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap();
    let t = &art.tasks[0];
    (t.atom_names.clone(), t.automaton.automaton.clone())
}

/// A `.finite.hoa` file is compared with tlc's automaton on finite words; a `.buchi.hoa` file
/// (LTL over infinite words) on infinite words, tlc's automaton read as a Büchi automaton: the
/// finite views differ where a prefix is a good prefix over infinite words but leaves a strong
/// `X` unmet (corpus formula 104: `(X X(!c U !a)) U (a | d | F a)` is `F a | F d` over infinite
/// words, but the two-state trajectory ∅, {d} does not satisfy it).
#[track_caller]
fn check_against_spot(path: &Path, formula: &str) {
    let spot = &read(path)[0];
    let (names, ours) = tlc_task(formula);
    if path.to_string_lossy().ends_with(".buchi.hoa") {
        let dfa = to_dfa(spot, Reading::Buchi, DEFAULT_MAX_STATES)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.render()));
        let (_, lasso) = omega_difference(&dfa, &spot.aps, ours.dfa(), &names);
        assert_eq!(
            lasso,
            None,
            "{}: not equivalent to `{formula}` over infinite words",
            path.display()
        );
    } else {
        let dfa = to_dfa(spot, Reading::Auto, DEFAULT_MAX_STATES)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.render()));
        let (_, word) = shortest_difference(&dfa, &spot.aps, ours.dfa(), &names);
        assert_eq!(word, None, "{}: not equivalent to `{formula}`", path.display());
        // no larger than Spot's DFA (a Büchi automaton of the same ω-language can be smaller:
        // 104's has 2 states where the finite-trajectory language needs 4)
        let spot_states = spot.states.unwrap() as usize;
        assert!(
            ours.stats().states <= spot_states,
            "{}: tlc {} states, Spot {spot_states}",
            path.display(),
            ours.stats().states
        );
    }
}

#[test]
fn the_corpus_automata_are_equivalent_and_no_smaller() {
    let Some(oracle) = oracle() else { return };
    let tsv = std::fs::read_to_string(oracle.join("corpus/formulas.tsv")).unwrap();
    let mut count = 0;
    for line in tsv.lines().filter(|l| !l.trim().is_empty()) {
        let cols: Vec<&str> = line.split('\t').collect();
        let (id, formula) = (cols[0], cols[2]);
        for kind in ["finite", "buchi"] {
            check_against_spot(&oracle.join(format!("corpus/{id}.{kind}.hoa")), formula);
        }
        count += 1;
    }
    assert_eq!(count, 200);
}

#[test]
fn the_paper_automata_are_equivalent_and_no_smaller() {
    let Some(oracle) = oracle() else { return };
    for (name, formula) in [
        ("phi1", "F a | F b"),
        ("phi2", "F (c & F d)"),
        ("grid_flat", "(F a | F b) & F (c & F d)"),
        ("grid_high", "F p1 & F p2"),
        ("r1", "F r11 | (F r12 & F r13)"),
        ("r2", "F (r21 & F r22)"),
        ("r3", "F r31 & F r32"),
        ("particle_high", "F r1 & F r2 & F r3"),
        ("particle_flat", "(F r11 | (F r12 & F r13)) & F (r21 & F r22) & (F r31 & F r32)"),
    ] {
        for kind in ["finite", "buchi"] {
            check_against_spot(&oracle.join(format!("paper/{name}.{kind}.hoa")), formula);
        }
    }
}

#[test]
fn every_oracle_file_converts_or_is_refused_by_name() {
    let Some(oracle) = oracle() else { return };
    let mut files = Vec::new();
    for dir in ["corpus", "paper", "hoa-features"] {
        for e in std::fs::read_dir(oracle.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "hoa") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 440, "{} files", files.len());
    let (mut converted, mut refused) = (0, Vec::new());
    for path in &files {
        for aut in read(path) {
            match to_dfa(&aut, Reading::Auto, DEFAULT_MAX_STATES) {
                Ok(_) => converted += 1,
                Err(e) => {
                    assert_eq!(e.kind(), tlc::ErrorKind::BadHoa, "{}", e.render());
                    let m = e.message();
                    assert!(
                        m.contains("acceptance `")
                            || m.contains("universal branching")
                            || m.contains("not co-safe")
                            || m.contains("nondeterministic Büchi"),
                        "{}: {m}",
                        path.display()
                    );
                    refused.push(format!("{}: {m}", path.file_name().unwrap().to_string_lossy()));
                }
            }
        }
    }
    assert!(converted >= 418, "{converted} converted; refused: {refused:#?}");
    // the refusals name what they refuse
    assert!(refused.iter().any(|r| r.contains("co-Buchi")), "{refused:#?}");
    assert!(refused.iter().any(|r| r.contains("parity")), "{refused:#?}");
}

fn round_trip(name: &str, a: &Automaton, names: &[String]) -> Automaton {
    let text = to_hoa(name, a, names);
    let auts = parse_hoa(&Source::new("emitted.hoa", text)).unwrap();
    assert_eq!(auts.len(), 1);
    assert_eq!(auts[0].aps, names);
    Automaton::new(&to_dfa(&auts[0], Reading::Auto, DEFAULT_MAX_STATES).unwrap())
}

#[test]
fn import_of_emit_is_the_same_automaton_for_the_fixtures() {
    for file in ["grid.tl", "particle.tl"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs").join(file);
        let spec = tlc::load_spec(&Source::new(file, std::fs::read_to_string(path).unwrap()), &[])
            .unwrap();
        let art =
            Artifact::compile(&spec, &[], spec.root().unwrap(), true, DEFAULT_MAX_STATES).unwrap();
        for t in &art.tasks {
            assert_eq!(
                &round_trip(&t.name, &t.automaton.automaton, &t.atom_names),
                &t.automaton.automaton,
                "{file} {}",
                t.name
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn import_of_emit_is_the_same_automaton(text in common::formula()) {
        let (names, a) = tlc_task(&text);
        prop_assert_eq!(&round_trip("main", &a, &names), &a, "{}", text);
    }
}
