//! The `Monitor` class: the augmented MDP of a wrapper (`TemporalLogicWrapper`), whose
//! observations come from Python, and how observations are read from Python.

use numpy::{PyArray1, PyArrayMethods, ToPyArray};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use tlc::runtime::env::Env;
use tlc::runtime::mdp::observed::ObservedMdp;

use crate::artifact::PyArtifact;
use crate::errors::{ok, usage};
use crate::mdp::{settings, Report};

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
pub(crate) struct Monitor {
    inner: ObservedMdp,
    report: Report,
    one_hot: bool,
    guidance: bool,
    f32: bool,
    /// A var that is not finite ends the episode as a failure instead of raising.
    fail_on_non_finite: bool,
    values: Vec<f64>,
    joined: Vec<f64>,
    /// The dense literals as Python strings, by predicate: (positive, negative).
    literals: Vec<(Py<PyString>, Py<PyString>)>,
    /// Whether an episode was started: before the first reset (a new or unpickled wrapper)
    /// the automata have read no s_0, and a step is refused.
    started: bool,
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
        float32=false, fail_on_non_finite=false))]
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
        fail_on_non_finite: bool,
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
            fail_on_non_finite,
            values: Vec::new(),
            joined: Vec::new(),
            literals,
            started: false,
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
        self.started = true;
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
        if !self.started {
            return Err(usage(
                "step() before reset(): the automata have read no first observation; call \
                 reset() first (an unpickled or copied wrapper must be reset too: its automata \
                 start again, while the environment inside goes on from where it was)",
            ));
        }
        read_values(obs, &mut self.values)?;
        let t = ok(self.inner.step(&self.values, self.fail_on_non_finite))?;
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
