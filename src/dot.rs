//! Graphviz DOT (`tlc dot`, `Artifact.to_dot()` in Python): automata as one cluster per task,
//! accepting states doubled, the trap greyed.

use crate::artifact::Artifact;
use crate::hoa::quote;

/// DOT of the tasks `tasks` of `art` (indices into `art.tasks`): a cluster per task when there
/// are several, the task's title as the graph's label when there is one.
pub fn to_dot(art: &Artifact, tasks: &[usize]) -> String {
    let mut out = String::from("digraph tlc {\n  rankdir=LR;\n  node [shape=circle];\n");
    for &t in tasks {
        let task = &art.tasks[t];
        let a = &task.automaton.automaton;
        let title = task.title();
        let indent = if tasks.len() > 1 { "    " } else { "  " };
        if tasks.len() > 1 {
            out.push_str(&format!("  subgraph cluster_{t} {{\n    label={};\n", quote(&title)));
        } else {
            out.push_str(&format!("  label={};\n  labelloc=t;\n", quote(&title)));
        }
        out.push_str(&format!(
            "{indent}t{t}_start [shape=point, label=\"\"];\n{indent}t{t}_start -> t{t}_q0;\n"
        ));
        for q in 0..a.len() as u32 {
            let mut attrs = vec![format!("label=\"{q}\"")];
            if a.is_accepting(q) {
                attrs.push("shape=doublecircle".into());
            }
            if a.trap() == Some(q) {
                attrs
                    .push("style=filled, fillcolor=lightgrey, color=grey, fontcolor=grey40".into());
            }
            out.push_str(&format!("{indent}t{t}_q{q} [{}];\n", attrs.join(", ")));
        }
        for e in a.edges() {
            let label = quote(&e.guard.text(&task.atom_names));
            let grey = if a.trap() == Some(e.to) { ", color=grey, fontcolor=grey40" } else { "" };
            out.push_str(&format!(
                "{indent}t{t}_q{} -> t{t}_q{} [label={label}{grey}];\n",
                e.from, e.to
            ));
        }
        if tasks.len() > 1 {
            out.push_str("  }\n");
        }
    }
    out.push_str("}\n");
    out
}
