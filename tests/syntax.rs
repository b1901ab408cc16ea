//! Parsing: operator precedence and associativity, every spelling, comments, and the formulas
//! of Spot's corpus (read in place from `../shared/oracle/spot/corpus/formulas.txt`).

use std::path::Path;

use tlc::span::Source;

mod common;

/// The normalised formula of a bare formula, as text.
fn norm(text: &str) -> String {
    let spec = tlc::load_formula(&Source::new("<formula>", text))
        .unwrap_or_else(|e| panic!("{text}: {}", e.render()));
    spec.formula_text(&spec.tasks()[0].formula)
}

#[track_caller]
fn same(a: &str, b: &str) {
    assert_eq!(norm(a), norm(b), "`{a}` vs `{b}`");
}

#[track_caller]
fn differ(a: &str, b: &str) {
    assert_ne!(norm(a), norm(b), "`{a}` vs `{b}`");
}

#[test]
fn precedence_loosest_first() {
    same("a | b & c", "a | (b & c)");
    differ("a | b & c", "(a | b) & c");
    same("a & b U c", "a & (b U c)");
    same("a -> b | c", "a -> (b | c)");
    same("a | b -> c", "(a | b) -> c");
    same("F a U b", "(F a) U b");
    same("!a & b", "(!a) & b");
    same("X a & b", "(X a) & b");
    same("F a T b", "(F a) T b");
    same("x < 1 & y > 2", "(x < 1) & (y > 2)");
    same("F x < 1", "F (x < 1)");
}

#[test]
fn associativity() {
    same("a U b U c", "a U (b U c)");
    differ("a U b U c", "(a U b) U c");
    same("a T b T c", "a T (b T c)");
    same("a U b T c", "a U (b T c)");
    same("a -> b -> c", "a -> (b -> c)");
    differ("a -> b -> c", "(a -> b) -> c");
    same("x - y - 1 < 0", "(x - y) - 1 < 0");
    differ("x - y - 1 < 0", "x - (y - 1) < 0");
    same("x / y / 2 < 0", "(x / y) / 2 < 0");
    same("x + y * 2 < 0", "x + (y * 2) < 0");
    same("-x * y < 0", "(-x) * y < 0");
}

#[test]
fn every_spelling() {
    same("a -> b", "a => b");
    same("a -> b", "a → b");
    same("a -> b", "a ⇒ b");
    same("a | b", "a || b");
    same("a | b", "a or b");
    same("a | b", "a ∨ b");
    same("a & b", "a && b");
    same("a & b", "a and b");
    same("a & b", "a ∧ b");
    same("!a", "not a");
    same("!a", "¬a");
    same("F a", "eventually a");
    same("F a", "◇a");
    same("X a", "next a");
    same("X a", "○a");
    same("!G a", "!always a");
    same("!G a", "¬□a");
    same("a U b", "a until b");
    same("a T b", "a then b");
    same("true", "⊤");
    same("false", "⊥");
    same("F(a)", "F a");
}

#[test]
fn comments_and_whitespace() {
    same("F /* inline */ a // to the end\n & b", "F a & b");
}

#[test]
fn normal_form() {
    assert_eq!(norm("!(a & !b)"), "!a | b");
    assert_eq!(norm("a -> F b"), "!a | F b");
    assert_eq!(norm("!(a -> b)"), "a & !b");
    assert_eq!(norm("!!a"), "a");
    assert_eq!(norm("!G !a"), "F a");
    assert_eq!(norm("F F a"), "F a");
    assert_eq!(norm("true U a"), "F a");
    assert_eq!(norm("b & a & b"), "a & b");
    assert_eq!(norm("!(x < 1)"), "!(x < 1)");
    assert_eq!(norm("F (x - 1 < 2 * 3)"), "F (x - 1 < 6)");
}

#[test]
fn spec_files_in_fixtures_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs");
    for name in ["grid.tl", "grid_flat.tl", "particle.tl", "particle_flat.tl"] {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let spec = tlc::load_spec(&Source::new(name, text), &[]).unwrap();
        let root = spec.task(spec.root().unwrap());
        assert_eq!(root.name, "main");
        assert_eq!(root.is_hierarchical(), !name.contains("flat"), "{name}");
    }
}

#[test]
fn grid_spec_normalises_as_written() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs/grid.tl"),
    )
    .unwrap();
    let spec = tlc::load_spec(&Source::new("grid.tl", text), &[]).unwrap();
    let texts: Vec<String> = spec.tasks().iter().map(|t| spec.formula_text(&t.formula)).collect();
    assert_eq!(texts, ["F A | F B", "F (C & F D)", "F phi1 & F phi2"]);
    assert_eq!(spec.pred_text(tlc::logic::PredId(0)), "abs(x - 1) + abs(y - 1) < 1.5");
    // --set replaces the constant everywhere it is used
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/specs/grid.tl"),
    )
    .unwrap();
    let spec = tlc::load_spec(&Source::new("grid.tl", text), &[("th".into(), 2.0)]).unwrap();
    assert_eq!(spec.pred_text(tlc::logic::PredId(3)), "abs(x - 7) + abs(y - 1) < 2");
}

#[test]
fn spot_corpus_formulas_parse_and_round_trip() {
    let Some(shared) = common::shared_dir() else { return };
    let path = shared.join("oracle/spot/corpus/formulas.txt");
    let corpus = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!("the Spot corpus is read in place from {}: {e}", path.display())
    });
    let mut count = 0;
    for line in corpus.lines().filter(|l| !l.trim().is_empty()) {
        let printed = norm(line);
        assert_eq!(norm(&printed), printed, "round trip of {line}");
        count += 1;
    }
    assert_eq!(count, 200);
}
