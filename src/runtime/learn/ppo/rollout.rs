//! Rollouts: a worker per thread, each with its own clone of the MDP and network buffers,
//! runs whole episodes from given seeds (sampled actions for learning, the deterministic
//! action for evaluation).

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::SeedableRng;

use super::{AutomatonEncoding, Networks, PpoConfig};
use crate::error::{Error, ErrorKind, Result};
use crate::nn::fit;
use crate::nn::mlp::Workspace;
use crate::runtime::env::{ActionSpace, Env};
use crate::runtime::mdp::Mdp;

/// One episode's samples.
#[derive(Clone, Debug, Default)]
pub(super) struct EpisodeData {
    pub(super) obs: Vec<f32>,
    pub(super) actions: Vec<f32>,
    pub(super) log_probs: Vec<f32>,
    pub(super) values: Vec<f32>,
    pub(super) rewards: Vec<f64>,
    /// V after the last step when it is bootstrapped, else 0.
    pub(super) last_value: f32,
    pub(super) success: bool,
    pub(super) ret: f64,
    pub(super) length: usize,
    pub(super) finite: bool,
    /// The observations and automaton states visited, start included (when the worker
    /// records).
    pub(super) observations: Vec<Vec<f64>>,
    pub(super) automata: Vec<Vec<u32>>,
}

/// What an environment's action is made of from a policy's: an index for a categorical
/// policy, the components for a Gaussian one.
pub trait PolicyAction: Sized {
    /// Whether a policy over `space` gives this kind of action; an error says why not.
    fn check(space: &ActionSpace) -> Result<()>;

    /// The action from the policy's numbers (one index, or the components).
    fn from_policy(action: &[f32]) -> Self;
}

impl PolicyAction for usize {
    fn check(space: &ActionSpace) -> Result<()> {
        match space {
            ActionSpace::Discrete(n) if *n > 0 => Ok(()),
            _ => Err(Error::new(
                ErrorKind::Usage,
                "an action index needs a discrete action space of at least one action",
            )),
        }
    }

    fn from_policy(action: &[f32]) -> usize {
        action[0] as usize
    }
}

impl<const N: usize> PolicyAction for [f64; N] {
    fn check(space: &ActionSpace) -> Result<()> {
        match space {
            ActionSpace::Box { low, high } if low.len() == N && high.len() == N => Ok(()),
            _ => Err(Error::new(
                ErrorKind::Usage,
                format!("an action of {N} numbers needs a box action space of {N} components"),
            )),
        }
    }

    fn from_policy(action: &[f32]) -> [f64; N] {
        std::array::from_fn(|i| f64::from(action[i]))
    }
}

/// A rollout worker: its own MDP and network buffers.
pub(super) struct Worker<E: Env> {
    pub(super) mdp: Mdp<E>,
    pws: Workspace<f32>,
    vws: Workspace<f32>,
    obs64: Vec<f64>,
    x: DMatrix<f32>,
    pub(super) record: bool,
}

impl<E> Worker<E>
where
    E: Env,
    E::Action: PolicyAction,
{
    pub(super) fn new(mdp: Mdp<E>) -> Worker<E> {
        Worker {
            mdp,
            pws: Workspace::new(),
            vws: Workspace::new(),
            obs64: Vec::new(),
            x: DMatrix::zeros(0, 0),
            record: false,
        }
    }

    /// The width of the observation the networks read.
    pub(super) fn observation_size(&mut self, config: &PpoConfig) -> usize {
        self.observe(config);
        self.obs64.len()
    }

    fn record(&self, data: &mut EpisodeData) {
        if self.record {
            data.observations.push(self.mdp.env().observation().to_vec());
            data.automata.push(self.mdp.automaton_states().to_vec());
        }
    }

    /// The learner's observation: the environment's (as [`Env::learner_view`] hands it),
    /// the automaton states, and the guidance when asked.
    fn observe(&mut self, config: &PpoConfig) {
        let one_hot = config.automaton_encoding == AutomatonEncoding::OneHot;
        self.mdp.observe(&mut self.obs64, one_hot);
        if config.guidance {
            self.mdp.guidance(&mut self.obs64);
        }
        let n = self.mdp.env().observation().len();
        self.mdp.env().learner_view(&mut self.obs64[..n]);
        fit(&mut self.x, self.obs64.len(), 1);
        for (x, &o) in self.x.as_mut_slice().iter_mut().zip(&self.obs64) {
            *x = o as f32;
        }
    }

    fn value(&mut self, nets: &Networks) -> f32 {
        nets.value.forward(&self.x, &mut self.vws)[(0, 0)]
    }

    /// One episode from the seed `seed`; `deterministic` takes the mean action and skips the
    /// value network.
    pub(super) fn episode(
        &mut self,
        nets: &Networks,
        config: &PpoConfig,
        seed: u64,
        deterministic: bool,
    ) -> EpisodeData {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut data = EpisodeData { finite: true, ..EpisodeData::default() };
        let start = self.mdp.reset(&mut rng);
        self.record(&mut data);
        if start.terminated {
            data.success = self.mdp.root_accepts();
            return data;
        }
        let d = nets.policy.action_size();
        let mut action = vec![0f32; d];
        loop {
            self.observe(config);
            let out = nets.policy.net().forward(&self.x, &mut self.pws);
            if deterministic {
                nets.policy.mode(out.as_slice(), &mut action);
            } else {
                nets.policy.sample(out.as_slice(), &mut rng, &mut action);
                let lp = nets.policy.log_prob(out.as_slice(), &action);
                data.finite &= lp.is_finite();
                data.log_probs.push(lp);
                data.obs.extend_from_slice(self.x.as_slice());
                data.actions.extend_from_slice(&action);
                let v = self.value(nets);
                data.values.push(v);
            }
            let a = E::Action::from_policy(&action);
            let t = self.mdp.step(&a, &mut rng);
            self.record(&mut data);
            data.rewards.push(t.reward);
            data.ret += t.reward;
            data.length += 1;
            if t.end.terminated || t.end.truncated {
                data.success = t.success;
                if t.end.truncated
                    && !t.end.terminated
                    && config.bootstrap_truncated
                    && !deterministic
                {
                    self.observe(config);
                    data.last_value = self.value(nets);
                }
                break;
            }
        }
        data.finite &= data.ret.is_finite() && data.last_value.is_finite();
        data
    }
}
