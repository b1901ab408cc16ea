//! Reading HOA v1 and v1.1 streams (<http://adl.github.io/hoaf/>) into [`HoaAutomaton`]s.
//!
//! Tokens come from a nom lexer (the "Common Tokens" of the specification, with nested
//! `/* ... */` comments); the productions are a recursive descent whose doc comments quote the
//! grammar of the specification. Whitespace, newlines included, only separates tokens, so the
//! one-line output of `autfilt -Hl` reads like any other.
//!
//! An automaton is checked once its `--END--` is read: AP indices against `AP:`, aliases
//! against the `Alias:` lines before their use, states against `States:` (or, without it,
//! against the `State:` lines), acceptance marks against `Acceptance: m`, and the labels of
//! each state (a state label and edge labels do not mix; implicit labels need `2^|AP|` edges).
//! An automaton ended by `--ABORT--` (allowed after any token) is skipped, errors included, and
//! reading resumes after it.
//!
//! Spot extensions accepted beyond the v1 grammar: identifiers and header names may contain `.`
//! (`HOA: v1.1`, `spot.highlight.edges:`), and `properties:` may list negated properties
//! (`!complete`, HOA v1.1).
//!
//! The productions are split along the grammar: the tokens in `lex`, the header items in
//! `header`, labels and acceptance conditions in `label`, states and edges in `body`, and
//! the references checked at `--END--` in `check`. This file holds the entry point, the cursor
//! over the tokens (with its errors), and `stream` and `automaton`.

mod body;
mod check;
mod header;
mod label;
mod lex;

use std::cell::Cell;
use std::sync::Arc;

use nom::IResult;

use super::ast::HoaAutomaton;
use crate::error::{Error, ErrorKind, Result};
use crate::span::{Source, Span};

use check::Draft;
use lex::{int_value, skip_trivia, token, Sym, Tok, MAX_INT};

/// How deep `!` and parentheses may nest in a label or an acceptance condition. Deeper input
/// gets [`ErrorKind::TooDeep`], never a stack overflow.
pub const HOA_NEST_LIMIT: usize = 256;

/// When less than this much stack is left at a nesting step, a new segment is allocated.
const STACK_RED_ZONE: usize = 128 * 1024;
/// The size of each new stack segment.
const STACK_GROWTH: usize = 2 * 1024 * 1024;

/// Reads every automaton of a HOA stream, in order. An automaton ended by `--ABORT--` is
/// skipped; a stream of whitespace and comments holds no automata.
///
/// ```
/// use tlc::span::Source;
/// let src = Source::new("a.hoa", "HOA: v1 States: 1 Start: 0 AP: 1 \"a\" Acceptance: 1 Inf(0)
///     --BODY-- State: 0 {0} [0] 0 --END--");
/// let automata = tlc::hoa::parse_hoa(&src)?;
/// assert_eq!(automata[0].aps, ["a"]);
/// assert_eq!(automata[0].body[0].edges[0].label, Some(tlc::hoa::Label::Ap(0)));
/// # Ok::<(), tlc::Error>(())
/// ```
pub fn parse_hoa(source: &Arc<Source>) -> Result<Vec<HoaAutomaton>> {
    let text = source.text();
    let end = text.trim_end_matches([' ', '\t', '\r', '\n']).len();
    let p = Parser { source, depth: Cell::new(0), opener: Cell::new(Opener::None), end };
    match p.stream(text) {
        Ok((_, automata)) => Ok(automata),
        Err(nom::Err::Error(e) | nom::Err::Failure(e)) => Err(p.render(e)),
        Err(nom::Err::Incomplete(_)) => {
            Err(Error::new(ErrorKind::Internal, "the HOA parser asked for more input"))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The parser
// ---------------------------------------------------------------------------------------------

/// A parse failure.
#[derive(Debug)]
enum PErr {
    /// Something else was expected at byte `at`; the token found there is described when the
    /// error is rendered.
    Expected { at: usize, what: String },
    /// A finished error.
    Fatal(Box<Error>),
    /// `--ABORT--`, ending at byte `after`.
    Abort { after: usize },
}

type In<'a> = &'a str;
type PResult<'a, T> = IResult<In<'a>, T, PErr>;
type Next<'a> = (Tok<'a>, Span, In<'a>);
type Fail = nom::Err<PErr>;

struct Parser<'a> {
    source: &'a Arc<Source>,
    depth: Cell<usize>,
    opener: Cell<Opener>,
    /// The end of the text without its trailing whitespace: errors at the end point there.
    end: usize,
}

/// The part of an automaton being read, for errors at the end of the input.
#[derive(Clone, Copy)]
enum Opener {
    None,
    /// The header, opened by `HOA:` here.
    Header(Span),
    /// The body, opened by `--BODY--` here.
    Body(Span),
}

impl<'a> Parser<'a> {
    fn src(&self) -> &'a str {
        self.source.text()
    }

    fn off(&self, i: In<'a>) -> usize {
        self.src().len() - i.len()
    }

    fn error(&self, span: Span, message: impl Into<String>, label: impl Into<String>) -> Error {
        Error::at(ErrorKind::BadHoa, message, self.source, span, label)
    }

    fn fatal(&self, e: Error) -> Fail {
        nom::Err::Failure(PErr::Fatal(Box::new(e)))
    }

    /// A failure "expected `what`" at the next token of `i`.
    fn expected(&self, i: In<'a>, what: impl Into<String>) -> Fail {
        let at = self.off(skip_trivia(i).unwrap_or(i));
        nom::Err::Failure(PErr::Expected { at, what: what.into() })
    }

    fn render(&self, e: PErr) -> Error {
        match e {
            PErr::Fatal(e) => *e,
            PErr::Abort { after } => Error::new(
                ErrorKind::Internal,
                format!("`--ABORT--` at byte {after} escaped the HOA stream reader"),
            ),
            PErr::Expected { at, what } => {
                let (tok, rest) = token(self.src().get(at..).unwrap_or(""));
                if tok == Tok::Eof {
                    return self.end_of_input(&what);
                }
                let span = Span::new(at, self.off(rest));
                let found = tok.describe();
                let err = self.error(
                    span,
                    format!("expected {what}, found {found}"),
                    format!("expected {what}"),
                );
                match tok {
                    Tok::Ident(_) if what.starts_with("a label") => err.with_help(
                        "labels name atomic propositions by their number in `AP:` (like `0` or \
                         `!1`), or by an alias (`@name`)",
                    ),
                    _ => err,
                }
            }
        }
    }

    /// The input ends where `what` was expected.
    fn end_of_input(&self, what: &str) -> Error {
        let here = Span::new(self.end, self.end);
        match self.opener.get() {
            Opener::Body(body) => self
                .error(
                    here,
                    format!("unexpected end of input in the body of an automaton: expected {what}"),
                    "the input ends here",
                )
                .with_note(body, "the body starts here and is never closed by `--END--`")
                .with_help("the automaton is truncated; every automaton ends with `--END--`"),
            Opener::Header(hoa) => self
                .error(
                    here,
                    format!(
                        "unexpected end of input in the header of an automaton: expected {what}"
                    ),
                    "the input ends here",
                )
                .with_note(hoa, "the automaton starts here and never reaches `--BODY--`")
                .with_help(
                    "the automaton is truncated; a header is followed by `--BODY--`, the states, \
                     and `--END--`",
                ),
            Opener::None => self.error(
                here,
                format!("unexpected end of input: expected {what}"),
                "the input ends here",
            ),
        }
    }

    /// The next token after trivia, its span and the input after it, with lexical errors
    /// reported; `--ABORT--` is returned as a token.
    fn lex(&self, i: In<'a>) -> std::result::Result<Next<'a>, Fail> {
        let i = skip_trivia(i).map_err(|rel| {
            let at = self.off(i) + rel;
            self.fatal(
                self.error(
                    Span::new(at, at + 2),
                    "unclosed comment",
                    "this comment is never closed",
                )
                .with_help("close it with `*/` (comments nest: each `/*` needs its own `*/`)"),
            )
        })?;
        let start = self.off(i);
        let (tok, rest) = token(i);
        let span = Span::new(start, self.off(rest));
        match tok {
            Tok::Eof => Ok((tok, Span::new(self.end, self.end), rest)),
            Tok::Int(digits) if int_value(digits).is_none() => {
                let e = if digits.len() > 1 && digits.starts_with('0') {
                    self.error(span, format!("malformed integer `{digits}`"), "leading zero")
                        .with_help("HOA integers are written without leading zeros")
                } else {
                    self.error(span, format!("integer `{digits}` is too large"), "too large")
                        .with_help(format!("HOA integers are at most {MAX_INT} (2^31 - 1)"))
                };
                Err(self.fatal(e))
            }
            Tok::OpenStr => Err(self.fatal(
                self.error(
                    Span::new(start, start + 1),
                    "unclosed string",
                    "this string is never closed",
                )
                .with_help("close it with `\"`; write `\\\"` for a quote inside a string"),
            )),
            Tok::Marker(text) => Err(self.fatal(
                self.error(span, format!("unknown marker `{text}`"), "not a HOA marker")
                    .with_help("the markers are `--BODY--`, `--END--` and `--ABORT--`"),
            )),
            Tok::Unknown(c) => Err(self.fatal(self.error(
                span,
                format!("unexpected character {}", crate::span::describe_char(c)),
                "no HOA token starts with this character",
            ))),
            _ => Ok((tok, span, rest)),
        }
    }

    /// [`Self::lex`], with `--ABORT--` ending the automaton being read.
    fn peek(&self, i: In<'a>) -> std::result::Result<Next<'a>, Fail> {
        let next = self.lex(i)?;
        match next.0 {
            Tok::Abort => Err(nom::Err::Failure(PErr::Abort { after: next.1.end })),
            _ => Ok(next),
        }
    }

    /// An `INT`, with its span.
    fn int(&self, i: In<'a>, what: &str) -> PResult<'a, (u32, Span)> {
        let (tok, span, rest) = self.peek(i)?;
        match tok {
            Tok::Int(digits) => match int_value(digits) {
                Some(n) => Ok((rest, (n, span))),
                None => Err(self.expected(i, what)),
            },
            _ => Err(self.expected(i, what)),
        }
    }

    /// Expects `sym`.
    fn sym(&self, i: In<'a>, sym: Sym, what: &str) -> PResult<'a, Span> {
        let (tok, span, rest) = self.peek(i)?;
        if tok == Tok::Sym(sym) {
            Ok((rest, span))
        } else {
            Err(self.expected(i, what))
        }
    }

    /// Runs `f` one nesting level deeper, failing with [`ErrorKind::TooDeep`] past the limit.
    fn nested<T>(&self, i: In<'a>, f: impl FnOnce(In<'a>) -> PResult<'a, T>) -> PResult<'a, T> {
        let depth = self.depth.get();
        if depth >= HOA_NEST_LIMIT {
            let (_, span, _) = self.peek(i)?;
            return Err(self.fatal(
                Error::at(
                    ErrorKind::TooDeep,
                    "input nested too deeply",
                    self.source,
                    span,
                    format!("more than {HOA_NEST_LIMIT} levels deep"),
                )
                .with_help(format!(
                    "`!` and parentheses may nest at most {HOA_NEST_LIMIT} levels deep in a \
                     label or an acceptance condition"
                )),
            ));
        }
        self.depth.set(depth + 1);
        let result = stacker::maybe_grow(STACK_RED_ZONE, STACK_GROWTH, || f(i));
        self.depth.set(depth);
        result
    }

    /// Expects the `)` that closes the `(` at `open`; `others` are the tokens that could also
    /// have come (`` `&`, `|` ``).
    fn close_paren(&self, i: In<'a>, open: Span, others: &str) -> PResult<'a, Span> {
        let (tok, span, rest) = self.peek(i)?;
        match tok {
            Tok::Sym(Sym::RParen) => Ok((rest, span)),
            Tok::Eof => Err(self.expected(i, format!("{others} or `)`"))),
            _ => Err(self.fatal(
                self.error(
                    span,
                    format!("expected {others} or `)`, found {}", tok.describe()),
                    "expected `)`",
                )
                .with_note(open, "this parenthesis is never closed"),
            )),
        }
    }

    // Stream and automaton

    /// `stream ::= (automaton | "--ABORT--")*`: automata one after another; one cut short by
    /// `--ABORT--` is dropped.
    fn stream(&self, mut i: In<'a>) -> PResult<'a, Vec<HoaAutomaton>> {
        let mut automata = Vec::new();
        loop {
            let (tok, span, rest) = self.lex(i)?;
            match tok {
                Tok::Eof => return Ok((rest, automata)),
                Tok::Abort => i = rest,
                Tok::Header("HOA") => match self.automaton(i) {
                    Ok((rest, automaton)) => {
                        automata.push(automaton);
                        i = rest;
                    }
                    Err(
                        nom::Err::Failure(PErr::Abort { after })
                        | nom::Err::Error(PErr::Abort { after }),
                    ) => {
                        self.opener.set(Opener::None);
                        i = self.src().get(after..).unwrap_or("");
                    }
                    Err(e) => return Err(e),
                },
                _ => {
                    let what =
                        if automata.is_empty() { "an automaton" } else { "another automaton" };
                    return Err(self.fatal(
                        self.error(
                            span,
                            format!("expected `HOA:`, found {}", tok.describe()),
                            format!("expected `HOA:` to start {what}"),
                        )
                        .with_help("every automaton starts with `HOA: v1` and ends with `--END--`"),
                    ));
                }
            }
        }
    }

    /// ```text
    /// automaton ::= header "--BODY--" body "--END--"
    /// header ::= format-version header-item*
    /// format-version ::= "HOA:" IDENTIFIER
    /// ```
    fn automaton(&self, i: In<'a>) -> PResult<'a, HoaAutomaton> {
        let (_, hoa, i) = self.peek(i)?;
        self.opener.set(Opener::Header(hoa));
        let mut d = Draft::default();
        let (tok, version_span, rest) = self.peek(i)?;
        let Tok::Ident(version) = tok else {
            return Err(self.expected(i, "a format version (`v1` or `v1.1`)"));
        };
        if version != "v1" && version != "v1.1" {
            return Err(self.fatal(
                self.error(
                    version_span,
                    format!("unsupported HOA version `{version}`"),
                    "not `v1` or `v1.1`",
                )
                .with_help("tlc reads HOA v1 and v1.1"),
            ));
        }
        d.version = version.to_string();
        let (i, (body_span, (sets, sets_span, acceptance))) = self.header(rest, &mut d, hoa)?;
        self.opener.set(Opener::Body(body_span));
        let (i, end_span) = self.body(i, &mut d, body_span)?;
        self.opener.set(Opener::None);
        self.validate(&d, sets, sets_span).map_err(|e| self.fatal(e))?;
        let automaton = HoaAutomaton {
            version: d.version,
            name: d.name,
            states: d.states.map(|(n, _)| n),
            start: d.start,
            aps: d.aps,
            acc_name: d.acc_name,
            acceptance_sets: sets,
            acceptance,
            properties: d.properties,
            aliases: d.aliases,
            other_headers: d.other_headers,
            body: d.body,
            span: hoa.to(end_span),
        };
        Ok((i, automaton))
    }
}
