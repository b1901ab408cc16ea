//! Random formulas and trajectories shared by the property tests, golden files, and the
//! reference data beside the repository (`../shared`).
#![allow(dead_code)]

use std::io::Write;
use std::path::PathBuf;

use proptest::prelude::*;
use tlc::eval::Trace;

/// `../shared` beside the repository (Spot's automata in `oracle/`), or `None` when it is not
/// there, as in a user's clone: the calling test then skips, with a one-line notice on standard
/// error. With `TLC_REQUIRE_SHARED=1` (CI, `.ci/run`) a missing `../shared` fails the test.
pub fn shared_dir() -> Option<PathBuf> {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = repo.parent().unwrap_or(repo).join("shared");
    if dir.join("oracle").is_dir() {
        return Some(dir);
    }
    let test = std::thread::current().name().unwrap_or("a test").to_string();
    if std::env::var_os("TLC_REQUIRE_SHARED").is_some_and(|v| v == "1") {
        panic!("{test}: {} is missing and TLC_REQUIRE_SHARED=1", dir.display());
    }
    // straight to the file descriptor: the test harness captures `eprintln!` of passing tests
    let _ = writeln!(
        std::io::stderr(),
        "skipped {test}: no {} (set TLC_REQUIRE_SHARED=1 to fail instead)",
        dir.display()
    );
    None
}

pub const COLUMNS: [&str; 5] = ["a", "b", "c", "x", "y"];

/// State formulas over the atoms `names`, with inline comparisons if `comparisons`,
/// constants, and Boolean operators.
pub fn state_formula(names: [&'static str; 3], comparisons: bool) -> BoxedStrategy<String> {
    let mut leaves: Vec<&'static str> = names.to_vec();
    leaves.extend(["true", "false"]);
    if comparisons {
        leaves.extend(["(x < 0.5)", "(x + y >= 1)", "(abs(y) <= 1)"]);
    }
    let leaf = proptest::sample::select(leaves).prop_map(str::to_string);
    leaf.prop_recursive(2, 6, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|f| format!("!({f})")),
            (inner.clone(), inner.clone()).prop_map(|(f, g)| format!("({f}) & ({g})")),
            (inner.clone(), inner.clone()).prop_map(|(f, g)| format!("({f}) | ({g})")),
            (inner.clone(), inner).prop_map(|(f, g)| format!("({f}) -> ({g})")),
        ]
    })
    .boxed()
}

/// Co-safe formulas over every operator, with negation and implication premises kept to state
/// formulas (and `!G` over a state formula, which lowers to `F !`).
pub fn formula_over(names: [&'static str; 3], comparisons: bool) -> BoxedStrategy<String> {
    let state = move || state_formula(names, comparisons);
    let leaf = prop_oneof![4 => state(), 1 => state().prop_map(|f| format!("!G ({f})"))];
    leaf.prop_recursive(4, 24, 3, move |inner| {
        prop_oneof![
            inner.clone().prop_map(|f| format!("F ({f})")),
            inner.clone().prop_map(|f| format!("X ({f})")),
            (inner.clone(), inner.clone()).prop_map(|(f, g)| format!("({f}) & ({g})")),
            (inner.clone(), inner.clone()).prop_map(|(f, g)| format!("({f}) | ({g})")),
            (inner.clone(), inner.clone()).prop_map(|(f, g)| format!("({f}) U ({g})")),
            (inner.clone(), inner.clone()).prop_map(|(f, g)| format!("({f}) T ({g})")),
            (state(), inner).prop_map(|(p, g)| format!("({p}) -> ({g})")),
        ]
    })
    .boxed()
}

pub fn formula() -> BoxedStrategy<String> {
    formula_over(["a", "b", "c"], true)
}

/// Trajectories of 1 to 6 states over [`COLUMNS`], with values on a coarse grid so that ties
/// (ρ = 0, equal margins) are frequent.
pub fn trace() -> impl Strategy<Value = Trace> {
    let value = (-4i32..=4).prop_map(|v| f64::from(v) / 2.0);
    (1usize..=6)
        .prop_flat_map(move |n| {
            proptest::collection::vec(proptest::collection::vec(value.clone(), 5), n)
        })
        .prop_map(|rows| Trace::new(COLUMNS.iter().map(|c| c.to_string()).collect(), &rows))
}

/// Compares `rendered` with the golden file beside `input` (`NAME.err`), byte for byte, and
/// adds any difference to `failures`; with `TLC_BLESS` set, rewrites the golden instead.
pub fn check_golden(input: &std::path::Path, rendered: &str, failures: &mut Vec<String>) {
    let golden = input.with_extension("err");
    if std::env::var_os("TLC_BLESS").is_some() {
        std::fs::write(&golden, rendered).unwrap();
        return;
    }
    match std::fs::read_to_string(&golden) {
        Ok(expected) if expected == rendered => {}
        Ok(expected) => failures
            .push(format!("{}:\n--- expected\n{expected}--- got\n{rendered}", input.display())),
        Err(_) => failures.push(format!("{}: no golden; got\n{rendered}", input.display())),
    }
}
