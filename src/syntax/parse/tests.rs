//! The parser's own tests: the comparison shortcut changes no parse.

use super::*;

/// Every input parses the same with the shortcut of [`Parser::may_compare`] as without:
/// every sequence of up to five tokens from a small alphabet and of up to six from a
/// smaller one, and the fixture specs.
#[test]
fn the_comparison_shortcut_changes_no_parse() {
    let mut all = Vec::new();
    for (alphabet, longest) in [
        (&["a", "x", "1", "(", ")", "&", "F", "<", "+", "-"][..], 5),
        (&["a", "1", "(", ")", "|", "<"][..], 6),
    ] {
        let mut inputs: Vec<String> = vec![String::new()];
        for _ in 0..longest {
            inputs = inputs
                .iter()
                .flat_map(|s| alphabet.iter().map(move |t| format!("{s} {t}")))
                .collect();
            all.extend(inputs.iter().cloned());
        }
    }
    let mut parsed = 0;
    for text in &all {
        let src = Source::new("t", text.as_str());
        let fast = Parser::new(&src, comparisons_end(text));
        let full = Parser::new(&src, usize::MAX);
        let (a, b) = (fast.whole_formula(text), full.whole_formula(text));
        match (&a, &b) {
            (Ok(a), Ok(b)) => {
                assert_eq!(a, b, "{text}");
                parsed += 1;
            }
            (Err(_), Err(_)) => {}
            _ => panic!("{text}: {a:?} with the shortcut, {b:?} without"),
        }
    }
    assert!(parsed > 300, "only {parsed} of the inputs parse");
    for spec in [
        include_str!("../../../fixtures/specs/particle.tl"),
        include_str!("../../../fixtures/specs/grid.tl"),
        include_str!("../../../fixtures/specs/avoid_hierarchical.tl"),
        "var x; pred p = x < 1; task t = ((x + 1) < 3 & (F (p))) | (x > 2);",
    ] {
        let src = Source::new("s.tl", spec);
        let fast = Parser::new(&src, comparisons_end(spec));
        let full = Parser::new(&src, usize::MAX);
        assert_eq!(fast.spec(spec).unwrap(), full.spec(spec).unwrap());
    }
}
