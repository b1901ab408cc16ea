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
use proptest::strategy::BoxedStrategy;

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

/// Arithmetic over `x` and `y` with every operator and function of the language, as text,
/// kept finite on [`trace`]'s values (no division; `log` and `sqrt` of what is positive;
/// `exp` of what is bounded; exponents 0 to 3).
fn arith() -> BoxedStrategy<String> {
    let leaf =
        proptest::sample::select(vec!["x", "y", "0.5", "2", "3", "-1.5"]).prop_map(str::to_string);
    leaf.prop_recursive(3, 12, 2, |e| {
        let unary = proptest::sample::select(vec![
            "sin(#)",
            "cos(#)",
            "abs(#)",
            "-(#)",
            "log(abs(#) + 1)",
            "exp(sin(#))",
            "sqrt(abs(#))",
        ]);
        let binary = proptest::sample::select(vec![
            "(#) + (@)",
            "(#) - (@)",
            "(#) * (@)",
            "min(#, @)",
            "max(#, @)",
            "norm(#, @)",
        ]);
        let power = prop_oneof![Just("^"), Just("**"), Just(" ^ ")];
        prop_oneof![
            (unary, e.clone()).prop_map(|(f, a)| f.replace('#', &a)),
            (binary, e.clone(), e.clone())
                .prop_map(|(f, a, b)| f.replace('#', &a).replace('@', &b)),
            (e, power, 0i32..=3).prop_map(|(a, p, n)| format!("({a}){p}{n}")),
        ]
    })
    .boxed()
}

/// Formulas whose comparisons are random [`arith`] expressions.
fn arith_formula() -> impl Strategy<Value = String> {
    let cmp = proptest::sample::select(vec!["<", "<=", ">", ">="]);
    let comparison = (arith(), cmp, arith()).prop_map(|(a, op, b)| format!("({a} {op} {b})"));
    (comparison.clone(), comparison.clone(), comparison)
        .prop_map(|(a, b, c)| format!("F {a} & ({b} U {c})"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 800, ..ProptestConfig::default() })]

    /// Issue 27, row 10: powers, `sin`, `cos`, `exp`, `log` (and the functions before them)
    /// evaluate as the reference semantics does, bit for bit; the lowered formula prints as
    /// text that parses back to itself; and an artifact's predicates survive its JSON.
    #[test]
    fn arithmetic_agrees_with_reference_and_round_trips(text in arith_formula(), tr in trace()) {
        let src = Source::new("<formula>", text.as_str());
        let ast = parse_formula(&src).unwrap_or_else(|e| panic!("{}", e.render()));
        let slow = reference::verdict(reference::Input::Formula(&ast), &tr, 100.0);
        prop_assert_eq!(fast(&text, &tr), (slow.satisfied, slow.robustness), "{}", text);
        let spec = tlc::load_formula(&src).unwrap();
        let printed = spec.formula_text(&spec.task(spec.root().unwrap()).formula);
        let again = tlc::load_formula(&Source::new("<printed>", printed.as_str()))
            .unwrap_or_else(|e| panic!("printed text does not parse: {printed}\n{}", e.render()));
        prop_assert_eq!(again.formula_text(&again.task(again.root().unwrap()).formula), printed.clone());
        prop_assert_eq!(fast(&printed, &tr), fast(&text, &tr), "{} printed as {}", text, printed);
        let art = tlc::artifact::Artifact::compile(&spec, &[], spec.root().unwrap(), false, 1000).unwrap();
        let json = art.to_json();
        let back = tlc::artifact::Artifact::from_json(&Source::new("a.json", json.as_str()))
            .unwrap_or_else(|e| panic!("{}", e.render()));
        prop_assert!(back == art, "the artifact of {} does not read back equal", text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Every finite constant of a predicate reads back from the artifact as written: serde_json
    /// parsed some (`0.9092974268256817`, sin 2) one ulp off without `float_roundtrip`, and the
    /// loader then refused the artifact as edited.
    #[test]
    fn every_constant_reads_back_from_the_artifact(
        c in prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO
    ) {
        let text = format!("var x; pred A = x < {c:e}; task main = F A;");
        let spec = tlc::load_spec(&Source::new("c.tl", text.as_str()), &[]).unwrap();
        let art = tlc::artifact::Artifact::compile(&spec, &[], spec.root().unwrap(), false, 1000).unwrap();
        let back = tlc::artifact::Artifact::from_json(&Source::new("c.json", art.to_json().as_str()))
            .unwrap_or_else(|e| panic!("{text}\n{}", e.render()));
        prop_assert!(back == art, "{}", text);
    }
}

#[test]
fn sin_2_reads_back_from_the_artifact() {
    let text = "var x; pred A = x < 0.9092974268256817; task main = F A;";
    let spec = tlc::load_spec(&Source::new("c.tl", text), &[]).unwrap();
    let art =
        tlc::artifact::Artifact::compile(&spec, &[], spec.root().unwrap(), false, 1000).unwrap();
    tlc::artifact::Artifact::from_json(&Source::new("c.json", art.to_json().as_str()))
        .unwrap_or_else(|e| panic!("{}", e.render()));
}
