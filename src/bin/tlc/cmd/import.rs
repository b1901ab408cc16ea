//! `tlc import`: HOA or Lomap automata (YAML or JSON) into an artifact.

use tlc::artifact::Artifact;
use tlc::automaton::Automaton;
use tlc::hoa::{is_hoa, parse_hoa, to_dfa};
use tlc::{Error, ErrorKind, Result};

use crate::args::ImportArgs;
use crate::input::{read_source, write_output};
use crate::Outcome;

pub fn run(args: &ImportArgs) -> Result<Outcome> {
    let source = read_source(&args.input)?;
    let automata: Vec<(String, Vec<String>, Automaton)> = if is_hoa(source.text()) {
        let parsed = parse_hoa(&source)?;
        if parsed.is_empty() {
            return Err(Error::new(
                ErrorKind::BadHoa,
                format!("{}: no automaton (all aborted?)", source.name()),
            ));
        }
        parsed
            .iter()
            .enumerate()
            .map(|(i, aut)| {
                let dfa = to_dfa(aut, args.reading.into(), args.bound.max_states)?;
                Ok((format!("automaton{i}"), aut.aps.clone(), Automaton::new(&dfa)))
            })
            .collect::<Result<_>>()?
    } else {
        let (names, nfa) = tlc::lomap::from_lomap(&source)?;
        vec![("lomap".to_string(), names, Automaton::new(&nfa.determinize(args.bound.max_states)?))]
    };
    let artifact = Artifact::imported(source.name(), source.text(), automata);
    write_output(&args.output, &artifact.to_json())?;
    Ok(Outcome::Yes)
}
