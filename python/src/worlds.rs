//! tlc's worlds as augmented MDPs stepped in Rust: `GridMdp` (the Rust half of `tlc/Grid-v0`),
//! `ParticleMdp` (of `tlc/Particle-v0`) and `ParticleVec` (many particle MDPs stepped together,
//! with the GIL released).

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::rngs::StdRng;
use rand::SeedableRng;

use tlc::artifact::Artifact;

use tlc::runtime::env::grid::{Grid, ACTIONS};
use tlc::runtime::env::particle::Particle;
use tlc::runtime::env::Env;
use tlc::runtime::mdp::{Mdp, Transition};
use tlc::runtime::run::grid::grid_world;
use tlc::runtime::run::ppo::particle_threshold;

use crate::artifact::PyArtifact;
use crate::errors::{ok, usage};
use crate::mdp::{settings, Report};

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
    /// Whether an episode was started: a step before the first reset (or after unpickling)
    /// would read automata that never read s_0.
    started: bool,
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
            started: false,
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

    /// The info of a reset, which starts an episode.
    fn reset_info<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.started = true;
        let d = PyDict::new(py);
        d.set_item("states", self.mdp.automaton_states().to_vec())?;
        Ok(d)
    }

    /// An error unless an episode was started.
    fn check_started(&self) -> PyResult<()> {
        if self.started {
            return Ok(());
        }
        Err(usage("step() before reset(): call reset() first (a copied or unpickled environment must be reset too)"))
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

/// A vector step: (observations, rewards, terminated, truncated, success).
type VecStep<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

/// The grid world of the paper (SPEC 8.1) as an augmented MDP: the Rust half of `tlc/Grid-v0`.
#[pyclass(module = "tlc._tlc")]
pub(crate) struct GridMdp {
    core: Core<Grid>,
    /// Each predicate's name and the cells where it holds (`cells[y * size + x]`).
    regions: Vec<(String, Vec<bool>)>,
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
        let (grid, regions) = ok(grid_world(&artifact.inner, size))?;
        let mdp = ok(Mdp::new(grid, &artifact.inner, root, s))?;
        let regions = regions.into_iter().map(|r| (r.name, r.cells)).collect();
        Ok(GridMdp { core: Core::new(mdp, &artifact.inner, one_hot, false), regions })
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
        if action >= ACTIONS {
            return Err(usage(format!("action {action}: the grid's actions are 0..=4")));
        }
        self.core.check_started()?;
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

    /// The current automaton states (children first, the root last).
    #[getter]
    fn automaton_states(&self) -> Vec<u32> {
        self.core.mdp.automaton_states().to_vec()
    }

    /// Each predicate's (name, cells), `cells[y * size + x]` whether it holds at (x, y),
    /// evaluated once when the MDP was built.
    fn regions(&self) -> Vec<(String, Vec<bool>)> {
        self.regions.clone()
    }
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
    let mdp = ok(Mdp::new(ok(Particle::new(particle_threshold(artifact)))?, artifact, root, s))?;
    Ok(Core::new(mdp, artifact, one_hot, guidance))
}

fn action2(a: &[f64]) -> PyResult<[f64; 2]> {
    match a {
        [x, y] if x.is_finite() && y.is_finite() => Ok([*x, *y]),
        [x, y] => Err(usage(format!("the action ({x}, {y}) is not finite"))),
        _ => Err(usage(format!("an action of {} values; the particle's has 2", a.len()))),
    }
}

/// The particle world of the paper (SPEC 8.2) as an augmented MDP: the Rust half of
/// `tlc/Particle-v0`.
#[pyclass(module = "tlc._tlc")]
pub(crate) struct ParticleMdp {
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
        self.core.check_started()?;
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

    /// The agent's position (px, py).
    #[getter]
    fn position(&self) -> (f64, f64) {
        let [x, y] = self.core.mdp.env().position();
        (x, y)
    }

    /// The sub-regions' radius (the spec's constant `th`, 0.1 without one).
    #[getter]
    fn th(&self) -> f64 {
        self.core.mdp.env().th()
    }

    /// The current automaton states (children first, the root last).
    #[getter]
    fn automaton_states(&self) -> Vec<u32> {
        self.core.mdp.automaton_states().to_vec()
    }
}

/// `num_envs` particle MDPs stepped together in Rust, with the GIL released, and Gymnasium
/// 1.x's next-step autoreset: the step after an episode ends resets that sub-environment and
/// returns its first observation, reward 0, not terminated, not truncated.
#[pyclass(module = "tlc._tlc")]
pub(crate) struct ParticleVec {
    envs: Vec<Core<Particle>>,
    obs_size: usize,
    /// The last step's actions (num_envs × 2), as f64.
    actions: Vec<f64>,
    /// With `record_infos(True)`, what each sub-environment did at the last step.
    last: Option<Vec<LastStep>>,
}

/// What a sub-environment did at a vector step, for its `info`: a step (its transition and
/// the automaton states before and after), a reset (the states it starts in), or both (an
/// episode that ended and was reset in the same step).
#[derive(Clone, Default)]
struct LastStep {
    step: Option<(Transition, Vec<u32>, Vec<u32>)>,
    reset: Option<Vec<u32>>,
}

impl LastStep {
    /// A reset into automaton states `states`.
    fn reset(states: &[u32]) -> LastStep {
        LastStep { step: None, reset: Some(states.to_vec()) }
    }
}

/// An error unless `shape` is (n, 2).
fn check_actions(shape: &[usize], n: usize) -> PyResult<()> {
    if shape != [n, 2] {
        return Err(usage(format!("actions of shape {shape:?}; the vector env needs ({n}, 2)")));
    }
    Ok(())
}

impl ParticleVec {
    /// Reads `actions` (num_envs × 2, float32 or float64) into the buffer, refusing a wrong
    /// shape, a value that is not finite, or a sub-environment never reset.
    fn read_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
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
        if let Some(i) = self.actions.iter().position(|x| !x.is_finite()) {
            return Err(usage(format!(
                "the action of sub-environment {} is not finite ({})",
                i / 2,
                self.actions[i]
            )));
        }
        if let Some(i) = self.envs.iter().position(|e| !e.started) {
            return Err(usage(format!(
                "step() before reset(): sub-environment {i} has no episode; call reset() first"
            )));
        }
        Ok(())
    }

    /// Steps every sub-environment on the buffered actions; with `last`, an episode that ends
    /// is reset at once and its last observation written to its row of `last`.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        mut last: Option<&mut [f32]>,
    ) -> PyResult<VecStep<'py>> {
        let n = self.envs.len();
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
        let (envs, a, mut record) = (&mut self.envs, &self.actions, self.last.as_mut());
        py.detach(|| {
            for (i, (e, row)) in envs.iter_mut().zip(o.chunks_exact_mut(size)).enumerate() {
                if e.done {
                    e.mdp.reset(&mut e.rng);
                    e.done = false;
                    e.started = true;
                    if let Some(rec) = record.as_deref_mut() {
                        rec[i] = LastStep::reset(e.mdp.automaton_states());
                    }
                } else {
                    let t = e.mdp.step(&[a[2 * i], a[2 * i + 1]], &mut e.rng);
                    if let Some(rec) = record.as_deref_mut() {
                        let (before, after) =
                            (e.mdp.previous_automaton_states(), e.mdp.automaton_states());
                        rec[i] = LastStep {
                            step: Some((t, before.to_vec(), after.to_vec())),
                            reset: None,
                        };
                    }
                    r[i] = t.reward;
                    te[i] = t.end.terminated;
                    tr[i] = t.end.truncated;
                    su[i] = t.success;
                    e.done = t.end.terminated || t.end.truncated;
                    if let (true, Some(last)) = (e.done, last.as_deref_mut()) {
                        let end = &mut last[i * size..(i + 1) * size];
                        for (y, &x) in end.iter_mut().zip(e.observe()) {
                            *y = x as f32;
                        }
                        e.mdp.reset(&mut e.rng);
                        e.done = false;
                        if let Some(rec) = record.as_deref_mut() {
                            rec[i].reset = Some(e.mdp.automaton_states().to_vec());
                        }
                    }
                }
                for (y, &x) in row.iter_mut().zip(e.observe()) {
                    *y = x as f32;
                }
            }
        });
        Ok((obs, rew, term, trunc, succ))
    }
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
        Ok(ParticleVec { envs, obs_size, actions: Vec::with_capacity(2 * num_envs), last: None })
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
        let (envs, size, mut record) = (&mut self.envs, self.obs_size, self.last.as_mut());
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(envs.len() * size);
            for (i, (e, s)) in envs.iter_mut().zip(seeds).enumerate() {
                e.seed(s);
                e.mdp.reset(&mut e.rng);
                e.done = false;
                e.started = true;
                if let Some(rec) = record.as_deref_mut() {
                    rec[i] = LastStep::reset(e.mdp.automaton_states());
                }
                out.extend(e.observe().iter().map(|&x| x as f32));
            }
            out
        });
        PyArray1::from_vec(py, out).reshape([self.envs.len(), size])
    }

    /// Steps every sub-environment on its row of `actions` (num_envs × 2, float32 or float64):
    /// (observations, rewards, terminated, truncated, success). A sub-environment whose
    /// episode ended at the last step is reset instead (next-step autoreset).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<VecStep<'py>> {
        self.read_actions(actions)?;
        self.run(py, None)
    }

    /// As `step`, but a sub-environment whose episode ends is reset at once (same-step
    /// autoreset, as Stable-Baselines3's vector environments do): its row of the
    /// observations is the new episode's first, and its row of the sixth array the last
    /// observation of the episode that ended (zeros for the other rows).
    #[allow(clippy::type_complexity)]
    fn step_same<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray2<f32>>,
    )> {
        self.read_actions(actions)?;
        let last = PyArray2::<f32>::zeros(py, [self.envs.len(), self.obs_size], false);
        // SAFETY: as in `run`: a new array, not seen by Python until it is returned.
        let (obs, rew, term, trunc, succ) = self.run(py, Some(unsafe { last.as_slice_mut()? }))?;
        Ok((obs, rew, term, trunc, succ, last))
    }

    /// Whether steps record what each sub-environment did, for `last_infos` (off: nothing is
    /// kept, the step costs what it did).
    fn record_infos(&mut self, on: bool) {
        self.last = on.then(|| vec![LastStep::default(); self.envs.len()]);
    }

    /// Per sub-environment, the info of its last step (the dict `ParticleEnv.step` gives, or
    /// None when it was reset instead) and of a reset in it (the dict `ParticleEnv.reset`
    /// gives, or None). Needs `record_infos(True)` before the step.
    #[allow(clippy::type_complexity)]
    fn last_infos<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(Option<Bound<'py, PyDict>>, Option<Bound<'py, PyDict>>)>> {
        let Some(last) = &self.last else {
            return Err(usage("last_infos() needs record_infos(True) before the step"));
        };
        last.iter()
            .zip(&self.envs)
            .map(|(l, e)| {
                let step = match &l.step {
                    Some((t, before, after)) => Some(e.report.info(py, t, before, after)?),
                    None => None,
                };
                let reset = match &l.reset {
                    Some(states) => {
                        let d = PyDict::new(py);
                        d.set_item("states", states.clone())?;
                        Some(d)
                    }
                    None => None,
                };
                Ok((step, reset))
            })
            .collect()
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
