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

use std::cell::Cell;
use std::collections::HashMap;
use std::sync::Arc;

use nom::branch::alt;
use nom::bytes::complete::{tag, take_while, take_while1};
use nom::character::complete::{alphanumeric0, digit1, multispace1, satisfy};
use nom::combinator::{recognize, value};
use nom::sequence::{pair, preceded};
use nom::{IResult, Parser as _};

use super::ast::{balanced, AccCond, EdgeDef, HoaAutomaton, Label, StateDef};
use crate::error::{Error, ErrorKind, Result};
use crate::span::{Source, Span};

/// How deep `!` and parentheses may nest in a label or an acceptance condition. Deeper input
/// gets [`ErrorKind::TooDeep`], never a stack overflow.
pub const HOA_NEST_LIMIT: usize = 256;

/// When less than this much stack is left at a nesting step, a new segment is allocated.
const STACK_RED_ZONE: usize = 128 * 1024;
/// The size of each new stack segment.
const STACK_GROWTH: usize = 2 * 1024 * 1024;

/// The largest integer of the format: `INT` is "less than 2^31".
const MAX_INT: u32 = (1 << 31) - 1;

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
// Tokens
// ---------------------------------------------------------------------------------------------

/// Punctuation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sym {
    Not,
    And,
    Or,
    LParen,
    RParen,
    LBracket,
    RBracket,
    LBrace,
    RBrace,
}

impl Sym {
    fn as_str(self) -> &'static str {
        match self {
            Sym::Not => "!",
            Sym::And => "&",
            Sym::Or => "|",
            Sym::LParen => "(",
            Sym::RParen => ")",
            Sym::LBracket => "[",
            Sym::RBracket => "]",
            Sym::LBrace => "{",
            Sym::RBrace => "}",
        }
    }
}

/// One token.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tok<'a> {
    /// `HEADERNAME`: an identifier immediately followed by `:` (held without the colon).
    Header(&'a str),
    /// `IDENTIFIER`, and the `BOOLEAN`s `t` and `f`.
    Ident(&'a str),
    /// `INT`, not yet validated (a leading `0`, or too large).
    Int(&'a str),
    /// `STRING`, as written: quotes and escapes included.
    Str(&'a str),
    /// A string that is never closed.
    OpenStr,
    /// `ANAME`, without the `@`.
    Alias(&'a str),
    /// Punctuation.
    Sym(Sym),
    /// `--BODY--`
    Body,
    /// `--END--`
    End,
    /// `--ABORT--`
    Abort,
    /// `--` followed by something other than the three markers.
    Marker(&'a str),
    /// A character that starts no token.
    Unknown(char),
    /// The end of the input.
    Eof,
}

impl Tok<'_> {
    /// How an error message names the token.
    fn describe(&self) -> String {
        match self {
            Tok::Header(name) => format!("`{name}:`"),
            Tok::Ident(s) | Tok::Int(s) | Tok::Marker(s) => format!("`{s}`"),
            Tok::Str(s) => {
                let short: String = s.chars().take(30).collect();
                if short.len() < s.len() {
                    format!("string `{short}...`")
                } else {
                    format!("string `{s}`")
                }
            }
            Tok::OpenStr => "an unterminated string".to_string(),
            Tok::Alias(name) => format!("`@{name}`"),
            Tok::Sym(s) => format!("`{}`", s.as_str()),
            Tok::Body => "`--BODY--`".to_string(),
            Tok::End => "`--END--`".to_string(),
            Tok::Abort => "`--ABORT--`".to_string(),
            Tok::Unknown(c) => format!("character {}", crate::span::describe_char(*c)),
            Tok::Eof => "end of input".to_string(),
        }
    }
}

type LexResult<'a, T> = IResult<&'a str, T, ()>;

/// Skips whitespace (`[ \t\n\r]`) and comments (`/* ... */`, which nest). Returns
/// `Err(offset)` for a comment that is never closed, the offset of its `/*` measured from the
/// start of `input`.
fn skip_trivia(mut input: &str) -> std::result::Result<&str, usize> {
    let start_len = input.len();
    loop {
        if let Ok((rest, _)) = multispace1::<&str, ()>(input) {
            input = rest;
        } else if input.starts_with("/*") {
            match skip_comment(input) {
                Some(rest) => input = rest,
                None => return Err(start_len - input.len()),
            }
        } else {
            return Ok(input);
        }
    }
}

/// The input after the comment that `input` starts with (`/*a/*b*/c*/` is one comment), or
/// `None` if it is never closed.
fn skip_comment(input: &str) -> Option<&str> {
    let bytes = input.as_bytes();
    let mut depth = 0usize;
    let mut k = 0;
    while k + 1 < bytes.len() {
        match (bytes[k], bytes[k + 1]) {
            (b'/', b'*') => {
                depth += 1;
                k += 2;
            }
            (b'*', b'/') => {
                depth = depth.saturating_sub(1);
                k += 2;
                if depth == 0 {
                    return input.get(k..);
                }
            }
            _ => k += 1,
        }
    }
    None
}

/// `IDENTIFIER: [a-zA-Z_][0-9a-zA-Z_-]*`, with `.` also allowed after the first character (Spot
/// writes `v1.1` and `spot.highlight.edges:`).
fn identifier(input: &str) -> LexResult<'_, &str> {
    recognize(pair(
        satisfy(|c| c.is_ascii_alphabetic() || c == '_'),
        take_while(|c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')),
    ))
    .parse(input)
}

/// `ANAME: @[0-9a-zA-Z_-]+`, returned without the `@`.
fn alias_name(input: &str) -> LexResult<'_, &str> {
    preceded(tag("@"), take_while1(|c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-')))
        .parse(input)
}

/// `--BODY--`, `--END--`, `--ABORT--`, or any other `--word--` (an error).
fn marker(input: &str) -> LexResult<'_, Tok<'_>> {
    let (rest, text) =
        recognize((tag("--"), alphanumeric0, take_while(|c| c == '-'))).parse(input)?;
    let tok = match text {
        "--BODY--" => Tok::Body,
        "--END--" => Tok::End,
        "--ABORT--" => Tok::Abort,
        _ => Tok::Marker(text),
    };
    Ok((rest, tok))
}

fn symbol(input: &str) -> LexResult<'_, Sym> {
    alt((
        value(Sym::Not, tag("!")),
        value(Sym::And, tag("&")),
        value(Sym::Or, tag("|")),
        value(Sym::LParen, tag("(")),
        value(Sym::RParen, tag(")")),
        value(Sym::LBracket, tag("[")),
        value(Sym::RBracket, tag("]")),
        value(Sym::LBrace, tag("{")),
        value(Sym::RBrace, tag("}")),
    ))
    .parse(input)
}

/// `STRING: "(\\.|[^\\"])*"`; `input` starts with `"`.
fn string(input: &str) -> (Tok<'_>, &str) {
    let bytes = input.as_bytes();
    let mut k = 1;
    while k < bytes.len() {
        match bytes[k] {
            b'\\' => k += 2,
            // A `"` is one byte, so `k + 1` is a character boundary.
            b'"' => {
                return match (input.get(..=k), input.get(k + 1..)) {
                    (Some(raw), Some(rest)) => (Tok::Str(raw), rest),
                    _ => (Tok::OpenStr, ""),
                }
            }
            _ => k += 1,
        }
    }
    (Tok::OpenStr, "")
}

/// The value of a `STRING` as written: without its quotes, each `\c` read as `c`.
fn unescape(raw: &str) -> String {
    let inner = raw.strip_prefix('"').and_then(|s| s.strip_suffix('"')).unwrap_or(raw);
    let mut out = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            if let Some(escaped) = chars.next() {
                out.push(escaped);
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The value of an `INT` lexeme: `0|[1-9][0-9]*`, below 2^31.
fn int_value(digits: &str) -> Option<u32> {
    if digits.len() > 1 && digits.starts_with('0') {
        return None;
    }
    digits.parse::<u32>().ok().filter(|&n| n <= MAX_INT)
}

/// The token at the start of `input` (trivia already skipped) and the input after it.
fn token(input: &str) -> (Tok<'_>, &str) {
    let Some(c) = input.chars().next() else {
        return (Tok::Eof, input);
    };
    if input.starts_with("--") {
        if let Ok((rest, tok)) = marker(input) {
            return (tok, rest);
        }
    }
    if c == '"' {
        return string(input);
    }
    if let Ok((rest, name)) = alias_name(input) {
        return (Tok::Alias(name), rest);
    }
    if let Ok((rest, digits)) = digit1::<&str, ()>(input) {
        return (Tok::Int(digits), rest);
    }
    if let Ok((rest, word)) = identifier(input) {
        if let Some(after) = rest.strip_prefix(':') {
            return (Tok::Header(word), after);
        }
        return (Tok::Ident(word), rest);
    }
    if let Ok((rest, sym)) = symbol(input) {
        return (Tok::Sym(sym), rest);
    }
    (Tok::Unknown(c), input.get(c.len_utf8()..).unwrap_or(""))
}

// ---------------------------------------------------------------------------------------------
// The automaton being read, and what to check at its `--END--`
// ---------------------------------------------------------------------------------------------

/// A reference checked when the automaton is complete, or an error found on the way that only
/// counts if the automaton is not aborted.
enum Check {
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
struct Draft {
    version: String,
    name: Option<String>,
    /// `States:` and the span of its value.
    states: Option<(u32, Span)>,
    start: Vec<Vec<u32>>,
    aps: Vec<String>,
    /// The span of the count of `AP:`.
    ap_count: Option<Span>,
    acc_name: Option<(String, Vec<String>)>,
    /// `Acceptance:`: the number of sets, the span of that number, the condition.
    acceptance: Option<(u32, Span, AccCond)>,
    properties: Vec<String>,
    aliases: Vec<(String, Label)>,
    /// Where each alias is defined: its index in `aliases` and the span of its name.
    alias_defs: HashMap<String, (usize, Span)>,
    other_headers: Vec<(String, String)>,
    /// The header items seen so far that may appear once, with the span of their name.
    once: HashMap<String, Span>,
    body: Vec<StateDef>,
    /// The span of the number of each `State:` line.
    state_defs: HashMap<u32, Span>,
    checks: Vec<Check>,
}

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

/// The part of an automaton being read, for errors at the end of the input.
#[derive(Clone, Copy)]
enum Opener {
    None,
    /// The header, opened by `HOA:` here.
    Header(Span),
    /// The body, opened by `--BODY--` here.
    Body(Span),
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

    // -----------------------------------------------------------------------------------------
    // Stream and automaton
    // -----------------------------------------------------------------------------------------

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

    /// The header items up to `--BODY--`; returns the span of `--BODY--` and `Acceptance:`.
    fn header(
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
    fn state_conj(&self, i: In<'a>, d: &mut Draft, initial: bool) -> PResult<'a, (Vec<u32>, Span)> {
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

    // -----------------------------------------------------------------------------------------
    // Labels and acceptance conditions
    // -----------------------------------------------------------------------------------------

    /// A `label` if the input starts with `[`.
    fn optional_label(
        &self,
        i: In<'a>,
        checks: &mut Vec<Check>,
    ) -> PResult<'a, (Option<Label>, Option<Span>)> {
        if self.peek(i)?.0 != Tok::Sym(Sym::LBracket) {
            return Ok((i, (None, None)));
        }
        let (i, (label, span)) = self.label(i, checks)?;
        Ok((i, (Some(label), Some(span))))
    }

    /// `label ::= "[" label-expr "]"`; `i` is at the `[`. Returns the label and the span of
    /// the brackets.
    fn label(&self, i: In<'a>, checks: &mut Vec<Check>) -> PResult<'a, (Label, Span)> {
        let (i, open) = self.sym(i, Sym::LBracket, "`[`")?;
        let (i, label) = self.label_expr(i, checks, usize::MAX)?;
        let (i, close) = self.sym(i, Sym::RBracket, "`&`, `|` or `]`")?;
        Ok((i, (label, open.to(close))))
    }

    /// ```text
    /// label-expr ::= BOOLEAN | INT | ANAME | "!" label-expr
    ///              | "(" label-expr ")"
    ///              | label-expr "&" label-expr
    ///              | label-expr "|" label-expr
    /// ```
    /// read as `conj ("|" conj)*`, since `!` binds tighter than `&`, which binds tighter than
    /// `|`. Only the first `visible` aliases may be used.
    fn label_expr(&self, i: In<'a>, checks: &mut Vec<Check>, visible: usize) -> PResult<'a, Label> {
        let conj = |p: &Self, i, c: &mut Vec<Check>| p.label_conj(i, c, visible);
        let (i, (first, rest)) = self.chain(i, checks, Sym::Or, conj)?;
        Ok((i, balanced(first, rest, |l, r| Label::Or(Box::new(l), Box::new(r)))))
    }

    /// `conj ::= unary ("&" unary)*`
    fn label_conj(&self, i: In<'a>, checks: &mut Vec<Check>, visible: usize) -> PResult<'a, Label> {
        let unary = |p: &Self, i, c: &mut Vec<Check>| p.label_unary(i, c, visible);
        let (i, (first, rest)) = self.chain(i, checks, Sym::And, unary)?;
        Ok((i, balanced(first, rest, |l, r| Label::And(Box::new(l), Box::new(r)))))
    }

    /// `operand (sym operand)*`: the first operand and the others, in order.
    fn chain<T>(
        &self,
        i: In<'a>,
        checks: &mut Vec<Check>,
        sym: Sym,
        operand: impl Fn(&Self, In<'a>, &mut Vec<Check>) -> PResult<'a, T>,
    ) -> PResult<'a, (T, Vec<T>)> {
        let (mut i, first) = operand(self, i, checks)?;
        let mut rest = Vec::new();
        loop {
            let (tok, _, after) = self.peek(i)?;
            if tok != Tok::Sym(sym) {
                return Ok((i, (first, rest)));
            }
            let (after, next) = operand(self, after, checks)?;
            rest.push(next);
            i = after;
        }
    }

    /// `unary ::= "!" unary | BOOLEAN | INT | ANAME | "(" label-expr ")"`
    fn label_unary(
        &self,
        i: In<'a>,
        checks: &mut Vec<Check>,
        visible: usize,
    ) -> PResult<'a, Label> {
        let (tok, span, rest) = self.peek(i)?;
        match tok {
            Tok::Sym(Sym::Not) => {
                let (i, arg) = self.nested(rest, |r| self.label_unary(r, checks, visible))?;
                Ok((i, Label::Not(Box::new(arg))))
            }
            Tok::Ident("t") => Ok((rest, Label::True)),
            Tok::Ident("f") => Ok((rest, Label::False)),
            Tok::Int(_) => {
                let (rest, (index, span)) = self.int(i, "a label")?;
                checks.push(Check::Ap { index, span });
                Ok((rest, Label::Ap(index)))
            }
            Tok::Alias(name) => {
                checks.push(Check::Alias { name: name.to_string(), span, visible });
                Ok((rest, Label::Alias(name.to_string())))
            }
            Tok::Sym(Sym::LParen) => {
                let (i, inner) = self.nested(rest, |r| self.label_expr(r, checks, visible))?;
                let (i, _) = self.close_paren(i, span, "`&`, `|`")?;
                Ok((i, inner))
            }
            _ => Err(self.expected(
                i,
                "a label (`t`, `f`, an atomic proposition number, an alias, `!` or `(`)",
            )),
        }
    }

    /// ```text
    /// acceptance-cond ::= IDENTIFIER "(" "!"? INT ")"
    ///                  | "(" acceptance-cond ")"
    ///                  | acceptance-cond "&" acceptance-cond
    ///                  | acceptance-cond "|" acceptance-cond
    ///                  | BOOLEAN
    /// ```
    /// read as `conj ("|" conj)*`, since `&` binds tighter than `|`.
    fn acc_or(&self, i: In<'a>, checks: &mut Vec<Check>) -> PResult<'a, AccCond> {
        let (i, (first, rest)) = self.chain(i, checks, Sym::Or, Self::acc_conj)?;
        Ok((i, balanced(first, rest, |l, r| AccCond::Or(Box::new(l), Box::new(r)))))
    }

    /// `conj ::= atom ("&" atom)*`
    fn acc_conj(&self, i: In<'a>, checks: &mut Vec<Check>) -> PResult<'a, AccCond> {
        let (i, (first, rest)) = self.chain(i, checks, Sym::And, Self::acc_atom)?;
        Ok((i, balanced(first, rest, |l, r| AccCond::And(Box::new(l), Box::new(r)))))
    }

    /// `atom ::= ("Inf" | "Fin") "(" "!"? INT ")" | "(" acceptance-cond ")" | BOOLEAN`
    fn acc_atom(&self, i: In<'a>, checks: &mut Vec<Check>) -> PResult<'a, AccCond> {
        let (tok, span, rest) = self.peek(i)?;
        match tok {
            Tok::Ident("t") => Ok((rest, AccCond::True)),
            Tok::Ident("f") => Ok((rest, AccCond::False)),
            Tok::Ident(kind @ ("Inf" | "Fin")) => {
                let (i, _) = self.sym(rest, Sym::LParen, &format!("`(` after `{kind}`"))?;
                let (tok, _, after) = self.peek(i)?;
                let (i, negated) = match tok {
                    Tok::Sym(Sym::Not) => (after, true),
                    _ => (i, false),
                };
                let what = if negated {
                    "an acceptance set number"
                } else {
                    "an acceptance set number or `!`"
                };
                let (i, (set, set_span)) = self.int(i, what)?;
                let (i, _) = self.sym(i, Sym::RParen, "`)`")?;
                checks.push(Check::Set { set, span: set_span, in_condition: true });
                Ok((
                    i,
                    if kind == "Inf" {
                        AccCond::Inf { set, negated }
                    } else {
                        AccCond::Fin { set, negated }
                    },
                ))
            }
            Tok::Ident(other) => Err(self.fatal(
                self.error(
                    span,
                    format!("unknown acceptance primitive `{other}`"),
                    "expected `Inf` or `Fin`",
                )
                .with_help(
                    "an acceptance condition combines `Inf(n)`, `Fin(n)`, `Inf(!n)`, `Fin(!n)`, \
                     `t` and `f` with `&`, `|` and parentheses",
                ),
            )),
            Tok::Sym(Sym::LParen) => {
                let (i, inner) = self.nested(rest, |r| self.acc_or(r, checks))?;
                let (i, _) = self.close_paren(i, span, "`&`, `|`")?;
                Ok((i, inner))
            }
            _ => {
                Err(self
                    .expected(i, "an acceptance condition (`Inf(n)`, `Fin(n)`, `t`, `f` or `(`)"))
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Body
    // -----------------------------------------------------------------------------------------

    /// `body ::= (state-name edge*)*`, up to and including `--END--`, whose span is returned.
    fn body(&self, mut i: In<'a>, d: &mut Draft, body: Span) -> PResult<'a, Span> {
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

    // -----------------------------------------------------------------------------------------
    // Checks
    // -----------------------------------------------------------------------------------------

    /// Checks the references of a complete automaton, in file order; `sets` and `sets_span` are
    /// the count of `Acceptance:` and its span.
    fn validate(&self, d: &Draft, sets: u32, sets_span: Span) -> std::result::Result<(), Error> {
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

/// `"s"` for counts other than one.
fn plural(n: u32) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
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

/// The tokens of `raw` separated by single spaces (strings kept whole).
fn words(raw: &str) -> String {
    let mut out = Vec::new();
    let mut rest = raw;
    while let Ok(next) = skip_trivia(rest) {
        let (tok, after) = token(next);
        if tok == Tok::Eof {
            break;
        }
        out.push(&next[..next.len() - after.len()]);
        rest = after;
    }
    out.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tokens(mut s: &str) -> Vec<Tok<'_>> {
        let mut out = Vec::new();
        loop {
            s = skip_trivia(s).unwrap();
            let (t, rest) = token(s);
            if t == Tok::Eof {
                return out;
            }
            out.push(t);
            s = rest;
        }
    }

    #[test]
    fn lexes_every_token() {
        assert_eq!(
            tokens(
                r#"HOA: v1.1 spot.highlight.edges: 12 "a\"b" @x-1 !&|()[]{} t f --BODY-- --END-- --ABORT-- foo--ABORT--"#
            ),
            vec![
                Tok::Header("HOA"),
                Tok::Ident("v1.1"),
                Tok::Header("spot.highlight.edges"),
                Tok::Int("12"),
                Tok::Str(r#""a\"b""#),
                Tok::Alias("x-1"),
                Tok::Sym(Sym::Not),
                Tok::Sym(Sym::And),
                Tok::Sym(Sym::Or),
                Tok::Sym(Sym::LParen),
                Tok::Sym(Sym::RParen),
                Tok::Sym(Sym::LBracket),
                Tok::Sym(Sym::RBracket),
                Tok::Sym(Sym::LBrace),
                Tok::Sym(Sym::RBrace),
                Tok::Ident("t"),
                Tok::Ident("f"),
                Tok::Body,
                Tok::End,
                Tok::Abort,
                Tok::Ident("foo--ABORT--"),
            ]
        );
    }

    #[test]
    fn comments_nest() {
        assert_eq!(tokens("1 /* a /* b */ c */ 2"), vec![Tok::Int("1"), Tok::Int("2")]);
        assert_eq!(skip_trivia(" /* /* */"), Err(1));
        assert_eq!(tokens("/*/ */ 3"), vec![Tok::Int("3")]);
    }

    #[test]
    fn strings_unescape() {
        assert_eq!(unescape(r#""a\"b\\c""#), "a\"b\\c");
        assert_eq!(unescape(r#""""#), "");
        assert_eq!(token(r#""open\""#).0, Tok::OpenStr);
        assert_eq!(words(r#" "a b"  /* c */ 1 x "#), r#""a b" 1 x"#);
    }

    #[test]
    fn integers() {
        assert_eq!(int_value("0"), Some(0));
        assert_eq!(int_value("2147483647"), Some(MAX_INT));
        assert_eq!(int_value("2147483648"), None);
        assert_eq!(int_value("01"), None);
        assert_eq!(int_value("99999999999999999999"), None);
    }

    #[test]
    fn numbered_counts() {
        assert_eq!(numbered(0, "set", "sets"), "no sets");
        assert_eq!(numbered(1, "set", "sets"), "1 set, numbered 0");
        assert_eq!(numbered(2, "set", "sets"), "2 sets, numbered 0 and 1");
        assert_eq!(numbered(5, "set", "sets"), "5 sets, numbered 0 to 4");
    }
}
