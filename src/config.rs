//! Run configs in TOML, read with every error located in the file (SPEC 13): a parse error
//! where the parser stopped, a value out of range on the line that sets it.

use crate::error::{Error, ErrorKind, Result};

/// Reads a TOML config named `name` and checks it with `check`, every error located in the
/// file: a parse error where the parser stopped, and a value out of range (`check` says
/// `FIELD: why`, e.g. `q.learning_rate: must be in (0, 1]`) on the line that sets it.
pub fn read_config<T: serde::de::DeserializeOwned>(
    name: &str,
    text: &str,
    check: impl FnOnce(&T) -> Result<()>,
) -> Result<T> {
    read_located(name, text, check, |config| Ok(config))
}

/// Reads a TOML config as [`read_config`] does, but every field the file leaves out, in any
/// table, has its value in `defaults` (not in its type's `Default`): a world whose defaults
/// differ from another's (the grid's `[mdp]` and `[q]`) keeps them under a partial table.
pub fn read_config_over<T: serde::de::DeserializeOwned + serde::Serialize>(
    name: &str,
    text: &str,
    defaults: &T,
    check: impl FnOnce(&T) -> Result<()>,
) -> Result<T> {
    let internal = |what: &str, e: &dyn std::fmt::Display| {
        Error::new(ErrorKind::Internal, format!("{name}: {what}: {e}"))
    };
    // the file already deserialised once (errors located there); now over the defaults
    read_located(name, text, check, |_: T| {
        let mut merged = toml::Table::try_from(defaults).map_err(|e| internal("defaults", &e))?;
        let given: toml::Table = toml::from_str(text).map_err(|e| internal("reread", &e))?;
        overlay(&mut merged, given);
        merged.try_into().map_err(|e| internal("merge", &e))
    })
}

/// `given` written over `base`: tables merged key by key, any other value replaced.
fn overlay(base: &mut toml::Table, given: toml::Table) {
    for (key, value) in given {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(g)) => overlay(b, g),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// Deserialises `text`, then `finish`es and checks it, errors located in the file.
fn read_located<T: serde::de::DeserializeOwned>(
    name: &str,
    text: &str,
    check: impl FnOnce(&T) -> Result<()>,
    finish: impl FnOnce(T) -> Result<T>,
) -> Result<T> {
    let source = crate::span::Source::new(name, text);
    let config: T = toml::from_str(text).map_err(|e| {
        let mut message = e.message().trim_end().lines().collect::<Vec<_>>().join(": ");
        match e.span() {
            Some(s) => {
                if let Some(key) = toml_key_at(text, s.start) {
                    message = format!("{key}: {message}");
                }
                let span = crate::span::Span::new(s.start, s.end.max(s.start));
                Error::at(ErrorKind::Usage, message, &source, span, "here")
            }
            None => Error::new(ErrorKind::Usage, format!("{name}: {message}")),
        }
    })?;
    let config = finish(config)?;
    check(&config).map_err(|e| {
        if !e.labels().is_empty() {
            return e;
        }
        let field = e.message().split(": ").next().unwrap_or("");
        let located = match toml_value_span(text, field) {
            Some(span) => Error::at(e.kind(), e.message(), &source, span, "this value"),
            // a default value, or a rule between fields: name the file
            None => Error::new(e.kind(), format!("{name}: {}", e.message())),
        };
        match e.help() {
            Some(help) => located.with_help(help),
            None => located,
        }
    })?;
    Ok(config)
}

/// Where `path` (`table.key` or `key`) is given a value in a TOML text, if it is, as a plain
/// `key = value` under `[table]` or a dotted `table.key = value` before any table.
fn toml_value_span(text: &str, path: &str) -> Option<crate::span::Span> {
    if path.is_empty() || path.contains(char::is_whitespace) {
        return None;
    }
    let (want_table, key) = path.rsplit_once('.').unwrap_or(("", path));
    let mut table = String::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let body = line.split('#').next().unwrap_or("").trim_end();
        let trimmed = body.trim_start();
        if let Some(rest) = trimmed.strip_prefix('[') {
            table = rest.trim_end_matches(']').trim().to_string();
            continue;
        }
        let Some((lhs, _)) = trimmed.split_once('=') else { continue };
        let lhs: String = lhs.chars().filter(|c| !c.is_whitespace()).collect();
        if (table == want_table && lhs == key) || (table.is_empty() && lhs == path) {
            let value_start = start + body.find('=')? + 1;
            let value = &text[value_start..start + body.len()];
            let lead = value.len() - value.trim_start().len();
            return Some(crate::span::Span::new(value_start + lead, start + body.len()));
        }
    }
    None
}

/// The `table.key` whose value starts at `offset` of a TOML text (after the `=` of its line).
fn toml_key_at(text: &str, offset: usize) -> Option<String> {
    let before = text.get(..offset)?;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let (lhs, _) = before[line_start..].split_once('=')?;
    let key = lhs.trim();
    if key.is_empty() || key.starts_with('[') {
        return None;
    }
    let table = before[..line_start]
        .lines()
        .rev()
        .find_map(|l| {
            l.trim_start().strip_prefix('[').map(|t| t.split(']').next().unwrap_or("").trim())
        })
        .unwrap_or("");
    Some(if table.is_empty() { key.to_string() } else { format!("{table}.{key}") })
}
