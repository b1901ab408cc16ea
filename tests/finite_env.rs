//! The learners are not tied to their worlds: tabular Q-learning on a finite environment of
//! the test's own (a ring of cells, not the grid), to the shortest satisfying episodes found by
//! search; and Q-learning refused, with a reason, on a continuous world.

use rand::rngs::StdRng;
use rand::Rng;
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::particle::Particle;
use tlc::runtime::env::{ActionSpace, Env, FiniteEnv};
use tlc::runtime::learn::qlearn::{self, QConfig};
use tlc::runtime::mdp::{Mdp, Reward, Settings};
use tlc::span::Source;

/// A ring of `n` cells: action 0 steps back, 1 forward, 2 stays. Episodes start in cells
/// 3..=5.
#[derive(Clone, Debug)]
struct Ring {
    n: usize,
    at: usize,
    names: Vec<String>,
    obs: [f64; 1],
}

impl Ring {
    fn new(n: usize) -> Ring {
        Ring { n, at: 0, names: vec!["pos".into()], obs: [0.0] }
    }

    fn put(&mut self, at: usize) {
        self.at = at;
        self.obs = [at as f64];
    }
}

impl Env for Ring {
    type Action = usize;

    fn observation_names(&self) -> &[String] {
        &self.names
    }

    fn observation(&self) -> &[f64] {
        &self.obs
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(3)
    }

    fn reset(&mut self, rng: &mut StdRng) {
        let at = rng.gen_range(3..=5);
        self.put(at);
    }

    fn step(&mut self, action: &usize, _rng: &mut StdRng) {
        let at = match action {
            0 => (self.at + self.n - 1) % self.n,
            1 => (self.at + 1) % self.n,
            _ => self.at,
        };
        self.put(at);
    }

    fn state_count(&self) -> Option<usize> {
        Some(self.n)
    }

    fn state_index(&self) -> usize {
        self.at
    }
}

impl FiniteEnv for Ring {
    fn set_state_index(&mut self, index: usize) {
        self.put(index);
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

/// Visit cell 9 and then cell 1, never passing cell 0 before reaching 9: the way forward
/// (3 → 9 → 1, through 0 only after 9) is the only way.
const SPEC: &str = "var pos;
pred nine = abs(pos - 9) < 0.5;
pred one = abs(pos - 1) < 0.5;
pred zero = pos < 0.5;
task main = !zero U (nine & F one);";

fn artifact() -> Artifact {
    let spec = tlc::load_spec(&Source::new("ring.tl", SPEC), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap()
}

#[test]
fn q_learning_learns_a_task_on_an_environment_of_its_own() {
    let art = artifact();
    let q = QConfig { learning_rate: 1.0, initial: 1.0, updates: 40_000, ..QConfig::default() };
    let settings = Settings {
        w: 0.0,
        horizon: 60,
        reward: Reward::Acceptance { gamma: q.gamma },
        ..Settings::default()
    };
    let mut mdp = Mdp::new(Ring::new(12), &art, art.root.index(), settings).unwrap();
    let (table, rows) = qlearn::train(&mut mdp, &q, 3, |_| {}, |_| {}).unwrap();
    assert_eq!(rows.len() as u64, q.updates / q.log_every);
    assert_eq!(rows.last().unwrap().env_steps, q.updates);
    let mut rng = <StdRng as rand::SeedableRng>::seed_from_u64(0);
    for start in 3..=5 {
        let e = qlearn::greedy_episode(&mut mdp, &table, start, &mut rng);
        // forward to 9, then forward through 0 to 1
        let shortest = (9 - start) + 4;
        assert_eq!(e.optimal, Some(shortest), "start {start}: the search's optimum");
        assert!(e.success, "start {start}: {e:?}");
        assert_eq!(e.length, shortest, "start {start}: {e:?}");
        assert!(e.path.iter().take_while(|(c, _)| *c != 9).all(|(c, _)| *c != 0));
    }
}

#[test]
fn q_learning_refuses_a_continuous_world_and_says_why() {
    let e = qlearn::action_count(&Particle::new(0.1).unwrap()).unwrap_err();
    assert!(e.message().contains("finitely many states"), "{}", e.render());
    assert!(e.help().is_some_and(|h| h.contains("PPO")), "{}", e.render());
}
