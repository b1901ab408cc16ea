//! Stage 1: text to syntax trees. See `grammar/tl.ebnf` for the grammar.

pub mod ast;
pub mod lex;
mod parse;
pub mod spot;

pub use ast::*;
pub use parse::{parse_formula, parse_spec, FUNCTIONS, NEST_LIMIT};
