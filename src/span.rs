//! Byte spans into named source texts, and line/column lookup.

use std::sync::Arc;

/// A half-open byte range `start..end` into a [`Source`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Span {
    /// First byte of the range.
    pub start: usize,
    /// One past the last byte of the range.
    pub end: usize,
}

impl Span {
    /// The range `start..end`.
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// The smallest span that covers both `self` and `other`.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// A text with the name it is reported under (a file path, `<stdin>`, `<formula>`).
#[derive(Debug, PartialEq, Eq)]
pub struct Source {
    name: String,
    text: String,
    /// Byte offset of the start of every line.
    line_starts: Vec<usize>,
}

impl Source {
    /// A shared source named `name` holding `text`.
    /// A leading UTF-8 byte order mark (U+FEFF, written by some editors) is dropped.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Arc<Source> {
        let mut text = text.into();
        if text.starts_with('\u{feff}') {
            text.drain(..'\u{feff}'.len_utf8());
        }
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Arc::new(Source { name: name.into(), text, line_starts })
    }

    /// The name the source is reported under.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The whole text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The 1-based line and 1-based column (in characters) of byte `offset`.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = self.floor_char_boundary(offset.min(self.text.len()));
        let line = self.line_starts.partition_point(|&s| s <= offset) - 1;
        let col = self.text[self.line_starts[line]..offset].chars().count() + 1;
        (line + 1, col)
    }

    /// The text of 1-based line `line`, without its line break.
    pub fn line(&self, line: usize) -> &str {
        let start = self.line_starts[line - 1];
        let end = self.line_starts.get(line).map_or(self.text.len(), |&e| e - 1);
        let line = &self.text[start..end];
        line.strip_suffix('\r').unwrap_or(line)
    }

    /// The byte offset where 1-based line `line` starts.
    pub fn line_start(&self, line: usize) -> usize {
        self.line_starts[line - 1]
    }

    /// `offset` moved into the text and back to the start of the character it falls in.
    pub fn clamp(&self, offset: usize) -> usize {
        self.floor_char_boundary(offset.min(self.text.len()))
    }

    fn floor_char_boundary(&self, mut offset: usize) -> usize {
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        offset
    }
}

/// How an error message names a character: `` `c` ``, with its code point and, for a few
/// kinds that look like ASCII but are not, what it is: `` `А` (U+0410, a Cyrillic letter) ``.
pub fn describe_char(c: char) -> String {
    if c.is_ascii_graphic() {
        return format!("`{c}`");
    }
    let code = format!("U+{:04X}", u32::from(c));
    let kind = match u32::from(c) {
        0xFEFF => Some("ZERO WIDTH NO-BREAK SPACE, a byte order mark"),
        0x00A0 => Some("NO-BREAK SPACE"),
        0x200B => Some("ZERO WIDTH SPACE"),
        0x2018 | 0x2019 | 0x201C | 0x201D => Some("a typographic quote"),
        0x2013 | 0x2014 | 0x2212 => Some("a dash, not the ASCII `-`"),
        0x0370..=0x03FF => Some("a Greek letter"),
        0x0400..=0x04FF => Some("a Cyrillic letter"),
        0x00C0..=0x024F => Some("a Latin letter with a diacritic"),
        _ if c.is_control() => Some("a control character"),
        _ => None,
    };
    let shown = if c.is_control() { String::new() } else { format!("`{c}` ") };
    match kind {
        Some(k) => format!("{shown}({code}, {k})"),
        None => format!("{shown}({code})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        let s = Source::new("t", "ab\n¬c\n");
        assert_eq!(s.line_col(0), (1, 1));
        assert_eq!(s.line_col(2), (1, 3));
        assert_eq!(s.line_col(3), (2, 1));
        assert_eq!(s.line_col(5), (2, 2));
        assert_eq!(s.line_col(7), (3, 1));
        assert_eq!(s.line(2), "¬c");
        assert_eq!(s.line(3), "");
    }
}
