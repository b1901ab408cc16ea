//! HOA parse throughput (MB/s) on a large generated automaton: 2000 states over 8 atomic
//! propositions, 8 edges per state with explicit labels and marks, about 1 MB of text, the
//! shape Spot writes. Parsing only, and parsing plus conversion to a DFA. Then the import of a
//! chain of 10^4 and 10^5 states (parse, determinise, minimise with Hopcroft's refinement:
//! n log n), as `tlc import` does it: one chain whose states all differ, and one that
//! minimises to 2 states.
//!
//! Run: `cargo bench --bench hoa`.

use std::fmt::Write;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use tlc::hoa::{parse_hoa, to_dfa, Reading};
use tlc::span::Source;

fn large_automaton(states: usize, aps: usize) -> String {
    let mut out = String::from("HOA: v1\nname: \"generated\"\n");
    writeln!(out, "States: {states}\nStart: 0").unwrap();
    write!(out, "AP: {aps}").unwrap();
    for i in 0..aps {
        write!(out, " \"p{i}\"").unwrap();
    }
    out.push_str("\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n");
    out.push_str("properties: trans-labels explicit-labels state-acc deterministic\n--BODY--\n");
    for q in 0..states {
        let mark = if q % 7 == 0 { " {0}" } else { "" };
        writeln!(out, "State: {q}{mark}").unwrap();
        // 8 disjoint cubes over the first three APs, each with two more literals' worth of text
        for k in 0..8usize {
            let lits: Vec<String> = (0..3)
                .map(|b| if k >> b & 1 == 1 { b.to_string() } else { format!("!{b}") })
                .collect();
            let target = (q * 31 + k * 17 + 1) % states;
            writeln!(
                out,
                "[{} | {}&{}&!{}] {target}",
                lits.join("&"),
                lits.join("&"),
                (3 + k) % aps,
                (3 + k) % aps
            )
            .unwrap();
        }
    }
    out.push_str("--END--\n");
    out
}

fn hoa(c: &mut Criterion) {
    let text = large_automaton(2000, 8);
    let source = Source::new("generated.hoa", text.as_str());
    let mut group = c.benchmark_group("hoa");
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.sample_size(20);
    group.bench_function(format!("parse {} KB", text.len() / 1024), |b| {
        b.iter(|| parse_hoa(&source).unwrap())
    });
    let aut = parse_hoa(&source).unwrap().remove(0);
    group.bench_function("convert to a DFA", |b| {
        b.iter(|| to_dfa(&aut, Reading::Finite, 1_000_000).unwrap())
    });
    group.finish();
}

/// A chain of `states` states over one AP, the last accepting (`all_but_first`: every state
/// but the first accepting, so that the chain minimises to 2 states).
fn chain(states: usize, all_but_first: bool) -> String {
    let mut out = format!("HOA: v1\nStates: {states}\nStart: 0\nAP: 1 \"a\"\n");
    out.push_str("acc-name: Buchi\nAcceptance: 1 Inf(0)\n--BODY--\n");
    for q in 0..states {
        let accepting = if all_but_first { q > 0 } else { q == states - 1 };
        writeln!(out, "State: {q}{}", if accepting { " {0}" } else { "" }).unwrap();
        let next = (q + 1).min(states - 1);
        writeln!(out, "[0] {next}\n[!0] {next}").unwrap();
    }
    out.push_str("--END--\n");
    out
}

fn import(c: &mut Criterion) {
    let mut group = c.benchmark_group("import chain");
    group.sample_size(10);
    for states in [10_000, 100_000] {
        for (all_but_first, what) in [(false, "distinct"), (true, "minimises to 2")] {
            let text = chain(states, all_but_first);
            let source = Source::new("chain.hoa", text.as_str());
            group.bench_function(format!("{states} states, {what}"), |b| {
                b.iter(|| {
                    let aut = parse_hoa(&source).unwrap().remove(0);
                    let dfa = to_dfa(&aut, Reading::Finite, 1_000_000).unwrap();
                    tlc::automaton::Automaton::new(&dfa)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, hoa, import);
criterion_main!(benches);
