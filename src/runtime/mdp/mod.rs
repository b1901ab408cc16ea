//! FSA-augmented MDPs built from an artifact alone (SPEC 7): the paper's Definition 4 (flat,
//! reward of equation 7) and Definition 5 (hierarchical, reward of equation 11), and the
//! potential-based variant.
//!
//! On reset every automaton moves from its initial state on s_0. After the environment moves
//! s → s', every leaf automaton moves on the predicates at s', then every parent on its
//! children's acceptance after their move. Rewards use the automaton states before the move:
//!
//! - flat: r = ρ(s', D^q);
//! - hierarchical: r = 1[the root leaves q_h for another non-trap state] + w · ρ(s', D^{q_C}),
//!   where C is the set of children named in the guards that leave q_h for another non-trap
//!   state, and D^{q_C} the guard of the letters on which the product of C's automata, in
//!   states q_C, leaves q_C without any component entering its trap (a component that already
//!   accepts stays: its guard to itself is `true`). Deeper hierarchies (SPEC 7 leaves the
//!   definition to us): C's sub-hierarchy is C and every task beneath it, and D^{q_C} is the
//!   set of letters of the predicates beneath C on which that sub-hierarchy, stepped
//!   bottom-up as in a real step, changes some state with no task of C entering its trap. At
//!   depth 2 the sub-hierarchy is C itself, so this is equation 11 exactly;
//! - potential-based (Ng, Harada and Russell): r = 1[the root (flat: the automaton) leaves its
//!   state for another non-trap state] + γ·Φ(s̃') − Φ(s̃), with Φ(s̃) = w·ρ(s, D) computed from
//!   s̃'s own automaton states (D^q flat, D^{q_C} hierarchical), and Φ = 0 once the root accepts.
//!
//! An episode ends when the root accepts (success), when the root fails (its trap, or see below;
//! switchable), or at the horizon (truncated).
//!
//! **Failing never pays (a deliberate departure; the paper is silent).** Equations 7 and 11
//! are mostly negative far from a region, so an episode that ends in the trap at once would be
//! worth more than one that tries, and a learner walks into the avoid region (issue 14). So
//! the trap is made the worst outcome under every reward; see [`Mdp::trap_reward`] and
//! [`Mdp::trap_potential`] for the bounds:
//!
//! - paper: the step that enters the root's trap, when `end_on_trap`, pays −(R·H + 1) instead
//!   of equation 7 or 11, where −R bounds every other step's reward from below (R = ρ_max
//!   flat, w·ρ_max hierarchical) and H = min(horizon, 1/(1 − γ)) for the learner's discount
//!   γ ([`Settings::effective_horizon`]). Any other action's return over the rest of an
//!   episode of at most `horizon` steps is at least −R·horizon, and a discounted return is at
//!   least −R/(1 − γ) whatever the length, so entering the trap is worse. So every step's
//!   reward is bounded by R·H + 1, whatever the horizon (10⁴ + 1 for ρ_max 100 and γ 0.99
//!   flat; an unset horizon no longer makes it 10²¹). Without `end_on_trap` every step in
//!   the trap already pays the least reward, −R;
//! - shaped rewards (potential, acceptance, progress): the trap's potential is
//!   Φ_trap = −(Φ_bound + 1), where −Φ_bound bounds Φ over the other states from below
//!   (w·ρ_max, plus the sum of each automaton's largest distance to acceptance for
//!   progress). A return from s̃ is the sparse rewards plus γⁿΦ(s̃ₙ) − Φ(s̃) ≥ −γⁿΦ_bound −
//!   Φ(s̃), and entering the trap returns γΦ_trap − Φ(s̃), which is less. When the trap ends
//!   the episode, this is a terminal penalty beyond Ng et al.'s shaping (which would have
//!   Φ = 0 there); it changes no optimal policy except to make the trap strictly worse than
//!   giving up elsewhere.
//!
//! The hovering problem of the paper's reward remains (its dense term can make staying near a
//! region worth more than finishing; `configs/grid-shortest.toml` uses `acceptance` with w =
//! 0 and optimistic Q-values, which also finds its way round a region to avoid).
//!
//! "The trap" here is failure: the root in its trap, or in a state from which it can no longer
//! accept because a sub-task it needs can no longer accept (`main = F safe & F b` with `safe`
//! in its trap; [`Mdp::root_failed`]). Failure ends the episode when `end_on_trap` (SPEC 7:
//! "an automaton enters its trap"; a sub-task in its trap that the root does not need, as in
//! `F a | F b`, does not end it).

mod automata;
mod build;
mod dense;
pub mod observed;
mod program;
mod reward;

use std::sync::{Arc, OnceLock};

use rand::rngs::StdRng;
use rustc_hash::FxHashMap;

use self::automata::{Automata, Bits};
use self::dense::{can_accept, lock, DenseGuard, DenseGuards};
use self::program::Program;
pub use self::reward::{Literal, MdpConfig, Reward, RewardName, Settings, Transition, MAX_HORIZON};
use super::env::{Env, StepEnd};
use crate::automaton::TaskAutomaton;
use crate::logic::{Atom, Predicate};

/// The most automaton-state tuples for which dense guards are kept in a table (else a map).
const MAX_DENSE_TABLE: u64 = 1 << 16;

/// The most predicate values remembered for an environment with finitely many states.
const MAX_CACHED_VALUES: usize = 1 << 22;

/// A row of [`Values`] not yet filled.
const NO_ROW: u32 = u32::MAX;

/// The most (row, automaton-state tuple) pairs whose staying steps are remembered.
const MAX_STAYS: usize = 1 << 18;

/// The predicates' values as a step reads them, in rows: each predicate's robustness
/// (saturated) and each automaton's letter over its predicate atoms. An environment with
/// finitely many states has a row per state met, filled at its first visit; any other has
/// one row, filled at every step.
#[derive(Clone, Debug)]
struct Values {
    program: Program,
    /// By environment state, its row (`NO_ROW` before its first visit); empty when the
    /// environment's states are not counted or too many.
    row_of: Vec<u32>,
    /// Rows of ρ, signed: 2p is predicate p's, 2p + 1 its negation's (so a literal is an
    /// index); and rows of letters by automaton.
    rho: Vec<f64>,
    letters: Vec<u64>,
    /// The current row.
    row: usize,
    /// Scratch for the verdicts.
    holds: Bits,
}

/// The steps that leave every automaton where it was, by the row they move to and the
/// automaton-state tuple: in an environment with finitely many states, the augmented MDP's
/// transition is a function of the two, and most steps are such steps. The first step from a
/// tuple into a row is computed in full and its [`Outcome`] remembered; the rows first visited
/// come first, up to [`MAX_STAYS`] pairs in all, and none when the environment's states are
/// not counted.
#[derive(Clone, Debug)]
struct Stays {
    /// The tuples, a row's stride in `steps`.
    tuples: usize,
    /// The rows remembered: those below it.
    rows: usize,
    /// `None` while unknown, and for a step that moves an automaton.
    steps: Vec<Option<Outcome>>,
}

/// What a step gives, before the reward is paid from it ([`Mdp::pay`]).
#[derive(Clone, Copy, Debug)]
struct Outcome {
    /// Whether the root left its state for another non-trap one.
    left: bool,
    success: bool,
    terminated: bool,
    root_edge: (u32, u32),
    /// The paper's dense term, or Φ of the state reached (shaped rewards).
    value: f64,
    witness: Option<Literal>,
}

/// An FSA-augmented MDP over an environment. A clone (of an MDP whose environment clones)
/// shares the dense guards computed so far and to come, so N copies of one MDP compute each
/// guard once (vector environments, parallel rollouts).
#[derive(Clone, Debug)]
pub struct Mdp<E: Env> {
    env: E,
    preds: Vec<Predicate>,
    var_obs: Vec<usize>,
    /// By predicate, the observation components it reads (what guidance differentiates).
    pred_obs: Vec<Vec<usize>>,
    tasks: Vec<TaskAutomaton>,
    /// Task ids, children before parents; the root is last.
    order: Vec<usize>,
    /// Where each task id sits in `order`.
    position: Vec<usize>,
    /// The automata of `order`, as a step reads them.
    automata: Automata,
    states: Vec<u32>,
    previous: Vec<u32>,
    /// By position, whether that automaton accepts in its state.
    accepts: Bits,
    values: Values,
    stays: Stays,
    hierarchical: bool,
    /// D^q of the root, by state (flat roots).
    progress: Vec<DenseGuard>,
    /// D^{q_C} by the tuple's mixed-radix index, shared with the clones.
    dense: Arc<DenseGuards>,
    /// The guards of `dense.map` this MDP has used (no lock on the step path).
    dense_seen: FxHashMap<u64, Arc<DenseGuard>>,
    /// The number of states of each automaton, in `order`.
    radix: Vec<u64>,
    /// Whether the automata stayed in `states` on the letters `settled_on` (by automaton),
    /// with `previous` the same states: then they stay there on those letters again.
    settled: bool,
    settled_on: Vec<u64>,
    /// The mixed-radix indices of `states` and `previous`.
    key: u64,
    previous_key: u64,
    potential: f64,
    /// By position in `order`, each state's distance to acceptance (transitions; the trap and
    /// states that cannot accept count 0, they end the episode or never progress).
    distance: Vec<Vec<u32>>,
    settings: Settings,
    /// By position in `order`, whether that automaton can no longer accept.
    failed: Vec<bool>,
    /// Whether an automaton (by position) in a state, with the children whose flags are known
    /// (bits) and their values, can no longer accept.
    failed_cache: FxHashMap<(u32, u32, u64, u64), bool>,
    /// −R, the least reward of any step of the paper's reward.
    lowest_reward: f64,
    /// The reward of the step entering the root's trap when that ends the episode (paper).
    trap_reward: f64,
    /// Φ of a state whose root is in its trap (shaped rewards).
    trap_potential: f64,
    steps: usize,
}

impl<E: Env> Mdp<E> {
    /// The paper reward's pay for the step that enters the root's trap when that ends the
    /// episode: −(R·H + 1), R = ρ_max (flat) or w·ρ_max (hierarchical), H the horizon or
    /// 1/(1 − γ) when shorter; less than the return of any other way to spend the rest of the
    /// episode (see the module doc).
    pub fn trap_reward(&self) -> f64 {
        self.trap_reward
    }

    /// The shaped rewards' Φ in a state whose root is in its trap: −(Φ_bound + 1), below Φ of
    /// every other state (see the module doc).
    pub fn trap_potential(&self) -> f64 {
        self.trap_potential
    }

    /// The environment.
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The environment, to change.
    pub fn env_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The episode length at which an episode is truncated.
    pub fn horizon(&self) -> usize {
        self.settings.horizon
    }

    /// Whether the root task is over tasks.
    pub fn is_hierarchical(&self) -> bool {
        self.hierarchical
    }

    /// The automaton states, one per task in order (children first, the root last).
    pub fn automaton_states(&self) -> &[u32] {
        &self.states
    }

    /// The task ids of the automata, in the order of `automaton_states` (children before
    /// parents, the root last).
    pub fn task_ids(&self) -> &[usize] {
        &self.order
    }

    /// The automaton states before the last step (after a reset, the initial states).
    pub fn previous_automaton_states(&self) -> &[u32] {
        &self.previous
    }

    /// The number of states of each automaton, in the same order.
    pub fn automaton_sizes(&self) -> Vec<usize> {
        self.order.iter().map(|&t| self.tasks[t].automaton.len()).collect()
    }

    /// Sets the automaton states (for sub-policy extraction and search).
    /// Φ is recomputed for the new states.
    pub fn set_automaton_states(&mut self, states: &[u32]) {
        self.states.copy_from_slice(states);
        self.settled = false;
        self.automata.acceptance(states, &mut self.accepts);
        self.key = self.tuple_key(states);
        self.update_failed();
        self.potential = self.phi().0;
    }

    /// Whether the root accepts.
    pub fn root_accepts(&self) -> bool {
        self.accepts.get(self.order.len() - 1)
    }

    /// Whether the root accepts in the automaton-state tuple `states`.
    pub fn is_accepting_tuple(&self, states: &[u32]) -> bool {
        let last = self.order.len() - 1;
        self.automata.is_accepting(last, states[last])
    }

    /// Whether the root can no longer accept (its trap, or a state from which acceptance
    /// needs a sub-task that can no longer accept): the episode has failed.
    pub fn root_failed(&self) -> bool {
        self.failed[self.order.len() - 1]
    }

    /// Which automata can no longer accept, bottom-up: a task over predicates when it is in
    /// its trap (in a minimal automaton every other state can still accept); a task over
    /// tasks when no accepting state is reachable on letters that keep each child that can no
    /// longer accept false and each child that accepts true (co-safe tasks accept for good).
    fn update_failed(&mut self) {
        for i in 0..self.order.len() {
            let task = &self.tasks[self.order[i]];
            let q = self.states[i];
            if task.automaton.trap() == Some(q) {
                self.failed[i] = true;
                continue;
            }
            let (mut known, mut value) = (0u64, 0u64);
            for (bit, atom) in task.atoms.iter().enumerate() {
                if let Atom::Task(c) = atom {
                    let j = self.position[c.index()];
                    if self.failed[j] {
                        known |= 1 << bit;
                    } else if self.accepts.get(j) {
                        known |= 1 << bit;
                        value |= 1 << bit;
                    }
                }
            }
            self.failed[i] = known != 0 && {
                let key = (i as u32, q, known, value);
                match self.failed_cache.get(&key) {
                    Some(&f) => f,
                    None => {
                        let f = !can_accept(task, q, known, value);
                        self.failed_cache.insert(key, f);
                        f
                    }
                }
            };
        }
    }

    /// The observation handed to a learner: the environment's, then the automaton states as
    /// integers, or one-hot (one block per automaton).
    pub fn observe(&self, out: &mut Vec<f64>, one_hot: bool) {
        out.clear();
        out.extend_from_slice(self.env.observation());
        for (i, &t) in self.order.iter().enumerate() {
            if one_hot {
                let len = self.tasks[t].automaton.len();
                out.extend((0..len as u32).map(|q| f64::from(u8::from(q == self.states[i]))));
            } else {
                out.push(f64::from(self.states[i]));
            }
        }
    }

    /// Appends the task's guidance at the current state (beyond the paper, for learners that
    /// want it): ρ(s, D) of the dense term for the current automaton states (D^q flat,
    /// D^{q_C} hierarchical), then its gradient with respect to each of the environment's
    /// observation components, by central differences on the literal that attains it (0
    /// where that literal does not read the component). All 0 once the root accepts.
    pub fn guidance(&mut self, out: &mut Vec<f64>) {
        let n = self.env.observation().len();
        let start = out.len();
        out.resize(start + 1 + n, 0.0);
        if self.root_accepts() {
            return;
        }
        let (rho, lit) = self.dense_term(false);
        out[start] = rho;
        let Some((p, positive)) = lit else { return };
        let (pred, obs) = (&self.preds[p.index()], self.env.observation());
        let sign = if positive { 1.0 } else { -1.0 };
        const H: f64 = 1e-5;
        // only the components the literal reads: the others' differences are 0
        for &j in &self.pred_obs[p.index()] {
            let g = &mut out[start + 1 + j];
            let at = |d: f64| {
                pred.eval(&|v| {
                    let k = self.var_obs[v.index()];
                    obs[k] + if k == j { d } else { 0.0 }
                })
                .1
            };
            *g = sign * (at(H) - at(-H)) / (2.0 * H);
        }
    }

    /// Makes the current row of `values` the environment's state's, filling it if need be.
    #[inline(always)]
    fn evaluate_predicates(&mut self) {
        let v = &mut self.values;
        if !v.row_of.is_empty() {
            let row = v.row_of[self.env.state_index()];
            if row != NO_ROW {
                v.row = row as usize;
                return;
            }
            self.add_row();
        }
        self.fill_row();
    }

    /// Makes a new row the current one, the environment's state's, met for the first time.
    #[cold]
    fn add_row(&mut self) {
        let v = &mut self.values;
        let (n, preds) = (self.order.len(), self.preds.len());
        let state = self.env.state_index();
        v.row = v.letters.len() / n;
        v.row_of[state] = v.row as u32;
        v.rho.resize(v.rho.len() + 2 * preds, 0.0);
        v.letters.resize(v.letters.len() + n, 0);
        if v.row < self.stays.rows {
            self.stays.steps.resize((v.row + 1) * self.stays.tuples, None);
        }
    }

    /// Evaluates the predicates into the current row.
    #[inline(always)]
    fn fill_row(&mut self) {
        let v = &mut self.values;
        let (n, preds) = (self.order.len(), self.preds.len());
        let rho_max = self.settings.rho_max;
        let signed = &mut v.rho[v.row * 2 * preds..(v.row + 1) * 2 * preds];
        let holds = &mut v.holds;
        holds.clear();
        let mut first = 0; // the first 64 verdicts, in a register
        v.program.run(self.env.observation(), |p, h, r| {
            match p {
                0..64 => first |= u64::from(h) << p,
                _ => holds.or(p, h),
            }
            let r = r.clamp(-rho_max, rho_max);
            let pair = &mut signed[2 * p..2 * p + 2];
            (pair[0], pair[1]) = (r, -r);
        });
        holds.or_word(0, first);
        self.automata.predicate_letters(holds, &mut v.letters[v.row * n..(v.row + 1) * n]);
    }

    /// The predicates' robustness in the current state, signed (see [`Values::rho`]).
    fn rho(&self) -> &[f64] {
        let width = 2 * self.preds.len();
        &self.values.rho[self.values.row * width..(self.values.row + 1) * width]
    }

    /// Moves every automaton on the current state, from `previous` into `states`; returns
    /// whether any state changed.
    #[inline(always)]
    fn move_automata(&mut self) -> bool {
        let n = self.order.len();
        let letters = &self.values.letters[self.values.row * n..(self.values.row + 1) * n];
        if self.settled && letters.iter().zip(&self.settled_on).all(|(a, b)| a == b) {
            return false; // `previous` is `states`, which stay on these letters
        }
        let changed =
            self.automata.step(&self.previous, &mut self.states, &mut self.accepts, letters);
        self.settled = !changed;
        if !changed {
            self.settled_on.copy_from_slice(letters);
        }
        changed
    }

    /// Starts an episode: the environment resets and every automaton reads s_0.
    pub fn reset(&mut self, rng: &mut StdRng) -> StepEnd {
        self.env.reset(rng);
        self.restart()
    }

    /// Starts an episode from the state `place` puts the environment in (evaluation from
    /// chosen starts, tests).
    pub fn reset_with(&mut self, place: impl FnOnce(&mut E)) -> StepEnd {
        place(&mut self.env);
        self.restart()
    }

    fn restart(&mut self) -> StepEnd {
        self.steps = 0;
        self.previous.iter_mut().for_each(|s| *s = 0);
        self.settled = false;
        self.automata.acceptance(&self.previous, &mut self.accepts);
        self.evaluate_predicates();
        self.move_automata();
        self.previous_key = 0;
        self.key = self.tuple_key(&self.states);
        self.update_failed();
        self.potential = self.phi().0;
        StepEnd {
            terminated: self.root_accepts() || (self.settings.end_on_trap && self.root_failed()),
            truncated: false,
        }
    }

    /// The first predicate whose value is not a number on observation `obs` (`sqrt` or `log`
    /// of a negative, 0/0, ∞ − ∞), with its text; it would read as false, so `F !(...)` would
    /// be paid as success.
    pub fn nan_predicate(&self, obs: &[f64]) -> Option<(usize, String)> {
        let mut first: Option<usize> = None;
        self.values.program.run(obs, |p, _, r| {
            if r.is_nan() && first.is_none_or(|f| p < f) {
                first = Some(p);
            }
        });
        let names = self.env.observation_names();
        first.map(|p| (p, self.preds[p].text(&|v| names[self.var_obs[v.index()]].clone())))
    }

    /// A step that fails the episode whatever the environment did (a caller's verdict, such as
    /// a non-finite observation it chose to end as a failure): the automata stay where they
    /// are, the step pays what entering the trap pays, and the episode terminates.
    pub fn fail_step(&mut self) -> Transition {
        self.steps += 1;
        self.previous.copy_from_slice(&self.states);
        self.previous_key = self.key;
        let q = self.states[self.order.len() - 1];
        let value = match self.settings.reward {
            Reward::Paper => self.trap_reward,
            _ => self.trap_potential,
        };
        let outcome = Outcome {
            left: false,
            success: false,
            terminated: true,
            root_edge: (q, q),
            value,
            witness: None,
        };
        self.pay(outcome)
    }

    /// Applies an action and pays the reward.
    pub fn step(&mut self, action: &E::Action, rng: &mut StdRng) -> Transition {
        self.env.step(action, rng);
        self.steps += 1;
        match self.remembered_stay() {
            Some(t) => t,
            None => self.move_and_pay(),
        }
    }

    /// The step just taken, when it is a remembered stay ([`Stays`]).
    #[inline(always)]
    fn remembered_stay(&mut self) -> Option<Transition> {
        if self.stays.rows == 0 {
            return None;
        }
        let row = self.values.row_of[self.env.state_index()] as usize; // NO_ROW is past `rows`
        if row >= self.stays.rows {
            return None;
        }
        let stay = (*self.stays.steps.get(row * self.stays.tuples + self.key as usize)?)?;
        self.values.row = row;
        if self.previous_key != self.key {
            self.previous.copy_from_slice(&self.states);
            self.previous_key = self.key;
        }
        Some(self.pay(stay))
    }

    /// The step just taken, in full: the automata move on the state reached and the reward
    /// is paid; remembered when it is a stay.
    fn move_and_pay(&mut self) -> Transition {
        std::mem::swap(&mut self.previous, &mut self.states);
        self.previous_key = self.key;
        self.evaluate_predicates();
        // failure is a function of the states: unchanged states, unchanged flags
        if self.move_automata() {
            self.key = self.tuple_key(&self.states);
            self.update_failed();
        }
        let last = self.order.len() - 1;
        let root = &self.tasks[self.order[last]].automaton;
        let (q, q2) = (self.previous[last], self.states[last]);
        // leaving for a state from which the root can no longer accept is no progress
        let left = q2 != q && root.trap() != Some(q2) && !self.root_failed();
        let success = self.root_accepts();
        let (value, witness) = match self.settings.reward {
            // equation 7 is ρ itself; equation 11 weighs it by w
            Reward::Paper if self.root_failed() => {
                let r =
                    if self.settings.end_on_trap { self.trap_reward } else { self.lowest_reward };
                (r, None)
            }
            Reward::Paper => {
                let (rho, lit) = self.dense_term(true);
                (if self.hierarchical { self.settings.w * rho } else { rho }, lit)
            }
            Reward::Potential { .. } | Reward::Acceptance { .. } | Reward::Progress { .. } => {
                self.phi()
            }
        };
        let terminated = success || (self.settings.end_on_trap && self.root_failed());
        let outcome = Outcome { left, success, terminated, root_edge: (q, q2), value, witness };
        if self.values.row < self.stays.rows {
            let at = self.values.row * self.stays.tuples + self.previous_key as usize;
            self.stays.steps[at] = (self.key == self.previous_key).then_some(outcome);
        }
        self.pay(outcome)
    }

    /// The reward of a step that gave `outcome`.
    #[inline(always)]
    fn pay(&mut self, outcome: Outcome) -> Transition {
        let sparse = match self.settings.reward {
            Reward::Paper if !self.hierarchical => false,
            Reward::Acceptance { .. } => outcome.success,
            _ => outcome.left,
        };
        let sparse = f64::from(u8::from(sparse));
        let dense = match self.settings.reward {
            Reward::Paper => outcome.value,
            Reward::Potential { gamma }
            | Reward::Acceptance { gamma }
            | Reward::Progress { gamma } => {
                let dense = gamma * outcome.value - self.potential;
                self.potential = outcome.value;
                dense
            }
        };
        let truncated = !outcome.terminated && self.steps >= self.settings.horizon;
        Transition {
            reward: sparse + dense,
            sparse,
            dense,
            end: StepEnd { terminated: outcome.terminated, truncated },
            success: outcome.success,
            root_edge: outcome.root_edge,
            witness: outcome.witness,
        }
    }

    /// Φ of the current state: w·ρ(s, D) from the current automaton states, 0 once the root
    /// accepts.
    #[inline(always)]
    fn phi(&mut self) -> (f64, Option<Literal>) {
        if self.root_accepts() {
            return (0.0, None);
        }
        if self.root_failed() {
            return (self.trap_potential, None);
        }
        let (rho, lit) = self.dense_term(false);
        let mut phi = self.settings.w * rho;
        if let Reward::Progress { .. } = self.settings.reward {
            for (d, &q) in self.distance.iter().zip(&self.states) {
                phi -= f64::from(d[q as usize]);
            }
        }
        (phi, lit)
    }

    /// ρ(s, D) at the current state, with D from the automaton states before the move
    /// (`previous`) or now: D^q for a flat root, D^{q_C} for a hierarchical one.
    #[inline(always)]
    fn dense_term(&mut self, previous: bool) -> (f64, Option<Literal>) {
        if self.hierarchical {
            self.dense_rho(previous)
        } else {
            let states = if previous { &self.previous } else { &self.states };
            self.flat_rho(states[states.len() - 1])
        }
    }

    /// ρ at the current state of D^q of the (flat) root in state q.
    #[inline(always)]
    fn flat_rho(&self, q: u32) -> (f64, Option<Literal>) {
        self.progress[q as usize].rho(self.rho(), self.settings.rho_max)
    }

    /// ρ at the current state of D^{q_C} for the automaton states before the move
    /// (`previous`) or now; guards are computed once per tuple and cached.
    #[inline(always)]
    fn dense_rho(&mut self, previous: bool) -> (f64, Option<Literal>) {
        let key = if previous { self.previous_key } else { self.key };
        if let Some(g) = self.dense.table.get(key as usize).and_then(OnceLock::get) {
            return g.rho(self.rho(), self.settings.rho_max);
        }
        self.first_dense_rho(previous)
    }

    /// [`dense_rho`](Self::dense_rho) where the guard may not be known yet, or where guards
    /// are kept in a map.
    fn first_dense_rho(&mut self, previous: bool) -> (f64, Option<Literal>) {
        let (states, key) =
            if previous { (&self.previous, self.previous_key) } else { (&self.states, self.key) };
        let g = if self.dense.table.is_empty() {
            if !self.dense_seen.contains_key(&key) {
                let known = lock(&self.dense.map).get(&key).cloned();
                let g = match known {
                    Some(g) => g,
                    None => {
                        let g = Arc::new(self.dense_guard(states));
                        lock(&self.dense.map).entry(key).or_insert(g).clone()
                    }
                };
                self.dense_seen.insert(key, g);
            }
            &self.dense_seen[&key]
        } else {
            self.dense.table[key as usize].get_or_init(|| self.dense_guard(states))
        };
        g.rho(self.rho(), self.settings.rho_max)
    }

    /// The mixed-radix index of an automaton-state tuple.
    fn tuple_key(&self, states: &[u32]) -> u64 {
        states.iter().zip(&self.radix).fold(0, |k, (&q, &r)| k * r + u64::from(q))
    }
}

#[cfg(test)]
mod tests;
