//! Spot's formula syntax (`--syntax spot`): every formula of Spot's corpus, as Spot prints it,
//! compiles and is equivalent to Spot's own automata; the operators Spot has and tlc's syntax
//! lacks mean what Spot means. The corpus is read in place from `../shared/oracle/spot/`.

mod common;

use std::path::PathBuf;

use tlc::artifact::Artifact;
use tlc::automaton::{omega_difference, shortest_difference, Automaton, DEFAULT_MAX_STATES};
use tlc::hoa::{parse_hoa, to_dfa, Reading};
use tlc::span::Source;
use tlc::syntax::spot::NextReading;

/// `../shared/oracle/spot`, or `None` with a one-line notice when `../shared` is absent (a
/// failure instead when `TLC_REQUIRE_SHARED=1`).
fn oracle() -> Option<PathBuf> {
    common::shared_dir().map(|shared| shared.join("oracle/spot"))
}

fn compile(spec: tlc::logic::Spec) -> (Vec<String>, Automaton) {
    let art =
        Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap();
    let t = &art.tasks[0];
    (t.atom_names.clone(), t.automaton.automaton.clone())
}

fn spot(text: &str, x: NextReading) -> (Vec<String>, Automaton) {
    let spec = tlc::load_spot_formula(&Source::new("<spot>", text), x)
        .unwrap_or_else(|e| panic!("`{text}`: {}", e.render()));
    compile(spec)
}

fn tlc_formula(text: &str) -> (Vec<String>, Automaton) {
    compile(tlc::load_formula(&Source::new("<tlc>", text)).unwrap())
}

#[track_caller]
fn assert_same(a: &(Vec<String>, Automaton), b: &(Vec<String>, Automaton), what: &str) {
    let (_, word) = shortest_difference(a.1.dfa(), &a.0, b.1.dfa(), &b.0);
    assert_eq!(word, None, "{what}");
}

#[test]
fn every_corpus_formula_in_spot_syntax_is_equivalent_to_spots_automata() {
    let Some(oracle) = oracle() else { return };
    let tsv = std::fs::read_to_string(oracle.join("corpus/formulas.tsv")).unwrap();
    let mut count = 0;
    for line in tsv.lines().filter(|l| !l.trim().is_empty()) {
        let cols: Vec<&str> = line.split('\t').collect();
        let (id, formula) = (cols[0], cols[1]);
        let ours = spot(formula, NextReading::Strong);
        // the same formula in tlc's syntax (column 3) gives the same automaton
        assert_eq!(ours, tlc_formula(cols[2]), "{id}: `{formula}`");
        for kind in ["finite", "buchi"] {
            let path = oracle.join(format!("corpus/{id}.{kind}.hoa"));
            let text = std::fs::read_to_string(&path).unwrap();
            let aut = &parse_hoa(&Source::new(path.display().to_string(), text)).unwrap()[0];
            if kind == "finite" {
                let dfa = to_dfa(aut, Reading::Auto, DEFAULT_MAX_STATES).unwrap();
                let (_, word) = shortest_difference(&dfa, &aut.aps, ours.1.dfa(), &ours.0);
                assert_eq!(word, None, "{id}: `{formula}` differs from {}", path.display());
            } else {
                let dfa = to_dfa(aut, Reading::Buchi, DEFAULT_MAX_STATES).unwrap();
                let (_, lasso) = omega_difference(&dfa, &aut.aps, ours.1.dfa(), &ours.0);
                assert_eq!(lasso, None, "{id}: `{formula}` differs from {}", path.display());
            }
        }
        count += 1;
    }
    assert_eq!(count, 200, "corpus formulas read");
    eprintln!("{count} of {count} corpus formulas in Spot syntax compile and are equivalent");
}

#[test]
fn spot_operators_mean_what_spot_means() {
    let s = NextReading::Strong;
    for (spot_text, tlc_text) in [
        ("F!Ga", "F F !a"),
        ("!G!Fa", "F F a"),
        ("XFa & FXb", "X F a & F X b"),
        ("XXX a", "X X X a"),
        ("X[!] a", "X a"),
        ("!X a", "X !a"),
        ("a M b", "b U (a & b)"),
        ("!(a R b)", "!a U !b"),
        ("!(a V b)", "!a U !b"),
        ("!(a W b)", "!b U (!a & !b)"),
        ("a <-> b", "(a & b) | (!a & !b)"),
        ("F(a <=> Xb)", "F ((a & X b) | (!a & X !b))"),
        ("a xor b", "(a & !b) | (!a & b)"),
        ("F(a ^ b)", "F ((a & !b) | (!a & b))"),
        ("1 U a", "true U a"),
        ("0 | a", "false | a"),
        ("true & F false", "true & F false"),
        ("<>a & <>(b -> X c)", "F a & F (b -> X c)"),
        ("!([]!a)", "F a"),
        ("a => F b", "a -> F b"),
        ("a --> b", "a -> b"),
        ("a /\\ b \\/ c", "(a & b) | c"),
        ("~a && b || c", "(!a & b) | c"),
        ("a | b ^ c & d", "a | ((b & !(c & d)) | (!b & c & d))"),
        ("Fa U b", "(F a) U b"),
        ("a U b U c", "a U (b U c)"),
        ("a -> b -> c", "a -> (b -> c)"),
        ("F\"a\"", "F a"),
        ("F aUb", "F aUb"),
        ("F F1", "F F1"),
    ] {
        assert_same(&spot(spot_text, s), &tlc_formula(tlc_text), spot_text);
    }
    let quoted = spot("F \"a\" & F \"c_d\"", s);
    assert_eq!(quoted.0, ["a", "c_d"]);
    // names tlc's syntax would not read back as the same atom
    for refused in ["F \"a b\"", "F a.b", "F and", "T U a", "F \"Fc\"", "F \"c\\\"d\""] {
        let err = tlc::load_spot_formula(&Source::new("<spot>", refused), s).unwrap_err();
        assert_eq!(err.kind(), tlc::ErrorKind::ReservedName, "{refused}: {}", err.render());
    }
}

#[test]
fn the_weak_reading_of_x_is_accepted_only_under_a_negation() {
    let w = NextReading::Weak;
    // !X a (weak) is X[!] !a
    assert_same(&spot("F(b & !X a)", w), &tlc_formula("F (b & X !a)"), "negated weak X");
    assert_same(&spot("X[!] a", w), &tlc_formula("X a"), "strong X");
    for refused in ["X a", "F(a & X b)", "!X[!] a"] {
        let err = tlc::load_spot_formula(&Source::new("<spot>", refused), w).unwrap_err();
        assert_eq!(err.kind(), tlc::ErrorKind::NotCoSafe, "{refused}: {}", err.render());
    }
}

#[test]
fn deep_and_exploding_spot_formulas_get_errors() {
    let s = NextReading::Strong;
    for text in [
        format!("{}a", "X".repeat(100_000)),
        format!("{}a{}", "(".repeat(100_000), ")".repeat(100_000)),
    ] {
        let err = tlc::load_spot_formula(&Source::new("deep", text.as_str()), s).unwrap_err();
        assert_eq!(err.kind(), tlc::ErrorKind::TooDeep);
    }
    let nested = (0..40).fold("a".to_string(), |f, i| format!("(p{i} <-> {f})"));
    let err = tlc::load_spot_formula(&Source::new("wide", nested.as_str()), s).unwrap_err();
    assert_eq!(err.kind(), tlc::ErrorKind::TooLarge);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 2000, ..Default::default() })]

    /// Any soup of Spot's tokens (and some that are not) parses or gets an error that renders;
    /// what parses prints as tlc-syntax text that loads again, and compiles or is refused by
    /// name; never a panic.
    #[test]
    fn the_spot_parser_never_panics(
        tokens in proptest::collection::vec(proptest::sample::select(vec![
            "a", "b", "\"c d\"", "F", "G", "X", "X[!]", "X[2]", "U", "R", "W", "M", "V", "!",
            "~", "&", "&&", "|", "||", "->", "=>", "<->", "xor", "^", "(", ")", "1", "0",
            "true", "false", "[]", "<>", "{", "}", "[", "]", " ", "#", "Fa", "GFb", "aUb",
            "F1", "\"", "\\", "é", "/\\", "\\/",
        ]), 0..24),
        weak in proptest::bool::ANY,
        spaced in proptest::bool::ANY,
    ) {
        let text = tokens.join(if spaced { " " } else { "" });
        let x = if weak { NextReading::Weak } else { NextReading::Strong };
        match tlc::load_spot_formula(&Source::new("<fuzz>", text.as_str()), x) {
            Ok(spec) => {
                // an artifact stores the formula as tlc-syntax text: it must load again
                let printed = spec.formula_text(&spec.tasks()[0].formula);
                let again = tlc::load_formula(&Source::new("<printed>", printed.as_str()));
                proptest::prop_assert!(again.is_ok(), "`{}` printed as `{}`", text, printed);
                if let Err(e) = Artifact::compile(&spec, &[], spec.root().unwrap(), false, 2000) {
                    let _ = e.render();
                }
            }
            Err(e) => {
                let _ = e.render();
            }
        }
    }
}
