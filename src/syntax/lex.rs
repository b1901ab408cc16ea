//! Tokens of the spec language, read byte by byte (this is the parser's innermost loop).
//!
//! Trivia (whitespace, `// line` and `/* block */` comments) is skipped before every token.
//! Identifiers are ASCII (`[A-Za-z_][A-Za-z0-9_]*`) and read by maximal munch, so `Fa` is a name
//! while `F a` and `F(a)` are the eventually operator applied to `a`.

/// Operators, punctuation and word tokens.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sym {
    /// `(`
    LParen,
    /// `)`
    RParen,
    /// `,`
    Comma,
    /// `;`
    Semi,
    /// `=`
    Assign,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `+`
    Plus,
    /// `-`
    Minus,
    /// `*`
    Star,
    /// `/`
    Slash,
    /// `^` `**`
    Power,
    /// `->` `=>` `→` `⇒`
    Implies,
    /// `|` `||` `or` `∨`
    Or,
    /// `&` `&&` `and` `∧`
    And,
    /// `!` `not` `¬`
    Not,
    /// `F` `eventually` `◇`
    Eventually,
    /// `X` `next` `○`
    Next,
    /// `G` `always` `□`
    Always,
    /// `U` `until`
    Until,
    /// `T` `then`
    Then,
    /// `true` `⊤`
    True,
    /// `false` `⊥`
    False,
    /// `var`
    Var,
    /// `const`
    Const,
    /// `pred`
    Pred,
    /// `task`
    Task,
}

impl Sym {
    /// The token as the grammar's first spelling writes it.
    pub fn as_str(self) -> &'static str {
        use Sym::*;
        match self {
            LParen => "(",
            RParen => ")",
            Comma => ",",
            Semi => ";",
            Assign => "=",
            Lt => "<",
            Le => "<=",
            Gt => ">",
            Ge => ">=",
            Plus => "+",
            Minus => "-",
            Star => "*",
            Slash => "/",
            Power => "^",
            Implies => "->",
            Or => "|",
            And => "&",
            Not => "!",
            Eventually => "F",
            Next => "X",
            Always => "G",
            Until => "U",
            Then => "T",
            True => "true",
            False => "false",
            Var => "var",
            Const => "const",
            Pred => "pred",
            Task => "task",
        }
    }
}

/// The words and single capitals that are tokens, not names.
pub const RESERVED: &[(&str, Sym)] = &[
    ("F", Sym::Eventually),
    ("X", Sym::Next),
    ("G", Sym::Always),
    ("U", Sym::Until),
    ("T", Sym::Then),
    ("eventually", Sym::Eventually),
    ("next", Sym::Next),
    ("always", Sym::Always),
    ("until", Sym::Until),
    ("then", Sym::Then),
    ("or", Sym::Or),
    ("and", Sym::And),
    ("not", Sym::Not),
    ("true", Sym::True),
    ("false", Sym::False),
    ("var", Sym::Var),
    ("const", Sym::Const),
    ("pred", Sym::Pred),
    ("task", Sym::Task),
];

/// One token.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tok<'a> {
    /// A name.
    Ident(&'a str),
    /// A number lexeme, not yet validated.
    Number(&'a str),
    /// Anything else with a fixed spelling.
    Sym(Sym),
    /// A character that starts no token.
    Unknown(char),
    /// The end of the input.
    Eof,
}

impl Tok<'_> {
    /// How an error message names the token.
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Number(s) => format!("number `{s}`"),
            Tok::Sym(s) if matches!(s, Sym::Var | Sym::Const | Sym::Pred | Sym::Task) => {
                format!("keyword `{}`", s.as_str())
            }
            Tok::Sym(s) => format!("`{}`", s.as_str()),
            Tok::Unknown(c) => format!("character {}", crate::span::describe_char(*c)),
            Tok::Eof => "end of input".to_string(),
        }
    }
}

/// Skips whitespace and comments. Returns `Err(offset_of_comment)` for an unclosed `/*`, with
/// the offset measured from the start of `input`.
pub fn skip_trivia(mut input: &str) -> Result<&str, usize> {
    let start_len = input.len();
    loop {
        let unblanked = input.trim_start_matches([' ', '\t', '\n', '\r']);
        if unblanked.len() < input.len() {
            input = unblanked;
        } else if let Some(rest) = input.strip_prefix("//") {
            input = rest.find('\n').map_or("", |n| &rest[n..]);
        } else if let Some(rest) = input.strip_prefix("/*") {
            match rest.find("*/") {
                Some(end) => input = &rest[end + 2..],
                None => return Err(start_len - input.len()),
            }
        } else {
            return Ok(input);
        }
    }
}

/// The non-ASCII spellings of operators.
const UNICODE_SYMBOLS: &[(&str, Sym)] = &[
    ("→", Sym::Implies),
    ("⇒", Sym::Implies),
    ("∨", Sym::Or),
    ("∧", Sym::And),
    ("¬", Sym::Not),
    ("◇", Sym::Eventually),
    ("○", Sym::Next),
    ("□", Sym::Always),
    ("⊤", Sym::True),
    ("⊥", Sym::False),
];

fn symbol(input: &str) -> Option<(Sym, &str)> {
    let bytes = input.as_bytes();
    let second = bytes.get(1).copied();
    let (sym, len) = match (*bytes.first()?, second) {
        (b'-' | b'=', Some(b'>')) => (Sym::Implies, 2),
        (b'|', Some(b'|')) => (Sym::Or, 2),
        (b'|', _) => (Sym::Or, 1),
        (b'&', Some(b'&')) => (Sym::And, 2),
        (b'&', _) => (Sym::And, 1),
        (b'!', _) => (Sym::Not, 1),
        (b'<', Some(b'=')) => (Sym::Le, 2),
        (b'<', _) => (Sym::Lt, 1),
        (b'>', Some(b'=')) => (Sym::Ge, 2),
        (b'>', _) => (Sym::Gt, 1),
        (b'(', _) => (Sym::LParen, 1),
        (b')', _) => (Sym::RParen, 1),
        (b',', _) => (Sym::Comma, 1),
        (b';', _) => (Sym::Semi, 1),
        (b'=', _) => (Sym::Assign, 1),
        (b'+', _) => (Sym::Plus, 1),
        (b'-', _) => (Sym::Minus, 1),
        (b'*', Some(b'*')) => (Sym::Power, 2),
        (b'*', _) => (Sym::Star, 1),
        (b'^', _) => (Sym::Power, 1),
        (b'/', _) => (Sym::Slash, 1),
        (c, _) if c.is_ascii() => return None,
        _ => {
            let &(s, sym) = UNICODE_SYMBOLS.iter().find(|(s, _)| input.starts_with(s))?;
            (sym, s.len())
        }
    };
    Some((sym, &input[len..]))
}

/// An identifier, `[A-Za-z_][A-Za-z0-9_]*`, and the input after it.
fn identifier(input: &str) -> Option<(&str, &str)> {
    let bytes = input.as_bytes();
    if !bytes.first().is_some_and(|&c| c.is_ascii_alphabetic() || c == b'_') {
        return None;
    }
    let end = bytes.iter().position(|&c| !(c.is_ascii_alphanumeric() || c == b'_'));
    Some(input.split_at(end.unwrap_or(bytes.len())))
}

/// A number-like lexeme: it starts with a digit and runs over everything a number could be made
/// of, so that `1.2.3` and `3x` are one malformed lexeme rather than several tokens.
fn number_lexeme(input: &str) -> Option<(&str, &str)> {
    let bytes = input.as_bytes();
    if !bytes.first().is_some_and(u8::is_ascii_digit) {
        return None;
    }
    let mut end = 0;
    while end < bytes.len() {
        let c = bytes[end];
        let sign_after_exponent = (c == b'+' || c == b'-')
            && matches!(bytes[end - 1], b'e' | b'E')
            && bytes[..end - 1].iter().all(|b| b.is_ascii_digit() || *b == b'.');
        if c.is_ascii_alphanumeric() || c == b'.' || c == b'_' || sign_after_exponent {
            end += 1;
        } else {
            break;
        }
    }
    Some(input.split_at(end))
}

/// Whether a number lexeme follows `digits ("." digits)? ([eE] [+-]? digits)?`.
pub fn is_valid_number(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > start
    };
    if !digits(&mut i) {
        return false;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        if !digits(&mut i) {
            return false;
        }
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len()
}

/// The token at the start of `input` (trivia already skipped) and the input after it.
pub fn token(input: &str) -> (Tok<'_>, &str) {
    if input.is_empty() {
        return (Tok::Eof, input);
    }
    if let Some((lexeme, rest)) = number_lexeme(input) {
        return (Tok::Number(lexeme), rest);
    }
    if let Some((name, rest)) = identifier(input) {
        if let Some(&(_, sym)) = RESERVED.iter().find(|(w, _)| *w == name) {
            return (Tok::Sym(sym), rest);
        }
        return (Tok::Ident(name), rest);
    }
    if let Some((sym, rest)) = symbol(input) {
        return (Tok::Sym(sym), rest);
    }
    let c = input.chars().next().expect("input is not empty");
    (Tok::Unknown(c), &input[c.len_utf8()..])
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
    fn spellings() {
        use Sym::*;
        assert_eq!(
            tokens("a->b => → ⇒ | || or ∨ & && and ∧ ! not ¬ F ◇ X ○ G □ U until T then ⊤ ⊥"),
            vec![
                Tok::Ident("a"),
                Tok::Sym(Implies),
                Tok::Ident("b"),
                Tok::Sym(Implies),
                Tok::Sym(Implies),
                Tok::Sym(Implies),
                Tok::Sym(Or),
                Tok::Sym(Or),
                Tok::Sym(Or),
                Tok::Sym(Or),
                Tok::Sym(And),
                Tok::Sym(And),
                Tok::Sym(And),
                Tok::Sym(And),
                Tok::Sym(Not),
                Tok::Sym(Not),
                Tok::Sym(Not),
                Tok::Sym(Eventually),
                Tok::Sym(Eventually),
                Tok::Sym(Next),
                Tok::Sym(Next),
                Tok::Sym(Always),
                Tok::Sym(Always),
                Tok::Sym(Until),
                Tok::Sym(Until),
                Tok::Sym(Then),
                Tok::Sym(Then),
                Tok::Sym(True),
                Tok::Sym(False),
            ]
        );
    }

    #[test]
    fn numbers_and_comments() {
        assert_eq!(
            tokens("x-1.5e-3 /* c */ <= 2 // end\n3x 1.2.3"),
            vec![
                Tok::Ident("x"),
                Tok::Sym(Sym::Minus),
                Tok::Number("1.5e-3"),
                Tok::Sym(Sym::Le),
                Tok::Number("2"),
                Tok::Number("3x"),
                Tok::Number("1.2.3"),
            ]
        );
        assert!(is_valid_number("1.5e-3") && is_valid_number("10") && is_valid_number("2E7"));
        for bad in ["3x", "1.2.3", "1.", "1e", "1e+", "1_0"] {
            assert!(!is_valid_number(bad), "{bad}");
        }
        assert_eq!(skip_trivia("  /* open"), Err(2));
    }

    #[test]
    fn names_are_maximal() {
        assert_eq!(tokens("Fa F_ Xb"), vec![Tok::Ident("Fa"), Tok::Ident("F_"), Tok::Ident("Xb")]);
    }
}
