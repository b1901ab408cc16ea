//! An augmented MDP whose environment lives elsewhere (a Python simulator, a recorded
//! trajectory): the caller supplies each observation, and [`ObservedMdp`] moves the automata
//! and pays the reward of SPEC 7 exactly as [`Mdp`] does over a Rust [`Env`].
//!
//! [`Observed`] is the environment: its observation is whatever was last supplied, its action
//! is the next observation itself. [`ObservedMdp`] is [`Mdp<Observed>`] with the seeded
//! generator that [`Mdp::step`] asks for (nothing here draws from it), so a step is
//! `step(&next_observation)` and returns the same [`Transition`] (reward, sparse and dense
//! terms, root edge, dense literal) that `tlc train --trace-rewards` records for the same
//! trajectory.

use rand::rngs::StdRng;
use rand::SeedableRng;

use super::{Mdp, Settings, Transition};
use crate::artifact::Artifact;
use crate::error::{Error, ErrorKind, Result};
use crate::runtime::env::{ActionSpace, Env, StepEnd};

/// An environment whose observation is supplied from outside.
#[derive(Clone, Debug)]
pub struct Observed {
    names: Vec<String>,
    obs: Vec<f64>,
}

impl Observed {
    /// An environment whose observation has components named `names` (spec vars bind to them
    /// by name; other names are carried along and ignored), all 0 until one is supplied.
    pub fn new(names: Vec<String>) -> Observed {
        let obs = vec![0.0; names.len()];
        Observed { names, obs }
    }

    /// Replaces the observation.
    ///
    /// # Panics
    /// If `obs` does not have one value per name.
    pub fn set(&mut self, obs: &[f64]) {
        self.obs.copy_from_slice(obs);
    }
}

impl Env for Observed {
    /// The next observation.
    type Action = [f64];

    fn observation_names(&self) -> &[String] {
        &self.names
    }

    fn observation(&self) -> &[f64] {
        &self.obs
    }

    /// Any next observation.
    fn action_space(&self) -> ActionSpace {
        let n = self.names.len();
        ActionSpace::Box { low: vec![f64::NEG_INFINITY; n], high: vec![f64::INFINITY; n] }
    }

    /// Keeps the observation (set it before the reset: [`ObservedMdp::reset`] does).
    fn reset(&mut self, _rng: &mut StdRng) {}

    fn step(&mut self, next: &[f64], _rng: &mut StdRng) {
        self.set(next);
    }
}

/// An FSA-augmented MDP stepped on supplied observations.
#[derive(Debug)]
pub struct ObservedMdp {
    mdp: Mdp<Observed>,
    rng: StdRng,
}

impl ObservedMdp {
    /// The augmented MDP of `artifact`'s task `root` over observations whose components are
    /// named `names` (every var of the artifact must be among them).
    pub fn new(
        artifact: &Artifact,
        root: usize,
        names: Vec<String>,
        settings: Settings,
    ) -> Result<ObservedMdp> {
        let mdp = Mdp::new(Observed::new(names), artifact, root, settings)?;
        Ok(ObservedMdp { mdp, rng: StdRng::seed_from_u64(0) })
    }

    fn check(&self, obs: &[f64]) -> Result<()> {
        let want = self.mdp.env().names.len();
        if obs.len() != want {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("an observation of {} values, where {want} are named", obs.len()),
            ));
        }
        Ok(())
    }

    /// Starts an episode at observation `obs` (s_0): every automaton reads it.
    pub fn reset(&mut self, obs: &[f64]) -> Result<StepEnd> {
        self.check(obs)?;
        Ok(self.mdp.reset_with(|env| env.set(obs)))
    }

    /// The environment moved to observation `obs` (s'): the automata move and the reward is paid.
    pub fn step(&mut self, obs: &[f64]) -> Result<Transition> {
        self.check(obs)?;
        Ok(self.mdp.step(obs, &mut self.rng))
    }

    /// The augmented MDP (automaton states, observation encoding, guidance).
    pub fn mdp(&self) -> &Mdp<Observed> {
        &self.mdp
    }

    /// The augmented MDP, to change (guidance needs it).
    pub fn mdp_mut(&mut self) -> &mut Mdp<Observed> {
        &mut self.mdp
    }
}

#[cfg(test)]
mod tests {
    use rand::Rng;

    use super::*;
    use crate::runtime::env::grid::Grid;
    use crate::runtime::mdp::Reward;
    use crate::span::Source;

    const SPEC: &str = include_str!("../../../fixtures/specs/grid.tl");

    fn artifact(flat: bool) -> Artifact {
        let spec = crate::load_spec(&Source::new("grid.tl", SPEC), &[]).unwrap();
        Artifact::compile(&spec, &[], spec.root().unwrap(), flat, 10_000).unwrap()
    }

    /// Stepped on the grid's observations, the observed MDP pays what the grid's MDP pays.
    #[test]
    fn observed_steps_equal_the_envs() {
        for flat in [false, true] {
            let art = artifact(flat);
            let root = art.root.index();
            for reward in [
                Reward::Paper,
                Reward::Potential { gamma: 0.99 },
                Reward::Acceptance { gamma: 0.99 },
                Reward::Progress { gamma: 0.99 },
            ] {
                let settings = Settings { reward, ..Settings::default() };
                let mut mdp = Mdp::new(Grid::new(9, |_, _| true), &art, root, settings).unwrap();
                let mut observed =
                    ObservedMdp::new(&art, root, vec!["y".into(), "x".into()], settings).unwrap();
                let mut rng = StdRng::seed_from_u64(7);
                let swap = |o: &[f64]| [o[1], o[0]];
                for _ in 0..20 {
                    let a = mdp.reset(&mut rng);
                    let b = observed.reset(&swap(mdp.env().observation())).unwrap();
                    assert_eq!(a, b);
                    assert_eq!(mdp.automaton_states(), observed.mdp().automaton_states());
                    for _ in 0..60 {
                        let t = mdp.step(&rng.gen_range(0..5), &mut rng);
                        let u = observed.step(&swap(mdp.env().observation())).unwrap();
                        assert_eq!(t, u);
                        assert_eq!(mdp.automaton_states(), observed.mdp().automaton_states());
                        if t.end.terminated || t.end.truncated {
                            break;
                        }
                    }
                }
                assert!(observed.step(&[1.0]).is_err());
            }
        }
    }
}
