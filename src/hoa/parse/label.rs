//! Labels and acceptance conditions: `label ::= "[" label-expr "]"`, `label-expr` (`!`
//! binding tighter than `&`, `&` than `|`), and `acceptance-cond` (`Inf`, `Fin`, `t`, `f`,
//! `&`, `|` and parentheses).

use super::check::Check;
use super::lex::{Sym, Tok};
use super::{In, PResult, Parser};
use crate::hoa::ast::{balanced, AccCond, Label};
use crate::span::Span;

impl<'a> Parser<'a> {
    /// A `label` if the input starts with `[`.
    pub(super) fn optional_label(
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
    pub(super) fn label_expr(
        &self,
        i: In<'a>,
        checks: &mut Vec<Check>,
        visible: usize,
    ) -> PResult<'a, Label> {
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
    pub(super) fn acc_or(&self, i: In<'a>, checks: &mut Vec<Check>) -> PResult<'a, AccCond> {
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
}
