//! `tlc dot`: automata as Graphviz DOT, one cluster per task, accepting states doubled, the
//! trap greyed.

use tlc::Result;

use crate::args::ExportArgs;
use crate::input::{artifact, write_output};
use crate::Outcome;

pub fn run(args: &ExportArgs) -> Result<Outcome> {
    let art = artifact(&args.input, &args.set, args.bound.max_states)?;
    let tasks = match &args.task {
        Some(name) => vec![art.select_task(Some(name))?.index()],
        None => art.below(art.root.index()),
    };
    write_output(&args.output, &tlc::dot::to_dot(&art, &tasks))?;
    Ok(Outcome::Yes)
}
