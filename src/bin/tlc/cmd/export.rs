//! `tlc hoa`, `tlc lomap` and `tlc rm`: automata for Spot's, Lomap's and reward_machines' users.
//!
//! A hierarchical task reads its sub-tasks' acceptance, which no other tool can supply: it is
//! exported as its flat composition (one automaton over predicates, the artifact's own when it
//! was compiled with `--flat`), and the output says so in a comment (HOA, Lomap YAML, reward
//! machine) and in its name.

use tlc::artifact::{Artifact, CompiledTask};
use tlc::logic::TaskId;
use tlc::Result;

use crate::args::{ExportArgs, LomapArgs, LomapFormatArg};
use crate::input::{artifact, write_output};
use crate::Outcome;

/// What is exported for task `t`: the task itself, or, for a hierarchy, its flat composition
/// with the note that says so.
fn exported(
    art: &Artifact,
    t: TaskId,
    max_states: usize,
) -> Result<(CompiledTask, Option<String>)> {
    match art.flat_task(t, max_states)? {
        Some(flat) => {
            let name = &art.tasks[t.index()].name;
            let note = format!(
                "tlc: the flat composition of hierarchical task `{name}` (its sub-tasks composed \
                 in, over predicates); a sub-task alone: --task NAME"
            );
            Ok((flat, Some(note)))
        }
        None => Ok((art.tasks[t.index()].clone(), None)),
    }
}

pub fn hoa(args: &ExportArgs) -> Result<Outcome> {
    let max_states = args.bound.max_states;
    let art = artifact(&args.input, &args.set, max_states)?;
    let tasks: Vec<usize> = match &args.task {
        Some(name) => vec![art.select_task(Some(name))?.index()],
        // a hierarchical root: its flat composition alone (the tasks below are in it)
        None if art.is_hierarchical(art.root) => vec![art.root.index()],
        None => art.below(art.root.index()),
    };
    let mut text = String::new();
    for t in tasks {
        let (task, note) = exported(&art, TaskId(t as u32), max_states)?;
        let hoa = tlc::hoa::to_hoa(&task.title(), &task.automaton.automaton, &task.atom_names);
        match note {
            // a comment after the format line (HOA v1 allows comments between any tokens)
            Some(note) => {
                let (first, rest) = hoa.split_once('\n').expect("HOA text has a first line");
                text.push_str(&format!("{first}\n/* {note} */\n{rest}"));
            }
            None => text.push_str(&hoa),
        }
    }
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}

pub fn lomap(lomap: &LomapArgs) -> Result<Outcome> {
    let args = &lomap.export;
    let art = artifact(&args.input, &args.set, args.bound.max_states)?;
    let t = art.select_task(args.task.as_deref())?;
    let (task, note) = exported(&art, t, args.bound.max_states)?;
    let value = tlc::lomap::to_lomap(&task.name, &task.automaton.automaton, &task.atom_names)?;
    let text = match lomap.format {
        LomapFormatArg::Yaml => {
            let yaml = tlc::lomap::write(&value, tlc::lomap::LomapFormat::Yaml);
            match note {
                Some(note) => format!("# {note}\n{yaml}"),
                None => yaml,
            }
        }
        // JSON has no comments: the name (`TASK.flat`) says it
        LomapFormatArg::Json => tlc::lomap::write(&value, tlc::lomap::LomapFormat::Json),
    };
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}

pub fn reward_machine(args: &ExportArgs) -> Result<Outcome> {
    let art = artifact(&args.input, &args.set, args.bound.max_states)?;
    let t = art.select_task(args.task.as_deref())?;
    let (task, note) = exported(&art, t, args.bound.max_states)?;
    let mut text =
        tlc::reward_machine::to_reward_machine(&task.automaton.automaton, &task.atom_names)?;
    if let Some(note) = note {
        // the first line is `0 # initial state...`: the note joins its comment
        let (first, rest) = text.split_once('\n').unwrap_or((&text, ""));
        text = format!("{first}; {note}\n{rest}");
    }
    write_output(&args.output, &text)?;
    Ok(Outcome::Yes)
}
