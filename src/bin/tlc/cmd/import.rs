//! `tlc import`: HOA or Lomap automata (YAML or JSON) into an artifact.

use tlc::artifact::Artifact;
use tlc::hoa::{imported, is_hoa, parse_nonempty};
use tlc::Result;

use crate::args::ImportArgs;
use crate::input::{read_source, write_output};
use crate::Outcome;

pub fn run(args: &ImportArgs) -> Result<Outcome> {
    let source = read_source(&args.input)?;
    if looks_like_reward_machine(source.text()) {
        return Err(tlc::Error::new(
            tlc::ErrorKind::Usage,
            format!(
                "`{}` looks like a reward machine (the reward_machines project's text format: \
                 `(u1, u2, 'dnf', ConstantRewardFunction(r))` lines), which tlc writes \
                 (`tlc rm`) but does not read",
                args.input
            ),
        )
        .with_help("tlc import reads HOA (`HOA: v1 ...`) and Lomap files (YAML or JSON)"));
    }
    let automata = if is_hoa(source.text()) {
        imported(&parse_nonempty(&source)?, args.reading.into(), args.bound.max_states)?
    } else {
        tlc::lomap::imported(&source, args.bound.max_states)?
    };
    let artifact = Artifact::imported(source.name(), source.text(), automata);
    write_output(&args.output, &artifact.to_json())?;
    Ok(Outcome::Yes)
}

/// Whether `text` is in the reward_machines project's format (what `tlc rm` writes): a line
/// `(u1, u2, 'dnf', ...RewardFunction(r))`.
fn looks_like_reward_machine(text: &str) -> bool {
    text.lines().any(|l| l.trim_start().starts_with('(') && l.contains("RewardFunction("))
}
