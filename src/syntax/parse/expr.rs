//! The expression grammar: sums, products, negation, numbers, names, calls of the built-in
//! functions and parenthesised expressions, each chain counted against the nesting limit.

use super::*;

impl<'a> Parser<'a> {
    /// `expr := term { ("+" | "-") term }`
    ///
    /// With `soft`, input that is not an expression fails softly (see [`Self::primary`]).
    pub(super) fn sum(&self, i: In<'a>, soft: bool) -> PResult<'a, ExprAst> {
        self.arith_chain(
            i,
            soft,
            &[(Sym::Plus, ArithOp::Add), (Sym::Minus, ArithOp::Sub)],
            Self::product,
        )
    }

    /// `term := factor { ("*" | "/") factor }`
    pub(super) fn product(&self, i: In<'a>, soft: bool) -> PResult<'a, ExprAst> {
        self.arith_chain(
            i,
            soft,
            &[(Sym::Star, ArithOp::Mul), (Sym::Slash, ArithOp::Div)],
            Self::factor,
        )
    }

    pub(super) fn arith_chain(
        &self,
        i: In<'a>,
        soft: bool,
        ops: &[(Sym, ArithOp)],
        operand: fn(&Self, In<'a>, bool) -> PResult<'a, ExprAst>,
    ) -> PResult<'a, ExprAst> {
        let (mut i, mut acc) = operand(self, i, soft)?;
        let mut length = 0;
        loop {
            let (tok, op_span, rest) = self.peek(i)?;
            let Some(&(_, op)) = ops.iter().find(|(s, _)| tok == Tok::Sym(*s)) else {
                return Ok((i, acc));
            };
            length += 1;
            if self.depth.get() + length >= NEST_LIMIT {
                return Err(self.fatal(too_deep(self.source, op_span)));
            }
            let (rest, rhs) = operand(self, rest, false)?;
            let span = acc.span.to(rhs.span);
            acc = ExprAst { kind: ExprKind::Binary(op, Box::new(acc), Box::new(rhs)), span };
            i = rest;
        }
    }

    /// `factor := "-" factor | power`
    pub(super) fn factor(&self, i: In<'a>, soft: bool) -> PResult<'a, ExprAst> {
        let (tok, span, rest) = self.peek(i)?;
        if tok != Tok::Sym(Sym::Minus) {
            return self.power(i, soft);
        }
        let (i, arg) = self.nested(rest, |r| self.factor(r, soft))?;
        let span = span.to(arg.span);
        Ok((i, ExprAst { kind: ExprKind::Neg(Box::new(arg)), span }))
    }

    /// `power := atom [ ("^" | "**") factor ]` (right-associative: `x ^ 2 ^ 3` is `x ^ 8`,
    /// and `-x ^ 2` is `-(x ^ 2)`)
    pub(super) fn power(&self, i: In<'a>, soft: bool) -> PResult<'a, ExprAst> {
        let (i, base) = self.arith_atom(i, soft)?;
        let (tok, _, rest) = self.peek(i)?;
        if tok != Tok::Sym(Sym::Power) {
            return Ok((i, base));
        }
        let (i, exponent) = self.nested(rest, |r| self.factor(r, false))?;
        let span = base.span.to(exponent.span);
        Ok((i, ExprAst { kind: ExprKind::Power(Box::new(base), Box::new(exponent)), span }))
    }

    /// `atom := NUMBER | IDENT "(" expr { "," expr } ")" | IDENT | "(" expr ")"`
    pub(super) fn arith_atom(&self, i: In<'a>, soft: bool) -> PResult<'a, ExprAst> {
        let (tok, span, rest) = self.peek(i)?;
        match tok {
            Tok::Number(s) => {
                let value: f64 = s.parse().expect("validated number lexeme");
                if !value.is_finite() {
                    return Err(self.fatal(Error::at(
                        ErrorKind::MalformedNumber,
                        format!("number `{s}` is out of range"),
                        self.source,
                        span,
                        "too large for a 64-bit float",
                    )));
                }
                Ok((rest, ExprAst { kind: ExprKind::Num(value), span }))
            }
            Tok::Ident(name) => {
                let ident = Ident { name: name.to_string(), span };
                let (next, open, after) = self.peek(rest)?;
                if next != Tok::Sym(Sym::LParen) {
                    return Ok((rest, ExprAst { kind: ExprKind::Name(ident), span }));
                }
                self.call(ident, open, after)
            }
            Tok::Sym(Sym::LParen) => {
                let (i, inner) = self.nested(rest, |r| self.sum(r, soft))?;
                let (i, close) = self.close_paren(i, span, soft)?;
                Ok((i, ExprAst { span: span.to(close), ..inner }))
            }
            _ if soft => Err(self.soft(i)),
            _ => Err(self.expected(i, "an arithmetic expression")),
        }
    }

    /// The arguments of a call `name(` ... `)`; `i` is just after the `(`.
    pub(super) fn call(&self, name: Ident, open: Span, i: In<'a>) -> PResult<'a, ExprAst> {
        let Some(&(_, min_args, max_args)) = FUNCTIONS.iter().find(|(f, _, _)| *f == name.name)
        else {
            let names: Vec<&str> = FUNCTIONS.iter().map(|f| f.0).collect();
            return Err(self.fatal(
                Error::at(
                    ErrorKind::UnknownName,
                    format!("unknown function `{}`", name.name),
                    self.source,
                    name.span,
                    "not a function",
                )
                .with_help(format!("the functions are {}", names.join(", "))),
            ));
        };
        self.nested(i, |mut i| {
            let mut args = Vec::new();
            loop {
                let (rest, arg) = self.sum(i, false)?;
                args.push(arg);
                let (tok, _, after) = self.peek(rest)?;
                match tok {
                    Tok::Sym(Sym::Comma) => i = after,
                    _ => {
                        let (rest, close) = self.close_paren(rest, open, false)?;
                        if args.len() < min_args || args.len() > max_args {
                            let takes = if max_args == 1 {
                                "one argument".to_string()
                            } else {
                                format!("at least {min_args} argument")
                            };
                            return Err(self.fatal(Error::at(
                                ErrorKind::UnexpectedToken,
                                format!("`{}` takes {takes}, not {}", name.name, args.len()),
                                self.source,
                                name.span.to(close),
                                "wrong number of arguments",
                            )));
                        }
                        let span = name.span.to(close);
                        return Ok((rest, ExprAst { kind: ExprKind::Call(name, args), span }));
                    }
                }
            }
        })
    }
}
