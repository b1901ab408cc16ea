//! tlc: scTLTL task specifications for temporal-logic-guided reinforcement learning.
//!
//! # Pipeline
//!
//! ```text
//! text ──syntax──▶ SpecAst / FormulaAst ──logic──▶ Spec (resolved, normal form) ──eval──▶ Verdict
//! ```
//!
//! - [`syntax`]: the nom lexer and parser (grammar: `grammar/tl.ebnf`), spans on every node.
//! - [`logic`]: name resolution, constant folding, co-safety checks, negation normal form
//!   through smart constructors, and a printer whose output parses back to the same formula.
//! - [`eval`]: trajectories, the evaluator (Boolean verdict and robustness), and the reference
//!   semantics it is tested against.
//! - [`error`]: errors as data, rendered with the source line and a caret by the binary.
//!
//! # Example
//!
//! ```
//! use tlc::eval::{evaluate, Settings, Trace};
//! use tlc::span::Source;
//!
//! let src = Source::new("grid.tl", "var x, y;
//!     pred A = abs(x - 1) + abs(y - 1) < 1.5;
//!     pred C = abs(x - 1) + abs(y - 7) < 1.5;
//!     task reach_a = F A;
//!     task reach_c = F C;
//!     task main = F (reach_a & F reach_c);");
//! let spec = tlc::load_spec(&src, &[])?;
//! let trace = Trace::new(vec!["x".into(), "y".into()], &[vec![1.0, 1.0], vec![1.0, 7.0]]);
//! let verdict = evaluate(&spec, spec.root()?, &trace, Settings::default())?;
//! assert!(verdict.satisfied);
//! assert_eq!(verdict.robustness, 1.5);
//! # Ok::<(), tlc::Error>(())
//! ```
#![deny(missing_docs)]

pub mod config;
pub mod error;
pub mod span;
pub mod syntax;

pub use error::{Error, ErrorKind, Result};
pub mod artifact;
pub mod automaton;
pub mod dot;
pub mod eval;
pub mod export;
pub mod hoa;
pub mod logic;
pub mod lomap;
pub mod nn;
pub mod output;
pub mod plot;
pub mod reward_machine;
pub mod runtime;

use std::sync::Arc;

use span::Source;

/// Parses and lowers a spec file; `overrides` replace constants (`--set NAME=VALUE`).
pub fn load_spec(source: &Arc<Source>, overrides: &logic::Overrides) -> Result<logic::Spec> {
    automaton::set_phase(automaton::Phase::Reading);
    let ast = syntax::parse_spec(source)?;
    logic::lower_spec(&ast, source, overrides)
}

/// Parses and lowers a bare formula over free propositions into a spec whose one task is `main`.
pub fn load_formula(source: &Arc<Source>) -> Result<logic::Spec> {
    automaton::set_phase(automaton::Phase::Reading);
    let ast = syntax::parse_formula(source)?;
    logic::lower_formula(&ast, source)
}

/// Parses a bare formula in Spot's syntax (see [`syntax::spot`]) and lowers it as
/// [`load_formula`] does; `x` says how Spot's plain `X` is read.
pub fn load_spot_formula(
    source: &Arc<Source>,
    x: syntax::spot::NextReading,
) -> Result<logic::Spec> {
    let ast = syntax::spot::parse_spot(source, x)?;
    logic::lower_formula(&ast, source)
}
