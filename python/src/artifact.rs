//! The `Artifact` class: a compiled spec (or imported automata), its exports (JSON, HOA, DOT,
//! Lomap, reward machines), its sizes and what it holds, and its pickling.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use tlc::artifact::Artifact;
use tlc::span::Source;

use crate::compiler::bound;
use crate::errors::{ok, usage};

/// A compiled spec (an FSA artifact, `grammar/artifact-v1.md`): vars, predicates and every
/// task's minimal DFA. Immutable; pickles as its JSON.
#[pyclass(module = "tlc._tlc", name = "Artifact", frozen)]
#[derive(Clone)]
pub(crate) struct PyArtifact {
    pub(crate) inner: Arc<Artifact>,
}

impl PyArtifact {
    pub(crate) fn new(a: Artifact) -> PyArtifact {
        PyArtifact { inner: Arc::new(a) }
    }

    pub(crate) fn task_index(&self, task: Option<&str>) -> PyResult<usize> {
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

    /// HOA v1 (`tlc hoa`): the task, or the root (a hierarchical root as its flat
    /// composition, with a comment that says so; a flat root with every task beneath it).
    #[pyo3(signature = (task=None, *, max_states=None))]
    fn to_hoa(&self, task: Option<&str>, max_states: Option<usize>) -> PyResult<String> {
        ok(tlc::export::hoa(&self.inner, task, bound(max_states)))
    }

    /// Graphviz DOT (`tlc dot`): one cluster per task, accepting states doubled, the trap grey.
    #[pyo3(signature = (task=None))]
    fn to_dot(&self, task: Option<&str>) -> PyResult<String> {
        Ok(tlc::dot::to_dot(&self.inner, &self.below(task)?))
    }

    /// Lomap's FSA (`tlc lomap`), for the task or the root (a hierarchy as its flat
    /// composition): the YAML document Lomap's `Fsa.load_yaml` reads, or (`format="json"`) the
    /// same structure as JSON.
    #[pyo3(signature = (task=None, format="yaml", *, max_states=None))]
    fn to_lomap(
        &self,
        task: Option<&str>,
        format: &str,
        max_states: Option<usize>,
    ) -> PyResult<String> {
        let format = match format {
            "yaml" => tlc::lomap::LomapFormat::Yaml,
            "json" => tlc::lomap::LomapFormat::Json,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "format must be \"yaml\" or \"json\", not {other:?}"
                )))
            }
        };
        ok(tlc::export::lomap(&self.inner, task, format, bound(max_states)))
    }

    /// The reward_machines text format (`tlc rm`), for the task or the root (a hierarchy as
    /// its flat composition).
    #[pyo3(signature = (task=None, *, max_states=None))]
    fn to_reward_machine(&self, task: Option<&str>, max_states: Option<usize>) -> PyResult<String> {
        ok(tlc::export::reward_machine(&self.inner, task, bound(max_states)))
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
