//! tlc's errors as Python exceptions: `TlcError` (a `ValueError`) and its subclasses, one per
//! kind of error, carrying the rendered diagnostic and its location; and the helpers every
//! binding converts its results with.

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

use tlc::{ErrorKind, Result as TlcResult};

create_exception!(_tlc, TlcError, PyValueError, "Base class of tlc's errors (a ValueError).");
create_exception!(_tlc, SpecError, TlcError, "A spec or formula that does not parse or lower.");
create_exception!(_tlc, ArtifactError, TlcError, "A malformed or inconsistent artifact.");
create_exception!(_tlc, HoaError, TlcError, "Malformed HOA, or an automaton tlc cannot convert.");
create_exception!(_tlc, TraceError, TlcError, "A trajectory that the spec cannot read.");
create_exception!(_tlc, TooLargeError, TlcError, "A construction past its size bound.");
create_exception!(_tlc, UsageError, TlcError, "An argument that cannot be used.");

/// A tlc error as a Python exception: the message is the rendered diagnostic (as the command
/// line prints it); `line` and `column` (from 1, or None), `location`, `kind`, `summary` and
/// `help` are attributes.
pub(crate) fn py_err(e: tlc::Error) -> PyErr {
    let text = in_python_terms(e.render().trim_end());
    let err = match e.kind() {
        ErrorKind::UnexpectedToken
        | ErrorKind::Unclosed
        | ErrorKind::MalformedNumber
        | ErrorKind::ReservedName
        | ErrorKind::UnknownName
        | ErrorKind::DuplicateName
        | ErrorKind::WrongSort
        | ErrorKind::Cycle
        | ErrorKind::MixedTask
        | ErrorKind::NotCoSafe
        | ErrorKind::TooDeep
        | ErrorKind::NotFinite => SpecError::new_err(text),
        ErrorKind::BadArtifact => ArtifactError::new_err(text),
        ErrorKind::BadHoa => HoaError::new_err(text),
        ErrorKind::BadTrace => TraceError::new_err(text),
        ErrorKind::TooLarge => TooLargeError::new_err(text),
        ErrorKind::Usage => UsageError::new_err(text),
        ErrorKind::Io => return PyOSError::new_err(text),
        _ => TlcError::new_err(text),
    };
    let location = e.location();
    let (line, column) = match location.as_deref().map(|l| l.rsplitn(3, ':').collect::<Vec<_>>()) {
        Some(parts) if parts.len() == 3 => {
            (parts[1].parse::<usize>().ok(), parts[0].parse::<usize>().ok())
        }
        _ => (None, None),
    };
    Python::attach(|py| {
        let value = err.value(py);
        let _ = value.setattr("line", line);
        let _ = value.setattr("column", column);
        let _ = value.setattr("location", location);
        let _ = value.setattr("kind", format!("{:?}", e.kind()));
        let _ = value.setattr("summary", e.message());
        let _ = value.setattr("help", e.help().map(in_python_terms));
    });
    err
}

/// A message with the command line's options (`--max-states N`) spelled as this module's
/// keyword arguments (`max_states=N`).
fn in_python_terms(text: &str) -> String {
    const OPTIONS: [(&str, &str); 2] =
        [("--max-states N", "max_states=N"), ("--task NAME", "task=\"NAME\"")];
    OPTIONS.iter().fold(text.to_string(), |t, (cli, py)| t.replace(cli, py))
}

pub(crate) fn ok<T>(r: TlcResult<T>) -> PyResult<T> {
    r.map_err(py_err)
}

pub(crate) fn usage(message: impl Into<String>) -> PyErr {
    py_err(tlc::Error::new(ErrorKind::Usage, message.into()))
}
