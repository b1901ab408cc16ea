//! PPO on the particle world with the paper's networks (SPEC 9, 12): seconds per iteration
//! (10 episodes of up to 150 steps, then 10 epochs of minibatches of 64 on both 300-200-100
//! networks) and for the rollouts alone, with the floating-point work they need.
//!
//! Run: `cargo bench --bench ppo`. For scale (SPEC 12, issue 6): Stable-Baselines3 takes about
//! 1.25 s per iteration on this kind of machine; the update needs about 16 GFLOP.

use criterion::{criterion_group, criterion_main, Criterion};
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::particle::Particle;
use tlc::runtime::learn::ppo::{PpoConfig, PpoTrainer};
use tlc::runtime::run::ppo::particle_trainer;
use tlc::span::Source;

fn trainer() -> PpoTrainer<Particle> {
    let path = format!("{}/fixtures/specs/particle.tl", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let spec = tlc::load_spec(&Source::new("particle.tl", text), &[]).unwrap();
    let art =
        Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap();
    particle_trainer(&PpoConfig::default(), &art, art.root.index()).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut t = trainer();
    let mut group = c.benchmark_group("ppo");
    group.sample_size(10);
    group.bench_function("rollout (10 episodes)", |b| b.iter(|| t.rollout_only()));
    let mut t = trainer();
    group.bench_function("iteration (rollout + update)", |b| b.iter(|| t.iteration().unwrap()));
    group.finish();
    let rows = t.rows();
    let steps = rows
        .iter()
        .map(|r| r.episodes.episode_length_mean * r.episodes.episodes as f64)
        .sum::<f64>()
        / rows.len() as f64;
    let update = t.update_macs_per_sample() as f64 * 2.0 * steps * 10.0;
    let rollout = t.rollout_macs_per_step() as f64 * 2.0 * steps;
    println!(
        "work per iteration, {steps:.0} samples on average: update {:.2} GFLOP, rollout {:.2} GFLOP",
        update / 1e9,
        rollout / 1e9
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
