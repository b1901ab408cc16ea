//! Reading inputs (a path, or `-` for standard input) and writing outputs atomically.

use std::io::{Read, Write};
use std::sync::Arc;

use tlc::artifact::Artifact;
use tlc::logic::parse_override;
use tlc::span::Source;
use tlc::{Error, ErrorKind, Result};

use crate::args::SpecArgs;

/// Reads `path` (or standard input for `-`) into a source named after it.
pub fn read_source(path: &str) -> Result<Arc<Source>> {
    let (name, text) = if path == "-" {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| Error::new(ErrorKind::Io, format!("cannot read standard input: {e}")))?;
        ("<stdin>".to_string(), text)
    } else {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::new(ErrorKind::Io, format!("cannot read `{path}`: {e}")))?;
        (path.to_string(), text)
    };
    Ok(Source::new(name, text))
}

/// The `--set` overrides.
pub fn overrides(args: &SpecArgs) -> Result<Vec<(String, f64)>> {
    args.set.iter().map(|s| parse_override(s)).collect()
}

/// Whether a source holds an artifact rather than a spec: by the file's extension first
/// (`.json` an artifact, `.tl` a spec, whatever they hold, so an empty `fsa.json` is reported
/// as an empty artifact), else by its content (JSON starts with `{`).
pub fn is_artifact(source: &Source) -> bool {
    match std::path::Path::new(source.name()).extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => true,
        Some(e) if e.eq_ignore_ascii_case("tl") => false,
        _ => source.text().trim_start().starts_with('{'),
    }
}

/// An artifact read from `path`, or compiled from the spec there.
pub fn artifact(path: &str, set: &SpecArgs, max_states: usize) -> Result<Artifact> {
    let source = read_source(path)?;
    if is_artifact(&source) {
        if !set.set.is_empty() {
            return Err(Error::new(
                ErrorKind::Usage,
                "--set applies to specs; an artifact's constants are fixed",
            )
            .with_help("compile the spec again with --set"));
        }
        return Artifact::from_json(&source);
    }
    let overrides = overrides(set)?;
    let spec = tlc::load_spec(&source, &overrides)?;
    Artifact::compile(&spec, &overrides, spec.root()?, false, max_states)
}

/// Writes `text` to `path` (standard output for `-`): through a temporary file and a rename
/// for a regular file, so that a failed run never leaves a half-written file; through a link
/// to its target; directly into a device or FIFO ([`tlc::output`]).
pub fn write_output(path: &str, text: &str) -> Result<()> {
    let io = |e: std::io::Error| Error::new(ErrorKind::Io, format!("cannot write `{path}`: {e}"));
    if path == "-" {
        return match std::io::stdout().lock().write_all(text.as_bytes()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(io(e)),
            _ => Ok(()),
        };
    }
    tlc::output::write(std::path::Path::new(path), text.as_bytes()).map_err(io)
}
