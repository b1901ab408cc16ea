//! Automata of the paper's tasks (SPEC 3, 4): sizes, D^q, flat compositions, minimality,
//! determinism of the output.

use std::path::Path;

use tlc::automaton::{
    compile_flat, compile_task, Automaton, Stats, TaskAutomaton, DEFAULT_MAX_STATES,
};
use tlc::logic::{Atom, Spec};
use tlc::span::Source;

fn spec(file: &str) -> Spec {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs").join(file);
    tlc::load_spec(&Source::new(file, std::fs::read_to_string(path).unwrap()), &[]).unwrap()
}

fn task(spec: &Spec, name: &str) -> TaskAutomaton {
    compile_task(spec, spec.task_named(name).unwrap(), DEFAULT_MAX_STATES).unwrap()
}

fn flat(spec: &Spec) -> TaskAutomaton {
    compile_flat(spec, spec.root().unwrap(), DEFAULT_MAX_STATES).unwrap()
}

fn counts(a: &Automaton) -> (usize, usize, usize) {
    let Stats { states, edges, edges_total, .. } = a.stats();
    (states, edges, edges_total)
}

#[test]
fn the_papers_figures() {
    let grid_flat = spec("grid_flat.tl");
    assert_eq!(counts(&task(&grid_flat, "main").automaton), (6, 17, 18));
    let particle = spec("particle.tl");
    assert_eq!(counts(&task(&particle, "main").automaton), (8, 26, 27));
    assert_eq!(counts(&task(&particle, "R1").automaton), (4, 8, 9));
    assert_eq!(counts(&task(&particle, "R2").automaton), (3, 5, 6));
    assert_eq!(counts(&task(&particle, "R3").automaton), (4, 8, 9));
    let particle_flat = spec("particle_flat.tl");
    assert_eq!(counts(&task(&particle_flat, "main").automaton), (48, 485, 486));
}

#[test]
fn progress_guards_of_a_sequence() {
    // D^q of F (C & F D): C at the initial state, D at the next (SPEC 3)
    let grid = spec("grid.tl");
    let phi2 = task(&grid, "phi2");
    let names = phi2.atom_names(&grid);
    assert_eq!(names, ["C", "D"]);
    let a = &phi2.automaton;
    assert_eq!(a.progress_guard(0).text(&names), "C");
    let next =
        a.edges().iter().find(|e| e.from == 0 && e.to != 0 && !a.is_accepting(e.to)).unwrap().to;
    assert_eq!(a.progress_guard(next).text(&names), "D");
    let accepting = (0..a.len() as u32).find(|&s| a.is_accepting(s)).unwrap();
    assert!(a.progress_guard(accepting).is_false());
}

#[test]
fn guards_print_as_prime_implicant_sums() {
    let grid = spec("grid.tl");
    let phi2 = task(&grid, "phi2");
    let names = phi2.atom_names(&grid);
    let edges: Vec<(u32, u32, String)> =
        phi2.automaton.edges().iter().map(|e| (e.from, e.to, e.guard.text(&names))).collect();
    assert_eq!(
        edges,
        [
            (0, 0, "!C".to_string()),
            (0, 1, "C & !D".to_string()),
            (0, 2, "C & D".to_string()),
            (1, 1, "!D".to_string()),
            (1, 2, "D".to_string()),
            (2, 2, "true".to_string()),
        ]
    );
}

fn assert_equivalent(a: &TaskAutomaton, a_spec: &Spec, b: &TaskAutomaton, b_spec: &Spec) {
    let (names, word) = tlc::automaton::shortest_difference(
        a.automaton.dfa(),
        &a.atom_names(a_spec),
        b.automaton.dfa(),
        &b.atom_names(b_spec),
    );
    assert_eq!(word, None, "differ on a word over {names:?}");
}

#[test]
fn flat_compositions_match_the_hand_written_flat_formulas() {
    for (hierarchical, hand_written, states) in
        [("grid.tl", "grid_flat.tl", 6), ("particle.tl", "particle_flat.tl", 48)]
    {
        let (h, f) = (spec(hierarchical), spec(hand_written));
        let composed = flat(&h);
        let direct = task(&f, "main");
        assert_eq!(composed.automaton.stats().states, states, "{hierarchical}");
        assert_eq!(direct.automaton.stats().states, states, "{hand_written}");
        assert_equivalent(&composed, &h, &direct, &f);
        // minimal and canonical: the composition is the very same automaton
        assert_eq!(composed.automaton, direct.automaton, "{hierarchical}");
    }
}

#[test]
fn different_languages_give_a_shortest_word() {
    let s = tlc::load_formula(&Source::new("-e", "F (a & F b)")).unwrap();
    let t = tlc::load_formula(&Source::new("-e", "F a & F b")).unwrap();
    let (a, b) = (
        compile_task(&s, s.root().unwrap(), 100).unwrap(),
        compile_task(&t, t.root().unwrap(), 100).unwrap(),
    );
    let (names, word) = tlc::automaton::shortest_difference(
        a.automaton.dfa(),
        &a.atom_names(&s),
        b.automaton.dfa(),
        &b.atom_names(&t),
    );
    assert_eq!(names, ["a", "b"]);
    // b then a: accepted by F a & F b only
    assert_eq!(word, Some(vec![0b10, 0b01]));
}

#[test]
fn outputs_are_deterministic() {
    let p = spec("particle_flat.tl");
    assert_eq!(task(&p, "main"), task(&p, "main"));
    assert!(!task(&p, "main").automaton.dfa().has_equivalent_states());
}

#[test]
fn max_states_bounds_the_construction() {
    let p = spec("particle_flat.tl");
    let err = compile_task(&p, p.root().unwrap(), 20).unwrap_err();
    assert_eq!(err.kind(), tlc::ErrorKind::TooLarge);
    assert_eq!(err.message(), "the automaton has more than 20 states");
    let h = spec("particle.tl");
    let err = compile_flat(&h, h.root().unwrap(), 30).unwrap_err();
    assert_eq!(err.kind(), tlc::ErrorKind::TooLarge);
}

#[test]
fn structural_invariants_of_the_paper_automata() {
    for file in ["grid.tl", "grid_flat.tl", "particle.tl", "particle_flat.tl"] {
        let s = spec(file);
        for t in s.tasks() {
            let a = task(&s, &t.name).automaton;
            let letters = 1u64 << a.dfa().atoms();
            let accepting: Vec<u32> = (0..a.len() as u32).filter(|&q| a.is_accepting(q)).collect();
            assert_eq!(accepting.len(), 1, "{file} {}: one accepting state", t.name);
            assert!((0..letters).all(|l| a.dfa().step(accepting[0], l) == accepting[0]));
            for q in 0..a.len() as u32 {
                let out: Vec<_> = a.edges().iter().filter(|e| e.from == q).collect();
                for l in 0..letters {
                    let hits = out.iter().filter(|e| e.guard.covers(l)).count();
                    assert_eq!(
                        hits, 1,
                        "{file} {}: guards at {q} are disjoint and complete",
                        t.name
                    );
                }
                let mut targets: Vec<u32> = out.iter().map(|e| e.to).collect();
                targets.dedup();
                assert_eq!(targets.len(), out.len(), "one edge per pair");
            }
        }
    }
    let _ = Atom::Pred;
}

#[test]
fn products_of_definition_3() {
    use tlc::automaton::{product, Acceptance};
    let s =
        tlc::load_formula(&Source::new("-e", "F r11 | (F r12 & F r13) | F (r21 & F r22) | r31"))
            .unwrap();
    let one = |text: &str| {
        // a task over the same predicates (ids), so that the products line up with `s`
        let t = tlc::load_formula(&Source::new("-e", text)).unwrap();
        let atoms = t.task(t.root().unwrap()).formula.map_atoms(&|a| {
            let name = t.atom_text(a);
            (0..s.preds().len() as u32)
                .map(tlc::logic::PredId)
                .map(Atom::Pred)
                .find(|&b| s.atom_text(b) == name)
                .unwrap()
        });
        let mut ids = atoms.atoms();
        ids.sort();
        let dfa = tlc::automaton::translate(
            &atoms,
            &ids,
            &tlc::automaton::Limits::new(DEFAULT_MAX_STATES),
        )
        .unwrap();
        TaskAutomaton { atoms: ids, automaton: Automaton::new(&dfa) }
    };
    let r1 = one("F r11 | (F r12 & F r13)");
    let r2 = one("F (r21 & F r22)");
    let both = product(&r1, &r2, Acceptance::Both, DEFAULT_MAX_STATES).unwrap();
    let either = product(&r1, &r2, Acceptance::Either, DEFAULT_MAX_STATES).unwrap();
    assert_eq!(both.automaton, one("(F r11 | (F r12 & F r13)) & F (r21 & F r22)").automaton);
    assert_eq!(either.automaton, one("F r11 | (F r12 & F r13) | F (r21 & F r22)").automaton);
    // 4 x 3 component states; the minimal product of the conjunction keeps all 12
    assert_eq!(both.automaton.len(), 12);
}
