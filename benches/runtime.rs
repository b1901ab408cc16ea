//! The learning runtime's hot paths (issue 5): the 1.5×10⁵ Q-learning updates of the paper's
//! grid protocol, and one step of an augmented MDP (environment, predicates, automata and
//! reward), flat and hierarchical, on the grid and on a particle-sized artifact (the paper's
//! particle task: 7 predicates over 18 observations, 4 automata). The particle-sized steps
//! replay recorded observations, so they time the automata and the reward, not the dynamics.
//! The goal is tens of nanoseconds for a grid step, with no allocation on the step path (a
//! test, `tests/step_alloc.rs`, counts them), and as fast with 40 predicates (nothing of size
//! 2^predicates is read).
//!
//! Run: `cargo bench --bench runtime`.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::grid::{Grid, ACTIONS};
use tlc::runtime::env::{ActionSpace, Env};
use tlc::runtime::learn::qlearn::{self, QConfig};
use tlc::runtime::mdp::{Mdp, Reward, Settings};
use tlc::span::Source;

fn artifact(file: &str, flat: bool) -> Artifact {
    let path = format!("{}/fixtures/specs/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let spec = tlc::load_spec(&Source::new(file, text.as_str()), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), flat, DEFAULT_MAX_STATES).unwrap()
}

fn grid_mdp(flat: bool) -> Mdp<Grid> {
    let art = artifact("grid.tl", flat);
    let grid = Grid::new(9, |x, y| (x + y) as i64 % 3 == 1);
    Mdp::new(grid, &art, art.root.index(), Settings::default()).unwrap()
}

/// The grid with 40 one-cell regions (`fixtures/specs/forty.tl`), whose automata read 40
/// predicates; episodes start on the cells no region covers.
fn forty_mdp(flat: bool) -> Mdp<Grid> {
    let art = artifact("forty.tl", flat);
    let grid = Grid::new(9, |x, y| (x + y) as i64 % 2 == 1);
    Mdp::new(grid, &art, art.root.index(), Settings::default()).unwrap()
}

/// An environment that replays recorded observations (the particle task's 18 components).
struct Replay {
    names: Vec<String>,
    frames: Vec<Vec<f64>>,
    at: usize,
}

impl Env for Replay {
    type Action = ();
    fn observation_names(&self) -> &[String] {
        &self.names
    }
    fn observation(&self) -> &[f64] {
        &self.frames[self.at]
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(1)
    }
    fn reset(&mut self, _: &mut StdRng) {}
    fn step(&mut self, _: &(), _: &mut StdRng) {
        self.at = (self.at + 1) % self.frames.len();
    }
}

fn particle_mdp(flat: bool) -> Mdp<Replay> {
    let art = artifact("particle.tl", flat);
    let mut rng = StdRng::seed_from_u64(1);
    // sub-region centres fixed, the agent wandering over the arena
    let centres: Vec<f64> = (0..14).map(|_| rng.gen_range(-0.7..0.7)).collect();
    let frames = (0..4096)
        .map(|i| {
            let t = i as f64 * 0.01;
            let mut f = vec![(t * 1.3).sin(), (t * 0.7).cos(), 0.1, -0.1];
            f.extend(&centres);
            f
        })
        .collect();
    let names = art.vars.clone();
    let env = Replay { names, frames, at: 0 };
    let settings = Settings { horizon: 150, ..Settings::default() };
    Mdp::new(env, &art, art.root.index(), settings).unwrap()
}

fn q_learning(c: &mut Criterion) {
    let mut group = c.benchmark_group("q-learning");
    group.sample_size(20);
    for flat in [false, true] {
        let name = if flat { "1.5e5 updates, flat" } else { "1.5e5 updates, hierarchical" };
        let mut mdp = grid_mdp(flat);
        group.bench_function(name, |b| {
            b.iter(|| qlearn::train(&mut mdp, &QConfig::default(), 0, |_| {}, |_| {}).unwrap())
        });
    }
    group.finish();
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("augmented step");
    for reward in [Reward::Paper, Reward::Potential { gamma: 0.99 }] {
        let tag = if reward == Reward::Paper { "paper" } else { "potential" };
        for flat in [false, true] {
            let kind = if flat { "flat" } else { "hierarchical" };
            let mut rng = StdRng::seed_from_u64(0);
            let actions: Vec<usize> = (0..4096).map(|_| rng.gen_range(0..ACTIONS)).collect();
            let grids = [("grid", grid_mdp(flat)), ("grid with 40 predicates", forty_mdp(flat))];
            for (world, mut mdp) in grids {
                if world != "grid" && reward != Reward::Paper {
                    continue;
                }
                mdp.reset(&mut rng);
                let mut i = 0;
                group.bench_function(format!("{world}, {kind}, {tag}"), |b| {
                    b.iter(|| {
                        i = (i + 1) & 4095;
                        let t = mdp.step(&actions[i], &mut rng);
                        if t.end.terminated || t.end.truncated {
                            mdp.reset(&mut rng);
                        }
                        t.reward
                    })
                });
            }
            let mut mdp = particle_mdp(flat);
            mdp.reset(&mut rng);
            group.bench_function(format!("particle-sized, {kind}, {tag}"), |b| {
                b.iter(|| {
                    let t = mdp.step(&(), &mut rng);
                    if t.end.terminated || t.end.truncated {
                        mdp.reset(&mut rng);
                    }
                    t.reward
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, q_learning, steps);
criterion_main!(benches);
