//! Golden diagnostics: every input under `fixtures/errors/` must be rejected, and its rendered
//! error must equal the `.err` file beside it byte for byte. `.tl` files are specs, `.ltl` files
//! bare formulas, `.spot` bare formulas in Spot's syntax (`.spotweak`: with Spot's `X` read as
//! the weak next), `.csv` files trajectories read for `fixtures/specs/grid.tl`.
//! `TLC_BLESS=1 cargo test --test golden` rewrites the `.err` files (review the diff).

use std::path::{Path, PathBuf};

use tlc::eval::{bind_vars, Trace};
use tlc::syntax::spot::NextReading;

mod common;
use tlc::span::Source;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn reject(path: &Path) -> tlc::Error {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.file_name().unwrap().to_str().unwrap();
    let src = Source::new(name, text.trim_end_matches('\n'));
    let result = match path.extension().and_then(|e| e.to_str()) {
        Some("tl") => tlc::load_spec(&src, &[]).map(drop),
        Some("ltl") => tlc::load_formula(&src).map(drop),
        Some("spot") => tlc::load_spot_formula(&src, NextReading::Strong).map(drop),
        Some("spotweak") => tlc::load_spot_formula(&src, NextReading::Weak).map(drop),
        Some("csv") => {
            let grid = std::fs::read_to_string(fixtures().join("specs/grid.tl")).unwrap();
            let spec = tlc::load_spec(&Source::new("grid.tl", grid), &[]).unwrap();
            Trace::from_csv(&src).and_then(|t| bind_vars(&spec, &t)).map(drop)
        }
        _ => panic!("unexpected fixture {}", path.display()),
    };
    match result {
        Err(e) => e,
        Ok(()) => panic!("{} was accepted", path.display()),
    }
}

#[test]
fn every_error_fixture_renders_as_its_golden() {
    let dir = fixtures().join("errors");
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "err"))
        .collect();
    inputs.sort();
    assert!(inputs.len() >= 30, "fixtures missing from {}", dir.display());
    let mut stems: Vec<_> = inputs.iter().map(|p| p.with_extension("")).collect();
    stems.dedup();
    assert_eq!(stems.len(), inputs.len(), "two fixtures share a golden file name");
    let mut failures = Vec::new();
    for input in &inputs {
        common::check_golden(input, &reject(input).render(), &mut failures);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn formulas_nested_100000_deep_get_an_error() {
    for text in [
        format!("{}a{}", "(".repeat(100_000), ")".repeat(100_000)),
        format!("{}a", "F ".repeat(100_000)),
        format!("{}a", "!".repeat(100_000)),
        format!("a{}", " U a".repeat(100_000)),
        format!("a{}", " -> a".repeat(100_000)),
        format!("x{} < 1", " + x".repeat(100_000)),
        format!("{}x < 1", "-".repeat(100_000)),
        format!("{}x{} < 1", "abs(".repeat(100_000), ")".repeat(100_000)),
        "(".repeat(100_000),
    ] {
        let err = tlc::load_formula(&Source::new("deep", text.as_str())).unwrap_err();
        assert_eq!(err.kind(), tlc::ErrorKind::TooDeep, "{}", err.render());
    }
    // a long flat chain is not deep: `&` and `|` are n-ary
    let wide = format!("a{}", " & a".repeat(100_000));
    assert!(tlc::load_formula(&Source::new("wide", wide.as_str())).is_ok());
}

#[test]
fn nesting_up_to_the_limit_is_accepted() {
    let depth = tlc::syntax::NEST_LIMIT - 1;
    let text = format!("{}a{}", "(F ".repeat(depth / 2), ")".repeat(depth / 2));
    assert!(tlc::load_formula(&Source::new("deep", text.as_str())).is_ok());
}
