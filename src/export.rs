//! An artifact's tasks in other tools' formats: HOA (Spot), Lomap's FSA, reward machines.
//!
//! A hierarchical task reads its sub-tasks' acceptance, which no other tool can supply: it is
//! exported as its flat composition (one automaton over predicates, the artifact's own when it
//! was compiled with `--flat`), and the output says so in a comment (HOA, Lomap YAML, reward
//! machine) and in its name (`TASK.flat`). `tlc hoa`, `tlc lomap`, `tlc rm` and the Python
//! `Artifact.to_hoa`, `to_lomap`, `to_reward_machine` all write through here.

use crate::artifact::{Artifact, CompiledTask};
use crate::logic::TaskId;
use crate::lomap::LomapFormat;
use crate::Result;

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

/// HOA v1, one automaton after another: the named task, or without a name the root (a
/// hierarchical root alone, as its flat composition) and, below a flat root, every task it
/// reads. `max_states` bounds the composition.
pub fn hoa(art: &Artifact, task: Option<&str>, max_states: usize) -> Result<String> {
    let tasks: Vec<usize> = match task {
        Some(name) => vec![art.select_task(Some(name))?.index()],
        None if art.is_hierarchical(art.root) => vec![art.root.index()],
        None => art.below(art.root.index()),
    };
    let mut text = String::new();
    for t in tasks {
        let (task, note) = exported(art, TaskId(t as u32), max_states)?;
        let hoa = crate::hoa::to_hoa(&task.title(), &task.automaton.automaton, &task.atom_names);
        match note {
            // a comment after the format line (HOA v1 allows comments between any tokens)
            Some(note) => {
                let (first, rest) = hoa.split_once('\n').expect("HOA text has a first line");
                text.push_str(&format!("{first}\n/* {note} */\n{rest}"));
            }
            None => text.push_str(&hoa),
        }
    }
    Ok(text)
}

/// Lomap's FSA for the named task or the root: the YAML document `Fsa.load_yaml` reads, or
/// the same structure as JSON (which has no comments: the name `TASK.flat` says it).
pub fn lomap(
    art: &Artifact,
    task: Option<&str>,
    format: LomapFormat,
    max_states: usize,
) -> Result<String> {
    let t = art.select_task(task)?;
    let (task, note) = exported(art, t, max_states)?;
    let value = crate::lomap::to_lomap(&task.name, &task.automaton.automaton, &task.atom_names)?;
    let text = crate::lomap::write(&value, format);
    Ok(match (note, format) {
        (Some(note), LomapFormat::Yaml) => format!("# {note}\n{text}"),
        _ => text,
    })
}

/// The reward_machines text format for the named task or the root.
pub fn reward_machine(art: &Artifact, task: Option<&str>, max_states: usize) -> Result<String> {
    let t = art.select_task(task)?;
    let (task, note) = exported(art, t, max_states)?;
    let text =
        crate::reward_machine::to_reward_machine(&task.automaton.automaton, &task.atom_names)?;
    Ok(match note {
        // the first line is `0 # initial state...`: the note joins its comment
        Some(note) => {
            let (first, rest) = text.split_once('\n').unwrap_or((&text, ""));
            format!("{first}; {note}\n{rest}")
        }
        None => text,
    })
}
