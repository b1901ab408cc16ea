//! Property tests on random formulas and trajectories:
//! - the evaluator agrees exactly with the reference semantics (Boolean and robustness), for
//!   bare formulas and for hierarchical specs;
//! - the verdicts on every prefix (one forward pass, what hierarchical tasks read of their
//!   children) agree with the reference on each prefix cut off, on trajectories up to 12 long;
//! - the sign property: ρ > 0 implies satisfied, ρ < 0 implies violated;
//! - printing the normalised formula gives text that parses back to a formula that prints the
//!   same and has the same verdict and robustness.

use proptest::prelude::*;
use tlc::eval::{evaluate, prefix_verdicts, reference, Settings, Trace};
use tlc::span::Source;
use tlc::syntax::{parse_formula, parse_spec};

mod common;

use common::{formula, formula_over, trace, COLUMNS};

fn fast(text: &str, tr: &Trace) -> (bool, f64) {
    let spec = tlc::load_formula(&Source::new("<formula>", text))
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let v = evaluate(&spec, spec.root().unwrap(), tr, Settings::default()).unwrap();
    (v.satisfied, v.robustness)
}

/// ρ > 0 implies satisfied and ρ < 0 implies violated (at ρ = 0 either may hold).
fn sign_agrees(satisfied: bool, rho: f64) -> bool {
    if rho > 0.0 {
        satisfied
    } else if rho < 0.0 {
        !satisfied
    } else {
        true
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn evaluator_agrees_with_reference(text in formula(), tr in trace()) {
        let src = Source::new("<formula>", text.as_str());
        let ast = parse_formula(&src).unwrap();
        let slow = reference::verdict(reference::Input::Formula(&ast), &tr, 100.0);
        prop_assert_eq!(fast(&text, &tr), (slow.satisfied, slow.robustness), "{}", text);
    }

    #[test]
    fn sign_property(text in formula(), tr in trace()) {
        let (sat, rho) = fast(&text, &tr);
        prop_assert!(sign_agrees(sat, rho), "ρ = {} but satisfied = {}: {}", rho, sat, text);
    }

    #[test]
    fn print_parse_round_trip(text in formula(), tr in trace()) {
        let spec = tlc::load_formula(&Source::new("<formula>", text.as_str())).unwrap();
        let printed = spec.formula_text(&spec.task(spec.root().unwrap()).formula);
        let again = tlc::load_formula(&Source::new("<printed>", printed.as_str()))
            .unwrap_or_else(|e| panic!("printed text does not parse: {printed}\n{}", e.render()));
        let reprinted = again.formula_text(&again.task(again.root().unwrap()).formula);
        prop_assert_eq!(&reprinted, &printed, "from {}", text);
        prop_assert_eq!(fast(&printed, &tr), fast(&text, &tr), "{} printed as {}", text, printed);
    }
}

/// Hierarchical specs: two flat children and a parent over them, random formulas at each level.
fn hierarchical_spec() -> impl Strategy<Value = String> {
    let child = || formula_over(["pa", "pb", "pc"], true);
    (child(), child(), formula_over(["k1", "k2", "k1"], false)).prop_map(|(k1, k2, top)| {
        format!(
            "var a, b, c, x, y;\npred pa = a > 0; pred pb = b > 0; pred pc = c > 0;\n\
             task k1 = {k1};\ntask k2 = {k2};\ntask main = {top};\n"
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn hierarchical_evaluator_agrees_with_reference(text in hierarchical_spec(), tr in trace()) {
        let src = Source::new("h.tl", text.as_str());
        let spec = tlc::load_spec(&src, &[]).unwrap_or_else(|e| panic!("{}\n{text}", e.render()));
        let v = evaluate(&spec, spec.root().unwrap(), &tr, Settings::default()).unwrap();
        let ast = parse_spec(&src).unwrap();
        let slow = reference::verdict(reference::Input::Spec { ast: &ast, task: "main", overrides: &[] }, &tr, 100.0);
        prop_assert_eq!((v.satisfied, v.robustness), (slow.satisfied, slow.robustness), "{}", text);
        prop_assert!(sign_agrees(v.satisfied, v.robustness));
    }
}

/// Trajectories of 1 to 12 states over [`COLUMNS`], as rows.
fn rows() -> impl Strategy<Value = Vec<Vec<f64>>> {
    let value = (-4i32..=4).prop_map(|v| f64::from(v) / 2.0);
    (1usize..=12).prop_flat_map(move |n| {
        proptest::collection::vec(proptest::collection::vec(value.clone(), COLUMNS.len()), n)
    })
}

fn columns() -> Vec<String> {
    COLUMNS.iter().map(|c| c.to_string()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    #[test]
    fn prefix_verdicts_agree_with_reference_on_every_prefix(text in formula(), rows in rows()) {
        let src = Source::new("<formula>", text.as_str());
        let spec = tlc::load_formula(&src).unwrap();
        let tr = Trace::new(columns(), &rows);
        let fast = prefix_verdicts(&spec, spec.root().unwrap(), &tr, Settings::default()).unwrap();
        let ast = parse_formula(&src).unwrap();
        for (t, v) in fast.iter().enumerate() {
            let prefix = Trace::new(columns(), &rows[..=t]);
            let slow = reference::verdict(reference::Input::Formula(&ast), &prefix, 100.0);
            prop_assert_eq!((v.satisfied, v.robustness), (slow.satisfied, slow.robustness), "{} at {}", text, t);
        }
    }
}
