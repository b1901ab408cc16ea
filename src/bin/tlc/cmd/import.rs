//! `tlc import`: HOA or Lomap automata (YAML or JSON) into an artifact.

use tlc::artifact::Artifact;
use tlc::hoa::{imported, is_hoa, parse_nonempty};
use tlc::Result;

use crate::args::ImportArgs;
use crate::input::{read_source, write_output};
use crate::Outcome;

pub fn run(args: &ImportArgs) -> Result<Outcome> {
    let source = read_source(&args.input)?;
    let automata = if is_hoa(source.text()) {
        imported(&parse_nonempty(&source)?, args.reading.into(), args.bound.max_states)?
    } else {
        tlc::lomap::imported(&source, args.bound.max_states)?
    };
    let artifact = Artifact::imported(source.name(), source.text(), automata);
    write_output(&args.output, &artifact.to_json())?;
    Ok(Outcome::Yes)
}
