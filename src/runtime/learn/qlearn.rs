//! Tabular Q-learning on the augmented MDP of any finite environment ([`FiniteEnv`] with
//! discrete actions; SPEC 9): γ 0.99, learning rate 0.03, ε-greedy with ε linear from 1.0 to
//! 0.1 over 2×10⁵ steps, 1.5×10⁵ update steps, Q initialised to 0, greedy evaluation. A
//! state is the environment's state index and the automaton states.

use std::collections::{HashMap, VecDeque};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::{mean_std, MetricsRow};
use crate::error::{Error, ErrorKind, Result};
use crate::runtime::env::{ActionSpace, Env, FiniteEnv};
use crate::runtime::mdp::{Mdp, Transition};

/// Q-learning settings (the paper's values are the defaults).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QConfig {
    /// Discount γ.
    pub gamma: f64,
    /// Learning rate.
    pub learning_rate: f64,
    /// ε at the start.
    pub epsilon_start: f64,
    /// ε at the end of the schedule.
    pub epsilon_end: f64,
    /// Steps over which ε falls linearly.
    pub epsilon_steps: u64,
    /// Update steps in all.
    pub updates: u64,
    /// Updates between two rows of metrics.
    pub log_every: u64,
    /// The value every Q-value starts at (the paper: 0). A value above every return
    /// ("optimism in the face of uncertainty") makes the greedy policy try each action until
    /// its value is learned; see configs/grid-shortest.toml.
    pub initial: f64,
}

impl Default for QConfig {
    fn default() -> Self {
        QConfig {
            gamma: 0.99,
            learning_rate: 0.03,
            epsilon_start: 1.0,
            epsilon_end: 0.1,
            epsilon_steps: 200_000,
            updates: 150_000,
            log_every: 5_000,
            initial: 0.0,
        }
    }
}

impl QConfig {
    /// Checks every value's range.
    pub fn check(&self) -> Result<()> {
        let bad =
            |field: &str, why: &str| Err(Error::new(ErrorKind::Usage, format!("q.{field}: {why}")));
        if !(0.0..=1.0).contains(&self.gamma) {
            return bad("gamma", "must be in [0, 1]");
        }
        if !(self.learning_rate > 0.0 && self.learning_rate <= 1.0) {
            return bad("learning_rate", "must be in (0, 1]");
        }
        for (f, v) in [("epsilon_start", self.epsilon_start), ("epsilon_end", self.epsilon_end)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(f, "must be in [0, 1]");
            }
        }
        if !self.initial.is_finite() {
            return bad("initial", "must be a finite number");
        }
        // each named by itself, so that the config reader puts the caret on its line
        for (f, v) in [
            ("updates", self.updates),
            ("log_every", self.log_every),
            ("epsilon_steps", self.epsilon_steps),
        ] {
            if v == 0 {
                return bad(f, "must be positive");
            }
        }
        Ok(())
    }

    /// ε after `step` steps.
    pub fn epsilon(&self, step: u64) -> f64 {
        let f = (step as f64 / self.epsilon_steps as f64).min(1.0);
        self.epsilon_start + (self.epsilon_end - self.epsilon_start) * f
    }
}

/// A Q-table over environment states × automaton states.
#[derive(Clone, Debug, PartialEq)]
pub struct QTable {
    env_states: usize,
    actions: usize,
    radix: Vec<usize>,
    /// `actions` values per state, state by state.
    values: Vec<f64>,
}

impl QTable {
    /// A table whose every value is `value`, for `env_states` environment states, `actions`
    /// actions and automata of the given sizes.
    pub fn filled(
        env_states: usize,
        actions: usize,
        automaton_sizes: &[usize],
        value: f64,
    ) -> QTable {
        let states = env_states * automaton_sizes.iter().product::<usize>();
        QTable {
            env_states,
            actions,
            radix: automaton_sizes.to_vec(),
            values: vec![value; states * actions],
        }
    }

    /// The index of a state: the automaton states in mixed radix, then the environment's.
    #[inline]
    pub fn index(&self, env_state: usize, automata: &[u32]) -> usize {
        let mut i = 0;
        for (&q, &r) in automata.iter().zip(&self.radix) {
            i = i * r + q as usize;
        }
        i * self.env_states + env_state
    }

    /// The number of actions.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// The values of a state, one per action.
    #[inline]
    pub fn values(&self, state: usize) -> &[f64] {
        &self.values[state * self.actions..(state + 1) * self.actions]
    }

    /// The table as JSON: `fields` (what the environment says of itself), the automaton
    /// radices, and one row of action values per state.
    pub fn to_json(&self, fields: &[(&str, serde_json::Value)]) -> String {
        let mut json = serde_json::Map::new();
        for (k, v) in fields {
            json.insert(k.to_string(), v.clone());
        }
        json.insert("automaton_sizes".into(), serde_json::json!(self.radix));
        let rows: Vec<&[f64]> = self.values.chunks(self.actions).collect();
        json.insert("values".into(), serde_json::json!(rows));
        format!("{}\n", serde_json::Value::Object(json))
    }

    /// The greedy action (the first of equal values).
    pub fn greedy(&self, state: usize) -> usize {
        let v = self.values(state);
        (0..self.actions).fold(0, |best, a| if v[a] > v[best] { a } else { best })
    }
}

/// One training step, as [`train`] shows it to its observer.
#[derive(Clone, Copy, Debug)]
pub struct StepView<'a> {
    /// The episode, from 0.
    pub episode: u64,
    /// The step within the episode, from 1.
    pub step: u64,
    /// The action taken.
    pub action: usize,
    /// The environment's state reached (its index).
    pub state: usize,
    /// The automaton states before the step (children first, the root last).
    pub before: &'a [u32],
    /// The automaton states after it.
    pub after: &'a [u32],
    /// The reward and how the step ended.
    pub transition: &'a Transition,
}

/// The number of actions of a finite environment, or an error naming what tabular learning
/// needs.
pub fn action_count<E: Env>(env: &E) -> Result<usize> {
    let refuse = |why: &str| {
        Err(Error::new(ErrorKind::Usage, format!("tabular Q-learning needs {why}"))
            .with_help("learn a continuous world with PPO (--learner ppo)"))
    };
    if env.state_count().is_none() {
        return refuse("an environment with finitely many states");
    }
    match env.action_space() {
        ActionSpace::Discrete(n) if n > 0 => Ok(n),
        ActionSpace::Discrete(_) => refuse("at least one action"),
        ActionSpace::Box { .. } => refuse("discrete actions"),
    }
}

/// Trains a Q-table with ε-greedy exploration; `on_step` sees every step, `progress` every
/// metrics row.
pub fn train<E: FiniteEnv<Action = usize>>(
    mdp: &mut Mdp<E>,
    config: &QConfig,
    seed: u64,
    on_step: impl FnMut(&StepView),
    progress: impl FnMut(&MetricsRow),
) -> Result<(QTable, Vec<MetricsRow>)> {
    config.check()?;
    // the grid's five actions get loops the compiler unrolls (a table of any width cost 30%
    // more instructions per update)
    match action_count(mdp.env())? {
        5 => train_with(mdp, Fixed::<5>, config, seed, on_step, progress),
        n => train_with(mdp, Dynamic(n), config, seed, on_step, progress),
    }
}

/// A number of actions, known when the code is compiled or only when it runs.
trait Width: Copy {
    fn get(self) -> usize;
}

#[derive(Clone, Copy)]
struct Fixed<const N: usize>;

impl<const N: usize> Width for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

#[derive(Clone, Copy)]
struct Dynamic(usize);

impl Width for Dynamic {
    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }
}

fn train_with<E: FiniteEnv<Action = usize>>(
    mdp: &mut Mdp<E>,
    width: impl Width,
    config: &QConfig,
    seed: u64,
    mut on_step: impl FnMut(&StepView),
    mut progress: impl FnMut(&MetricsRow),
) -> Result<(QTable, Vec<MetricsRow>)> {
    let actions = width.get();
    // loops of `width.get()` rounds, which the compiler unrolls when the width is fixed
    let best_of = |values: &[f64], state: usize| {
        let at = state * width.get();
        (0..width.get()).fold(f64::NEG_INFINITY, |m, a| m.max(values[at + a]))
    };
    let env_states = mdp.env().state_count().expect("checked by action_count");
    let mut rng = StdRng::seed_from_u64(seed);
    let mut q = QTable::filled(env_states, actions, &mdp.automaton_sizes(), config.initial);
    let mut rows = Vec::new();
    let (mut lengths, mut returns, mut successes) = (Vec::new(), Vec::new(), 0usize);
    mdp.reset(&mut rng);
    let (mut length, mut ret, mut episode) = (0u64, 0.0, 0u64);
    let mut state = q.index(mdp.env().state_index(), mdp.automaton_states());
    for update in 1..=config.updates {
        let action = if rng.gen::<f64>() < config.epsilon(update - 1) {
            rng.gen_range(0..actions)
        } else {
            // ties broken at random while learning
            let best = best_of(&q.values, state);
            let at = state * width.get();
            let v = |a: usize| q.values[at + a];
            let ties = (0..width.get()).filter(|&a| v(a) == best).count();
            let k = rng.gen_range(0..ties);
            (0..width.get()).filter(|&a| v(a) == best).nth(k).expect("k < ties")
        };
        let t = mdp.step(&action, &mut rng);
        on_step(&StepView {
            episode,
            step: length + 1,
            action,
            state: mdp.env().state_index(),
            before: mdp.previous_automaton_states(),
            after: mdp.automaton_states(),
            transition: &t,
        });
        let next = q.index(mdp.env().state_index(), mdp.automaton_states());
        let target = if t.end.terminated {
            t.reward
        } else {
            t.reward + config.gamma * best_of(&q.values, next)
        };
        let cell = &mut q.values[state * width.get() + action];
        *cell += config.learning_rate * (target - *cell);
        if !cell.is_finite() {
            return Err(Error::new(
                ErrorKind::Internal,
                format!("a Q-value became {cell} at update {update}"),
            ));
        }
        length += 1;
        ret += t.reward;
        state = next;
        if t.end.terminated || t.end.truncated {
            lengths.push(length as f64);
            returns.push(ret);
            successes += usize::from(t.success);
            mdp.reset(&mut rng);
            state = q.index(mdp.env().state_index(), mdp.automaton_states());
            (length, ret) = (0, 0.0);
            episode += 1;
        }
        if update % config.log_every == 0 {
            let (lm, ls) = mean_std(&lengths);
            let row = MetricsRow {
                updates: update,
                env_steps: update,
                episodes: lengths.len(),
                episode_length_mean: lm,
                episode_length_std: ls,
                success_fraction: if lengths.is_empty() {
                    f64::NAN
                } else {
                    successes as f64 / lengths.len() as f64
                },
                mean_return: mean_std(&returns).0,
            };
            progress(&row);
            rows.push(row);
            lengths.clear();
            returns.clear();
            successes = 0;
        }
    }
    Ok((q, rows))
}

/// The outcome of one greedy episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// The start (the environment's state index).
    pub start: usize,
    /// Whether the root accepted.
    pub success: bool,
    /// Steps taken.
    pub length: usize,
    /// The shortest satisfying episode from the same start, if there is one.
    pub optimal: Option<usize>,
    /// The states visited and the automaton states there, the start included, up to the first
    /// state visited twice (included): from there the greedy policy, deterministic on a
    /// deterministic grid, repeats the same cycle until the horizon. So the path is never
    /// longer than the number of states, whatever the horizon (issue 14: all of a 10⁶-step
    /// horizon was kept).
    pub path: Vec<(usize, Vec<u32>)>,
}

/// Runs the greedy policy from `start`. A state reached twice means the policy cycles: the
/// episode is a failure of the horizon's length, found without stepping to the horizon.
pub fn greedy_episode<E: FiniteEnv<Action = usize>>(
    mdp: &mut Mdp<E>,
    q: &QTable,
    start: usize,
    rng: &mut StdRng,
) -> Episode {
    let end = mdp.reset_with(|e| e.set_state_index(start));
    let mut path = vec![(start, mdp.automaton_states().to_vec())];
    let mut seen: std::collections::HashSet<usize> =
        std::collections::HashSet::from([q.index(start, mdp.automaton_states())]);
    let mut length = 0;
    let success = if end.terminated {
        mdp.root_accepts()
    } else {
        loop {
            let a = q.greedy(q.index(mdp.env().state_index(), mdp.automaton_states()));
            let t = mdp.step(&a, rng);
            length += 1;
            let cell = mdp.env().state_index();
            path.push((cell, mdp.automaton_states().to_vec()));
            if t.end.terminated || t.end.truncated {
                break t.success;
            }
            if !seen.insert(q.index(cell, mdp.automaton_states())) {
                length = mdp.horizon();
                break false;
            }
        }
    };
    let optimal = if mdp.env().is_deterministic() { shortest(mdp, start, rng) } else { None };
    Episode { start, success, length, optimal, path }
}

/// The fewest steps from `start` to the root's acceptance, by breadth-first search over
/// environment states × automaton states (for a deterministic environment).
pub fn shortest<E: FiniteEnv<Action = usize>>(
    mdp: &mut Mdp<E>,
    start: usize,
    rng: &mut StdRng,
) -> Option<usize> {
    let actions = action_count(mdp.env()).ok()?;
    mdp.reset_with(|e| e.set_state_index(start));
    let first = (start, mdp.automaton_states().to_vec());
    let mut seen: HashMap<(usize, Vec<u32>), usize> = HashMap::from([(first.clone(), 0)]);
    let mut queue = VecDeque::from([first]);
    while let Some((cell, states)) = queue.pop_front() {
        let depth = seen[&(cell, states.clone())];
        for a in 0..actions {
            mdp.reset_with(|e| e.set_state_index(cell));
            mdp.set_automaton_states(&states);
            let t = mdp.step(&a, rng);
            if t.success {
                return Some(depth + 1);
            }
            if t.end.terminated {
                continue;
            }
            let key = (mdp.env().state_index(), mdp.automaton_states().to_vec());
            if !seen.contains_key(&key) {
                seen.insert(key.clone(), depth + 1);
                queue.push_back(key);
            }
        }
    }
    None
}
