//! Issue 14, row 1: failing never pays. On a task with an avoid region
//! (`fixtures/specs/avoid.tl`: visit A, then B, never touching the wall C before A), the
//! optimal policy of every reward, computed exactly by value iteration on the grid's augmented
//! MDP (cells × automaton states; deterministic), reaches acceptance from every start from
//! which acceptance is reachable; and entering the trap is worth less than any other return.

use std::collections::HashMap;

use rand::rngs::StdRng;
use rand::SeedableRng;
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::grid::{Grid, ACTIONS};
use tlc::runtime::learn::qlearn;
use tlc::runtime::mdp::{Mdp, Reward, Settings};
use tlc::span::Source;

const GAMMA: f64 = 0.99;

fn artifact(path: &str) -> Artifact {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let text = std::fs::read_to_string(&full)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", full.display()));
    let spec = tlc::load_spec(&Source::new(path, text.as_str()), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap()
}

fn mdp(art: &Artifact, settings: Settings) -> Mdp<Grid> {
    let regions = tlc::runtime::run::grid::grid_regions(art, 9);
    let grid = Grid::new(9, |x, y| {
        let c = (y as i64 * 9 + x as i64) as usize;
        regions.iter().all(|r| !r.cells[c])
    });
    Mdp::new(grid, art, art.root.index(), settings).unwrap()
}

type Key = ((i64, i64), Vec<u32>);

/// One deterministic step of the augmented MDP: reward, whether it ended (terminated), whether
/// the root accepts, the next state.
fn step(
    m: &mut Mdp<Grid>,
    (cell, states): &Key,
    a: usize,
    rng: &mut StdRng,
) -> (f64, bool, bool, Key) {
    m.reset_with(|g| g.set_cell(cell.0, cell.1));
    m.set_automaton_states(states);
    let t = m.step(&a, rng);
    (t.reward, t.end.terminated, t.success, (m.env().cell(), m.automaton_states().to_vec()))
}

/// How a greedy episode ended.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Outcome {
    Accepted,
    Trap,
    /// Still going at the horizon: the policy hovers.
    Horizon,
}

/// The optimal greedy policy by value iteration (γ = 0.99, no horizon: the target Q-learning
/// estimates, which bootstraps at truncation), then each start's greedy episode within the
/// horizon: (start, success, shortest).
fn optimal_policy_outcomes(
    m: &mut Mdp<Grid>,
    horizon: usize,
) -> Vec<((i64, i64), Outcome, Option<usize>)> {
    let x = explicit(m);
    let q = |v: &[f64], s: usize, a: usize| {
        let (r, j, _) = x.edges[s][a];
        r + j.map_or(0.0, |j| GAMMA * v[j])
    };
    let mut v = vec![0.0f64; x.keys.len()];
    for _ in 0..100_000 {
        let mut change = 0.0f64;
        for s in 0..v.len() {
            let best = (0..ACTIONS).map(|a| q(&v, s, a)).fold(f64::NEG_INFINITY, f64::max);
            change = change.max((best - v[s]).abs());
            v[s] = best;
        }
        if change < 1e-10 {
            break;
        }
    }
    let greedy = |s: usize| {
        (0..ACTIONS).fold(0, |b, a| if q(&v, s, a) > q(&v, s, b) + 1e-9 { a } else { b })
    };
    let mut rng = StdRng::seed_from_u64(0);
    let starts = m.env().starts().to_vec();
    starts
        .iter()
        .enumerate()
        .map(|(i, &start)| {
            // the starts are the first states of `explicit`, in order
            assert_eq!(x.keys[i].0, start);
            let mut s = i;
            let mut outcome = Outcome::Horizon;
            for _ in 0..horizon {
                match x.edges[s][greedy(s)] {
                    (_, Some(j), _) => s = j,
                    (_, None, trapped) => {
                        outcome = if trapped { Outcome::Trap } else { Outcome::Accepted };
                        break;
                    }
                }
            }
            let index = (start.1 * m.env().size() + start.0) as usize;
            (start, outcome, qlearn::shortest(m, index, &mut rng))
        })
        .collect()
}

/// The explicit MDP: every state reachable from a start, and for each action (reward, next
/// state or `None` when the step ends the episode, whether it entered the root's trap).
struct Explicit {
    keys: Vec<Key>,
    edges: Vec<[(f64, Option<usize>, bool); ACTIONS]>,
}

fn explicit(m: &mut Mdp<Grid>) -> Explicit {
    let mut rng = StdRng::seed_from_u64(0);
    let starts = m.env().starts().to_vec();
    let mut index: HashMap<Key, usize> = HashMap::new();
    let mut keys: Vec<Key> = Vec::new();
    for &s in &starts {
        m.reset_with(|g| g.set_cell(s.0, s.1));
        let k = (s, m.automaton_states().to_vec());
        if index.insert(k.clone(), keys.len()).is_none() {
            keys.push(k);
        }
    }
    let mut edges = Vec::new();
    let mut i = 0;
    while i < keys.len() {
        let key = keys[i].clone();
        let mut row = [(0.0, None, false); ACTIONS];
        for (a, slot) in row.iter_mut().enumerate() {
            let (r, end, ok, next) = step(m, &key, a, &mut rng);
            let j = (!end).then(|| {
                *index.entry(next.clone()).or_insert_with(|| {
                    keys.push(next);
                    keys.len() - 1
                })
            });
            *slot = (r, j, end && !ok);
        }
        edges.push(row);
        i += 1;
    }
    Explicit { keys, edges }
}

/// Entering the trap is worth less than the worst return of any other action: W, the least
/// return over all policies (value iteration with min), satisfies r(s, trap) < r(s, a) +
/// γ·W(s') for every other action a.
#[test]
fn entering_the_trap_is_the_worst_return_under_every_reward() {
    for (spec, (name, reward)) in specs().into_iter().flat_map(|s| rewards().map(|r| (s, r))) {
        let art = artifact(spec);
        let name = format!("{spec}: {name}");
        for settings in variants(reward) {
            let mut m = mdp(&art, settings);
            let x = explicit(&mut m);
            let mut w = vec![0.0f64; x.keys.len()];
            for _ in 0..100_000 {
                let mut change = 0.0f64;
                for s in 0..w.len() {
                    let worst = x.edges[s]
                        .iter()
                        .map(|&(r, j, _)| r + j.map_or(0.0, |j| GAMMA * w[j]))
                        .fold(f64::INFINITY, f64::min);
                    change = change.max((worst - w[s]).abs());
                    w[s] = worst;
                }
                if change < 1e-10 {
                    break;
                }
            }
            let mut trap_steps = 0;
            for (s, row) in x.edges.iter().enumerate() {
                for &(r_trap, _, trapped) in row.iter().filter(|e| e.2) {
                    assert!(trapped);
                    trap_steps += 1;
                    for &(r, j, _) in row.iter().filter(|e| !e.2) {
                        let other = r + j.map_or(0.0, |j| GAMMA * w[j]);
                        assert!(
                            r_trap < other,
                            "{name} {settings:?} at {:?}: the trap pays {r_trap}, another action at worst {other}",
                            x.keys[s]
                        );
                    }
                }
            }
            assert!(trap_steps > 0, "the avoid task has a trap next to some state");
        }
    }
}

/// The avoid task, flat, as a hierarchy whose root has the trap, and as one whose sub-task has
/// it (the root then fails without a trap of its own).
fn specs() -> [&'static str; 3] {
    [
        "fixtures/specs/avoid.tl",
        "fixtures/specs/avoid_hierarchical.tl",
        "fixtures/specs/avoid_child.tl",
    ]
}

fn rewards() -> [(&'static str, Reward); 4] {
    [
        ("paper", Reward::Paper),
        ("potential", Reward::Potential { gamma: GAMMA }),
        ("acceptance", Reward::Acceptance { gamma: GAMMA }),
        ("progress", Reward::Progress { gamma: GAMMA }),
    ]
}

/// The settings tried: the defaults, and a small ρ_max and a large w (where a trap that pays
/// less than the rest of the episode is easiest to miss).
fn variants(reward: Reward) -> Vec<Settings> {
    let d = Settings { reward, ..Settings::default() };
    vec![d, Settings { rho_max: 1.0, ..d }, Settings { w: 1.0, rho_max: 2.0, ..d }]
}

/// From every start that can accept, the optimal policy of every reward never ends in the trap
/// and, but for one case, reaches acceptance. The exception is not the trap: on the
/// hierarchies with the paper's reward at its defaults (w 0.2, ρ_max 100), the optimum hovers
/// next to a region from some starts, as equation 11 allows (README: hovering can beat
/// finishing): on avoid_hierarchical.tl from every start (from (0, 0) hovering is worth
/// −0.1/(1 − γ) = −10, and entering A, then going round the wall to B, −13.4), on
/// avoid_child.tl from 1 of 64. Its failures are checked to be exactly that case, so the test
/// fails when another appears.
#[test]
fn every_rewards_optimal_policy_reaches_acceptance_on_the_avoid_task() {
    let mut failures = Vec::new();
    let mut hovering = Vec::new();
    for (spec, (name, reward)) in specs().into_iter().flat_map(|s| rewards().map(|r| (s, r))) {
        let art = artifact(spec);
        let label = format!("{spec}: {name}");
        for settings in variants(reward) {
            let label = format!("{label} (w {}, rho_max {})", settings.w, settings.rho_max);
            let mut m = mdp(&art, settings);
            let outcomes = optimal_policy_outcomes(&mut m, settings.horizon);
            let reachable: Vec<_> = outcomes.iter().filter(|o| o.2.is_some()).collect();
            let reached = reachable.iter().filter(|o| o.1 == Outcome::Accepted).count();
            eprintln!(
                "{label}: optimal policy reaches acceptance from {reached} of {} starts",
                reachable.len()
            );
            for o in reachable {
                match o.1 {
                    Outcome::Accepted => {}
                    Outcome::Trap => {
                        failures.push(format!("{label}: into the trap from {:?}", o.0))
                    }
                    Outcome::Horizon => hovering.push((spec, name, settings, o.0)),
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
    let known = |&(spec, name, settings, _): &(&str, &str, Settings, (i64, i64))| {
        !spec.ends_with("/avoid.tl")
            && name == "paper"
            && settings == Settings { reward: Reward::Paper, ..Settings::default() }
    };
    let unknown: Vec<_> = hovering.iter().filter(|h| !known(h)).collect();
    assert!(unknown.is_empty(), "optimal policies that hover: {unknown:?}");
}
