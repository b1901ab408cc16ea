//! Trajectories: one row of numbers per time step, one named column per var.

use std::sync::Arc;

use crate::error::{Error, ErrorKind, Result};
use crate::span::{Source, Span};

/// A finite trajectory s_0 … s_{n-1}, n ≥ 1, stored row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    columns: Vec<String>,
    data: Vec<f64>,
    source: Option<Arc<Source>>,
}

impl Trace {
    /// A trajectory from named columns and rows; every row has one value per column.
    ///
    /// # Panics
    /// If a row has the wrong length or there are no rows.
    pub fn new(columns: Vec<String>, rows: &[Vec<f64>]) -> Trace {
        assert!(!rows.is_empty(), "a trajectory has at least one state");
        let mut data = Vec::with_capacity(rows.len() * columns.len());
        for row in rows {
            assert_eq!(row.len(), columns.len(), "every row has one value per column");
            data.extend_from_slice(row);
        }
        Trace { columns, data, source: None }
    }

    /// A trajectory from named columns and rows, refusing what [`Trace::from_csv`] refuses: no
    /// rows, a row of the wrong length, or a value that is not finite (named by step and column).
    pub fn from_rows(columns: Vec<String>, rows: &[Vec<f64>]) -> Result<Trace> {
        if rows.is_empty() {
            return Err(Error::new(ErrorKind::BadTrace, "a trajectory has at least one step"));
        }
        for (step, row) in rows.iter().enumerate() {
            if row.len() != columns.len() {
                return Err(Error::new(
                    ErrorKind::BadTrace,
                    format!("step {step} has {} values for {} columns", row.len(), columns.len()),
                ));
            }
            if let Some(i) = row.iter().position(|v| !v.is_finite()) {
                return Err(Error::new(
                    ErrorKind::BadTrace,
                    format!(
                        "`{}` is {} at step {step}: expected a finite number",
                        columns[i], row[i]
                    ),
                )
                .with_help(
                    "a value that is not finite has no robustness; end the trajectory before it",
                ));
            }
        }
        Ok(Trace::new(columns, rows))
    }

    /// Reads CSV: a header row of column names, then one row of numbers per step (at least one).
    /// Blank lines are skipped. Errors point at the offending field.
    pub fn from_csv(source: &Arc<Source>) -> Result<Trace> {
        let text = source.text();
        let mut lines = Vec::new();
        let mut offset = 0;
        for line in text.split('\n') {
            let content = line.strip_suffix('\r').unwrap_or(line);
            if !content.trim().is_empty() {
                lines.push((offset, content));
            }
            offset += line.len() + 1;
        }
        let err = |span: Span, message: String, label: &str| {
            Error::at(ErrorKind::BadTrace, message, source, span, label)
        };
        let Some(&(header_at, header)) = lines.first() else {
            return Err(Error::new(
                ErrorKind::BadTrace,
                format!("{}: the trajectory is empty", source.name()),
            )
            .with_help("write a header row of var names, then one row of numbers per step"));
        };
        let mut columns: Vec<String> = Vec::new();
        // a set beside the list: a header of 10^6 columns is checked in linear time
        let mut seen = std::collections::HashSet::new();
        for (at, field) in fields(header_at, header) {
            let name = field.trim();
            let span = Span::new(at, at + field.len());
            if name.is_empty() {
                return Err(err(span, "empty column name in the header".into(), "no name"));
            }
            if name.parse::<f64>().is_ok() {
                return Err(err(
                    span,
                    "the first row must name the columns".into(),
                    "a number, not a name",
                )
                .with_help("add a header row of var names, e.g. `x,y`"));
            }
            if !seen.insert(name) {
                return Err(err(
                    span,
                    format!("column `{name}` appears twice in the header"),
                    "again",
                ));
            }
            columns.push(name.to_string());
        }
        if lines.len() < 2 {
            return Err(err(
                Span::new(header_at, header_at + header.len()),
                "the trajectory has a header but no rows".into(),
                "header",
            )
            .with_help("a trajectory has at least one state: add a row of numbers"));
        }
        let mut data = Vec::with_capacity((lines.len() - 1) * columns.len());
        for &(line_at, line) in &lines[1..] {
            let row: Vec<(usize, &str)> = fields(line_at, line).collect();
            if row.len() != columns.len() {
                return Err(err(
                    Span::new(line_at, line_at + line.len()),
                    format!(
                        "this row has {} value{}, but the header names {} columns",
                        row.len(),
                        if row.len() == 1 { "" } else { "s" },
                        columns.len()
                    ),
                    "wrong number of values",
                ));
            }
            for (at, field) in row {
                let span = Span::new(at, at + field.len());
                match field.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => data.push(v),
                    _ => {
                        return Err(err(
                            span,
                            format!("expected a finite number, found `{}`", field.trim()),
                            "not a number",
                        ))
                    }
                }
            }
        }
        Ok(Trace { columns, data, source: Some(source.clone()) })
    }

    /// The number of states.
    pub fn len(&self) -> usize {
        self.data.len() / self.columns.len().max(1)
    }

    /// Whether there are no states (never true for a parsed trajectory).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The value of column `col` at step `t`.
    pub fn value(&self, t: usize, col: usize) -> f64 {
        self.data[t * self.columns.len() + col]
    }

    /// The source the trajectory was read from, if any.
    pub fn source(&self) -> Option<&Arc<Source>> {
        self.source.as_ref()
    }
}

/// The comma-separated fields of `line`, trimmed and with one pair of surrounding double
/// quotes removed (`"x"` is `x`, as spreadsheets write headers), each with the byte offset
/// where its text starts (`line_at` is the line's).
fn fields(line_at: usize, line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut at = line_at;
    line.split(',').map(move |f| {
        let mut start = at + (f.len() - f.trim_start().len());
        at += f.len() + 1;
        let mut field = f.trim();
        if let Some(inner) = field.strip_prefix('"').and_then(|g| g.strip_suffix('"')) {
            (field, start) = (inner.trim(), start + 1 + (inner.len() - inner.trim_start().len()));
        }
        (start, field)
    })
}
