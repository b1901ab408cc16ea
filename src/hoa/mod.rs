//! The Hanoi Omega-Automata format, version 1 (SPEC 5): writing tlc's automata the way Spot
//! writes deterministic Büchi automata, and reading every automaton of a stream.

mod ast;
mod convert;
mod emit;
mod import;
mod parse;

pub use ast::*;
pub use convert::{resolve, to_dfa, Reading};
pub use emit::{label, quote, to_hoa};
pub use import::{imported, parse_nonempty};
pub use parse::*;

/// Whether a text is HOA: after whitespace and comments, it starts with `HOA:`.
pub fn is_hoa(text: &str) -> bool {
    let mut rest = text.trim_start();
    while let Some(r) = rest.strip_prefix("/*") {
        rest = r.find("*/").map_or("", |e| &r[e + 2..]).trim_start();
    }
    rest.starts_with("HOA:")
}
