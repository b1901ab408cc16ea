//! `tlc hoa`, `tlc lomap` and `tlc rm`: automata for Spot's, Lomap's and reward_machines' users.

use tlc::Result;

use crate::args::{ExportArgs, LomapArgs, LomapFormatArg};
use crate::input::{artifact, write_output};
use crate::Outcome;

pub fn hoa(args: &ExportArgs) -> Result<Outcome> {
    let art = artifact(&args.input, &args.set, args.bound.max_states)?;
    let tasks = match &args.task {
        Some(name) => vec![art.select_task(Some(name))?.index()],
        None => art.below(art.root.index()),
    };
    let mut text = String::new();
    for t in tasks {
        let task = &art.tasks[t];
        text.push_str(&tlc::hoa::to_hoa(
            &task.title(),
            &task.automaton.automaton,
            &task.atom_names,
        ));
    }
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}

pub fn lomap(lomap: &LomapArgs) -> Result<Outcome> {
    let args = &lomap.export;
    let art = artifact(&args.input, &args.set, args.bound.max_states)?;
    let task = &art.tasks[art.select_task(args.task.as_deref())?.index()];
    let value = tlc::lomap::to_lomap(&task.name, &task.automaton.automaton, &task.atom_names)?;
    let format = match lomap.format {
        LomapFormatArg::Yaml => tlc::lomap::LomapFormat::Yaml,
        LomapFormatArg::Json => tlc::lomap::LomapFormat::Json,
    };
    write_output(&args.output, &tlc::lomap::write(&value, format))?;
    Ok(Outcome::Yes)
}

pub fn reward_machine(args: &ExportArgs) -> Result<Outcome> {
    let art = artifact(&args.input, &args.set, args.bound.max_states)?;
    let task = &art.tasks[art.select_task(args.task.as_deref())?.index()];
    let text = tlc::reward_machine::to_reward_machine(&task.automaton.automaton, &task.atom_names)?;
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}
