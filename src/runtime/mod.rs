//! Stage 5: learning on FSA-augmented MDPs (SPEC 7–9), in four layers whose imports go one way,
//! `run` → `learn` → `mdp` → `env`:
//!
//! - [`env`]: the [`env::Env`] interface (observation names, action space, finite state
//!   indices) and the worlds of the paper, the grid ([`env::grid`]) and the particle world
//!   ([`env::particle`]);
//! - [`mdp`]: the augmented MDP over any `Env`, built from an artifact alone: the automata's
//!   stepping, the predicates' programs, the rewards of SPEC 7 and termination; it knows no
//!   learner;
//! - [`learn`]: learners over any `Env`: tabular Q-learning over finite environments
//!   ([`learn::qlearn`]) and PPO with a Gaussian or categorical policy ([`learn::ppo`]), on the
//!   networks of [`crate::nn`];
//! - [`run`]: run directories for every learner: configs, `metrics.csv`, checkpoints and
//!   resume, evaluation, reward traces and plots.

pub mod env;
pub mod learn;
pub mod mdp;
pub mod run;
