//! The automata against the evaluator, on random formulas and trajectories: after every prefix
//! s_0 … s_t, the automaton accepts exactly when the evaluator says the prefix satisfies the
//! formula (so it first accepts at the first such step). The automata are minimal.

use proptest::prelude::*;
use tlc::artifact::Artifact;
use tlc::automaton::{
    compile_flat, compile_task, translate, Letters, Limits, Monitor, DEFAULT_MAX_STATES,
};
use tlc::eval::{prefix_verdicts, Settings};
use tlc::logic::Spec;
use tlc::span::Source;

mod common;

use common::{formula, formula_over, trace};

/// Whether the root's automaton (with its children's) accepts after each prefix.
fn monitored(spec: &Spec, tr: &tlc::eval::Trace) -> Vec<bool> {
    let root = spec.root().unwrap();
    let art = Artifact::compile(spec, &[], root, false, DEFAULT_MAX_STATES).unwrap();
    let automata = art.automata();
    Monitor::new(&automata, root.index()).run(&art.preds, &art.vars, tr).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn automaton_accepts_exactly_the_satisfying_prefixes(text in formula(), tr in trace()) {
        let spec = tlc::load_formula(&Source::new("<formula>", text.as_str())).unwrap();
        let root = spec.root().unwrap();
        let expected: Vec<bool> =
            prefix_verdicts(&spec, root, &tr, Settings::default()).unwrap().iter().map(|v| v.satisfied).collect();
        prop_assert_eq!(monitored(&spec, &tr), expected, "{}", text);
        let a = compile_task(&spec, root, DEFAULT_MAX_STATES).unwrap();
        prop_assert!(!a.automaton.dfa().has_equivalent_states(), "not minimal: {}", text);
    }

    /// A compiled automaton builds its letter-set table from its guards; the translation's
    /// own table, minimised, is the same one, and D^q is the complement of the letters that
    /// stay or fall into the trap.
    #[test]
    fn the_table_from_the_guards_is_the_translations(text in formula()) {
        let spec = tlc::load_formula(&Source::new("<formula>", text.as_str())).unwrap();
        let root = spec.root().unwrap();
        let task = compile_task(&spec, root, DEFAULT_MAX_STATES).unwrap();
        let a = task.automaton;
        let limits = Limits::new(DEFAULT_MAX_STATES);
        let direct = translate(&spec.task(root).formula, &task.atoms, &limits).unwrap().minimize();
        prop_assert_eq!(a.dfa(), &direct, "{}", text);
        for q in 0..a.len() as u32 {
            let stays = direct
                .edges(q)
                .iter()
                .filter(|(t, _)| *t == q || Some(*t) == a.trap())
                .fold(Letters::none(direct.atoms()), |acc, (_, l)| acc.or(l));
            prop_assert_eq!(a.progress_letters(q), stays.not(), "{} state {}", text, q);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn hierarchies_and_their_flat_composition(
        k1 in formula_over(["pa", "pb", "pc"], true),
        k2 in formula_over(["pa", "pb", "pc"], true),
        top in formula_over(["k1", "k2", "k1"], false),
        tr in trace(),
    ) {
        let text = format!(
            "var a, b, c, x, y;\npred pa = a > 0; pred pb = b > 0; pred pc = c > 0;\n\
             task k1 = {k1};\ntask k2 = {k2};\ntask main = {top};\n"
        );
        let spec = tlc::load_spec(&Source::new("h.tl", text.as_str()), &[]).unwrap();
        let root = spec.root().unwrap();
        let expected: Vec<bool> =
            prefix_verdicts(&spec, root, &tr, Settings::default()).unwrap().iter().map(|v| v.satisfied).collect();
        prop_assert_eq!(&monitored(&spec, &tr), &expected, "{}", text);
        // the flat composition, run as one automaton over predicates
        let flat = compile_flat(&spec, root, DEFAULT_MAX_STATES).unwrap();
        let cols = tlc::eval::bind_vars(&spec, &tr).unwrap();
        let mut q = 0;
        let mut got = Vec::new();
        for t in 0..tr.len() {
            let mut letter = 0;
            for (bit, atom) in flat.atoms.iter().enumerate() {
                let tlc::logic::Atom::Pred(p) = atom else { unreachable!() };
                letter |= u64::from(spec.pred(*p).eval(&|v| tr.value(t, cols[v.index()])).0) << bit;
            }
            q = flat.automaton.step(q, letter);
            got.push(flat.automaton.is_accepting(q));
        }
        prop_assert_eq!(got, expected, "flat: {}", text);
    }
}
