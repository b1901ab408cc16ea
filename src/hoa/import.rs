//! HOA streams imported as automata of an artifact (`tlc import`, and `import_hoa` in Python):
//! a stream must hold an automaton, and each is named by its place in the stream.

use std::sync::Arc;

use super::{parse_hoa, to_dfa, HoaAutomaton, Reading};
use crate::automaton::Automaton;
use crate::error::{Error, ErrorKind, Result};
use crate::span::Source;

/// Reads every automaton of a HOA stream ([`parse_hoa`]), and fails with
/// [`ErrorKind::BadHoa`] when it holds none (empty, or every automaton aborted): an import
/// needs at least one.
pub fn parse_nonempty(source: &Arc<Source>) -> Result<Vec<HoaAutomaton>> {
    let parsed = parse_hoa(source)?;
    if parsed.is_empty() {
        return Err(Error::new(
            ErrorKind::BadHoa,
            format!("{}: no automaton (all aborted?)", source.name()),
        ));
    }
    Ok(parsed)
}

/// The automata of a stream as [`crate::artifact::Artifact::imported`] takes them: the `i`-th
/// is named `automaton{i}`, reads its `AP:` names and is its DFA under `reading` (at most
/// `max_states` states). Stops at the first that cannot be converted.
pub fn imported(
    automata: &[HoaAutomaton],
    reading: Reading,
    max_states: usize,
) -> Result<Vec<(String, Vec<String>, Automaton)>> {
    automata
        .iter()
        .enumerate()
        .map(|(i, aut)| {
            let dfa = to_dfa(aut, reading, max_states)?;
            Ok((format!("automaton{i}"), aut.aps.clone(), Automaton::new(&dfa)))
        })
        .collect()
}
