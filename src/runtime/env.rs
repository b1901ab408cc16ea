//! The environment interface both worlds implement, and user environments can too.

use rand::rngs::StdRng;

/// How a step ended, as Gymnasium reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepEnd {
    /// The episode reached a terminal state (success or failure).
    pub terminated: bool,
    /// The episode was cut short (the horizon).
    pub truncated: bool,
}

/// An environment with named observation components.
pub trait Env {
    /// What an agent does.
    type Action: ?Sized;

    /// The names of the observation's components; spec vars bind to them by name.
    fn observation_names(&self) -> &[String];

    /// The current observation.
    fn observation(&self) -> &[f64];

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
}
