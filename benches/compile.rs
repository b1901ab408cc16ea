//! Translation throughput (SPEC 12): compiling each of the paper's specs (every task, and the
//! flat composition), and formulas per second over Spot's corpus of 200 random co-safe formulas
//! (`../shared/oracle/spot/corpus/formulas.txt`, read in place). For scale, on this kind of
//! machine: Spot's `ltl2tgba` ≈ 650 formulas/s over infinite words, ≈ 5 formulas/s for finite
//! words (`../shared/oracle/spot/README.md`); ltlf2dfa ≈ 34 formulas/s
//! (`../shared/oracle/ltlf2dfa-notes.md`; `tools/crosscheck-ltlf2dfa` measures both tools in one
//! run).
//!
//! Run: `cargo bench --bench compile`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use tlc::artifact::Artifact;
use tlc::automaton::{compile_task, DEFAULT_MAX_STATES};
use tlc::logic::Spec;
use tlc::span::Source;

#[path = "../tests/common/mod.rs"]
mod common;

fn spec(file: &str) -> (String, Spec) {
    let path = format!("{}/fixtures/specs/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let spec = tlc::load_spec(&Source::new(file, text.as_str()), &[]).unwrap();
    (text, spec)
}

fn paper_specs(c: &mut Criterion) {
    let mut group = c.benchmark_group("compile spec");
    for (file, flat) in [
        ("grid.tl", false),
        ("grid.tl", true),
        ("grid_flat.tl", false),
        ("particle.tl", false),
        ("particle.tl", true),
        ("particle_flat.tl", false),
    ] {
        let (text, _) = spec(file);
        let name = if flat { format!("{file} --flat") } else { file.to_string() };
        group.bench_function(name, |b| {
            b.iter(|| {
                let spec = tlc::load_spec(&Source::new(file, text.as_str()), &[]).unwrap();
                let root = spec.root().unwrap();
                Artifact::compile(&spec, &[], root, flat, DEFAULT_MAX_STATES).unwrap().to_json()
            })
        });
    }
    group.finish();
}

fn corpus(c: &mut Criterion) {
    let Some(shared) = common::shared_dir() else { return };
    let path = shared.join("oracle/spot/corpus/formulas.txt");
    let formulas: Vec<String> = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(str::to_string)
        .collect();
    let mut group = c.benchmark_group("corpus");
    group.throughput(Throughput::Elements(formulas.len() as u64));
    group.sample_size(20);
    group.bench_function("parse + minimal DFA, 200 formulas", |b| {
        b.iter(|| {
            for f in &formulas {
                let spec = tlc::load_formula(&Source::new("<formula>", f.as_str())).unwrap();
                compile_task(&spec, spec.root().unwrap(), DEFAULT_MAX_STATES).unwrap();
            }
        })
    });
    group.finish();
}

/// The reference families of SPEC 14, one size each (`tools/scale` prints every size beside
/// the peers).
fn families(c: &mut Criterion) {
    let conj_f = |n: usize| (1..=n).map(|i| format!("F p{i}")).collect::<Vec<_>>().join(" & ");
    let sequence =
        |n: usize| (1..n).rev().fold(format!("F p{n}"), |f, i| format!("F (p{i} & {f})"));
    let until_chain = |n: usize| (1..n).rev().fold(format!("p{n}"), |f, i| format!("p{i} U ({f})"));
    let pairs =
        |n: usize| (1..=n).map(|i| format!("(F a{i} & F b{i})")).collect::<Vec<_>>().join(" | ");
    let mut group = c.benchmark_group("families");
    group.sample_size(10);
    for (name, formula) in [
        ("conj-F 8", conj_f(8)),
        ("sequence 64", sequence(64)),
        ("until-chain 64", until_chain(64)),
        ("pairs 5", pairs(5)),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let spec = tlc::load_formula(&Source::new("<formula>", formula.as_str())).unwrap();
                compile_task(&spec, spec.root().unwrap(), DEFAULT_MAX_STATES).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, paper_specs, corpus, families);
criterion_main!(benches);
