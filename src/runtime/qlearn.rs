//! Tabular Q-learning on the grid's augmented MDP (SPEC 9): γ 0.99, learning rate 0.03,
//! ε-greedy with ε linear from 1.0 to 0.1 over 2×10⁵ steps, 1.5×10⁵ update steps, Q
//! initialised to 0, greedy evaluation. A state is the cell and the automaton states.

use std::collections::{HashMap, VecDeque};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::grid::{Grid, ACTIONS};
use super::mdp::{Mdp, Transition};
use crate::error::{Error, ErrorKind, Result};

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
        if self.updates == 0 || self.log_every == 0 || self.epsilon_steps == 0 {
            return bad("updates", "updates, log_every and epsilon_steps must be positive");
        }
        Ok(())
    }

    /// ε after `step` steps.
    pub fn epsilon(&self, step: u64) -> f64 {
        let f = (step as f64 / self.epsilon_steps as f64).min(1.0);
        self.epsilon_start + (self.epsilon_end - self.epsilon_start) * f
    }
}

/// A Q-table over cells × automaton states.
#[derive(Clone, Debug, PartialEq)]
pub struct QTable {
    size: usize,
    radix: Vec<usize>,
    values: Vec<[f64; ACTIONS]>,
}

impl QTable {
    /// A zero table for a grid of side `size` and automata of the given sizes.
    pub fn new(size: usize, automaton_sizes: &[usize]) -> QTable {
        QTable::filled(size, automaton_sizes, 0.0)
    }

    /// A table whose every value is `value`.
    pub fn filled(size: usize, automaton_sizes: &[usize], value: f64) -> QTable {
        let states = size * size * automaton_sizes.iter().product::<usize>();
        QTable { size, radix: automaton_sizes.to_vec(), values: vec![[value; ACTIONS]; states] }
    }

    /// The index of a state.
    pub fn index(&self, (x, y): (i64, i64), automata: &[u32]) -> usize {
        let mut i = 0;
        for (&q, &r) in automata.iter().zip(&self.radix) {
            i = i * r + q as usize;
        }
        i * self.size * self.size + y as usize * self.size + x as usize
    }

    /// The values of a state.
    pub fn values(&self, state: usize) -> &[f64; ACTIONS] {
        &self.values[state]
    }

    /// The table as JSON: the automaton radices, the grid size, and one row of action values
    /// per state.
    pub fn to_json(&self) -> String {
        let json = serde_json::json!({ "size": self.size, "automaton_sizes": self.radix, "values": self.values });
        format!("{json}\n")
    }

    /// The greedy action (the first of equal values).
    pub fn greedy(&self, state: usize) -> usize {
        let v = &self.values[state];
        (0..ACTIONS).fold(0, |best, a| if v[a] > v[best] { a } else { best })
    }
}

/// One row of metrics: the episodes that ended in the last `log_every` updates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricsRow {
    /// Policy updates so far.
    pub updates: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Episodes that ended in this window.
    pub episodes: usize,
    /// Their mean length.
    pub episode_length_mean: f64,
    /// Its standard deviation.
    pub episode_length_std: f64,
    /// The fraction that succeeded.
    pub success_fraction: f64,
    /// Their mean return.
    pub mean_return: f64,
}

impl MetricsRow {
    /// The CSV header of these columns (no newline).
    pub const CSV_HEADER: &'static str =
        "updates,env_steps,episodes,episode_length_mean,episode_length_std,success_fraction,mean_return";

    /// The row's CSV cells (no newline).
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{}",
            self.updates,
            self.env_steps,
            self.episodes,
            self.episode_length_mean,
            self.episode_length_std,
            self.success_fraction,
            self.mean_return
        )
    }
}

/// Mean and population standard deviation.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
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
    /// The cell reached.
    pub cell: (i64, i64),
    /// The automaton states before the step (children first, the root last).
    pub before: &'a [u32],
    /// The automaton states after it.
    pub after: &'a [u32],
    /// The reward and how the step ended.
    pub transition: &'a Transition,
}

/// Trains a Q-table with ε-greedy exploration; `on_step` sees every step, `progress` every
/// metrics row.
pub fn train(
    mdp: &mut Mdp<Grid>,
    config: &QConfig,
    seed: u64,
    mut on_step: impl FnMut(&StepView),
    mut progress: impl FnMut(&MetricsRow),
) -> Result<(QTable, Vec<MetricsRow>)> {
    config.check()?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut q = QTable::filled(mdp.env().size() as usize, &mdp.automaton_sizes(), config.initial);
    let mut rows = Vec::new();
    let (mut lengths, mut returns, mut successes) = (Vec::new(), Vec::new(), 0usize);
    mdp.reset(&mut rng);
    let (mut length, mut ret, mut episode) = (0u64, 0.0, 0u64);
    let mut state = q.index(mdp.env().cell(), mdp.automaton_states());
    for update in 1..=config.updates {
        let action = if rng.gen::<f64>() < config.epsilon(update - 1) {
            rng.gen_range(0..ACTIONS)
        } else {
            // ties broken at random while learning
            let v = &q.values[state];
            let best = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let ties = v.iter().filter(|&&x| x == best).count();
            let k = rng.gen_range(0..ties);
            (0..ACTIONS).filter(|&a| v[a] == best).nth(k).expect("k < ties")
        };
        let t = mdp.step(&action, &mut rng);
        on_step(&StepView {
            episode,
            step: length + 1,
            action,
            cell: mdp.env().cell(),
            before: mdp.previous_automaton_states(),
            after: mdp.automaton_states(),
            transition: &t,
        });
        let next = q.index(mdp.env().cell(), mdp.automaton_states());
        let target = if t.end.terminated {
            t.reward
        } else {
            t.reward
                + config.gamma * q.values[next].iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        };
        let cell = &mut q.values[state][action];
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
            state = q.index(mdp.env().cell(), mdp.automaton_states());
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
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Episode {
    /// The start cell.
    pub start: (i64, i64),
    /// Whether the root accepted.
    pub success: bool,
    /// Steps taken.
    pub length: usize,
    /// The shortest satisfying episode from the same start, if there is one.
    pub optimal: Option<usize>,
    /// The cells visited and the automaton states there, the start included, up to the first
    /// state visited twice (included): from there the greedy policy, deterministic on a
    /// deterministic grid, repeats the same cycle until the horizon. So the path is never
    /// longer than the number of states, whatever the horizon (issue 14: all of a 10⁶-step
    /// horizon was kept).
    #[serde(skip)]
    pub path: Vec<((i64, i64), Vec<u32>)>,
}

/// Runs the greedy policy from `start`. A state reached twice means the policy cycles: the
/// episode is a failure of the horizon's length, found without stepping to the horizon.
pub fn greedy_episode(
    mdp: &mut Mdp<Grid>,
    q: &QTable,
    start: (i64, i64),
    rng: &mut StdRng,
) -> Episode {
    let end = mdp.reset_with(|g| g.set_cell(start.0, start.1));
    let mut path = vec![(start, mdp.automaton_states().to_vec())];
    let mut seen: std::collections::HashSet<usize> =
        std::collections::HashSet::from([q.index(start, mdp.automaton_states())]);
    let mut length = 0;
    let success = if end.terminated {
        mdp.root_accepts()
    } else {
        loop {
            let a = q.greedy(q.index(mdp.env().cell(), mdp.automaton_states()));
            let t = mdp.step(&a, rng);
            length += 1;
            let cell = mdp.env().cell();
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
    Episode { start, success, length, optimal: shortest(mdp, start, rng), path }
}

/// The fewest steps from `start` to the root's acceptance, by breadth-first search over cells ×
/// automaton states (the grid is deterministic), within the horizon.
pub fn shortest(mdp: &mut Mdp<Grid>, start: (i64, i64), rng: &mut StdRng) -> Option<usize> {
    mdp.reset_with(|g| g.set_cell(start.0, start.1));
    let first = (start, mdp.automaton_states().to_vec());
    let mut seen: HashMap<((i64, i64), Vec<u32>), usize> = HashMap::from([(first.clone(), 0)]);
    let mut queue = VecDeque::from([first]);
    while let Some((cell, states)) = queue.pop_front() {
        let depth = seen[&(cell, states.clone())];
        for a in 0..ACTIONS {
            mdp.reset_with(|g| g.set_cell(cell.0, cell.1));
            mdp.set_automaton_states(&states);
            let t = mdp.step(&a, rng);
            if t.success {
                return Some(depth + 1);
            }
            if t.end.terminated {
                continue;
            }
            let key = (mdp.env().cell(), mdp.automaton_states().to_vec());
            if !seen.contains_key(&key) {
                seen.insert(key.clone(), depth + 1);
                queue.push_back(key);
            }
        }
    }
    None
}
