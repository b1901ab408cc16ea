//! Stage 5: FSA-augmented MDPs and the environments they are built over (SPEC 7, 8).

pub mod env;
pub mod grid;
pub mod mdp;
pub mod particle;
pub mod particle_plots;
pub mod ppo;
pub mod ppo_train;
pub mod qlearn;
pub mod train;
