//! Robustness and verdict of whole trajectories (`tlc::eval::evaluate`):
//! - the particle task (hierarchical, `fixtures/specs/particle.tl`) and its flat form on
//!   trajectories of 150, 10000 and 100000 steps (linear: children are judged in one forward pass);
//! - `F (x < 1)` on 100000 steps (rtamt, the Python robustness library, takes 293 ms for this
//!   one on this kind of machine: ../shared/oracle/ltlf2dfa-notes.md).
//!
//! Run: `cargo bench --bench eval`.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{rngs::StdRng, Rng, SeedableRng};
use tlc::eval::{evaluate, Settings, Trace};
use tlc::logic::Spec;
use tlc::span::Source;

fn spec(file: &str) -> Spec {
    let path = format!("{}/fixtures/specs/{file}", env!("CARGO_MANIFEST_DIR"));
    tlc::load_spec(&Source::new(file, std::fs::read_to_string(path).unwrap()), &[]).unwrap()
}

/// A particle trajectory: a random walk with momentum through the arena, sub-region centres
/// fixed for the episode (th is 0.1, so a random walk visits few sub-regions).
fn particle_trace(steps: usize, seed: u64) -> Trace {
    let mut rng = StdRng::seed_from_u64(seed);
    let columns: Vec<String> = [
        "px", "py", "vx", "vy", "r11x", "r11y", "r12x", "r12y", "r13x", "r13y", "r21x", "r21y",
        "r22x", "r22y", "r31x", "r31y", "r32x", "r32y",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let centres: Vec<f64> = (0..14).map(|_| rng.gen_range(-0.9..0.9)).collect();
    let (mut p, mut v) = ([0.0f64, 0.0], [0.0f64, 0.0]);
    let rows: Vec<Vec<f64>> = (0..steps)
        .map(|_| {
            for k in 0..2 {
                v[k] = v[k] * 0.75 + rng.gen_range(-1.0..1.0) * 0.5;
                p[k] = (p[k] + v[k] * 0.1).clamp(-1.0, 1.0);
            }
            let mut row = vec![p[0], p[1], v[0], v[1]];
            row.extend_from_slice(&centres);
            row
        })
        .collect();
    Trace::new(columns, &rows)
}

fn particle(c: &mut Criterion) {
    let mut group = c.benchmark_group("particle");
    group.sample_size(10);
    for file in ["particle.tl", "particle_flat.tl"] {
        let spec = spec(file);
        let root = spec.root().unwrap();
        for steps in [150, 10_000, 100_000] {
            let trace = particle_trace(steps, 7);
            group.bench_with_input(BenchmarkId::new(file, steps), &trace, |b, trace| {
                b.iter(|| evaluate(&spec, root, black_box(trace), Settings::default()).unwrap())
            });
        }
    }
    group.finish();
}

fn eventually(c: &mut Criterion) {
    let spec = tlc::load_formula(&Source::new("-e", "F (x < 1)")).unwrap();
    let root = spec.root().unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    let rows: Vec<Vec<f64>> = (0..100_000).map(|_| vec![rng.gen_range(1.0..10.0)]).collect();
    let trace = Trace::new(vec!["x".into()], &rows);
    c.bench_function("F (x < 1), 100000 steps", |b| {
        b.iter(|| evaluate(&spec, root, black_box(&trace), Settings::default()).unwrap())
    });
}

criterion_group!(benches, eventually, particle);
criterion_main!(benches);
