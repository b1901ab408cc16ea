//! The parser: text to [`SpecAst`] or [`FormulaAst`], following `grammar/tl.ebnf`.
//!
//! Tokens come from [`super::lex`] (nom); the productions below are a recursive descent whose
//! doc comments quote the grammar. Every production that is committed (after an operator, a `(`
//! that opened a formula, a declaration keyword) fails with `nom::Err::Failure`; the only
//! backtracking is at a formula primary, where `(x + 1 < 3)` and `(a & b)` share a prefix and an
//! inline comparison is tried first (when a comparison operator follows at all).
//!
//! This module holds the entry points, the token plumbing (errors, nesting), the declarations
//! and the spec; [`formula`] holds the formula grammar, [`expr`] the expression grammar.

use std::cell::Cell;
use std::sync::Arc;

use nom::IResult;

use super::ast::*;
use super::lex::{is_valid_number, skip_trivia, token, Sym, Tok};
use crate::error::{Error, ErrorKind, Result};
use crate::span::{Source, Span};

mod expr;
mod formula;

/// How deep parentheses, unary operators, right-associative chains and arithmetic may nest.
/// Deeper input gets [`ErrorKind::TooDeep`], never a stack overflow.
pub const NEST_LIMIT: usize = 256;

/// When less than this much stack is left at a nesting step, a new segment is allocated.
const STACK_RED_ZONE: usize = 128 * 1024;
/// The size of each new stack segment.
const STACK_GROWTH: usize = 2 * 1024 * 1024;

/// The functions of predicate expressions and how many arguments each takes (min, max).
pub const FUNCTIONS: &[(&str, usize, usize)] = &[
    ("abs", 1, 1),
    ("sqrt", 1, 1),
    ("min", 1, usize::MAX),
    ("max", 1, usize::MAX),
    ("norm", 1, usize::MAX),
    ("sin", 1, 1),
    ("cos", 1, 1),
    ("exp", 1, 1),
    ("log", 1, 1),
];

/// Parses a spec file.
///
/// ```
/// use tlc::span::Source;
/// let src = Source::new("s.tl", "var x; pred A = x < 1; task t = F A;");
/// let spec = tlc::syntax::parse_spec(&src)?;
/// assert_eq!(spec.decls.len(), 3);
/// # Ok::<(), tlc::Error>(())
/// ```
pub fn parse_spec(source: &Arc<Source>) -> Result<SpecAst> {
    parse_with_shortcut(source, |p| p.spec(source.text()))
}

/// Parses a bare formula (`tlc check -e 'F a & F b'`): the whole text is one formula.
pub fn parse_formula(source: &Arc<Source>) -> Result<FormulaAst> {
    parse_with_shortcut(source, |p| p.whole_formula(source.text()))
}

/// Runs `parse` with the shortcut of [`Parser::may_compare`]; if that fails, runs it again
/// without, so that an error is the one of the full grammar.
///
/// Where the shortcut skips an inline comparison, no comparison operator follows, so the
/// attempt could not have succeeded: it fails softly (and the parse goes on as with the
/// shortcut) or with an error on tokens (`+`, numbers, a call) that no formula without a
/// comparison contains. A parse that succeeds with the shortcut is therefore the parse without.
fn parse_with_shortcut<'a, T>(
    source: &'a Arc<Source>,
    parse: impl Fn(&Parser<'a>) -> PResult<'a, T>,
) -> Result<T> {
    let fast = Parser::new(source, comparisons_end(source.text()));
    match parse(&fast) {
        Ok((_, v)) => Ok(v),
        Err(_) => {
            let full = Parser::new(source, usize::MAX);
            full.finish(parse(&full))
        }
    }
}

/// The offset just past the start of the last comparison operator of `text` (0 if it has
/// none), or `usize::MAX` when the text does not lex to its end (the parse will fail; no
/// shortcut).
fn comparisons_end(text: &str) -> usize {
    let mut end = 0;
    let mut rest = text;
    loop {
        let Ok(at) = skip_trivia(rest) else { return usize::MAX };
        let (tok, after) = token(at);
        match tok {
            Tok::Eof => return end,
            Tok::Unknown(_) => return usize::MAX,
            _ if cmp_op(tok).is_some() => end = text.len() - at.len() + 1,
            _ => {}
        }
        rest = after;
    }
}

/// A parse failure: something was expected at byte `at`, or a finished error.
#[derive(Debug)]
enum PErr {
    Expected { at: usize, what: String },
    Fatal(Box<Error>),
}

type In<'a> = &'a str;
type PResult<'a, T> = IResult<In<'a>, T, PErr>;
type Next<'a> = (Tok<'a>, Span, In<'a>);

struct Parser<'a> {
    source: &'a Arc<Source>,
    depth: Cell<usize>,
    /// The last token [`peek`](Self::peek) read, by the address and length of the input it read
    /// it from: each precedence level peeks at the same place for its operator.
    last: Cell<Option<((*const u8, usize), Next<'a>)>>,
    /// Inline comparisons are tried only before this offset (see [`comparisons_end`]).
    comparisons_end: usize,
}

fn cmp_op(tok: Tok<'_>) -> Option<CmpOp> {
    match tok {
        Tok::Sym(Sym::Lt) => Some(CmpOp::Lt),
        Tok::Sym(Sym::Le) => Some(CmpOp::Le),
        Tok::Sym(Sym::Gt) => Some(CmpOp::Gt),
        Tok::Sym(Sym::Ge) => Some(CmpOp::Ge),
        _ => None,
    }
}

impl<'a> Parser<'a> {
    fn new(source: &'a Arc<Source>, comparisons_end: usize) -> Parser<'a> {
        Parser { source, depth: Cell::new(0), last: Cell::new(None), comparisons_end }
    }

    /// Whether a comparison operator follows `i`: where none does, an inline comparison cannot
    /// be read and a primary does not try one (a formula such as `((a) | (b))` would otherwise
    /// be read as arithmetic once per enclosing parenthesis).
    fn may_compare(&self, i: In<'a>) -> bool {
        self.off(i) < self.comparisons_end
    }

    fn src(&self) -> &'a str {
        self.source.text()
    }

    fn off(&self, i: In<'a>) -> usize {
        self.src().len() - i.len()
    }

    fn finish<T>(&self, r: PResult<'a, T>) -> Result<T> {
        match r {
            Ok((_, v)) => Ok(v),
            Err(nom::Err::Error(e) | nom::Err::Failure(e)) => Err(self.render(e)),
            Err(nom::Err::Incomplete(_)) => unreachable!("complete parsers only"),
        }
    }

    fn render(&self, e: PErr) -> Error {
        match e {
            PErr::Fatal(e) => *e,
            PErr::Expected { at, what } => {
                let (tok, rest) = token(&self.src()[at..]);
                let found = tok.describe();
                let span = Span::new(at, self.off(rest));
                let err = Error::at(
                    ErrorKind::UnexpectedToken,
                    format!("expected {what}, found {found}"),
                    self.source,
                    span,
                    format!("expected {what}"),
                );
                if what == "`;`" {
                    err.with_help("every declaration ends with `;`")
                } else {
                    err
                }
            }
        }
    }

    fn fatal(&self, e: Error) -> nom::Err<PErr> {
        nom::Err::Failure(PErr::Fatal(Box::new(e)))
    }

    /// A committed "expected X" failure at the next token of `i`.
    fn expected(&self, i: In<'a>, what: impl Into<String>) -> nom::Err<PErr> {
        let at = self.off(skip_trivia(i).unwrap_or(i));
        nom::Err::Failure(PErr::Expected { at, what: what.into() })
    }

    /// A recoverable failure, for backtracking.
    fn soft(&self, i: In<'a>) -> nom::Err<PErr> {
        nom::Err::Error(PErr::Expected { at: self.off(i), what: String::new() })
    }

    /// The next token after trivia, its span and the input after it.
    fn peek(&self, i: In<'a>) -> Result<Next<'a>, nom::Err<PErr>> {
        let at = (i.as_ptr(), i.len());
        if let Some((last, next)) = self.last.get() {
            if last == at {
                return Ok(next);
            }
        }
        let next = self.read_token(i)?;
        self.last.set(Some((at, next)));
        Ok(next)
    }

    fn read_token(&self, i: In<'a>) -> Result<Next<'a>, nom::Err<PErr>> {
        // `--timeout` bounds the reading of a huge input too (automaton::limits)
        crate::automaton::poll();
        let i = skip_trivia(i).map_err(|rel| {
            let at = self.off(i) + rel;
            self.fatal(
                Error::at(
                    ErrorKind::Unclosed,
                    "unclosed block comment",
                    self.source,
                    Span::new(at, at + 2),
                    "this comment is never closed",
                )
                .with_help("close it with `*/`"),
            )
        })?;
        let start = self.off(i);
        let (tok, rest) = token(i);
        let span = Span::new(start, self.off(rest));
        match tok {
            Tok::Number(s) if !is_valid_number(s) => Err(self.fatal(
                Error::at(
                    ErrorKind::MalformedNumber,
                    format!("malformed number `{s}`"),
                    self.source,
                    span,
                    "not a number",
                )
                .with_help("write numbers as digits with an optional fraction and exponent, like `3`, `0.5` or `1e-3`"),
            )),
            Tok::Unknown(c) => {
                let e = Error::at(
                    ErrorKind::UnexpectedToken,
                    format!("unexpected character {}", crate::span::describe_char(c)),
                    self.source,
                    span,
                    "no token starts with this character",
                );
                Err(self.fatal(if c.is_ascii() {
                    e
                } else {
                    e.with_help("names are ASCII; operators have ASCII, word and a few Unicode spellings (grammar/tl.ebnf): retype the character")
                }))
            }
            _ => Ok((tok, span, rest)),
        }
    }

    fn expect(&self, i: In<'a>, sym: Sym) -> PResult<'a, Span> {
        let (tok, span, rest) = self.peek(i)?;
        if tok == Tok::Sym(sym) {
            Ok((rest, span))
        } else {
            Err(self.expected(i, format!("`{}`", sym.as_str())))
        }
    }

    /// Runs `f` one nesting level deeper, failing with [`ErrorKind::TooDeep`] past the limit.
    fn nested<T>(&self, i: In<'a>, f: impl FnOnce(In<'a>) -> PResult<'a, T>) -> PResult<'a, T> {
        let depth = self.depth.get();
        if depth >= NEST_LIMIT {
            let (_, span, _) = self.peek(i)?;
            return Err(self.fatal(too_deep(self.source, span)));
        }
        self.depth.set(depth + 1);
        // Each level takes several frames; grow the stack on demand rather than trusting the
        // caller's thread (test threads have 2 MiB).
        let result = stacker::maybe_grow(STACK_RED_ZONE, STACK_GROWTH, || f(i));
        self.depth.set(depth);
        result
    }

    /// `spec := { decl } EOF`
    fn spec(&self, mut i: In<'a>) -> PResult<'a, SpecAst> {
        let mut decls = Vec::new();
        loop {
            let (tok, _, _) = self.peek(i)?;
            match tok {
                Tok::Eof => return Ok((i, SpecAst { decls })),
                Tok::Sym(Sym::Var | Sym::Const | Sym::Pred | Sym::Task) => {
                    let (rest, decl) = self.decl(i)?;
                    decls.push(decl);
                    i = rest;
                }
                _ => {
                    return Err(self.expected(i, "a declaration (`var`, `const`, `pred` or `task`)"))
                }
            }
        }
    }

    /// ```text
    /// decl := "var" IDENT { "," IDENT } ";"
    ///       | "const" IDENT "=" expr ";"
    ///       | "pred" IDENT "=" comparison ";"
    ///       | "task" IDENT "=" formula ";"
    /// ```
    fn decl(&self, i: In<'a>) -> PResult<'a, Decl> {
        let (keyword, start, i) = self.peek(i)?;
        let (i, kind) = match keyword {
            Tok::Sym(Sym::Var) => {
                let (mut i, first) = self.decl_name(i, "var")?;
                let mut names = vec![first];
                loop {
                    let (tok, _, rest) = self.peek(i)?;
                    if tok != Tok::Sym(Sym::Comma) {
                        break;
                    }
                    let (rest, name) = self.decl_name(rest, "var")?;
                    names.push(name);
                    i = rest;
                }
                (i, DeclKind::Var(names))
            }
            Tok::Sym(Sym::Const) => {
                let (i, name) = self.decl_name(i, "const")?;
                let (i, _) = self.expect(i, Sym::Assign)?;
                let (i, value) = self.sum(i, false)?;
                (i, DeclKind::Const { name, value })
            }
            Tok::Sym(Sym::Pred) => {
                let (i, name) = self.decl_name(i, "predicate")?;
                let (i, _) = self.expect(i, Sym::Assign)?;
                let (i, body) = self.comparison(i)?;
                (i, DeclKind::Pred { name, body })
            }
            Tok::Sym(Sym::Task) => {
                let (i, name) = self.decl_name(i, "task")?;
                let (i, _) = self.expect(i, Sym::Assign)?;
                let (i, body) = self.formula(i)?;
                (i, DeclKind::Task { name, body })
            }
            _ => unreachable!("spec() dispatches on declaration keywords"),
        };
        let (i, end) = match self.expect(i, Sym::Semi) {
            Err(nom::Err::Failure(PErr::Expected { at, .. }))
                if matches!(kind, DeclKind::Pred { .. }) =>
            {
                let (tok, rest) = token(&self.src()[at..]);
                let span = Span::new(at, self.off(rest));
                let found = tok.describe();
                return Err(self.fatal(
                    Error::at(
                        ErrorKind::UnexpectedToken,
                        format!("expected `;`, found {found}"),
                        self.source,
                        span,
                        "expected `;`",
                    )
                    .with_help(
                        "a predicate is one comparison; combine predicates in a task's formula",
                    ),
                ));
            }
            other => other?,
        };
        Ok((i, Decl { kind, span: start.to(end) }))
    }

    /// The name of a declaration, which must not be a reserved word.
    fn decl_name(&self, i: In<'a>, sort: &str) -> PResult<'a, Ident> {
        let (tok, span, rest) = self.peek(i)?;
        let text = &self.src()[span.start..span.end];
        match tok {
            Tok::Ident(name) => Ok((rest, Ident { name: name.to_string(), span })),
            Tok::Sym(_) if text.chars().all(|c| c.is_ascii_alphabetic()) => Err(self.fatal(
                Error::at(
                    ErrorKind::ReservedName,
                    format!("`{text}` is reserved and cannot name a {sort}"),
                    self.source,
                    span,
                    "reserved word",
                )
                .with_help(
                    "the capitals F, X, G, U, T, the operator words and the declaration keywords \
                     are reserved; choose another name",
                ),
            )),
            _ => Err(self.expected(i, format!("a name for the {sort}"))),
        }
    }
}

fn binary(op: BinaryOp, op_span: Span, lhs: FormulaAst, rhs: FormulaAst) -> FormulaAst {
    let span = lhs.span.to(rhs.span);
    FormulaAst {
        kind: FormulaKind::Binary { op, op_span, lhs: Box::new(lhs), rhs: Box::new(rhs) },
        span,
    }
}

fn too_deep(source: &Arc<Source>, span: Span) -> Error {
    Error::at(
        ErrorKind::TooDeep,
        "input nested too deeply",
        source,
        span,
        format!("more than {NEST_LIMIT} levels deep"),
    )
    .with_help("split the formula into tasks, or the expression into constants")
}

#[cfg(test)]
mod tests;
