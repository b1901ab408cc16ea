//! Spot's LTL formula syntax (`--syntax spot`), read into tlc's formula tree.
//!
//! Accepted, as Spot's parser reads them:
//!
//! - atoms: `[a-zA-Z_.][a-zA-Z0-9_.]*` and double-quoted names (with `\"` and `\\`), as long as
//!   the name is one tlc's own syntax reads back (an identifier, no keyword): an artifact
//!   stores its formulas as tlc-syntax text, so `"a b"` or `a.b` is refused with a hint;
//!   as in Spot's lexer, a name cannot start with `F`, `G` or `X` unless a digit follows, so
//!   unary operators juxtapose: `GFa` is `G F a`, `XFc` is `X F c`, `Fc` is `F c`; `U`, `R`,
//!   `V`, `W`, `M` alone are operators, inside a longer name (`aUb`, `Ua`) they are letters;
//! - constants `true`, `false`, `1`, `0`;
//! - `!` `~`; `&` `&&` `/\`; `|` `||` `\/`; `xor` `^`; `->` `=>` `-->`; `<->` `<=>` `<-->`;
//!   `F` `<>`; `G` `[]`; `X` `()`; `X[!]`; `U`, `R` (`V`), `W`, `M`;
//! - precedence, loosest first: `->` `<->` (right), `|`, `xor`, `&`, `U R W M` (right), then
//!   the unary operators.
//!
//! Negations are pushed inward here (`!(a R b)` is `!a U !b`, `!(a W b)` is `!b U (!a & !b)`,
//! `a M b` is `b U (a & b)`, `!G a` is `F !a`), and what is left must be co-safe: `G`, `R`,
//! `W`, a negated `F`, `U` or `M` are refused with an error that points at the operator.
//!
//! Spot's plain `X` has two readings ([`NextReading`]): over infinite words it is self-dual and
//! its co-safe formulas are judged on good prefixes, which is tlc's strong `X` (the default);
//! in Spot's LTLf it is the weak next, `X a` also holding on a trajectory that ends now, which
//! no co-safe automaton can express, so under that reading a plain `X` is accepted only under a
//! negation (`!X a` is `X[!] !a`). Refused outright, by name: SEREs (`{...}`), bounded
//! operators (`X[2]`, `F[1..3]`), and anything else Spot's LTL grammar does not have.

use std::sync::Arc;

use crate::error::{Error, ErrorKind, Result};
use crate::logic::spot_juxtaposition;
use crate::span::{Source, Span};
use crate::syntax::ast::{BinaryOp, FormulaAst, FormulaKind, Ident, NaryOp, UnaryOp};
use crate::syntax::lex::{token, Tok as Tok2};
use crate::syntax::NEST_LIMIT;

/// How Spot's plain `X` is read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NextReading {
    /// Spot's `X` over infinite words, on the good prefixes of a co-safe formula: tlc's strong
    /// `X` (and self-dual: `!X a` is `X !a`).
    #[default]
    Strong,
    /// Spot's LTLf `X`, the weak next: true on the last state of a trajectory.
    Weak,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Atom(String),
    Const(bool),
    Not,
    And,
    Or,
    Xor,
    Implies,
    Equiv,
    Unary(Un),
    Binary(Bin),
    Open,
    Close,
    End,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Un {
    F,
    G,
    X,
    StrongX,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Bin {
    U,
    R,
    W,
    M,
}

/// Spot's formula, before negations are pushed.
#[derive(Clone, Debug)]
enum Spot {
    Const(bool, Span),
    Atom(String, Span),
    Not(Span, Box<Spot>),
    Unary(Un, Span, Box<Spot>),
    Binary(Bin, Span, Box<Spot>, Box<Spot>),
    And(Vec<Spot>),
    Or(Vec<Spot>),
    Xor(Span, Box<Spot>, Box<Spot>),
    Implies(Span, Box<Spot>, Box<Spot>),
    Equiv(Span, Box<Spot>, Box<Spot>),
}

struct Lexer<'a> {
    source: &'a Arc<Source>,
    text: &'a str,
    pos: usize,
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '.'
}

impl<'a> Lexer<'a> {
    fn error(&self, span: Span, message: impl Into<String>, label: &str) -> Error {
        Error::at(ErrorKind::UnexpectedToken, message, self.source, span, label)
    }

    /// The next token and its span.
    fn next(&mut self) -> Result<(Tok, Span)> {
        let rest = &self.text[self.pos..];
        let trimmed = rest.trim_start();
        self.pos += rest.len() - trimmed.len();
        let start = self.pos;
        let rest = trimmed;
        let Some(c) = rest.chars().next() else {
            return Ok((Tok::End, Span::new(start, start)));
        };
        let symbols: &[(&str, Tok)] = &[
            ("<-->", Tok::Equiv),
            ("<->", Tok::Equiv),
            ("<=>", Tok::Equiv),
            ("-->", Tok::Implies),
            ("->", Tok::Implies),
            ("=>", Tok::Implies),
            ("&&", Tok::And),
            ("/\\", Tok::And),
            ("&", Tok::And),
            ("||", Tok::Or),
            ("\\/", Tok::Or),
            ("|", Tok::Or),
            ("^", Tok::Xor),
            ("!", Tok::Not),
            ("~", Tok::Not),
            ("[]", Tok::Unary(Un::G)),
            ("<>", Tok::Unary(Un::F)),
            ("()", Tok::Unary(Un::X)),
            ("(", Tok::Open),
            (")", Tok::Close),
            ("→", Tok::Implies),
            ("↔", Tok::Equiv),
            ("∧", Tok::And),
            ("∨", Tok::Or),
            ("¬", Tok::Not),
            ("⊕", Tok::Xor),
        ];
        for (s, t) in symbols {
            if rest.starts_with(s) {
                self.pos += s.len();
                return Ok((t.clone(), Span::new(start, self.pos)));
            }
        }
        if c == '{' {
            let span = Span::new(start, start + 1);
            return Err(self
                .error(span, "Spot's SEREs (`{...}`) are not supported", "a SERE starts here")
                .with_help(
                    "tlc reads Spot's LTL operators; write the sequence with `X`, `U` and `F`",
                ));
        }
        if c == '"' {
            let mut name = String::new();
            let mut chars = rest[1..].char_indices();
            while let Some((i, ch)) = chars.next() {
                match ch {
                    '"' => {
                        self.pos = start + 1 + i + 1;
                        return Ok((Tok::Atom(name), Span::new(start, self.pos)));
                    }
                    '\\' => match chars.next() {
                        Some((_, e)) => name.push(e),
                        None => break,
                    },
                    other => name.push(other),
                }
            }
            return Err(Error::at(
                ErrorKind::Unclosed,
                "unclosed double-quoted atom",
                self.source,
                Span::new(start, start + 1),
                "opened here",
            )
            .with_help("close the name with `\"`"));
        }
        if matches!(c, 'F' | 'G' | 'X') && !rest[1..].starts_with(|d: char| d.is_ascii_digit()) {
            self.pos += 1;
            let un = match c {
                'F' => Un::F,
                'G' => Un::G,
                _ => Un::X,
            };
            if rest[1..].starts_with("[!]") && c == 'X' {
                self.pos += 3;
                return Ok((Tok::Unary(Un::StrongX), Span::new(start, self.pos)));
            }
            if rest[1..].starts_with('[') {
                let end = rest.find(']').map_or(rest.len(), |e| e + 1);
                let span = Span::new(start, start + end);
                return Err(self
                    .error(
                        span,
                        format!("Spot's bounded operator `{}` is not supported", &rest[..end]),
                        "bounded operator",
                    )
                    .with_help(
                        "write the steps out: `X[2] a` is `X X a`, `F[0..1] a` is `a | X a`",
                    ));
            }
            return Ok((Tok::Unary(un), Span::new(start, self.pos)));
        }
        if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
            let len = rest.find(|ch: char| !is_name_char(ch)).unwrap_or(rest.len());
            let word = &rest[..len];
            self.pos += len;
            let span = Span::new(start, self.pos);
            let tok = match word {
                "U" => Tok::Binary(Bin::U),
                "R" | "V" => Tok::Binary(Bin::R),
                "W" => Tok::Binary(Bin::W),
                "M" => Tok::Binary(Bin::M),
                "true" | "1" => Tok::Const(true),
                "false" | "0" => Tok::Const(false),
                "xor" => Tok::Xor,
                w if w.starts_with(|d: char| d.is_ascii_digit()) => {
                    return Err(self
                        .error(span, format!("`{w}` is not an atom"), "starts with a digit")
                        .with_help("quote it, `\"{w}\"`, to use it as an atom's name"))
                }
                w => Tok::Atom(w.to_string()),
            };
            return Ok((tok, span));
        }
        let span = Span::new(start, start + c.len_utf8());
        Err(self
            .error(span, format!("unexpected character `{c}` in a Spot formula"), "here")
            .with_help(
                "Spot's LTL operators are ! & | xor ^ -> <-> F G X X[!] U R W M, with true, \
                 false, 1, 0 and atoms",
            ))
    }
}

struct Parser<'a> {
    lexer: Lexer<'a>,
    tok: Tok,
    span: Span,
    depth: usize,
}

impl<'a> Parser<'a> {
    fn bump(&mut self) -> Result<(Tok, Span)> {
        let (next, span) = self.lexer.next()?;
        let tok = std::mem::replace(&mut self.tok, next);
        Ok((tok, std::mem::replace(&mut self.span, span)))
    }

    fn deeper(&mut self) -> Result<()> {
        self.depth += 1;
        if self.depth >= NEST_LIMIT {
            return Err(Error::at(
                ErrorKind::TooDeep,
                "input nested too deeply",
                self.lexer.source,
                self.span,
                format!("more than {NEST_LIMIT} levels deep"),
            )
            .with_help("split the formula into tasks"));
        }
        Ok(())
    }

    fn expected(&self, what: &str) -> Error {
        let found = match &self.tok {
            Tok::End => "the end of the formula".to_string(),
            _ => format!("`{}`", &self.lexer.text[self.span.start..self.span.end]),
        };
        self.lexer.error(self.span, format!("expected {what}, found {found}"), "here")
    }

    /// `->` and `<->`, right-associative.
    fn implication(&mut self) -> Result<Spot> {
        self.deeper()?;
        let lhs = self.disjunction()?;
        let out = match self.tok {
            Tok::Implies | Tok::Equiv => {
                let (tok, span) = self.bump()?;
                let rhs = self.implication()?;
                if tok == Tok::Implies {
                    Spot::Implies(span, Box::new(lhs), Box::new(rhs))
                } else {
                    Spot::Equiv(span, Box::new(lhs), Box::new(rhs))
                }
            }
            _ => lhs,
        };
        self.depth -= 1;
        Ok(out)
    }

    fn disjunction(&mut self) -> Result<Spot> {
        let mut parts = vec![self.exclusive()?];
        while self.tok == Tok::Or {
            self.bump()?;
            parts.push(self.exclusive()?);
        }
        Ok(if parts.len() == 1 { parts.pop().unwrap() } else { Spot::Or(parts) })
    }

    /// `xor`, left-associative.
    fn exclusive(&mut self) -> Result<Spot> {
        let mut lhs = self.conjunction()?;
        let mut levels = 0;
        while self.tok == Tok::Xor {
            self.deeper()?;
            levels += 1;
            let (_, span) = self.bump()?;
            let rhs = self.conjunction()?;
            lhs = Spot::Xor(span, Box::new(lhs), Box::new(rhs));
        }
        self.depth -= levels;
        Ok(lhs)
    }

    fn conjunction(&mut self) -> Result<Spot> {
        let mut parts = vec![self.temporal()?];
        while self.tok == Tok::And {
            self.bump()?;
            parts.push(self.temporal()?);
        }
        Ok(if parts.len() == 1 { parts.pop().unwrap() } else { Spot::And(parts) })
    }

    /// `U R W M`, right-associative.
    fn temporal(&mut self) -> Result<Spot> {
        self.deeper()?;
        let lhs = self.unary()?;
        let out = if let Tok::Binary(b) = self.tok {
            let (_, span) = self.bump()?;
            let rhs = self.temporal()?;
            Spot::Binary(b, span, Box::new(lhs), Box::new(rhs))
        } else {
            lhs
        };
        self.depth -= 1;
        Ok(out)
    }

    fn unary(&mut self) -> Result<Spot> {
        self.deeper()?;
        let out = match self.tok.clone() {
            Tok::Not => {
                let (_, span) = self.bump()?;
                Spot::Not(span, Box::new(self.unary()?))
            }
            Tok::Unary(u) => {
                let (_, span) = self.bump()?;
                Spot::Unary(u, span, Box::new(self.unary()?))
            }
            Tok::Atom(name) => {
                let (_, span) = self.bump()?;
                Spot::Atom(name, span)
            }
            Tok::Const(b) => {
                let (_, span) = self.bump()?;
                Spot::Const(b, span)
            }
            Tok::Open => {
                let (_, open) = self.bump()?;
                let inner = self.implication()?;
                if self.tok != Tok::Close {
                    if self.tok == Tok::End {
                        return Err(Error::at(
                            ErrorKind::Unclosed,
                            "unclosed parenthesis",
                            self.lexer.source,
                            open,
                            "opened here",
                        )
                        .with_help("add `)`"));
                    }
                    return Err(self.expected("`)`"));
                }
                self.bump()?;
                inner
            }
            _ => return Err(self.expected("a formula")),
        };
        self.depth -= 1;
        Ok(out)
    }
}

/// Parses a formula in Spot's syntax into tlc's formula tree, negations pushed to the atoms;
/// `x` says how a plain `X` is read. What is not co-safe is an error here.
pub fn parse_spot(source: &Arc<Source>, x: NextReading) -> Result<FormulaAst> {
    let mut lexer = Lexer { source, text: source.text(), pos: 0 };
    let (tok, span) = lexer.next()?;
    let mut p = Parser { lexer, tok, span, depth: 0 };
    let spot = p.implication()?;
    if p.tok != Tok::End {
        return Err(p.expected("an operator or the end of the formula"));
    }
    Lower { source, x, nodes: std::cell::Cell::new(0) }.lower(&spot, None)
}

/// The most tree nodes the lowering builds: `<->` and `xor` copy both operands, so nested
/// equivalences grow exponentially.
const MAX_NODES: usize = 1_000_000;

struct Lower<'a> {
    source: &'a Arc<Source>,
    x: NextReading,
    nodes: std::cell::Cell<usize>,
}

fn node(kind: FormulaKind, span: Span) -> FormulaAst {
    FormulaAst { kind, span }
}

fn nary(op: NaryOp, operands: Vec<FormulaAst>) -> FormulaAst {
    let span = operands.iter().map(|o| o.span).reduce(Span::to).unwrap_or_default();
    node(FormulaKind::Nary { op, operands }, span)
}

fn unary(op: UnaryOp, op_span: Span, arg: FormulaAst) -> FormulaAst {
    let span = op_span.to(arg.span);
    node(FormulaKind::Unary { op, op_span, arg: Box::new(arg) }, span)
}

fn until(op_span: Span, lhs: FormulaAst, rhs: FormulaAst) -> FormulaAst {
    let span = lhs.span.to(rhs.span);
    node(
        FormulaKind::Binary {
            op: BinaryOp::Until,
            op_span,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        },
        span,
    )
}

impl Lower<'_> {
    /// An atom must have a name tlc's own syntax reads back as that atom (an artifact stores
    /// its formula as tlc-syntax text): an identifier that is no keyword, and that does not read
    /// as Spot's juxtaposed operators.
    fn check_name(&self, name: &str, span: Span) -> Result<()> {
        let identifier =
            matches!(token(name), (Tok2::Ident(n), rest) if n == name && rest.is_empty());
        if identifier && spot_juxtaposition(name).is_none() {
            return Ok(());
        }
        Err(Error::at(
            ErrorKind::ReservedName,
            format!("`{name}` cannot name an atom in tlc"),
            self.source,
            span,
            "atom name",
        )
        .with_help(
            "tlc names atoms with identifiers (`[A-Za-z_][A-Za-z0-9_]*`, neither a keyword such \
             as `and`, `until`, `T` nor operators glued to a name such as `Fc`); rename it, \
             e.g. with `_` for spaces and dots",
        ))
    }

    fn refuse(&self, op_span: Span, negated: Option<Span>, message: &str, help: &str) -> Error {
        let mut e = Error::at(
            ErrorKind::NotCoSafe,
            message,
            self.source,
            op_span,
            "no finite prefix can witness this",
        );
        if let Some(n) = negated {
            e = e.with_note(n, "negated here");
        }
        e.with_help(help)
    }

    /// `f` in negation normal form; `negated` is where the innermost odd negation is written.
    fn lower(&self, f: &Spot, negated: Option<Span>) -> Result<FormulaAst> {
        self.nodes.set(self.nodes.get() + 1);
        if self.nodes.get() > MAX_NODES {
            return Err(Error::new(
                ErrorKind::TooLarge,
                format!(
                    "{}: the formula expands to more than {MAX_NODES} operators (each `<->` \
                     and `xor` copies both sides)",
                    self.source.name()
                ),
            ));
        }
        let neg = negated.is_some();
        let flip = |span: Span| if neg { None } else { Some(span) };
        Ok(match f {
            Spot::Const(b, span) => node(FormulaKind::Const(*b != neg), *span),
            Spot::Atom(name, span) => {
                self.check_name(name, *span)?;
                let atom =
                    node(FormulaKind::Atom(Ident { name: name.clone(), span: *span }), *span);
                match negated {
                    Some(n) => unary(UnaryOp::Not, n, atom),
                    None => atom,
                }
            }
            Spot::Not(span, arg) => self.lower(arg, flip(*span))?,
            Spot::And(parts) | Spot::Or(parts) => {
                let is_and = matches!(f, Spot::And(_));
                let operands =
                    parts.iter().map(|p| self.lower(p, negated)).collect::<Result<Vec<_>>>()?;
                nary(if is_and != neg { NaryOp::And } else { NaryOp::Or }, operands)
            }
            Spot::Implies(span, a, b) => {
                let premise = self.lower(a, flip(*span))?;
                let conclusion = self.lower(b, negated)?;
                nary(if neg { NaryOp::And } else { NaryOp::Or }, vec![premise, conclusion])
            }
            Spot::Equiv(span, a, b) | Spot::Xor(span, a, b) => {
                // a <-> b is (a & b) | (!a & !b); xor is its negation
                let same = matches!(f, Spot::Equiv(..)) != neg;
                let (a_pos, a_neg) = (self.lower(a, None)?, self.lower(a, Some(*span))?);
                let (b_pos, b_neg) = (self.lower(b, None)?, self.lower(b, Some(*span))?);
                let (left, right) = if same {
                    (vec![a_pos, b_pos], vec![a_neg, b_neg])
                } else {
                    (vec![a_pos, b_neg], vec![a_neg, b_pos])
                };
                nary(NaryOp::Or, vec![nary(NaryOp::And, left), nary(NaryOp::And, right)])
            }
            Spot::Unary(Un::F, span, arg) => {
                if neg {
                    return Err(self.refuse(
                        *span,
                        negated,
                        "`F` under a negation is not co-safe",
                        "negated, `F` becomes `G` (always); push the negation inside, e.g. `F !a`",
                    ));
                }
                unary(UnaryOp::Eventually, *span, self.lower(arg, None)?)
            }
            Spot::Unary(Un::G, span, arg) => {
                if !neg {
                    return Err(self.refuse(
                        *span,
                        None,
                        "`G` (always) is not co-safe",
                        "scTLTL is the co-safe fragment: `G` is accepted only under a negation \
                         (`!G a` is `F !a`); say what must eventually happen with `F` or `U`",
                    ));
                }
                unary(UnaryOp::Eventually, *span, self.lower(arg, negated)?)
            }
            Spot::Unary(op @ (Un::X | Un::StrongX), span, arg) => {
                let strong = *op == Un::StrongX || self.x == NextReading::Strong;
                // over infinite words (the strong reading) X is self-dual
                if self.x == NextReading::Strong || strong != neg {
                    unary(UnaryOp::Next, *span, self.lower(arg, negated)?)
                } else if neg {
                    return Err(self.refuse(
                        *span,
                        negated,
                        "`X[!]` under a negation is not co-safe",
                        "negated, the strong next becomes Spot's weak `X`, true on a \
                         trajectory that ends here",
                    ));
                } else {
                    return Err(self.refuse(
                        *span,
                        None,
                        "Spot's weak `X` is not co-safe",
                        "with --spot-x weak, `X a` also holds on a trajectory that ends here; \
                         write `X[!] a` for the strong next, or read `X` as strong with \
                         --spot-x strong (the default)",
                    ));
                }
            }
            Spot::Binary(Bin::U, span, a, b) => {
                if neg {
                    return Err(self.refuse(
                        *span,
                        negated,
                        "`U` under a negation is not co-safe",
                        "negated, `a U b` becomes the release `!a R !b`",
                    ));
                }
                until(*span, self.lower(a, None)?, self.lower(b, None)?)
            }
            Spot::Binary(Bin::M, span, a, b) => {
                if neg {
                    return Err(self.refuse(
                        *span,
                        negated,
                        "`M` under a negation is not co-safe",
                        "negated, `a M b` becomes the weak until `!a W !b`",
                    ));
                }
                // a M b = b U (a & b)
                let both = nary(NaryOp::And, vec![self.lower(a, None)?, self.lower(b, None)?]);
                until(*span, self.lower(b, None)?, both)
            }
            Spot::Binary(Bin::R, span, a, b) => {
                if !neg {
                    return Err(self.refuse(
                        *span,
                        None,
                        "`R` (release) is not co-safe",
                        "`a R b` holds forever when `b` always does; only its negation, \
                         `!(a R b)` = `!a U !b`, or the strong release `a M b` is co-safe",
                    ));
                }
                // !(a R b) = !a U !b
                until(*span, self.lower(a, negated)?, self.lower(b, negated)?)
            }
            Spot::Binary(Bin::W, span, a, b) => {
                if !neg {
                    return Err(self.refuse(
                        *span,
                        None,
                        "`W` (weak until) is not co-safe",
                        "`a W b` also holds when `a` always does; write `a U b` for its \
                         co-safe part",
                    ));
                }
                // !(a W b) = !b U (!a & !b)
                let both =
                    nary(NaryOp::And, vec![self.lower(a, negated)?, self.lower(b, negated)?]);
                until(*span, self.lower(b, negated)?, both)
            }
        })
    }
}
