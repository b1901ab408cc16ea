//! The compiler's functions: `compile` and `compile_formula` (`tlc compile`), `import_hoa` and
//! `import_lomap` (`tlc import`), `equiv` (`tlc equiv`) and `check` (`tlc check`), and how
//! their arguments are read (a spec as text or a path, `set=` overrides, size bounds).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use tlc::artifact::{Artifact, Judgement};
use tlc::automaton::{shortest_difference, Alphabet};
use tlc::eval::{Settings as EvalSettings, Trace};
use tlc::logic::parse_override;
use tlc::span::Source;
use tlc::ErrorKind;

use crate::artifact::PyArtifact;
use crate::errors::{ok, py_err, usage};

/// A spec given as text or as a path: (source name, text). A `str` that names an existing file
/// and has no newline is a path, as is any `os.PathLike`. Spec text has at least one `;`, so a
/// `str` of one line without one that does not name a file is a missing path (an `OSError`).
pub(crate) fn spec_source(spec: &Bound<'_, PyAny>, name: Option<&str>) -> PyResult<Arc<Source>> {
    let path: PathBuf = if let Ok(text) = spec.extract::<String>() {
        let p = PathBuf::from(&text);
        let one_line = !text.contains('\n') && !text.trim().is_empty();
        if one_line && !text.contains(';') && !p.is_file() {
            return Err(PyFileNotFoundError::new_err(format!(
                "no spec file `{text}` (from {}); spec text has at least one `;`",
                std::env::current_dir().map(|d| d.display().to_string()).unwrap_or_default()
            )));
        }
        if !one_line || !p.is_file() {
            return Ok(Source::new(name.unwrap_or("<spec>"), text));
        }
        p
    } else {
        spec.extract::<PathBuf>()?
    };
    let text = std::fs::read_to_string(&path)
        .map_err(|e| PyOSError::new_err(format!("cannot read `{}`: {e}", path.display())))?;
    Ok(Source::new(path.to_string_lossy(), text))
}

/// The `set=` overrides: a mapping of names to numbers (in its order), or `NAME=VALUE` strings.
pub(crate) fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, f64)>> {
    let Some(set) = set else { return Ok(Vec::new()) };
    if set.is_none() {
        return Ok(Vec::new());
    }
    if let Ok(d) = set.cast::<PyDict>() {
        return d.iter().map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<f64>()?))).collect();
    }
    let items: Vec<String> = set.extract()?;
    items.iter().map(|s| ok(parse_override(s))).collect()
}

pub(crate) fn bound(m: Option<usize>) -> usize {
    m.unwrap_or(tlc::automaton::DEFAULT_MAX_STATES)
}

/// Compiles a spec to an artifact (every task's minimal DFA), as `tlc compile`.
///
/// `spec` is spec text (it holds at least one `;`) or the path of a spec file (an
/// `os.PathLike`, or a one-line `str` that names an existing file).
///
/// - `flat`: also compile the root task's flat composition, one automaton over the
///   predicates whose states are those of the whole hierarchy, and make it the root (task
///   `NAME.flat`), as `tlc compile --flat`. Without it the root stays hierarchical: a task that
///   reads other tasks keeps one automaton per task.
/// - `task`: the name of the root task (the one trained or checked by default), as `--task`;
///   default `main` if the spec declares it, else the one task no other task reads.
/// - `set`: overrides of the spec's constants (`const`), as `--set`: a dict `{"th": 0.2}` or
///   a list of `"NAME=VALUE"` strings; a name that is not a const is a `UsageError`.
/// - `max_states`: the bound on any automaton's states during the construction (default
///   100000), as `--max-states`; beyond it a `TooLargeError`.
/// - `name`: the name of spec text in diagnostics and in the artifact's `source_name`
///   (default `<spec>`); a path names itself.
///
/// Errors: `SpecError` (the diagnostic, with `line` and `column`), `UsageError`,
/// `TooLargeError`, `FileNotFoundError` for a missing path.
#[pyfunction]
#[pyo3(signature = (spec, *, flat=false, task=None, set=None, max_states=None, name=None))]
pub(crate) fn compile(
    spec: &Bound<'_, PyAny>,
    flat: bool,
    task: Option<&str>,
    set: Option<&Bound<'_, PyAny>>,
    max_states: Option<usize>,
    name: Option<&str>,
) -> PyResult<PyArtifact> {
    let source = spec_source(spec, name)?;
    let overrides = overrides(set)?;
    let spec = ok(tlc::load_spec(&source, &overrides))?;
    let root = ok(spec.select_task(task))?;
    let max = bound(max_states);
    Ok(PyArtifact::new(ok(Artifact::compile(&spec, &overrides, root, flat, max))?))
}

/// Compiles a bare formula over free propositions (`tlc compile -e`): task `main`.
#[pyfunction]
#[pyo3(signature = (formula, *, max_states=None, name="<formula>"))]
pub(crate) fn compile_formula(
    formula: &str,
    max_states: Option<usize>,
    name: &str,
) -> PyResult<PyArtifact> {
    let spec = ok(tlc::load_formula(&Source::new(name, formula)))?;
    let root = ok(spec.root())?;
    Ok(PyArtifact::new(ok(Artifact::compile(&spec, &[], root, false, bound(max_states)))?))
}

fn reading(r: &str) -> PyResult<tlc::hoa::Reading> {
    Ok(match r {
        "auto" => tlc::hoa::Reading::Auto,
        "finite" => tlc::hoa::Reading::Finite,
        "buchi" => tlc::hoa::Reading::Buchi,
        _ => return Err(usage(format!("reading `{r}`: use \"auto\", \"finite\" or \"buchi\""))),
    })
}

/// HOA v1 text (one or more automata) to an artifact, as `tlc import`.
#[pyfunction]
#[pyo3(signature = (text, *, reading="auto", max_states=None, name="<hoa>"))]
pub(crate) fn import_hoa(
    text: &str,
    reading: &str,
    max_states: Option<usize>,
    name: &str,
) -> PyResult<PyArtifact> {
    let source = Source::new(name, text);
    let parsed = ok(tlc::hoa::parse_nonempty(&source))?;
    let r = self::reading(reading)?;
    let automata = ok(tlc::hoa::imported(&parsed, r, bound(max_states)))?;
    Ok(PyArtifact::new(Artifact::imported(name, text, automata)))
}

/// A Lomap-style FSA (JSON text) to an artifact, as `tlc import`.
#[pyfunction]
#[pyo3(signature = (text, *, max_states=None, name="<lomap>"))]
pub(crate) fn import_lomap(
    text: &str,
    max_states: Option<usize>,
    name: &str,
) -> PyResult<PyArtifact> {
    let source = Source::new(name, text);
    let automata = ok(tlc::lomap::imported(&source, bound(max_states)))?;
    Ok(PyArtifact::new(Artifact::imported(name, text, automata)))
}

/// One side of `equiv`: an artifact (its root), an (artifact, task) pair, or HOA text.
fn language(side: &Bound<'_, PyAny>) -> PyResult<(tlc::automaton::Dfa, Vec<String>, String)> {
    if let Ok(a) = side.extract::<PyRef<PyArtifact>>() {
        let t = &a.inner.tasks[a.inner.root.index()];
        return Ok((t.automaton.automaton.dfa().clone(), t.atom_names.clone(), t.name.clone()));
    }
    if let Ok((a, task)) = side.extract::<(PyRef<PyArtifact>, String)>() {
        let t = &a.inner.tasks[a.task_index(Some(&task))?];
        return Ok((t.automaton.automaton.dfa().clone(), t.atom_names.clone(), t.name.clone()));
    }
    if let Ok(text) = side.extract::<String>() {
        if tlc::hoa::is_hoa(&text) {
            let parsed = ok(tlc::hoa::parse_hoa(&Source::new("<hoa>", text)))?;
            let aut = parsed.first().ok_or_else(|| usage("the HOA text holds no automaton"))?;
            let dfa = ok(tlc::hoa::to_dfa(aut, tlc::hoa::Reading::Finite, bound(None)))?;
            return Ok((dfa, aut.aps.clone(), "<hoa>#0".into()));
        }
    }
    Err(usage("equiv compares artifacts, (artifact, task) pairs or HOA text"))
}

/// Language equivalence over finite words: (equivalent, counterexample, accepted_by). The
/// counterexample is a shortest distinguishing trajectory, one dict of atom → bool per step,
/// and `accepted_by` is "a" or "b", the side that accepts it.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn equiv(
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
) -> PyResult<(bool, Option<Vec<Vec<(String, bool)>>>, Option<String>)> {
    let (da, na, _) = language(a)?;
    let (db, nb, _) = language(b)?;
    let (names, word) = shortest_difference(&da, &na, &db, &nb);
    let Some(word) = word else { return Ok((true, None, None)) };
    let alphabet = Alphabet::new(&na, &nb);
    let a_accepts = da.is_accepting(da.run(word.iter().map(|&l| alphabet.restrict(0, l))));
    let steps = word
        .iter()
        .map(|&l| names.iter().enumerate().map(|(i, n)| (n.clone(), l >> i & 1 == 1)).collect())
        .collect();
    Ok((false, Some(steps), Some(if a_accepts { "a" } else { "b" }.into())))
}

/// The verdict of a trajectory, as `tlc check --json`: (task, satisfied, robustness, accepted,
/// accepted_at, steps). `target` is an artifact or a spec (text or path); `data` has one row
/// per step and one column per name of `columns`.
#[pyfunction]
#[pyo3(signature = (target, columns, data, *, task=None, set=None, rho_max=100.0, max_states=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn check(
    target: &Bound<'_, PyAny>,
    columns: Vec<String>,
    data: PyReadonlyArray2<'_, f64>,
    task: Option<&str>,
    set: Option<&Bound<'_, PyAny>>,
    rho_max: f64,
    max_states: Option<usize>,
) -> PyResult<(String, bool, Option<f64>, bool, Option<usize>, usize)> {
    let overrides = overrides(set)?;
    let (spec, artifact) = if let Ok(a) = target.extract::<PyRef<PyArtifact>>() {
        if !overrides.is_empty() {
            return Err(usage("set= applies to specs; an artifact's constants are fixed"));
        }
        (a.inner.spec(), (*a.inner).clone())
    } else {
        let source = spec_source(target, None)?;
        let spec = ok(tlc::load_spec(&source, &overrides))?;
        let root = ok(spec.root())?;
        let artifact = ok(Artifact::compile(&spec, &overrides, root, false, bound(max_states)))?;
        (Ok(spec), artifact)
    };
    let shape = data.shape();
    if shape[1] != columns.len() {
        return Err(usage(format!(
            "the trace has {} columns for {} names",
            shape[1],
            columns.len()
        )));
    }
    let rows: Vec<Vec<f64>> = data.as_array().rows().into_iter().map(|r| r.to_vec()).collect();
    let trace = ok(Trace::from_rows(columns, &rows))?;
    let t = ok(artifact.select_task(task))?;
    let compiled = &artifact.tasks[t.index()];
    let Judgement { satisfied, robustness, accepted, accepted_at } =
        ok(artifact.judge(spec, t, &trace, EvalSettings { rho_max }))?;
    if accepted != satisfied {
        return Err(py_err(tlc::Error::new(
            ErrorKind::Internal,
            format!(
                "task {}: the automaton and the evaluator disagree: a bug in tlc",
                compiled.name
            ),
        )));
    }
    Ok((compiled.name.clone(), satisfied, robustness, accepted, accepted_at, trace.len()))
}
