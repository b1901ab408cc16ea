//! The body of an automaton (`body ::= (state-name edge*)*`, up to `--END--`): `state-name`,
//! `edge` and `acc-sig`, and the rules on the labels of a state's edges, checked when the state
//! is complete.

use super::check::{Check, Draft};
use super::lex::{unescape, Sym, Tok};
use super::{In, PResult, Parser};
use crate::error::Error;
use crate::hoa::ast::{EdgeDef, StateDef};
use crate::span::Span;

/// A `State:` whose edges are being read.
struct OpenState {
    def: StateDef,
    /// `State:` up to the state number.
    head: Span,
    /// The span of the state label, if any.
    label: Option<Span>,
    /// For each edge: the span of its label (if any) and of the whole edge.
    edges: Vec<(Option<Span>, Span)>,
}

impl<'a> Parser<'a> {
    /// `body ::= (state-name edge*)*`, up to and including `--END--`, whose span is returned.
    pub(super) fn body(&self, mut i: In<'a>, d: &mut Draft, body: Span) -> PResult<'a, Span> {
        let mut open: Option<OpenState> = None;
        loop {
            let (tok, span, rest) = self.peek(i)?;
            match tok {
                Tok::Header("State") => {
                    if let Some(state) = open.take() {
                        self.close_state(state, d);
                    }
                    let (rest, state) = self.state_name(span, rest, d)?;
                    open = Some(state);
                    i = rest;
                }
                Tok::Int(_) | Tok::Sym(Sym::LBracket) => {
                    let Some(state) = open.as_mut() else {
                        return Err(self.fatal(
                            self.error(
                                span,
                                "edge before the first `State:`",
                                "this edge has no source state",
                            )
                            .with_note(body, "the body starts here")
                            .with_help(
                                "the body lists states, each `State: n` followed by its edges",
                            ),
                        ));
                    };
                    let (rest, (edge, label_span)) = self.edge(i, d)?;
                    state.def.span = state.def.span.to(edge.span);
                    state.edges.push((label_span, edge.span));
                    state.def.edges.push(edge);
                    i = rest;
                }
                Tok::End => {
                    if let Some(state) = open.take() {
                        self.close_state(state, d);
                    }
                    return Ok((rest, span));
                }
                Tok::Eof => {
                    return Err(self.fatal(
                        self.error(
                            span,
                            "missing `--END--` at the end of the input",
                            "expected `--END--`",
                        )
                        .with_note(body, "the body starts here and is never closed")
                        .with_help(
                            "every automaton ends with `--END--` (or `--ABORT--` to discard it)",
                        ),
                    ))
                }
                Tok::Header("HOA") => {
                    return Err(self.fatal(
                        self.error(
                            span,
                            "missing `--END--` before the next automaton",
                            "a new automaton starts here",
                        )
                        .with_note(body, "the body of the previous automaton starts here")
                        .with_help(
                            "every automaton ends with `--END--` (or `--ABORT--` to discard it)",
                        ),
                    ))
                }
                _ => {
                    let what = if open.is_some() {
                        "an edge, `State:` or `--END--`"
                    } else {
                        "`State:` or `--END--`"
                    };
                    return Err(self.expected(i, what));
                }
            }
        }
    }

    /// `state-name ::= "State:" label? INT STRING? acc-sig?`; `i` is just after `State:`, at
    /// `keyword`.
    fn state_name(&self, keyword: Span, i: In<'a>, d: &mut Draft) -> PResult<'a, OpenState> {
        let (i, (label, label_span)) = self.optional_label(i, &mut d.checks)?;
        let what = if label.is_some() {
            "the state number after the label"
        } else {
            "a state number or a state label"
        };
        let (i, (id, id_span)) = self.int(i, what)?;
        d.checks.push(Check::StateId { id, span: id_span });
        match d.state_defs.get(&id) {
            Some(&first) => d.checks.push(Check::Failed(Box::new(
                self.error(id_span, format!("state {id} is defined twice"), "defined again")
                    .with_note(first, "first defined here")
                    .with_help("each state has one `State:` line, followed by all its edges"),
            ))),
            None => {
                d.state_defs.insert(id, id_span);
            }
        }
        let mut span = keyword.to(id_span);
        let (tok, name_span, rest) = self.peek(i)?;
        let (i, name) = match tok {
            Tok::Str(raw) => {
                span = span.to(name_span);
                (rest, Some(unescape(raw)))
            }
            _ => (i, None),
        };
        let (i, marks) = self.marks(i, &mut d.checks, &mut span)?;
        let def = StateDef { id, name, label, marks, edges: Vec::new(), span };
        Ok((i, OpenState { def, head: keyword.to(id_span), label: label_span, edges: Vec::new() }))
    }

    /// `edge ::= label? state-conj acc-sig?`; returns the edge and the span of its label.
    fn edge(&self, i: In<'a>, d: &mut Draft) -> PResult<'a, (EdgeDef, Option<Span>)> {
        let (i, (label, label_span)) = self.optional_label(i, &mut d.checks)?;
        let i = match label_span {
            Some(_) => {
                let (tok, _, _) = self.peek(i)?;
                if !matches!(tok, Tok::Int(_)) {
                    return Err(self.expected(i, "the destination state of the edge"));
                }
                i
            }
            None => i,
        };
        let (i, (targets, targets_span)) = self.state_conj(i, d, false)?;
        let mut span = label_span.map_or(targets_span, |l| l.to(targets_span));
        let (i, marks) = self.marks(i, &mut d.checks, &mut span)?;
        Ok((i, (EdgeDef { label, targets, marks, span }, label_span)))
    }

    /// `acc-sig ::= "{" INT* "}"`, if the next token is `{`; `span` is extended over it.
    fn marks(
        &self,
        i: In<'a>,
        checks: &mut Vec<Check>,
        span: &mut Span,
    ) -> PResult<'a, Option<Vec<u32>>> {
        let (tok, open, after) = self.peek(i)?;
        if tok != Tok::Sym(Sym::LBrace) {
            return Ok((i, None));
        }
        let mut i = after;
        let mut sets = Vec::new();
        loop {
            let (tok, tok_span, rest) = self.peek(i)?;
            match tok {
                Tok::Int(_) => {
                    let (rest, (set, set_span)) = self.int(i, "an acceptance set number")?;
                    checks.push(Check::Set { set, span: set_span, in_condition: false });
                    sets.push(set);
                    i = rest;
                }
                Tok::Sym(Sym::RBrace) => {
                    *span = span.to(open.to(tok_span));
                    return Ok((rest, Some(sets)));
                }
                _ => return Err(self.expected(i, "an acceptance set number or `}`")),
            }
        }
    }

    /// Checks the labels of a state whose edges are all read, and adds it to the body.
    ///
    /// "If a state has a `label`, no outgoing edge of this state should have a `label`. [...]
    /// If an edge has a `label`, all edges of this state should have a `label`. If one state has
    /// no `label`, and no labeled edges, then there should be exactly 2^a edges listed, where a
    /// is the number of atomic propositions."
    fn close_state(&self, state: OpenState, d: &mut Draft) {
        let id = state.def.id;
        let failed = if let Some(state_label) = state.label {
            state.edges.iter().find_map(|(label, _)| *label).map(|edge_label| {
                self.error(
                    edge_label,
                    format!("state {id} has a state label, so its edges cannot have labels"),
                    "edge label",
                )
                .with_note(state_label, "state label")
                .with_help("label either the state (`State: [label] n`) or each of its edges")
            })
        } else if let Some(&(first_label, first_edge)) = state.edges.first() {
            let labeled = first_label.is_some();
            if let Some(&(label, edge)) = state.edges.iter().find(|(l, _)| l.is_some() != labeled) {
                let (here, first) = match label {
                    Some(label) => (label, "the first edge has no label"),
                    None => (edge, "the first edge has a label"),
                };
                let what = if label.is_some() { "labeled" } else { "not labeled" };
                Some(
                    self.error(here, format!("state {id} mixes labeled and unlabeled edges"), what)
                        .with_note(first_label.unwrap_or(first_edge), first)
                        .with_help(
                            "either every edge of a state has a label, or none has and the state \
                             lists 2^|AP| edges (implicit labels)",
                        ),
                )
            } else if labeled {
                None
            } else {
                self.implicit_count(&state, d)
            }
        } else {
            None
        };
        if let Some(e) = failed {
            d.checks.push(Check::Failed(Box::new(e)));
        }
        d.body.push(state.def);
    }

    /// The error for a state with implicit labels and a number of edges other than 2^|AP|.
    fn implicit_count(&self, state: &OpenState, d: &Draft) -> Option<Error> {
        let count = state.edges.len();
        let ap_count = d.aps.len();
        let needed = u32::try_from(ap_count).ok().and_then(|k| 1usize.checked_shl(k));
        if needed == Some(count) {
            return None;
        }
        let needed = needed.map_or_else(|| format!("2^{ap_count}"), |n| n.to_string());
        let id = state.def.id;
        let props = match ap_count {
            0 => "no atomic propositions".to_string(),
            1 => "1 atomic proposition".to_string(),
            k => format!("{k} atomic propositions"),
        };
        let edges = if count == 1 { "1 edge".to_string() } else { format!("{count} edges") };
        let mut e = self
            .error(
                state.head,
                format!(
                    "state {id} has {edges} with implicit labels, but {props} need exactly {needed}"
                ),
                format!("{edges} without labels"),
            )
            .with_help(
                "without labels, edge k of a state is taken on letter k (AP 0 is the least \
                 significant bit); label the edges with `[...]` to list fewer",
            );
        if let Some(ap) = d.ap_count {
            e = e.with_note(ap, format!("{props} declared here"));
        }
        Some(e)
    }
}
