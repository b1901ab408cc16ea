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

    /// The first var the spec reads whose value in `obs` is not finite, by name, with its
    /// value.
    pub fn non_finite(&self, obs: &[f64]) -> Option<(&str, f64)> {
        let names = &self.mdp.env().names;
        self.mdp.var_obs.iter().map(|&i| (names[i].as_str(), obs[i])).find(|(_, v)| !v.is_finite())
    }

    /// The error for a non-finite `value` of `name` at step `step` (0: the reset's).
    fn non_finite_error(name: &str, value: f64, step: usize) -> Error {
        Error::new(
            ErrorKind::BadTrace,
            format!("the observation's `{name}` is {value} at step {step}: a non-finite value has no robustness and is never paid"),
        )
        .with_help("fix the simulator, or end such episodes as failures (`on_non_finite=\"fail\"`)")
    }

    /// The error for predicate `text`, not a number at step `step`.
    fn nan_predicate_error(text: &str, step: usize) -> Error {
        Error::new(
            ErrorKind::BadTrace,
            format!("predicate `{text}` is not a number at step {step}: it has no robustness and is never paid"),
        )
        .with_help("check for the square root or log of a negative number, 0/0 or inf - inf on this observation, or end such episodes as failures (`on_non_finite=\"fail\"`)")
    }

    /// Starts an episode at observation `obs` (s_0): every automaton reads it. A var that is
    /// not finite there is an error.
    pub fn reset(&mut self, obs: &[f64]) -> Result<StepEnd> {
        self.check(obs)?;
        if let Some((name, value)) = self.non_finite(obs) {
            return Err(Self::non_finite_error(name, value, 0));
        }
        if let Some((_, text)) = self.mdp.nan_predicate(obs) {
            return Err(Self::nan_predicate_error(&text, 0));
        }
        Ok(self.mdp.reset_with(|env| env.set(obs)))
    }

    /// The environment moved to observation `obs` (s'): the automata move and the reward is
    /// paid. A var that is not finite there is an error, or, with `fail_on_non_finite`, a step
    /// that ends the episode as a failure ([`Mdp::fail_step`]: the automata stay, the step pays
    /// what the trap pays).
    pub fn step(&mut self, obs: &[f64], fail_on_non_finite: bool) -> Result<Transition> {
        self.check(obs)?;
        let step = self.mdp.steps + 1;
        let error = match (self.non_finite(obs), self.mdp.nan_predicate(obs)) {
            (Some((name, value)), _) => Self::non_finite_error(name, value, step),
            (None, Some((_, text))) => Self::nan_predicate_error(&text, step),
            (None, None) => return Ok(self.mdp.step(obs, &mut self.rng)),
        };
        if fail_on_non_finite {
            return Ok(self.mdp.fail_step());
        }
        Err(error)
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
                        let u = observed.step(&swap(mdp.env().observation()), false).unwrap();
                        assert_eq!(t, u);
                        assert_eq!(mdp.automaton_states(), observed.mdp().automaton_states());
                        if t.end.terminated || t.end.truncated {
                            break;
                        }
                    }
                }
                assert!(observed.step(&[1.0], false).is_err());
            }
        }
    }

    /// A non-finite var is never paid (issue 26, row 2): `F !(x < 5)` would hold on NaN, and
    /// `F (x > 1.5)` pay its best. It is an error naming the var and the step, or, asked for,
    /// a failure that pays what the trap pays; a component the spec does not read may be NaN.
    #[test]
    fn a_non_finite_observation_is_refused_or_fails_never_pays() {
        let spec = "var x; task main = F !(x < 5);";
        let spec = crate::load_spec(&Source::new("nan.tl", spec), &[]).unwrap();
        let art = Artifact::compile(&spec, &[], spec.root().unwrap(), false, 1000).unwrap();
        for reward in [Reward::Paper, Reward::Potential { gamma: 0.99 }] {
            let settings = Settings { reward, ..Settings::default() };
            let names = vec!["x".to_string(), "other".to_string()];
            let mut m = ObservedMdp::new(&art, art.root.index(), names, settings).unwrap();
            assert!(m
                .reset(&[f64::NAN, 0.0])
                .unwrap_err()
                .message()
                .contains("`x` is NaN at step 0"));
            m.reset(&[1.0, f64::NAN]).unwrap();
            m.step(&[2.0, f64::INFINITY], false).unwrap();
            let e = m.step(&[f64::NAN, 0.0], false).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::BadTrace);
            assert!(e.message().contains("`x` is NaN at step 2"), "{}", e.message());
            let t = m.step(&[f64::NAN, 0.0], true).unwrap();
            assert!(t.end.terminated && !t.success, "{t:?}");
            // the trap's pay: −(ρ_max·100 + 1), or γΦ_trap − Φ(s) with Φ_trap = −(w·ρ_max + 1)
            match reward {
                Reward::Paper => assert_eq!(t.reward, m.mdp().trap_reward()),
                _ => assert!(t.reward < 0.99 * m.mdp().trap_potential() + 1.0, "{t:?}"),
            }
        }
    }
}
