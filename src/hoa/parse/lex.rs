//! The tokens of HOA v1 (the "Common Tokens" of the specification) and their nom lexer:
//! `IDENTIFIER`, `HEADERNAME`, `ANAME`, `STRING`, `INT`, `BOOLEAN` (as identifiers), the
//! punctuation, the markers `--BODY--`, `--END--` and `--ABORT--`, and the trivia between them
//! (whitespace and nested `/* ... */` comments).

use nom::branch::alt;
use nom::bytes::complete::{tag, take_while, take_while1};
use nom::character::complete::{alphanumeric0, digit1, multispace1, satisfy};
use nom::combinator::{recognize, value};
use nom::sequence::{pair, preceded};
use nom::{IResult, Parser as _};

/// The largest integer of the format: `INT` is "less than 2^31".
pub(super) const MAX_INT: u32 = (1 << 31) - 1;

/// Punctuation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Sym {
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
pub(super) enum Tok<'a> {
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
    pub(super) fn describe(&self) -> String {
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
pub(super) fn skip_trivia(mut input: &str) -> std::result::Result<&str, usize> {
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
pub(super) fn unescape(raw: &str) -> String {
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
pub(super) fn int_value(digits: &str) -> Option<u32> {
    if digits.len() > 1 && digits.starts_with('0') {
        return None;
    }
    digits.parse::<u32>().ok().filter(|&n| n <= MAX_INT)
}

/// The token at the start of `input` (trivia already skipped) and the input after it.
pub(super) fn token(input: &str) -> (Tok<'_>, &str) {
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

/// The tokens of `raw` separated by single spaces (strings kept whole).
pub(super) fn words(raw: &str) -> String {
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
}
