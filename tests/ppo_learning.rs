//! Learning tests of PPO. The particle task of the paper (SPEC 10) learned with
//! configs/particle-guidance.toml (Table 1 and the guidance observation), cut to 150
//! iterations: hierarchical and flat must both come from chance to at least 90% success of the
//! deterministic policy. And the grid task with a categorical policy (configs/grid-ppo.toml).
//! Release mode, about 45 s: `cargo test --release --test ppo_learning -- --ignored` (CI runs
//! it).

use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::learn::ppo::PpoConfig;
use tlc::runtime::run::ppo::{grid_trainer, particle_trainer};
use tlc::span::Source;

fn artifact(flat: bool) -> Artifact {
    let text = std::fs::read_to_string("fixtures/specs/particle.tl").unwrap();
    let spec = tlc::load_spec(&Source::new("particle.tl", text), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), flat, DEFAULT_MAX_STATES).unwrap()
}

#[test]
#[ignore = "learning test: cargo test --release --test ppo_learning -- --ignored"]
fn learns_the_particle_task_with_guidance() {
    let text = std::fs::read_to_string("configs/particle-guidance.toml").unwrap();
    let mut config = PpoConfig::from_toml("configs/particle-guidance.toml", &text).unwrap();
    config.iterations = 150;
    for flat in [false, true] {
        let art = artifact(flat);
        let mut t = particle_trainer(&config, &art, art.root.index()).unwrap();
        let before = t.evaluate(50).success_rate;
        for _ in 0..config.iterations {
            t.iteration().unwrap();
        }
        let after = t.evaluate(50);
        eprintln!("flat {flat}: success before {before}, after {after:?}");
        assert!(before <= 0.1, "flat {flat}: the untrained policy is at chance: {before}");
        assert!(after.success_rate >= 0.9, "flat {flat}: {after:?}");
    }
}

/// PPO on the grid (a categorical policy over the five moves) with configs/grid-ppo.toml:
/// hierarchical and flat, two seeds each, at least 95% greedy success (issue 28).
#[test]
#[ignore = "learning test: cargo test --release --test ppo_learning -- --ignored"]
fn learns_the_grid_task_with_a_categorical_policy() {
    let text = std::fs::read_to_string("configs/grid-ppo.toml").unwrap();
    let config = PpoConfig::from_toml("configs/grid-ppo.toml", &text).unwrap();
    for flat in [false, true] {
        let art = grid_artifact(flat);
        for seed in [0, 1] {
            let config = PpoConfig { seed, ..config.clone() };
            let mut t = grid_trainer(&config, &art, art.root.index()).unwrap();
            let before = t.evaluate(50).success_rate;
            for _ in 0..config.iterations {
                t.iteration().unwrap();
            }
            let after = t.evaluate(50);
            eprintln!("grid flat {flat} seed {seed}: success before {before}, after {after:?}");
            assert!(after.success_rate >= 0.95, "flat {flat} seed {seed}: {after:?}");
        }
    }
}

fn grid_artifact(flat: bool) -> Artifact {
    let text = std::fs::read_to_string("fixtures/specs/grid.tl").unwrap();
    let spec = tlc::load_spec(&Source::new("grid.tl", text), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), flat, DEFAULT_MAX_STATES).unwrap()
}
