//! Building an augmented MDP from an artifact: binding the spec's vars to the environment's
//! observation, ordering the automata children first, the predicates' program, the tables a
//! step reads, and the reward's bounds.

use std::sync::{Arc, Mutex, OnceLock};

use rustc_hash::FxHashMap;

use super::automata::{Automata, Bits};
use super::dense::{distances, DenseGuard, DenseGuards};
use super::program::Program;
use super::*;
use crate::artifact::Artifact;
use crate::automaton::task_order;
use crate::error::{Error, ErrorKind, Result};
use crate::logic::Atom;
use crate::runtime::env::Env;

impl<E: Env> Mdp<E> {
    /// The augmented MDP of `artifact`'s task `root` over `env`; the spec's vars bind to the
    /// environment's observation by name.
    pub fn new(env: E, artifact: &Artifact, root: usize, settings: Settings) -> Result<Mdp<E>> {
        let names = env.observation_names();
        let var_obs = artifact
            .vars
            .iter()
            .map(|v| {
                names.iter().position(|n| n == v).ok_or_else(|| {
                    Error::new(
                        ErrorKind::Usage,
                        format!("the environment has no observation `{v}`"),
                    )
                    .with_help(format!("its observation is {}", names.join(", ")))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let tasks = artifact.automata();
        let order = task_order(&tasks, root);
        let mut position = vec![usize::MAX; tasks.len()];
        for (i, &t) in order.iter().enumerate() {
            position[t] = i;
        }
        let hierarchical = tasks[root].atoms.iter().any(|a| matches!(a, Atom::Task(_)));
        let radix: Vec<u64> = order.iter().map(|&t| tasks[t].automaton.len() as u64).collect();
        let too_large = |what: String| {
            Error::new(ErrorKind::TooLarge, what)
                .with_help("train on its flat composition (`tlc compile --flat`)")
        };
        let Some(tuples) = radix.iter().try_fold(1u64, |p, &r| p.checked_mul(r)) else {
            return Err(too_large(format!(
                "the automata of task `{}` have more state combinations than 2^64",
                artifact.tasks[root].name
            )));
        };
        let n = order.len();
        let preds = artifact.preds.len();
        let row_of = match env.state_count() {
            Some(c) if c.checked_mul(preds).is_some_and(|v| v <= MAX_CACHED_VALUES) => {
                vec![NO_ROW; c]
            }
            _ => Vec::new(),
        };
        let values = Values {
            program: Program::new(&artifact.preds, &var_obs),
            rho: if row_of.is_empty() { vec![0.0; 2 * preds] } else { Vec::new() },
            letters: if row_of.is_empty() { vec![0; n] } else { Vec::new() },
            row_of,
            row: 0,
            holds: Bits::new(preds),
        };
        let stays = Stays {
            tuples: tuples as usize,
            rows: if values.row_of.is_empty() { 0 } else { MAX_STAYS / tuples as usize },
            steps: Vec::new(),
        };
        let automata = Automata::new(&tasks, &order, &position);
        let distance: Vec<Vec<u32>> = order.iter().map(|&t| distances(&tasks[t])).collect();
        let lowest_reward = if hierarchical { settings.w } else { 1.0 } * settings.rho_max;
        let trap_reward = -(lowest_reward * settings.effective_horizon() + 1.0);
        if !trap_reward.is_finite() {
            return Err(Error::new(
                ErrorKind::Usage,
                "the trap's penalty is unbounded: no horizon and a discount of 1",
            )
            .with_help("set a horizon, or a discount below 1"));
        }
        let mut phi_bound = settings.w * settings.rho_max;
        if let Reward::Progress { .. } = settings.reward {
            phi_bound += distance
                .iter()
                .map(|d| f64::from(d.iter().copied().max().unwrap_or(0)))
                .sum::<f64>();
        }
        let trap_potential = -(phi_bound + 1.0);
        let root_task = &tasks[root];
        let progress = if hierarchical {
            Vec::new()
        } else {
            (0..root_task.automaton.len() as u32)
                .map(|q| {
                    DenseGuard::new(&root_task.automaton.progress_guard(q), |bit| {
                        match root_task.atoms[bit] {
                            Atom::Pred(p) => p,
                            Atom::Task(_) => unreachable!("a flat root reads predicates"),
                        }
                    })
                })
                .collect()
        };
        let mut pred_obs: Vec<Vec<usize>> = artifact
            .preds
            .iter()
            .map(|p| p.vars().iter().map(|v| var_obs[v.index()]).collect())
            .collect();
        for reads in &mut pred_obs {
            reads.sort_unstable();
            reads.dedup();
        }
        Ok(Mdp {
            progress,
            env,
            preds: artifact.preds.clone(),
            var_obs,
            pred_obs,
            accepts: Bits::new(n),
            automata,
            values,
            stays,
            tasks,
            order,
            position,
            states: vec![0; n],
            previous: vec![0; n],
            settled: false,
            settled_on: vec![0; n],
            hierarchical,
            dense: Arc::new(DenseGuards {
                table: if tuples <= MAX_DENSE_TABLE {
                    (0..tuples).map(|_| OnceLock::new()).collect()
                } else {
                    Vec::new()
                },
                map: Mutex::default(),
            }),
            dense_seen: FxHashMap::default(),
            radix,
            key: 0,
            previous_key: 0,
            potential: 0.0,
            distance,
            settings,
            failed: vec![false; n],
            failed_cache: FxHashMap::default(),
            lowest_reward: -lowest_reward,
            trap_reward,
            trap_potential,
            steps: 0,
        })
    }
}
