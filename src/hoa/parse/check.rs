//! The automaton being read, and what to check at its `--END--`: the references that the
//! grammar cannot check as it reads (AP indices against `AP:`, aliases against the `Alias:`
//! lines, states against `States:` or the `State:` lines, acceptance sets against
//! `Acceptance:`), checked in file order once the automaton is complete.

use std::collections::HashMap;

use super::Parser;
use crate::error::Error;
use crate::hoa::ast::{AccCond, Label, StateDef};
use crate::span::Span;

/// A reference checked when the automaton is complete, or an error found on the way that only
/// counts if the automaton is not aborted.
pub(super) enum Check {
    /// An atomic proposition of a label.
    Ap { index: u32, span: Span },
    /// An alias used in a label; it must be among the first `visible` aliases.
    Alias { name: String, span: Span, visible: usize },
    /// A state of `Start:`.
    Initial { id: u32, span: Span },
    /// A state an edge goes to.
    Target { id: u32, span: Span },
    /// The number of a `State:` line.
    StateId { id: u32, span: Span },
    /// An acceptance set of `Acceptance:` (`in_condition`) or of a mark.
    Set { set: u32, span: Span, in_condition: bool },
    /// A finished error.
    Failed(Box<Error>),
}

/// The header items and states read so far.
#[derive(Default)]
pub(super) struct Draft {
    pub(super) version: String,
    pub(super) name: Option<String>,
    /// `States:` and the span of its value.
    pub(super) states: Option<(u32, Span)>,
    pub(super) start: Vec<Vec<u32>>,
    pub(super) aps: Vec<String>,
    /// The span of the count of `AP:`.
    pub(super) ap_count: Option<Span>,
    pub(super) acc_name: Option<(String, Vec<String>)>,
    /// `Acceptance:`: the number of sets, the span of that number, the condition.
    pub(super) acceptance: Option<(u32, Span, AccCond)>,
    pub(super) properties: Vec<String>,
    pub(super) aliases: Vec<(String, Label)>,
    /// Where each alias is defined: its index in `aliases` and the span of its name.
    pub(super) alias_defs: HashMap<String, (usize, Span)>,
    pub(super) other_headers: Vec<(String, String)>,
    /// The header items seen so far that may appear once, with the span of their name.
    pub(super) once: HashMap<String, Span>,
    pub(super) body: Vec<StateDef>,
    /// The span of the number of each `State:` line.
    pub(super) state_defs: HashMap<u32, Span>,
    pub(super) checks: Vec<Check>,
}

impl Parser<'_> {
    /// Checks the references of a complete automaton, in file order; `sets` and `sets_span` are
    /// the count of `Acceptance:` and its span.
    pub(super) fn validate(
        &self,
        d: &Draft,
        sets: u32,
        sets_span: Span,
    ) -> std::result::Result<(), Error> {
        for check in &d.checks {
            match check {
                Check::Ap { index, span } => {
                    let count = d.aps.len();
                    if (*index as usize) < count {
                        continue;
                    }
                    let message = format!("atomic proposition {index} is out of range");
                    return Err(match d.ap_count {
                        Some(ap) => self
                            .error(
                                *span,
                                message,
                                format!(
                                    "`AP:` declares {}",
                                    numbered(count, "atomic proposition", "atomic propositions")
                                ),
                            )
                            .with_note(ap, "declared here"),
                        None => self.error(
                            *span,
                            message,
                            "the header has no `AP:` item, so there are no atomic propositions",
                        ),
                    });
                }
                Check::Alias { name, span, visible } => match d.alias_defs.get(name) {
                    Some(&(index, _)) if index < *visible => {}
                    Some(&(_, defined)) => return Err(self
                        .error(
                            *span,
                            format!("alias `@{name}` is used before its definition"),
                            "used here",
                        )
                        .with_note(defined, "defined here, later")
                        .with_help(
                            "an `Alias:` may only use aliases defined on earlier `Alias:` lines",
                        )),
                    None => {
                        return Err(self
                            .error(*span, format!("undefined alias `@{name}`"), "not defined")
                            .with_help(format!(
                                "define it in the header, like `Alias: @{name} 0&!1`"
                            )))
                    }
                },
                Check::Initial { id, span } | Check::Target { id, span } => {
                    let message = if matches!(check, Check::Initial { .. }) {
                        format!("undefined initial state {id}")
                    } else {
                        format!("edge to undefined state {id}")
                    };
                    match d.states {
                        Some((n, _)) if *id < n => {}
                        Some((n, states)) => {
                            return Err(self
                                .error(
                                    *span,
                                    message,
                                    format!(
                                        "`States:` declares {}",
                                        numbered(n as usize, "state", "states")
                                    ),
                                )
                                .with_note(states, "declared here"))
                        }
                        None if d.state_defs.contains_key(id) => {}
                        None => {
                            return Err(self.error(
                                *span,
                                message,
                                format!("no `State: {id}` in the body"),
                            ))
                        }
                    }
                }
                Check::StateId { id, span } => match d.states {
                    Some((n, states)) if *id >= n => {
                        return Err(self
                            .error(
                                *span,
                                format!("state number {id} is out of range"),
                                format!(
                                    "`States:` declares {}",
                                    numbered(n as usize, "state", "states")
                                ),
                            )
                            .with_note(states, "declared here"))
                    }
                    _ => {}
                },
                Check::Set { set, span, in_condition } => {
                    if *set < sets {
                        continue;
                    }
                    let e = self
                        .error(
                            *span,
                            format!("acceptance set {set} is out of range"),
                            format!(
                                "`Acceptance:` declares {}",
                                numbered(sets as usize, "set", "sets")
                            ),
                        )
                        .with_note(sets_span, "declared here");
                    return Err(if *in_condition {
                        e
                    } else {
                        e.with_help(
                            "a mark `{...}` puts a state or an edge in acceptance sets, which \
                             must be among those `Acceptance:` declares",
                        )
                    });
                }
                Check::Failed(e) => return Err(e.as_ref().clone()),
            }
        }
        Ok(())
    }
}

/// `3 states, numbered 0 to 2`, `no sets`, ...
fn numbered(n: usize, one: &str, many: &str) -> String {
    match n {
        0 => format!("no {many}"),
        1 => format!("1 {one}, numbered 0"),
        2 => format!("2 {many}, numbered 0 and 1"),
        _ => format!("{n} {many}, numbered 0 to {}", n - 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbered_counts() {
        assert_eq!(numbered(0, "set", "sets"), "no sets");
        assert_eq!(numbered(1, "set", "sets"), "1 set, numbered 0");
        assert_eq!(numbered(2, "set", "sets"), "2 sets, numbered 0 and 1");
        assert_eq!(numbered(5, "set", "sets"), "5 sets, numbered 0 to 4");
    }
}
