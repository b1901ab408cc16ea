//! The environment interface that the augmented MDP and the learners work over, and the worlds
//! of the paper: the grid ([`grid`], SPEC 8.1) and the particle world ([`particle`], SPEC 8.2).
//! A user's environment implements [`Env`] (and [`FiniteEnv`] when it has finitely many
//! states, for tabular learners).

pub mod grid;
pub mod particle;

use rand::rngs::StdRng;

/// How a step ended, as Gymnasium reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepEnd {
    /// The episode reached a terminal state (success or failure).
    pub terminated: bool,
    /// The episode was cut short (the horizon).
    pub truncated: bool,
}

/// What an agent may do, as Gymnasium's `Discrete` and `Box` spaces say it.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionSpace {
    /// One of `n` actions, numbered from 0.
    Discrete(usize),
    /// A vector of `low.len()` numbers; the environment clips each to `[low, high]`.
    Box {
        /// The least value of each component.
        low: Vec<f64>,
        /// The greatest value of each component.
        high: Vec<f64>,
    },
}

/// An environment with named observation components.
pub trait Env {
    /// What an agent does.
    type Action: ?Sized;

    /// The names of the observation's components; spec vars bind to them by name.
    fn observation_names(&self) -> &[String];

    /// The current observation.
    fn observation(&self) -> &[f64];

    /// The actions an agent may take.
    fn action_space(&self) -> ActionSpace;

    /// Starts an episode, drawing any randomness from `rng`.
    fn reset(&mut self, rng: &mut StdRng);

    /// Applies an action; the environment itself never ends an episode (the augmented MDP
    /// decides termination from the automata, and truncation from the horizon).
    fn step(&mut self, action: &Self::Action, rng: &mut StdRng);

    /// For an environment with finitely many states whose observation is a function of the
    /// state: how many there are. The augmented MDP then evaluates each predicate once per
    /// state, and computes each step that leaves its automata where they were once per state
    /// and automaton states, and remembers them.
    fn state_count(&self) -> Option<usize> {
        None
    }

    /// The current state's index, in `0..state_count()` (read only when `state_count` is
    /// `Some`).
    fn state_index(&self) -> usize {
        0
    }

    /// Rewrites, in place, the environment's part of the observation a learner is handed (the
    /// predicates always read [`Env::observation`] itself). The default hands it over as is.
    fn learner_view(&self, _observation: &mut [f64]) {}
}

/// An environment with finitely many states (`state_count` is `Some`) that can be put in any
/// of them: what tabular learners need, to index a table and to evaluate from a given start.
pub trait FiniteEnv: Env {
    /// Puts the environment in the state of index `index` (in `0..state_count()`).
    fn set_state_index(&mut self, index: usize);

    /// Whether a step's outcome is a function of the state and the action alone (then the
    /// shortest satisfying episode can be found by search).
    fn is_deterministic(&self) -> bool;
}
