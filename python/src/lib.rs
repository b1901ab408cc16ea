//! `tlc._tlc`: the Rust half of the Python package `tlc` (PyO3). The Python half
//! (`python/tlc/`) adds the Gymnasium classes, named results and conversions; everything that
//! computes (compiling, checking, the automata, the rewards, the worlds) is here, through the
//! `tlc` library's public API.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use numpy::{PyUntypedArrayMethods, ToPyArray};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use rand::rngs::StdRng;
use rand::SeedableRng;

use tlc::artifact::{Artifact, Judgement};
use tlc::automaton::{shortest_difference, Alphabet};
use tlc::eval::{Settings as EvalSettings, Trace};
use tlc::logic::parse_override;
use tlc::runtime::env::Env;
use tlc::runtime::grid::Grid;
use tlc::runtime::mdp::{Mdp, Reward, Settings, Transition};
use tlc::runtime::observed::ObservedMdp;
use tlc::runtime::particle::Particle;
use tlc::runtime::train::grid_regions;
use tlc::span::Source;
use tlc::{ErrorKind, Result as TlcResult};

create_exception!(_tlc, TlcError, PyValueError, "Base class of tlc's errors (a ValueError).");
create_exception!(_tlc, SpecError, TlcError, "A spec or formula that does not parse or lower.");
create_exception!(_tlc, ArtifactError, TlcError, "A malformed or inconsistent artifact.");
create_exception!(_tlc, HoaError, TlcError, "Malformed HOA, or an automaton tlc cannot convert.");
create_exception!(_tlc, TraceError, TlcError, "A trajectory that the spec cannot read.");
create_exception!(_tlc, TooLargeError, TlcError, "A construction past its size bound.");
create_exception!(_tlc, UsageError, TlcError, "An argument that cannot be used.");

/// The paper's grid spec (`fixtures/specs/grid.tl`), the default of `tlc/Grid-v0`.
const GRID_SPEC: &str = include_str!("../../fixtures/specs/grid.tl");
/// The paper's particle spec (`fixtures/specs/particle.tl`), the default of `tlc/Particle-v0`.
const PARTICLE_SPEC: &str = include_str!("../../fixtures/specs/particle.tl");

/// A tlc error as a Python exception: the message is the rendered diagnostic (as the command
/// line prints it); `line` and `column` (from 1, or None), `location`, `kind`, `summary` and
/// `help` are attributes.
fn py_err(e: tlc::Error) -> PyErr {
    let text = e.render().trim_end().to_string();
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
        let _ = value.setattr("help", e.help());
    });
    err
}

fn ok<T>(r: TlcResult<T>) -> PyResult<T> {
    r.map_err(py_err)
}

fn usage(message: impl Into<String>) -> PyErr {
    py_err(tlc::Error::new(ErrorKind::Usage, message.into()))
}

/// A spec given as text or as a path: (source name, text). A `str` that names an existing file
/// and has no newline is a path, as is any `os.PathLike`.
fn spec_source(spec: &Bound<'_, PyAny>, name: Option<&str>) -> PyResult<Arc<Source>> {
    let path: Option<PathBuf> = if let Ok(text) = spec.extract::<String>() {
        let p = PathBuf::from(&text);
        if text.contains('\n') || text.is_empty() || !p.is_file() {
            return Ok(Source::new(name.unwrap_or("<spec>"), text));
        }
        Some(p)
    } else {
        Some(spec.extract::<PathBuf>()?)
    };
    let path = path.expect("set above");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| PyOSError::new_err(format!("cannot read `{}`: {e}", path.display())))?;
    Ok(Source::new(path.to_string_lossy(), text))
}

/// The `set=` overrides: a mapping of names to numbers (in its order), or `NAME=VALUE` strings.
fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, f64)>> {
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

fn bound(m: Option<usize>) -> usize {
    m.unwrap_or(tlc::automaton::DEFAULT_MAX_STATES)
}

/// A compiled spec (an FSA artifact, `grammar/artifact-v1.md`): vars, predicates and every
/// task's minimal DFA. Immutable; pickles as its JSON.
#[pyclass(module = "tlc._tlc", name = "Artifact", frozen)]
#[derive(Clone)]
struct PyArtifact {
    inner: Arc<Artifact>,
}

impl PyArtifact {
    fn new(a: Artifact) -> PyArtifact {
        PyArtifact { inner: Arc::new(a) }
    }

    fn task_index(&self, task: Option<&str>) -> PyResult<usize> {
        Ok(ok(self.inner.select_task(task))?.index())
    }

    /// `root` and every task beneath it, children first (as `tlc dot` and `tlc hoa` list them).
    fn below(&self, task: Option<&str>) -> PyResult<Vec<usize>> {
        Ok(match task {
            Some(_) => vec![self.task_index(task)?],
            None => self.inner.below(self.inner.root.index()),
        })
    }
}

#[pymethods]
impl PyArtifact {
    /// Reads and validates an artifact file (errors name the JSON path: `ArtifactError`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<PyArtifact> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| PyOSError::new_err(format!("cannot read `{}`: {e}", path.display())))?;
        let source = Source::new(path.to_string_lossy(), text);
        Ok(PyArtifact::new(ok(Artifact::from_json(&source))?))
    }

    /// Reads and validates an artifact from its JSON text; `name` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, name="<artifact>"))]
    fn from_json(text: String, name: &str) -> PyResult<PyArtifact> {
        Ok(PyArtifact::new(ok(Artifact::from_json(&Source::new(name, text)))?))
    }

    /// Writes the artifact's JSON to `path` atomically (a temporary file beside it, renamed).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let io = |e: std::io::Error| {
            PyOSError::new_err(format!("cannot write `{}`: {e}", path.display()))
        };
        let name = path.file_name().ok_or_else(|| usage("save: the path names no file"))?;
        let tmp =
            path.with_file_name(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
        std::fs::write(&tmp, self.inner.to_json()).map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })
    }

    /// The artifact as JSON: the bytes `tlc compile` writes.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// HOA v1 (`tlc hoa`): the task, or the root and every task beneath it.
    #[pyo3(signature = (task=None))]
    fn to_hoa(&self, task: Option<&str>) -> PyResult<String> {
        let mut text = String::new();
        for t in self.below(task)? {
            let c = &self.inner.tasks[t];
            text.push_str(&tlc::hoa::to_hoa(&c.title(), &c.automaton.automaton, &c.atom_names));
        }
        Ok(text)
    }

    /// Graphviz DOT (`tlc dot`): one cluster per task, accepting states doubled, the trap grey.
    #[pyo3(signature = (task=None))]
    fn to_dot(&self, task: Option<&str>) -> PyResult<String> {
        Ok(tlc::dot::to_dot(&self.inner, &self.below(task)?))
    }

    /// Lomap's FSA (`tlc lomap`), for the task or the root: the YAML document Lomap's
    /// `Fsa.load_yaml` reads, or (`format="json"`) the same structure as JSON.
    #[pyo3(signature = (task=None, format="yaml"))]
    fn to_lomap(&self, task: Option<&str>, format: &str) -> PyResult<String> {
        let t = &self.inner.tasks[self.task_index(task)?];
        let format = match format {
            "yaml" => tlc::lomap::LomapFormat::Yaml,
            "json" => tlc::lomap::LomapFormat::Json,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "format must be \"yaml\" or \"json\", not {other:?}"
                )))
            }
        };
        let value = ok(tlc::lomap::to_lomap(&t.name, &t.automaton.automaton, &t.atom_names))?;
        Ok(tlc::lomap::write(&value, format))
    }

    /// The reward_machines text format (`tlc rm`), for the task or the root.
    #[pyo3(signature = (task=None))]
    fn to_reward_machine(&self, task: Option<&str>) -> PyResult<String> {
        let t = &self.inner.tasks[self.task_index(task)?];
        ok(tlc::reward_machine::to_reward_machine(&t.automaton.automaton, &t.atom_names))
    }

    /// Per task, as `tlc stats --json`: name, states, edges, states_total, edges_total.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let rows = PyList::empty(py);
        for t in &self.inner.tasks {
            let s = t.automaton.automaton.stats();
            let d = PyDict::new(py);
            d.set_item("name", &t.name)?;
            d.set_item("states", s.states)?;
            d.set_item("edges", s.edges)?;
            d.set_item("states_total", s.states_total)?;
            d.set_item("edges_total", s.edges_total)?;
            rows.append(d)?;
        }
        Ok(rows)
    }

    /// The tasks' names, by task id.
    #[getter]
    fn tasks(&self) -> Vec<String> {
        self.inner.tasks.iter().map(|t| t.name.clone()).collect()
    }

    /// The root task's name (the task trained or checked by default).
    #[getter]
    fn root(&self) -> String {
        self.inner.tasks[self.inner.root.index()].name.clone()
    }

    /// The spec's vars, in order (the columns of a trace given as an array).
    #[getter]
    fn vars(&self) -> Vec<String> {
        self.inner.vars.clone()
    }

    /// The predicates: (name, text) pairs; the name is the text for an unnamed predicate.
    #[getter]
    fn predicates(&self) -> Vec<(String, String)> {
        self.inner.pred_names().into_iter().zip(self.inner.pred_texts.iter().cloned()).collect()
    }

    /// The constants after overrides.
    #[getter]
    fn consts(&self) -> Vec<(String, f64)> {
        self.inner.consts.clone()
    }

    /// The name of the spec it was compiled from.
    #[getter]
    fn source_name(&self) -> String {
        self.inner.source_name.clone()
    }

    /// Whether the task (default: the root) reads other tasks.
    #[pyo3(signature = (task=None))]
    fn is_hierarchical(&self, task: Option<&str>) -> PyResult<bool> {
        let t = &self.inner.tasks[self.task_index(task)?];
        Ok(t.automaton.atoms.iter().any(|a| matches!(a, tlc::logic::Atom::Task(_))))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<PyRef<PyArtifact>>().is_ok_and(|o| *o.inner == *self.inner)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.inner.to_json().hash(&mut h);
        h.finish()
    }

    fn __repr__(&self) -> String {
        format!(
            "<tlc.Artifact {}: tasks {:?}, root {}>",
            self.inner.source_name,
            self.tasks(),
            self.root()
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let from_json = py.get_type::<PyArtifact>().getattr("from_json")?;
        PyTuple::new(
            py,
            [from_json.into_any(), PyTuple::new(py, [self.inner.to_json()])?.into_any()],
        )
    }
}

/// Compiles a spec (text, or a path) to an artifact, as `tlc compile`; `name` names spec
/// text in diagnostics and in the artifact (a path names itself).
#[pyfunction]
#[pyo3(signature = (spec, *, flat=false, task=None, set=None, max_states=None, name=None))]
fn compile(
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
fn compile_formula(formula: &str, max_states: Option<usize>, name: &str) -> PyResult<PyArtifact> {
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
fn import_hoa(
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
fn import_lomap(text: &str, max_states: Option<usize>, name: &str) -> PyResult<PyArtifact> {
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
fn equiv(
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
fn check(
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
    if shape[0] == 0 {
        return Err(py_err(tlc::Error::new(
            ErrorKind::BadTrace,
            "a trajectory has at least one step",
        )));
    }
    let array = data.as_array();
    let rows: Vec<Vec<f64>> = array.rows().into_iter().map(|r| r.to_vec()).collect();
    let trace = Trace::new(columns, &rows);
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

/// The settings of an augmented MDP from the keyword arguments every runtime class takes.
fn settings(
    reward: &str,
    gamma: f64,
    w: f64,
    rho_max: f64,
    end_on_trap: bool,
    horizon: usize,
) -> PyResult<Settings> {
    let reward = match reward {
        "paper" => Reward::Paper,
        "potential" => Reward::Potential { gamma },
        "acceptance" => Reward::Acceptance { gamma },
        "progress" => Reward::Progress { gamma },
        _ => {
            return Err(usage(format!(
                "reward `{reward}`: use \"paper\", \"potential\", \"acceptance\" or \"progress\""
            )))
        }
    };
    if !(w >= 0.0 && w.is_finite()) {
        return Err(usage("w must be a non-negative number"));
    }
    if !(rho_max > 0.0 && rho_max.is_finite()) {
        return Err(usage("rho_max must be positive"));
    }
    if !(0.0..=1.0).contains(&gamma) {
        return Err(usage("gamma must be in [0, 1]"));
    }
    if horizon == 0 {
        return Err(usage("horizon must be positive"));
    }
    Ok(Settings { w, rho_max, end_on_trap, horizon, reward })
}

/// What every augmented MDP reports beside the observation.
struct Report {
    pred_names: Vec<String>,
    task_names: Vec<String>,
}

impl Report {
    fn new(artifact: &Artifact, order: &[usize]) -> Report {
        Report {
            pred_names: artifact.pred_names(),
            task_names: order.iter().map(|&t| artifact.tasks[t].name.clone()).collect(),
        }
    }

    fn literal(&self, t: &Transition) -> Option<String> {
        t.witness.map(|(p, positive)| {
            format!("{}{}", if positive { "" } else { "!" }, self.pred_names[p.index()])
        })
    }

    /// The `info` of a step: the automaton states before and after (children first, the root
    /// last), the root's edge, the sparse and dense terms, the dense literal, success.
    fn info<'py>(
        &self,
        py: Python<'py>,
        t: &Transition,
        before: &[u32],
        after: &[u32],
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("states_before", before.to_vec())?;
        d.set_item("states", after.to_vec())?;
        d.set_item("root_edge", t.root_edge)?;
        d.set_item("sparse", t.sparse)?;
        d.set_item("dense", t.dense)?;
        d.set_item("literal", self.literal(t))?;
        d.set_item("success", t.success)?;
        Ok(d)
    }
}

/// An observation from Python as f64 values: a float64 or float32 numpy array read in place,
/// or any sequence of numbers.
fn read_values(obs: &Bound<'_, PyAny>, out: &mut Vec<f64>) -> PyResult<()> {
    out.clear();
    if let Ok(a) = obs.cast::<PyArray1<f64>>() {
        // SAFETY: the array is only read, while the GIL is held, and not kept.
        if let Ok(s) = unsafe { a.as_slice() } {
            out.extend_from_slice(s);
            return Ok(());
        }
    }
    if let Ok(a) = obs.cast::<PyArray1<f32>>() {
        // SAFETY: as above.
        if let Ok(s) = unsafe { a.as_slice() } {
            out.extend(s.iter().map(|&x| f64::from(x)));
            return Ok(());
        }
    }
    let np = obs.py().import("numpy")?;
    let a = np.call_method1("ascontiguousarray", (obs, "float64"))?;
    let a = a.call_method0("ravel")?;
    let a = a.cast::<PyArray1<f64>>()?;
    out.extend_from_slice(a.readonly().as_slice()?);
    Ok(())
}

/// The augmented MDP of a wrapper: observations come from Python (`TemporalLogicWrapper`).
#[pyclass(module = "tlc._tlc")]
struct Monitor {
    inner: ObservedMdp,
    report: Report,
    one_hot: bool,
    guidance: bool,
    f32: bool,
    values: Vec<f64>,
    joined: Vec<f64>,
    /// The dense literals as Python strings, by predicate: (positive, negative).
    literals: Vec<(Py<PyString>, Py<PyString>)>,
}

impl Monitor {
    /// The observation handed on: `join` (the environment's, when the vars are computed from
    /// it) or the supplied values, then the automaton states [and the guidance].
    fn output<'py>(
        &mut self,
        py: Python<'py>,
        join: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut buf = std::mem::take(&mut self.joined);
        self.inner.mdp().observe(&mut buf, self.one_hot);
        if self.guidance {
            self.inner.mdp_mut().guidance(&mut buf);
        }
        let out = match join {
            None => self.array(py, &buf),
            Some(obs) => {
                let n = self.inner.mdp().env().observation().len();
                let mut whole = Vec::new();
                read_values(obs, &mut whole)?;
                whole.extend_from_slice(&buf[n..]);
                self.array(py, &whole)
            }
        };
        self.joined = buf;
        Ok(out)
    }

    fn array<'py>(&self, py: Python<'py>, v: &[f64]) -> Bound<'py, PyAny> {
        if self.f32 {
            let v: Vec<f32> = v.iter().map(|&x| x as f32).collect();
            PyArray1::from_vec(py, v).into_any()
        } else {
            v.to_pyarray(py).into_any()
        }
    }
}

#[pymethods]
impl Monitor {
    /// The augmented MDP of `artifact`'s task (default: the root) over observations whose
    /// components are named `names`; observations are handed on as float32 with `float32`.
    #[new]
    #[pyo3(signature = (artifact, names, *, task=None, reward="paper", gamma=0.99, w=0.2,
        rho_max=100.0, end_on_trap=true, horizon=usize::MAX, one_hot=true, guidance=false,
        float32=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        artifact: PyRef<PyArtifact>,
        names: Vec<String>,
        task: Option<&str>,
        reward: &str,
        gamma: f64,
        w: f64,
        rho_max: f64,
        end_on_trap: bool,
        horizon: usize,
        one_hot: bool,
        guidance: bool,
        float32: bool,
    ) -> PyResult<Monitor> {
        let root = artifact.task_index(task)?;
        let s = settings(reward, gamma, w, rho_max, end_on_trap, horizon)?;
        let inner = ok(ObservedMdp::new(&artifact.inner, root, names, s))?;
        let report = Report::new(&artifact.inner, inner.mdp().task_ids());
        let literals = report
            .pred_names
            .iter()
            .map(|n| (PyString::new(py, n).unbind(), PyString::new(py, &format!("!{n}")).unbind()))
            .collect();
        Ok(Monitor {
            inner,
            report,
            one_hot,
            guidance,
            f32: float32,
            values: Vec::new(),
            joined: Vec::new(),
            literals,
        })
    }

    /// Starts an episode at `obs` (the vars' values, by the names given): sets `info["states"]`
    /// and returns (the observation handed on, whether the root accepts already). With `join`,
    /// the observation handed on starts with `join` instead of `obs`.
    #[pyo3(signature = (obs, info, join=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        info: &Bound<'py, PyDict>,
        join: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, bool)> {
        read_values(obs, &mut self.values)?;
        let end = ok(self.inner.reset(&self.values))?;
        info.set_item(intern!(py, "states"), self.inner.mdp().automaton_states())?;
        Ok((self.output(py, join)?, end.terminated))
    }

    /// The environment moved to `obs`: the automata move, `info` gets `states_before`,
    /// `states`, `root_edge`, `sparse`, `dense`, `literal` and `success`; returns (the
    /// observation handed on, reward, terminated, truncated).
    #[pyo3(signature = (obs, info, join=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        info: &Bound<'py, PyDict>,
        join: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, f64, bool, bool)> {
        read_values(obs, &mut self.values)?;
        let t = ok(self.inner.step(&self.values))?;
        let mdp = self.inner.mdp();
        info.set_item(intern!(py, "states_before"), mdp.previous_automaton_states())?;
        info.set_item(intern!(py, "states"), mdp.automaton_states())?;
        info.set_item(intern!(py, "root_edge"), t.root_edge)?;
        info.set_item(intern!(py, "sparse"), t.sparse)?;
        info.set_item(intern!(py, "dense"), t.dense)?;
        match t.witness {
            Some((p, positive)) => {
                let (yes, no) = &self.literals[p.index()];
                info.set_item(intern!(py, "literal"), if positive { yes } else { no })?
            }
            None => info.set_item(intern!(py, "literal"), py.None())?,
        }
        info.set_item(intern!(py, "success"), t.success)?;
        Ok((self.output(py, join)?, t.reward, t.end.terminated, t.end.truncated))
    }

    /// The number of states of each automaton (children first, the root last).
    #[getter]
    fn automaton_sizes(&self) -> Vec<usize> {
        self.inner.mdp().automaton_sizes()
    }

    /// The tasks of the automata, in the same order.
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.report.task_names.clone()
    }

    /// Whether the task reads other tasks.
    #[getter]
    fn hierarchical(&self) -> bool {
        self.inner.mdp().is_hierarchical()
    }

    /// The current automaton states.
    #[getter]
    fn states(&self) -> Vec<u32> {
        self.inner.mdp().automaton_states().to_vec()
    }
}

/// An augmented MDP over one of tlc's worlds, with its generator and observation settings.
struct Core<E: Env> {
    mdp: Mdp<E>,
    rng: StdRng,
    report: Report,
    one_hot: bool,
    guidance: bool,
    buf: Vec<f64>,
    /// The episode ended at the last step (the vector environment resets it at the next).
    done: bool,
}

impl<E: Env> Core<E> {
    fn new(mdp: Mdp<E>, artifact: &Artifact, one_hot: bool, guidance: bool) -> Core<E> {
        let report = Report::new(artifact, mdp.task_ids());
        let mut core = Core {
            mdp,
            rng: StdRng::seed_from_u64(rand::random()),
            report,
            one_hot,
            guidance,
            buf: Vec::new(),
            done: false,
        };
        core.observe();
        core
    }

    fn observe(&mut self) -> &[f64] {
        self.mdp.observe(&mut self.buf, self.one_hot);
        if self.guidance {
            self.mdp.guidance(&mut self.buf);
        }
        &self.buf
    }

    fn seed(&mut self, seed: Option<u64>) {
        if let Some(s) = seed {
            self.rng = StdRng::seed_from_u64(s);
        }
    }

    fn obs_array<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let v: Vec<f32> = self.observe().iter().map(|&x| x as f32).collect();
        PyArray1::from_vec(py, v)
    }

    fn reset_info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("states", self.mdp.automaton_states().to_vec())?;
        Ok(d)
    }

    fn step_out<'py>(&mut self, py: Python<'py>, t: &Transition) -> PyResult<StepOut<'py>> {
        let info = self.report.info(
            py,
            t,
            self.mdp.previous_automaton_states(),
            self.mdp.automaton_states(),
        )?;
        Ok((self.obs_array(py), t.reward, t.end.terminated, t.end.truncated, info))
    }
}

type StepOut<'py> = (Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

/// The grid world of the paper (SPEC 8.1) as an augmented MDP: the Rust half of `tlc/Grid-v0`.
#[pyclass(module = "tlc._tlc")]
struct GridMdp {
    core: Core<Grid>,
}

#[pymethods]
impl GridMdp {
    #[new]
    #[pyo3(signature = (artifact, *, task=None, size=9, reward="paper", gamma=0.99, w=0.2,
        rho_max=100.0, end_on_trap=true, horizon=100, one_hot=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        artifact: PyRef<PyArtifact>,
        task: Option<&str>,
        size: i64,
        reward: &str,
        gamma: f64,
        w: f64,
        rho_max: f64,
        end_on_trap: bool,
        horizon: usize,
        one_hot: bool,
    ) -> PyResult<GridMdp> {
        if !(2..=64).contains(&size) {
            return Err(usage("size must be in 2..=64"));
        }
        let root = artifact.task_index(task)?;
        let s = settings(reward, gamma, w, rho_max, end_on_trap, horizon)?;
        let regions = grid_regions(&artifact.inner, size);
        if !(0..(size * size) as usize).any(|c| regions.iter().all(|r| !r.cells[c])) {
            return Err(usage("every cell satisfies some predicate: no cell can be a start"));
        }
        let grid = Grid::new(size, |x, y| {
            let c = (y as i64 * size + x as i64) as usize;
            regions.iter().all(|r| !r.cells[c])
        });
        let mdp = ok(Mdp::new(grid, &artifact.inner, root, s))?;
        Ok(GridMdp { core: Core::new(mdp, &artifact.inner, one_hot, false) })
    }

    /// Starts an episode (from `cell` when given, else a random start cell): (obs, info).
    #[pyo3(signature = (seed=None, cell=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        cell: Option<(i64, i64)>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        self.core.seed(seed);
        match cell {
            Some((x, y)) => {
                let n = self.core.mdp.env().size();
                if !(0..n).contains(&x) || !(0..n).contains(&y) {
                    return Err(usage(format!("cell ({x}, {y}) is off the {n}×{n} grid")));
                }
                self.core.mdp.reset_with(|g| g.set_cell(x, y));
            }
            None => {
                self.core.mdp.reset(&mut self.core.rng);
            }
        }
        let info = self.core.reset_info(py)?;
        Ok((self.core.obs_array(py), info))
    }

    /// Applies an action (0 stay, 1 left, 2 right, 3 up, 4 down): (obs, reward, terminated,
    /// truncated, info).
    fn step<'py>(&mut self, py: Python<'py>, action: usize) -> PyResult<StepOut<'py>> {
        if action >= tlc::runtime::grid::ACTIONS {
            return Err(usage(format!("action {action}: the grid's actions are 0..=4")));
        }
        let t = self.core.mdp.step(&action, &mut self.core.rng);
        self.core.step_out(py, &t)
    }

    /// The number of states of each automaton (children first, the root last).
    #[getter]
    fn automaton_sizes(&self) -> Vec<usize> {
        self.core.mdp.automaton_sizes()
    }

    /// The tasks of the automata, in the same order.
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.core.report.task_names.clone()
    }

    /// The grid's side.
    #[getter]
    fn size(&self) -> i64 {
        self.core.mdp.env().size()
    }

    /// The current cell.
    #[getter]
    fn cell(&self) -> (i64, i64) {
        self.core.mdp.env().cell()
    }
}

/// The particle world's threshold: the spec's constant `th` (0.1 without one).
fn threshold(artifact: &Artifact) -> f64 {
    artifact.consts.iter().find(|(n, _)| n == "th").map_or(0.1, |&(_, v)| v)
}

#[allow(clippy::too_many_arguments)]
fn particle_core(
    artifact: &Artifact,
    task: Option<&str>,
    reward: &str,
    gamma: f64,
    w: f64,
    rho_max: f64,
    end_on_trap: bool,
    horizon: usize,
    one_hot: bool,
    guidance: bool,
) -> PyResult<Core<Particle>> {
    let root = ok(artifact.select_task(task))?.index();
    let s = settings(reward, gamma, w, rho_max, end_on_trap, horizon)?;
    let mdp = ok(Mdp::new(ok(Particle::new(threshold(artifact)))?, artifact, root, s))?;
    Ok(Core::new(mdp, artifact, one_hot, guidance))
}

fn action2(a: &[f64]) -> PyResult<[f64; 2]> {
    match a {
        [x, y] => Ok([*x, *y]),
        _ => Err(usage(format!("an action of {} values; the particle's has 2", a.len()))),
    }
}

/// The particle world of the paper (SPEC 8.2) as an augmented MDP: the Rust half of
/// `tlc/Particle-v0`.
#[pyclass(module = "tlc._tlc")]
struct ParticleMdp {
    core: Core<Particle>,
}

#[pymethods]
impl ParticleMdp {
    #[new]
    #[pyo3(signature = (artifact, *, task=None, reward="paper", gamma=0.99, w=0.2,
        rho_max=100.0, end_on_trap=true, horizon=150, one_hot=true, guidance=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        artifact: PyRef<PyArtifact>,
        task: Option<&str>,
        reward: &str,
        gamma: f64,
        w: f64,
        rho_max: f64,
        end_on_trap: bool,
        horizon: usize,
        one_hot: bool,
        guidance: bool,
    ) -> PyResult<ParticleMdp> {
        let core = particle_core(
            &artifact.inner,
            task,
            reward,
            gamma,
            w,
            rho_max,
            end_on_trap,
            horizon,
            one_hot,
            guidance,
        )?;
        Ok(ParticleMdp { core })
    }

    /// Starts an episode (a new layout and start): (obs, info).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        self.core.seed(seed);
        self.core.mdp.reset(&mut self.core.rng);
        let info = self.core.reset_info(py)?;
        Ok((self.core.obs_array(py), info))
    }

    /// Applies a force (ax, ay), each clipped to [−1, 1]: (obs, reward, terminated, truncated,
    /// info).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<StepOut<'py>> {
        let a = action2(action.as_slice()?)?;
        let t = self.core.mdp.step(&a, &mut self.core.rng);
        self.core.step_out(py, &t)
    }

    /// The observation's length.
    #[getter]
    fn observation_size(&mut self) -> usize {
        self.core.observe().len()
    }

    /// The number of states of each automaton (children first, the root last).
    #[getter]
    fn automaton_sizes(&self) -> Vec<usize> {
        self.core.mdp.automaton_sizes()
    }

    /// The tasks of the automata, in the same order.
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.core.report.task_names.clone()
    }

    /// The region centres R1, R2, R3 and the sub-region centres (r11 … r32).
    fn layout(&self) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let env = self.core.mdp.env();
        (env.regions().to_vec(), env.sub_regions().to_vec())
    }
}

/// `num_envs` particle MDPs stepped together in Rust, with the GIL released, and Gymnasium
/// 1.x's next-step autoreset: the step after an episode ends resets that sub-environment and
/// returns its first observation, reward 0, not terminated, not truncated.
#[pyclass(module = "tlc._tlc")]
struct ParticleVec {
    envs: Vec<Core<Particle>>,
    obs_size: usize,
    /// The last step's actions (num_envs × 2), as f64.
    actions: Vec<f64>,
}

/// An error unless `shape` is (n, 2).
fn check_actions(shape: &[usize], n: usize) -> PyResult<()> {
    if shape != [n, 2] {
        return Err(usage(format!("actions of shape {shape:?}; the vector env needs ({n}, 2)")));
    }
    Ok(())
}

#[pymethods]
impl ParticleVec {
    #[new]
    #[pyo3(signature = (artifact, num_envs, *, task=None, reward="paper", gamma=0.99, w=0.2,
        rho_max=100.0, end_on_trap=true, horizon=150, one_hot=true, guidance=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        artifact: PyRef<PyArtifact>,
        num_envs: usize,
        task: Option<&str>,
        reward: &str,
        gamma: f64,
        w: f64,
        rho_max: f64,
        end_on_trap: bool,
        horizon: usize,
        one_hot: bool,
        guidance: bool,
    ) -> PyResult<ParticleVec> {
        if num_envs == 0 {
            return Err(usage("num_envs must be positive"));
        }
        let first = particle_core(
            &artifact.inner,
            task,
            reward,
            gamma,
            w,
            rho_max,
            end_on_trap,
            horizon,
            one_hot,
            guidance,
        )?;
        // clones of one MDP share its dense guards: each is computed once for all the envs
        let mut envs = Vec::with_capacity(num_envs);
        for _ in 1..num_envs {
            envs.push(Core::new(first.mdp.clone(), &artifact.inner, one_hot, guidance));
        }
        envs.push(first);
        let obs_size = envs[0].buf.len();
        Ok(ParticleVec { envs, obs_size, actions: Vec::with_capacity(2 * num_envs) })
    }

    /// Resets every sub-environment, sub-environment i with seed `seeds[i]` (None: its
    /// generator goes on): observations (num_envs × obs).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        if seeds.len() != self.envs.len() {
            return Err(usage(format!("{} seeds for {} envs", seeds.len(), self.envs.len())));
        }
        let (envs, size) = (&mut self.envs, self.obs_size);
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(envs.len() * size);
            for (e, s) in envs.iter_mut().zip(seeds) {
                e.seed(s);
                e.mdp.reset(&mut e.rng);
                e.done = false;
                out.extend(e.observe().iter().map(|&x| x as f32));
            }
            out
        });
        PyArray1::from_vec(py, out).reshape([self.envs.len(), size])
    }

    /// Steps every sub-environment on its row of `actions` (num_envs × 2, float32 or float64):
    /// (observations, rewards, terminated, truncated, success).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.envs.len();
        // read once, under the GIL, into a buffer kept between steps
        self.actions.clear();
        if let Ok(a) = actions.cast::<PyArray2<f32>>() {
            check_actions(a.shape(), n)?;
            let a = a.readonly();
            // as_slice is memory order, which is row order only for a C-contiguous array
            match a.as_slice() {
                Ok(s) if a.is_c_contiguous() => {
                    self.actions.extend(s.iter().map(|&x| f64::from(x)))
                }
                _ => self.actions.extend(a.as_array().iter().map(|&x| f64::from(x))),
            }
        } else if let Ok(a) = actions.cast::<PyArray2<f64>>() {
            check_actions(a.shape(), n)?;
            let a = a.readonly();
            match a.as_slice() {
                Ok(s) if a.is_c_contiguous() => self.actions.extend_from_slice(s),
                _ => self.actions.extend(a.as_array().iter().copied()),
            }
        } else {
            return Err(usage("actions must be a float32 or float64 array of shape (num_envs, 2)"));
        }
        let size = self.obs_size;
        // The results are written in place into new arrays that nothing else sees yet.
        let obs = PyArray2::<f32>::zeros(py, [n, size], false);
        let rew = PyArray1::<f64>::zeros(py, n, false);
        let (term, trunc, succ) = (
            PyArray1::<bool>::zeros(py, n, false),
            PyArray1::<bool>::zeros(py, n, false),
            PyArray1::<bool>::zeros(py, n, false),
        );
        // SAFETY: the arrays were just created, are contiguous and are not shared with Python
        // (nor with each other) until they are returned.
        let (o, r, te, tr, su) = unsafe {
            (
                obs.as_slice_mut()?,
                rew.as_slice_mut()?,
                term.as_slice_mut()?,
                trunc.as_slice_mut()?,
                succ.as_slice_mut()?,
            )
        };
        let (envs, a) = (&mut self.envs, &self.actions);
        py.detach(|| {
            for (i, (e, row)) in envs.iter_mut().zip(o.chunks_exact_mut(size)).enumerate() {
                if e.done {
                    e.mdp.reset(&mut e.rng);
                    e.done = false;
                } else {
                    let t = e.mdp.step(&[a[2 * i], a[2 * i + 1]], &mut e.rng);
                    r[i] = t.reward;
                    te[i] = t.end.terminated;
                    tr[i] = t.end.truncated;
                    su[i] = t.success;
                    e.done = t.end.terminated || t.end.truncated;
                }
                for (y, &x) in row.iter_mut().zip(e.observe()) {
                    *y = x as f32;
                }
            }
        });
        Ok((obs, rew, term, trunc, succ))
    }

    /// The number of sub-environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The length of one observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.obs_size
    }

    /// The number of states of each automaton (children first, the root last).
    #[getter]
    fn automaton_sizes(&self) -> Vec<usize> {
        self.envs[0].mdp.automaton_sizes()
    }
}

/// The Rust half of the `tlc` package.
#[pymodule]
fn _tlc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GRID_SPEC", GRID_SPEC)?;
    m.add("PARTICLE_SPEC", PARTICLE_SPEC)?;
    m.add("TlcError", py.get_type::<TlcError>())?;
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("ArtifactError", py.get_type::<ArtifactError>())?;
    m.add("HoaError", py.get_type::<HoaError>())?;
    m.add("TraceError", py.get_type::<TraceError>())?;
    m.add("TooLargeError", py.get_type::<TooLargeError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add_class::<PyArtifact>()?;
    m.add_class::<Monitor>()?;
    m.add_class::<GridMdp>()?;
    m.add_class::<ParticleMdp>()?;
    m.add_class::<ParticleVec>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(compile_formula, m)?)?;
    m.add_function(wrap_pyfunction!(import_hoa, m)?)?;
    m.add_function(wrap_pyfunction!(import_lomap, m)?)?;
    m.add_function(wrap_pyfunction!(equiv, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    Ok(())
}
