//! The header of an automaton (`header ::= format-version header-item*`): each `header-item`
//! (`States:`, `Start:`, `AP:`, `Alias:`, `Acceptance:`, `acc-name:`, `tool:`, `name:`,
//! `properties:` and any other `HEADERNAME`), and `state-conj`, which `Start:` and the edges
//! share.

use super::check::{Check, Draft};
use super::lex::{unescape, words, Sym, Tok};
use super::{Fail, In, PResult, Parser};
use crate::error::Error;
use crate::hoa::ast::AccCond;
use crate::span::Span;

impl<'a> Parser<'a> {
    /// The header items up to `--BODY--`; returns the span of `--BODY--` and `Acceptance:`.
    pub(super) fn header(
        &self,
        mut i: In<'a>,
        d: &mut Draft,
        hoa: Span,
    ) -> PResult<'a, (Span, (u32, Span, AccCond))> {
        let mut continuation = String::new();
        loop {
            let (tok, span, rest) = self.peek(i)?;
            match tok {
                Tok::Body => {
                    return match d.acceptance.take() {
                        Some(acceptance) => Ok((rest, (span, acceptance))),
                        None => Err(self.fatal(
                            self.error(
                                span,
                                "the header has no `Acceptance:` item",
                                "the header ends here",
                            )
                            .with_note(hoa, "the automaton starts here")
                            .with_help(
                                "every automaton declares its acceptance condition, like \
                                 `Acceptance: 1 Inf(0)` (or `Acceptance: 0 t`)",
                            ),
                        )),
                    };
                }
                Tok::Header(name) => {
                    let (rest, next) = self.header_item(name, span, rest, d, hoa)?;
                    continuation = next;
                    i = rest;
                }
                Tok::End => {
                    return Err(self.fatal(
                        self.error(
                            span,
                            "`--END--` before `--BODY--`",
                            "expected a header item or `--BODY--`",
                        )
                        .with_note(hoa, "the automaton starts here")
                        .with_help("the header ends with `--BODY--`, then come the states"),
                    ))
                }
                _ => {
                    return Err(
                        self.expected(i, format!("{continuation}a header item or `--BODY--`"))
                    )
                }
            }
        }
    }

    /// Fails if the header item `name` (at `span`) was already given.
    fn once(&self, d: &mut Draft, name: &str, span: Span) -> std::result::Result<(), Fail> {
        if let Some(&first) = d.once.get(name) {
            return Err(self.fatal(self.duplicate(name, span, first)));
        }
        d.once.insert(name.to_string(), span);
        Ok(())
    }

    /// The header item `name` given again at `span`, first at `first`.
    fn duplicate(&self, name: &str, span: Span, first: Span) -> Error {
        let e = self
            .error(span, format!("duplicate `{name}:` header"), "given again")
            .with_note(first, "first given here");
        if name == "HOA" {
            e.with_help(
                "the automaton that starts at the first `HOA:` has no `--BODY--`; each \
                 automaton is `HOA: ... --BODY-- ... --END--`",
            )
        } else {
            e.with_help(
                "only `Start:`, `Alias:` and `properties:` may appear more than once in a header",
            )
        }
    }

    /// One header item; `i` is just after its name. Returns the tokens that could have
    /// continued the item, for the error message if what follows is no header item.
    ///
    /// ```text
    /// header-item ::= "States:" INT
    ///              | "Start:" state-conj
    ///              | "AP:" INT STRING*
    ///              | "Alias:" ANAME label-expr
    ///              | "Acceptance:" INT acceptance-cond
    ///              | "acc-name:" IDENTIFIER (BOOLEAN|INT|IDENTIFIER)*
    ///              | "tool:" STRING STRING?
    ///              | "name:" STRING
    ///              | "properties:" IDENTIFIER*
    ///              | HEADERNAME (BOOLEAN|INT|STRING|IDENTIFIER)*
    /// ```
    fn header_item(
        &self,
        name: &'a str,
        span: Span,
        i: In<'a>,
        d: &mut Draft,
        hoa: Span,
    ) -> PResult<'a, String> {
        match name {
            "HOA" => Err(self.fatal(self.duplicate(name, span, hoa))),
            "State" => Err(self.fatal(
                self.error(span, "`State:` in the header", "expected `--BODY--` before the states")
                    .with_note(hoa, "the header of this automaton starts here")
                    .with_help("the header ends with `--BODY--`, then come the states"),
            )),
            "States" => {
                self.once(d, name, span)?;
                let (i, states) = self.int(i, "the number of states")?;
                d.states = Some(states);
                Ok((i, String::new()))
            }
            "Start" => {
                let (i, (conj, _)) = self.state_conj(i, d, true)?;
                d.start.push(conj);
                Ok((i, "`&`, ".to_string()))
            }
            "AP" => {
                self.once(d, name, span)?;
                let (i, ()) = self.aps(i, d)?;
                Ok((i, "a string, ".to_string()))
            }
            "Alias" => {
                let (i, ()) = self.alias(i, d)?;
                Ok((i, "`&`, `|`, ".to_string()))
            }
            "Acceptance" => {
                self.once(d, name, span)?;
                let (i, (sets, sets_span)) = self.int(i, "the number of acceptance sets")?;
                let (i, cond) = self.acc_or(i, &mut d.checks)?;
                d.acceptance = Some((sets, sets_span, cond));
                Ok((i, "`&`, `|`, ".to_string()))
            }
            "acc-name" => {
                self.once(d, name, span)?;
                let (tok, _, mut i) = self.peek(i)?;
                let Tok::Ident(acc) = tok else {
                    return Err(self.expected(i, "an acceptance name (like `Buchi`)"));
                };
                let mut params = Vec::new();
                loop {
                    let (tok, _, rest) = self.peek(i)?;
                    match tok {
                        Tok::Ident(p) | Tok::Int(p) => params.push(p.to_string()),
                        _ => break,
                    }
                    i = rest;
                }
                d.acc_name = Some((acc.to_string(), params));
                Ok((i, "a parameter (an identifier or an integer), ".to_string()))
            }
            "tool" => {
                self.once(d, name, span)?;
                let (tok, first, rest) = self.peek(i)?;
                if !matches!(tok, Tok::Str(_)) {
                    return Err(self.expected(i, "the tool's name as a string"));
                }
                let (tok, second, after) = self.peek(rest)?;
                let (i, values) = match tok {
                    Tok::Str(_) => (after, first.to(second)),
                    _ => (rest, first),
                };
                let raw = self.src().get(values.start..values.end).unwrap_or("");
                d.other_headers.push((name.to_string(), words(raw)));
                Ok((i, String::new()))
            }
            "name" => {
                self.once(d, name, span)?;
                let (tok, _, rest) = self.peek(i)?;
                let Tok::Str(raw) = tok else {
                    return Err(self.expected(i, "the automaton's name as a string"));
                };
                d.name = Some(unescape(raw));
                Ok((rest, String::new()))
            }
            "properties" => {
                let (i, ()) = self.properties(i, d)?;
                Ok((i, "a property, ".to_string()))
            }
            _ => {
                let mut i = i;
                let mut values = Vec::new();
                loop {
                    let (tok, span, rest) = self.peek(i)?;
                    match tok {
                        Tok::Ident(_) | Tok::Int(_) | Tok::Str(_) => {
                            values.push(self.src().get(span.start..span.end).unwrap_or(""));
                        }
                        _ => break,
                    }
                    i = rest;
                }
                d.other_headers.push((name.to_string(), values.join(" ")));
                Ok((i, format!("a value of `{name}:` (an integer, an identifier or a string), ")))
            }
        }
    }

    /// `"AP:" INT STRING*`: the number of strings must be the count, and the names distinct.
    fn aps(&self, i: In<'a>, d: &mut Draft) -> PResult<'a, ()> {
        let (mut i, (count, count_span)) = self.int(i, "the number of atomic propositions")?;
        let mut names: Vec<(String, Span)> = Vec::new();
        loop {
            let (tok, span, rest) = self.peek(i)?;
            let Tok::Str(raw) = tok else { break };
            let name = unescape(raw);
            if let Some((_, first)) = names.iter().find(|(n, _)| *n == name) {
                return Err(self.fatal(
                    self.error(span, format!("atomic proposition {raw} is named twice"), "again")
                        .with_note(*first, "first named here")
                        .with_help("the names of `AP:` must all be different"),
                ));
            }
            names.push((name, span));
            i = rest;
        }
        if names.len() != count as usize {
            let given = match names.len() {
                0 => "no names".to_string(),
                1 => "1 name".to_string(),
                n => format!("{n} names"),
            };
            let mut e = self
                .error(
                    count_span,
                    format!(
                        "`AP:` declares {count} atomic proposition{} but gives {given}",
                        plural(count)
                    ),
                    format!("{count} declared"),
                )
                .with_help(
                    "write one double-quoted name per proposition, like `AP: 2 \"a\" \"b\"`",
                );
            if let (Some((_, first)), Some((_, last))) = (names.first(), names.last()) {
                e = e.with_note(first.to(*last), format!("{given} given"));
            }
            return Err(self.fatal(e));
        }
        d.aps = names.into_iter().map(|(n, _)| n).collect();
        d.ap_count = Some(count_span);
        Ok((i, ()))
    }

    /// `"Alias:" ANAME label-expr`: an alias is defined once, and uses only aliases defined
    /// before it.
    fn alias(&self, i: In<'a>, d: &mut Draft) -> PResult<'a, ()> {
        let (tok, span, rest) = self.peek(i)?;
        let Tok::Alias(name) = tok else {
            return Err(self.expected(i, "an alias name (like `@a`)"));
        };
        if let Some(&(_, first)) = d.alias_defs.get(name) {
            return Err(self.fatal(
                self.error(span, format!("alias `@{name}` is defined twice"), "defined again")
                    .with_note(first, "first defined here")
                    .with_help("an alias may not be redefined; give the second one another name"),
            ));
        }
        let visible = d.aliases.len();
        let (i, label) = self.label_expr(rest, &mut d.checks, visible)?;
        d.alias_defs.insert(name.to_string(), (visible, span));
        d.aliases.push((name.to_string(), label));
        Ok((i, ()))
    }

    /// `"properties:" IDENTIFIER*`, where an identifier may be negated (`!complete`, v1.1).
    fn properties(&self, mut i: In<'a>, d: &mut Draft) -> PResult<'a, ()> {
        loop {
            let (tok, _, rest) = self.peek(i)?;
            match tok {
                Tok::Ident(p) => d.properties.push(p.to_string()),
                Tok::Sym(Sym::Not) => {
                    let (tok, _, after) = self.peek(rest)?;
                    let Tok::Ident(p) = tok else {
                        return Err(self.expected(rest, "a property name after `!`"));
                    };
                    d.properties.push(format!("!{p}"));
                    i = after;
                    continue;
                }
                _ => return Ok((i, ())),
            }
            i = rest;
        }
    }

    /// `state-conj ::= INT | state-conj "&" INT`, in `Start:` (`initial`) or as the
    /// destination of an edge. Returns the states and the span of the whole conjunction.
    pub(super) fn state_conj(
        &self,
        i: In<'a>,
        d: &mut Draft,
        initial: bool,
    ) -> PResult<'a, (Vec<u32>, Span)> {
        let check = |id, span| {
            if initial {
                Check::Initial { id, span }
            } else {
                Check::Target { id, span }
            }
        };
        let (mut i, (first, first_span)) = self.int(i, "a state number")?;
        d.checks.push(check(first, first_span));
        let mut states = vec![first];
        let mut span = first_span;
        loop {
            let (tok, _, rest) = self.peek(i)?;
            if tok != Tok::Sym(Sym::And) {
                return Ok((i, (states, span)));
            }
            let (rest, (next, next_span)) = self.int(rest, "a state number after `&`")?;
            d.checks.push(check(next, next_span));
            states.push(next);
            span = span.to(next_span);
            i = rest;
        }
    }
}

/// `"s"` for counts other than one.
fn plural(n: u32) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}
