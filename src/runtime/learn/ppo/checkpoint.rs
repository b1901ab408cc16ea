//! A PPO learner's exact state as JSON (`checkpoint.json`): the networks and Adam's moments
//! as f32 bit patterns, the counters, and the metrics rows so far, so that a resumed run
//! writes the same bytes as an uninterrupted one.

use serde::{Deserialize, Serialize};

use super::PpoTrainer;
use crate::error::{Error, ErrorKind, Result};
use crate::nn::adam::Adam;
use crate::nn::Params;
use crate::runtime::env::Env;

const CHECKPOINT_FORMAT: &str = "tlc-ppo-checkpoint";
const CHECKPOINT_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct AdamBits {
    t: u64,
    m: Vec<Vec<u32>>,
    v: Vec<Vec<u32>>,
}

impl AdamBits {
    fn of(a: &Adam) -> AdamBits {
        let b =
            |x: &Vec<Vec<f32>>| x.iter().map(|t| t.iter().map(|f| f.to_bits()).collect()).collect();
        AdamBits { t: a.t, m: b(&a.m), v: b(&a.v) }
    }

    fn restore(&self, like: &Adam) -> std::result::Result<Adam, String> {
        let shape = |x: &Vec<Vec<u32>>, y: &Vec<Vec<f32>>| {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.len() == b.len())
        };
        if !shape(&self.m, &like.m) || !shape(&self.v, &like.v) {
            return Err("moments do not fit the networks of the config".into());
        }
        let f = |x: &Vec<Vec<u32>>| {
            x.iter().map(|t| t.iter().map(|&b| f32::from_bits(b)).collect()).collect()
        };
        Ok(Adam { t: self.t, m: f(&self.m), v: f(&self.v), ..like.clone() })
    }
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    version: u32,
    task: String,
    iteration: usize,
    env_steps: u64,
    gradient_steps: u64,
    policy: Vec<Vec<u32>>,
    value: Vec<Vec<u32>>,
    adam_policy: AdamBits,
    adam_value: AdamBits,
    /// The lines of metrics.csv so far, as written.
    metrics: Vec<String>,
}

fn bits(p: &dyn Params<f32>) -> Vec<Vec<u32>> {
    p.tensors().iter().map(|t| t.iter().map(|f| f.to_bits()).collect()).collect()
}

fn unbits(p: &mut dyn Params<f32>, b: &[Vec<u32>]) -> std::result::Result<(), String> {
    let mut tensors = p.tensors_mut();
    if tensors.len() != b.len() || tensors.iter().zip(b).any(|(t, b)| t.len() != b.len()) {
        return Err("tensors do not fit the networks of the config".into());
    }
    for (t, b) in tensors.iter_mut().zip(b) {
        for (x, &bits) in t.iter_mut().zip(b) {
            *x = f32::from_bits(bits);
        }
    }
    Ok(())
}
impl<E: Env> PpoTrainer<E> {
    /// The learner's state as checkpoint JSON (exact: tensors as f32 bit patterns).
    pub fn checkpoint_json(&self) -> String {
        let c = Checkpoint {
            format: CHECKPOINT_FORMAT.into(),
            version: CHECKPOINT_VERSION,
            task: self.task.clone(),
            iteration: self.iteration,
            env_steps: self.env_steps,
            gradient_steps: self.gradient_steps,
            policy: bits(&self.nets.policy),
            value: bits(&self.nets.value),
            adam_policy: AdamBits::of(&self.adam_policy),
            adam_value: AdamBits::of(&self.adam_value),
            metrics: self.csv.clone(),
        };
        serde_json::to_string(&c).expect("checkpoints serialize")
    }

    /// Restores the state of [`PpoTrainer::checkpoint_json`] (same config and artifact).
    pub fn restore(&mut self, name: &str, json: &str) -> Result<()> {
        let bad = |why: String| Error::new(ErrorKind::Usage, format!("{name}: {why}"));
        let c: Checkpoint =
            serde_json::from_str(json).map_err(|e| bad(format!("not a checkpoint: {e}")))?;
        if c.format != CHECKPOINT_FORMAT || c.version != CHECKPOINT_VERSION {
            return Err(bad(format!("unknown format `{}` version {}", c.format, c.version)));
        }
        if c.task != self.task {
            return Err(bad(format!("trained on task `{}`, not `{}`", c.task, self.task)));
        }
        if c.metrics.len() != c.iteration {
            return Err(bad("metrics and iteration count disagree".into()));
        }
        let mut nets = self.nets.clone();
        unbits(&mut nets.policy, &c.policy).map_err(|w| bad(format!("policy: {w}")))?;
        unbits(&mut nets.value, &c.value).map_err(|w| bad(format!("value: {w}")))?;
        let ap = c
            .adam_policy
            .restore(&self.adam_policy)
            .map_err(|w| bad(format!("adam_policy: {w}")))?;
        let av =
            c.adam_value.restore(&self.adam_value).map_err(|w| bad(format!("adam_value: {w}")))?;
        self.nets = nets;
        self.adam_policy = ap;
        self.adam_value = av;
        self.iteration = c.iteration;
        self.env_steps = c.env_steps;
        self.gradient_steps = c.gradient_steps;
        self.csv = c.metrics;
        self.rows.clear();
        Ok(())
    }
}
