//! `tlc hoa`, `tlc lomap` and `tlc rm`: automata for Spot's, Lomap's and reward_machines' users,
//! written by [`tlc::export`] (a hierarchy as its flat composition, with a note that says so).

use tlc::Result;

use crate::args::{ExportArgs, LomapArgs, LomapFormatArg};
use crate::input::{artifact, write_output};
use crate::Outcome;

pub fn hoa(args: &ExportArgs) -> Result<Outcome> {
    let max_states = args.bound.max_states;
    let art = artifact(&args.input, &args.set, max_states)?;
    let text = tlc::export::hoa(&art, args.task.as_deref(), max_states)?;
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}

pub fn lomap(lomap: &LomapArgs) -> Result<Outcome> {
    let args = &lomap.export;
    let max_states = args.bound.max_states;
    let art = artifact(&args.input, &args.set, max_states)?;
    let format = match lomap.format {
        LomapFormatArg::Yaml => tlc::lomap::LomapFormat::Yaml,
        LomapFormatArg::Json => tlc::lomap::LomapFormat::Json,
    };
    let text = tlc::export::lomap(&art, args.task.as_deref(), format, max_states)?;
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}

pub fn reward_machine(args: &ExportArgs) -> Result<Outcome> {
    let max_states = args.bound.max_states;
    let art = artifact(&args.input, &args.set, max_states)?;
    let text = tlc::export::reward_machine(&art, args.task.as_deref(), max_states)?;
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}
