//! The data-driven suites of `fixtures/suites/` (their format is documented at the top of each
//! file), run against every engine: the evaluator and the reference semantics.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use tlc::eval::{evaluate, reference, Settings, Trace};
use tlc::span::Source;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

#[derive(Deserialize)]
struct Semantics {
    case: Vec<SemanticsCase>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SemanticsCase {
    name: String,
    formula: Option<String>,
    spec: Option<String>,
    task: Option<String>,
    /// `"spot"` for a formula in Spot's syntax (`X` read as strong); tlc's syntax by default.
    syntax: Option<String>,
    #[serde(default)]
    satisfy: Vec<String>,
    #[serde(default)]
    violate: Vec<String>,
}

/// A bare formula's syntax tree, in the case's syntax.
fn formula_ast(
    case: &SemanticsCase,
    src: &std::sync::Arc<Source>,
) -> tlc::Result<tlc::syntax::FormulaAst> {
    match case.syntax.as_deref() {
        None | Some("tlc") => tlc::syntax::parse_formula(src),
        Some("spot") => tlc::syntax::spot::parse_spot(src, tlc::syntax::spot::NextReading::Strong),
        Some(other) => panic!("{}: unknown syntax `{other}`", case.name),
    }
}

/// `"x,y; 1,2; 3,4"`: header, then rows.
fn trace(text: &str) -> Trace {
    let csv = text.split(';').map(str::trim).collect::<Vec<_>>().join("\n");
    Trace::from_csv(&Source::new("case", csv)).unwrap_or_else(|e| panic!("{}", e.render()))
}

#[derive(Clone, Copy, Debug)]
enum Engine {
    Evaluator,
    Reference,
}

fn run_semantics(engine: Engine) {
    let text = std::fs::read_to_string(fixtures().join("suites/semantics.toml")).unwrap();
    let suite: Semantics = toml::from_str(&text).unwrap();
    let mut names: Vec<&str> = suite.case.iter().map(|c| c.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), suite.case.len(), "case names must be unique");
    let filter = std::env::var("TLC_TEST").unwrap_or_default();
    let mut checked = 0;
    for case in suite.case.iter().filter(|c| c.name.contains(&filter)) {
        let (src, is_spec) = match (&case.formula, &case.spec) {
            (Some(f), None) => (Source::new("<formula>", f.as_str()), false),
            (None, Some(file)) => {
                let text = std::fs::read_to_string(fixtures().join("specs").join(file)).unwrap();
                (Source::new(file.as_str(), text), true)
            }
            _ => panic!("{}: give exactly one of `formula` and `spec`", case.name),
        };
        let spec = if is_spec {
            tlc::load_spec(&src, &[])
        } else {
            formula_ast(case, &src).and_then(|ast| tlc::logic::lower_formula(&ast, &src))
        }
        .unwrap_or_else(|e| panic!("{}: {}", case.name, e.render()));
        let task = spec.select_task(case.task.as_deref()).unwrap();
        let task_name = spec.task(task).name.clone();
        let expectations =
            case.satisfy.iter().map(|t| (t, true)).chain(case.violate.iter().map(|t| (t, false)));
        for (text, expected) in expectations {
            let tr = trace(text);
            let got = match engine {
                Engine::Evaluator => {
                    evaluate(&spec, task, &tr, Settings::default()).unwrap().satisfied
                }
                Engine::Reference if is_spec => {
                    let ast = tlc::syntax::parse_spec(&src).unwrap();
                    let input =
                        reference::Input::Spec { ast: &ast, task: &task_name, overrides: &[] };
                    reference::verdict(input, &tr, 100.0).satisfied
                }
                Engine::Reference => {
                    let ast = formula_ast(case, &src).unwrap();
                    reference::verdict(reference::Input::Formula(&ast), &tr, 100.0).satisfied
                }
            };
            assert_eq!(got, expected, "{engine:?}, case `{}`, trajectory `{text}`", case.name);
            checked += 1;
        }
    }
    assert!(checked > 0 || !filter.is_empty(), "no trajectory checked");
}

#[test]
fn semantics_suite_on_the_evaluator() {
    run_semantics(Engine::Evaluator);
}

#[test]
fn semantics_suite_on_the_reference() {
    run_semantics(Engine::Reference);
}

#[derive(Deserialize)]
struct Reject {
    case: Vec<RejectCase>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RejectCase {
    formula: Option<String>,
    spec_text: Option<String>,
    kind: String,
    message: String,
}

#[test]
fn reject_suite() {
    let text = std::fs::read_to_string(fixtures().join("suites/reject.toml")).unwrap();
    let suite: Reject = toml::from_str(&text).unwrap();
    assert!(suite.case.len() >= 20);
    for case in &suite.case {
        let result = match (&case.formula, &case.spec_text) {
            (Some(f), None) => tlc::load_formula(&Source::new("<formula>", f.as_str())),
            (None, Some(s)) => tlc::load_spec(&Source::new("spec.tl", s.as_str()), &[]),
            _ => panic!("give exactly one of `formula` and `spec_text`"),
        };
        let input = case.formula.as_ref().or(case.spec_text.as_ref()).unwrap();
        let err = match result {
            Err(e) => e,
            Ok(_) => panic!("`{input}` was accepted"),
        };
        assert_eq!(err.message(), case.message, "`{input}`");
        assert_eq!(format!("{:?}", err.kind()), case.kind, "`{input}`");
    }
}
