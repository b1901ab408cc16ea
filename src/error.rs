//! Errors as data: a kind, a message, labelled spans into one source, and a hint.
//!
//! The library never prints. [`Error::render`] turns an error into the text the binary shows:
//!
//! ```text
//! error: unknown name `Aa`
//!  --> grid.tl:5:12
//!   |
//! 5 | task t = F Aa;
//!   |            ^^ not declared
//!   |
//!   = help: did you mean `A`?
//! ```

use std::fmt;
use std::sync::Arc;

use crate::span::{Source, Span};

/// What went wrong, for callers that branch on it. The message says the rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A token that the grammar does not allow here.
    UnexpectedToken,
    /// A parenthesis or comment that is never closed.
    Unclosed,
    /// A number that does not follow the grammar (`1.2.3`, `1e`, `3x`).
    MalformedNumber,
    /// A reserved word or operator letter used as a name.
    ReservedName,
    /// A name that is not declared.
    UnknownName,
    /// A name declared twice.
    DuplicateName,
    /// A name of the wrong sort (a var where a predicate is needed, ...).
    WrongSort,
    /// Tasks or constants that depend on themselves.
    Cycle,
    /// A task whose formula names both predicates and tasks.
    MixedTask,
    /// A formula outside the co-safe fragment.
    NotCoSafe,
    /// Input nested deeper than the parser's limit.
    TooDeep,
    /// A constant or expression that is not a finite number.
    NotFinite,
    /// A malformed trajectory file or a trajectory the spec cannot read.
    BadTrace,
    /// A malformed or inconsistent artifact.
    BadArtifact,
    /// A malformed HOA file, or an automaton tlc cannot convert.
    BadHoa,
    /// A construction that passes its size bound (`--max-states`, the number of atoms).
    TooLarge,
    /// A command-line value that cannot be used.
    Usage,
    /// A file that cannot be read or written.
    Io,
    /// Training produced a loss, parameter or sample that is not finite (the run stops and
    /// keeps its last good checkpoint).
    Diverged,
    /// A bug in tlc, detected by a consistency check.
    Internal,
}

/// A span with the text shown beside it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// Where.
    pub span: Span,
    /// What to say there (may be empty).
    pub text: String,
    /// The primary label is drawn with `^`, the others with `-`.
    pub primary: bool,
}

/// A user-facing error: see the module documentation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    kind: ErrorKind,
    message: String,
    labels: Vec<Label>,
    help: Option<String>,
    source: Option<Arc<Source>>,
}

impl Error {
    /// An error without a location.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Error {
        let message = shorten(message.into());
        Error { kind, message, labels: Vec::new(), help: None, source: None }
    }

    /// An error at `span` of `source`, the label saying `label`.
    pub fn at(
        kind: ErrorKind,
        message: impl Into<String>,
        source: &Arc<Source>,
        span: Span,
        label: impl Into<String>,
    ) -> Error {
        Error::new(kind, message).with_source(source).with_label(span, label, true)
    }

    /// Attaches the source that the labels point into.
    pub fn with_source(mut self, source: &Arc<Source>) -> Error {
        self.source = Some(source.clone());
        self
    }

    /// Adds a label.
    pub fn with_label(mut self, span: Span, text: impl Into<String>, primary: bool) -> Error {
        self.labels.push(Label { span, text: text.into(), primary });
        self
    }

    /// Adds a secondary label ("declared here").
    pub fn with_note(self, span: Span, text: impl Into<String>) -> Error {
        self.with_label(span, text, false)
    }

    /// Sets the hint that says what to do.
    pub fn with_help(mut self, help: impl Into<String>) -> Error {
        self.help = Some(help.into());
        self
    }

    /// What went wrong.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The one-line message.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The hint, if any.
    pub fn help(&self) -> Option<&str> {
        self.help.as_deref()
    }

    /// The labelled spans.
    pub fn labels(&self) -> &[Label] {
        &self.labels
    }

    /// `file:line:col` of the primary label, if the error has a location.
    pub fn location(&self) -> Option<String> {
        let source = self.source.as_ref()?;
        let label = self.labels.iter().find(|l| l.primary).or(self.labels.first())?;
        let (line, col) = source.line_col(label.span.start);
        Some(format!("{}:{line}:{col}", source.name()))
    }

    /// The error as the command line shows it: message, location, the source lines with carets
    /// under the labelled spans, and the hint.
    pub fn render(&self) -> String {
        let mut out = format!("error: {}\n", self.message);
        if let (Some(source), false) = (&self.source, self.labels.is_empty()) {
            render_snippet(&mut out, source, &self.labels, self.location());
        }
        if let Some(help) = &self.help {
            let pad = " ".repeat(self.gutter_width());
            out.push_str(&format!("{pad} = help: {help}\n"));
        }
        out
    }

    fn gutter_width(&self) -> usize {
        match &self.source {
            Some(source) if !self.labels.is_empty() => {
                max_line(source, &self.labels).to_string().len()
            }
            _ => 0,
        }
    }
}

fn max_line(source: &Source, labels: &[Label]) -> usize {
    labels.iter().map(|l| source.line_col(l.span.start).0).max().unwrap_or(1)
}

/// Lines longer than this many characters are shown as a window around their first label.
const MAX_SHOWN: usize = 100;
/// How many characters a window shows before its first label.
const CONTEXT_BEFORE: usize = 40;

fn render_snippet(out: &mut String, source: &Source, labels: &[Label], location: Option<String>) {
    let width = max_line(source, labels).to_string().len();
    let pad = " ".repeat(width);
    out.push_str(&format!("{pad}--> {}\n", location.unwrap_or_default()));
    out.push_str(&format!("{pad} |\n"));
    let mut sorted: Vec<&Label> = labels.iter().collect();
    sorted.sort_by_key(|l| (l.span.start, !l.primary));
    let mut previous_line = None;
    let mut skip = 0;
    for label in &sorted {
        let (line, col) = source.line_col(label.span.start);
        let chars: Vec<char> = source.line(line).chars().collect();
        if previous_line != Some(line) {
            if previous_line.is_some_and(|p| p + 1 < line) {
                out.push_str(&format!("{pad}...\n"));
            }
            skip = if chars.len() > MAX_SHOWN {
                (col - 1).saturating_sub(CONTEXT_BEFORE).min(chars.len())
            } else {
                0
            };
            let end = (skip + MAX_SHOWN).min(chars.len());
            let shown: String = chars[skip..end].iter().collect();
            let before = if skip > 0 { "..." } else { "" };
            let after = if end < chars.len() { "..." } else { "" };
            out.push_str(&format!("{line:>width$} | {before}{shown}{after}\n"));
            previous_line = Some(line);
        }
        let mut lead: String = if skip > 0 { "   ".to_string() } else { String::new() };
        let from = (col - 1).max(skip);
        lead.extend(chars[skip.min(chars.len())..from.min(chars.len())].iter().map(|&c| {
            if c == '\t' {
                '\t'
            } else {
                ' '
            }
        }));
        lead.extend(std::iter::repeat_n(' ', from.saturating_sub(chars.len().max(skip))));
        let line_end = source.line_start(line) + source.line(line).len();
        let start = source.clamp(label.span.start).min(line_end);
        let end = source.clamp(label.span.end).min(line_end).max(start);
        let len = source.text()[start..end].chars().count();
        let len = len.min((skip + MAX_SHOWN).saturating_sub(from)).max(1);
        let mark = if label.primary { "^" } else { "-" }.repeat(len);
        let sep = if label.text.is_empty() { "" } else { " " };
        out.push_str(&format!("{pad} | {lead}{mark}{sep}{}\n", label.text));
    }
    out.push_str(&format!("{pad} |\n"));
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location() {
            Some(loc) => write!(f, "{loc}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for Error {}

/// Results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A message with every quoted fragment of more than 80 characters (a 10 MB token, say) cut
/// to its first 60 and `…`, so that the message stays one readable line.
fn shorten(message: String) -> String {
    if message.len() <= 200 {
        return message;
    }
    let mut out = String::with_capacity(256);
    let mut rest = message.as_str();
    while let Some(open) = rest.find('`') {
        out.push_str(&rest[..=open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find('`') else {
            rest = after;
            break;
        };
        let inner = &after[..close];
        if inner.chars().nth(80).is_some() {
            out.extend(inner.chars().take(60));
            out.push('…');
        } else {
            out.push_str(inner);
        }
        out.push('`');
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_primary_and_secondary_labels() {
        let src = Source::new("s.tl", "pred A = x < 1;\npred A = y < 2;\n");
        let e = Error::at(
            ErrorKind::DuplicateName,
            "`A` is declared twice",
            &src,
            Span::new(21, 22),
            "declared again",
        )
        .with_note(Span::new(5, 6), "first declared here")
        .with_help("rename one of them");
        let expected = "\
error: `A` is declared twice
 --> s.tl:2:6
  |
1 | pred A = x < 1;
  |      - first declared here
2 | pred A = y < 2;
  |      ^ declared again
  |
  = help: rename one of them
";
        assert_eq!(e.render(), expected);
        assert_eq!(e.to_string(), "s.tl:2:6: `A` is declared twice");
    }
}
