//! The formula grammar: comparisons, formulas by precedence (implication, disjunction,
//! conjunction, `U`/`T` chains, temporal and unary operators), primaries and inline
//! comparisons.

use super::*;

impl<'a> Parser<'a> {
    /// `comparison := expr CMP expr` with `CMP := "<" | "<=" | ">" | ">="`
    pub(super) fn comparison(&self, i: In<'a>) -> PResult<'a, Comparison> {
        let (i, lhs) = self.sum(i, false)?;
        let (tok, _, rest) = self.peek(i)?;
        let Some(op) = cmp_op(tok) else {
            return Err(self.expected(i, "a comparison operator (`<`, `<=`, `>`, `>=`)"));
        };
        let (i, rhs) = self.sum(rest, false)?;
        let span = lhs.span.to(rhs.span);
        Ok((i, Comparison { lhs, op, rhs, span }))
    }

    /// A formula that runs to the end of `i`.
    pub(super) fn whole_formula(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        let (rest, f) = self.formula(i)?;
        match self.peek(rest)?.0 {
            Tok::Eof => Ok((rest, f)),
            _ => Err(self.expected(rest, "an operator or the end of the formula")),
        }
    }

    /// `formula := implication`
    pub(super) fn formula(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        self.implication(i)
    }

    /// `implication := disjunction [ IMPLIES implication ]` (right-associative)
    pub(super) fn implication(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        let (i, lhs) = self.disjunction(i)?;
        let (tok, op_span, rest) = self.peek(i)?;
        if tok != Tok::Sym(Sym::Implies) {
            return Ok((i, lhs));
        }
        let (i, rhs) = self.nested(rest, |r| self.implication(r))?;
        Ok((i, binary(BinaryOp::Implies, op_span, lhs, rhs)))
    }

    /// `disjunction := conjunction { OR conjunction }`
    pub(super) fn disjunction(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        self.chain(i, Sym::Or, NaryOp::Or, Self::conjunction)
    }

    /// `conjunction := temporal { AND temporal }`
    pub(super) fn conjunction(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        self.chain(i, Sym::And, NaryOp::And, Self::temporal)
    }

    pub(super) fn chain(
        &self,
        i: In<'a>,
        sym: Sym,
        op: NaryOp,
        operand: fn(&Self, In<'a>) -> PResult<'a, FormulaAst>,
    ) -> PResult<'a, FormulaAst> {
        let (mut i, first) = operand(self, i)?;
        let mut operands = vec![first];
        loop {
            let (tok, _, rest) = self.peek(i)?;
            if tok != Tok::Sym(sym) {
                break;
            }
            let (rest, next) = operand(self, rest)?;
            operands.push(next);
            i = rest;
        }
        if operands.len() == 1 {
            return Ok((i, operands.pop().expect("one operand")));
        }
        let span = operands[0].span.to(operands[operands.len() - 1].span);
        Ok((i, FormulaAst { kind: FormulaKind::Nary { op, operands }, span }))
    }

    /// `temporal := unary [ (UNTIL | THEN) temporal ]` (right-associative)
    pub(super) fn temporal(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        let (i, lhs) = self.unary(i)?;
        let (tok, op_span, rest) = self.peek(i)?;
        let op = match tok {
            Tok::Sym(Sym::Until) => BinaryOp::Until,
            Tok::Sym(Sym::Then) => BinaryOp::Then,
            _ => return Ok((i, lhs)),
        };
        let (i, rhs) = self.nested(rest, |r| self.temporal(r))?;
        Ok((i, binary(op, op_span, lhs, rhs)))
    }

    /// `unary := (NOT | EVENTUALLY | NEXT | ALWAYS) unary | primary`
    pub(super) fn unary(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        let (tok, op_span, rest) = self.peek(i)?;
        let op = match tok {
            Tok::Sym(Sym::Not) => UnaryOp::Not,
            Tok::Sym(Sym::Eventually) => UnaryOp::Eventually,
            Tok::Sym(Sym::Next) => UnaryOp::Next,
            Tok::Sym(Sym::Always) => UnaryOp::Always,
            _ => return self.primary(i),
        };
        let (i, arg) = self.nested(rest, |r| self.unary(r))?;
        let span = op_span.to(arg.span);
        Ok((i, FormulaAst { kind: FormulaKind::Unary { op, op_span, arg: Box::new(arg) }, span }))
    }

    /// `primary := TRUE | FALSE | comparison | IDENT | "(" formula ")"`
    ///
    /// A comparison is tried first; if what follows is no comparison, the primary is read again
    /// as a name or a parenthesised formula.
    pub(super) fn primary(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        let (tok, span, rest) = self.peek(i)?;
        match tok {
            Tok::Sym(Sym::True) => {
                return Ok((rest, FormulaAst { kind: FormulaKind::Const(true), span }))
            }
            Tok::Sym(Sym::False) => {
                return Ok((rest, FormulaAst { kind: FormulaKind::Const(false), span }))
            }
            Tok::Ident(_) | Tok::Number(_) | Tok::Sym(Sym::LParen | Sym::Minus) => {}
            _ => return Err(self.expected(i, "a formula")),
        }
        if self.may_compare(i) {
            match self.inline_comparison(i) {
                Err(nom::Err::Error(_)) => {}
                other => return other,
            }
        }
        match tok {
            Tok::Ident(name) => {
                let ident = Ident { name: name.to_string(), span };
                Ok((rest, FormulaAst { kind: FormulaKind::Atom(ident), span }))
            }
            Tok::Sym(Sym::LParen) => {
                let (i, inner) = self.nested(rest, |r| self.formula(r))?;
                let (i, close) = self.close_paren(i, span, false)?;
                Ok((i, FormulaAst { span: span.to(close), ..inner }))
            }
            _ => Err(self.expected(i, "a formula")),
        }
    }

    /// An inline comparison in a formula. Fails softly (for backtracking) when the input is not
    /// an arithmetic expression, or is a bare name not followed by a comparison operator.
    pub(super) fn inline_comparison(&self, i: In<'a>) -> PResult<'a, FormulaAst> {
        let (after_lhs, lhs) = self.sum(i, true)?;
        let (tok, _, rest) = self.peek(after_lhs)?;
        match cmp_op(tok) {
            Some(op) => {
                let (i, rhs) = self.sum(rest, false)?;
                let span = lhs.span.to(rhs.span);
                let cmp = Comparison { lhs, op, rhs, span };
                Ok((i, FormulaAst { kind: FormulaKind::Compare(cmp), span }))
            }
            None if matches!(lhs.kind, ExprKind::Name(_)) => Err(self.soft(i)),
            None => Err(self.expected(after_lhs, "a comparison operator (`<`, `<=`, `>`, `>=`)")),
        }
    }

    /// Expects the `)` that closes the `(` at `open`.
    pub(super) fn close_paren(&self, i: In<'a>, open: Span, soft: bool) -> PResult<'a, Span> {
        let (tok, span, rest) = self.peek(i)?;
        if tok == Tok::Sym(Sym::RParen) {
            return Ok((rest, span));
        }
        if soft {
            return Err(self.soft(i));
        }
        Err(self.fatal(
            Error::at(
                ErrorKind::Unclosed,
                format!("unclosed parenthesis: expected `)`, found {}", tok.describe()),
                self.source,
                span,
                "expected `)`",
            )
            .with_note(open, "this parenthesis is never closed"),
        ))
    }
}
