//! The compiler at scale (SPEC 14): the reference families have their analytic sizes, automata
//! over 20 to 40 atoms agree with the evaluator on random formulas and words, and an artifact
//! with 40 predicates trains on the grid (nothing of size 2^atoms is built anywhere).

use proptest::prelude::*;
use tlc::automaton::{compile_task, Automaton, DEFAULT_MAX_STATES};
use tlc::eval::{evaluate, Settings, Trace};
use tlc::span::Source;

fn automaton(formula: &str) -> Automaton {
    let spec = tlc::load_formula(&Source::new("<formula>", formula)).unwrap();
    compile_task(&spec, spec.root().unwrap(), DEFAULT_MAX_STATES)
        .unwrap_or_else(|e| panic!("{formula}: {}", e.render()))
        .automaton
}

fn conj_f(n: usize) -> String {
    (1..=n).map(|i| format!("F p{i}")).collect::<Vec<_>>().join(" & ")
}

fn sequence(n: usize) -> String {
    (1..n).rev().fold(format!("F p{n}"), |f, i| format!("F (p{i} & {f})"))
}

fn until_chain(n: usize) -> String {
    (1..n).rev().fold(format!("p{n}"), |f, i| format!("p{i} U ({f})"))
}

#[test]
fn the_families_have_their_analytic_sizes() {
    for n in 1..=7 {
        let a = automaton(&conj_f(n));
        assert_eq!(a.len(), 1 << n, "conj-F {n}: every subset of the F's still to meet");
        // from a state with k obligations left, every subset of them can be met at once
        assert_eq!(a.edges().len(), 3usize.pow(n as u32), "conj-F {n}");
    }
    for n in [1, 2, 5, 16, 40, 64] {
        let a = automaton(&sequence(n));
        assert_eq!(a.len(), n + 1, "sequence {n}: the waypoints reached so far");
        assert_eq!(a.trap(), None, "sequence {n}");
        if n > 1 {
            let u = automaton(&until_chain(n));
            assert_eq!(u.len(), n + 1, "until-chain {n}: the untils still open, and the trap");
        }
    }
}

#[test]
fn more_than_64_atoms_is_an_error_that_names_the_limit() {
    let spec = tlc::load_formula(&Source::new("<formula>", sequence(65).as_str())).unwrap();
    let e = compile_task(&spec, spec.root().unwrap(), DEFAULT_MAX_STATES).unwrap_err();
    assert!(e.message().contains("at most 64"), "{}", e.message());
}

/// A random co-safe formula in which each of `atoms` atoms occurs: the atoms in random order,
/// cut into chunks of two to four; each chunk a random state formula; the chunks chained from
/// the last by `F (s & rest)`, `s U rest` or `s & X rest`. Tasks over many
/// atoms look like this (waypoints, regions to avoid until, alternatives), and their minimal
/// DFAs stay small enough to check often.
fn random_cosafe(atoms: usize) -> impl Strategy<Value = String> {
    let order = Just((0..atoms).collect::<Vec<usize>>()).prop_shuffle();
    (order, proptest::collection::vec(0u8..12, atoms * 3)).prop_map(|(order, choices)| {
        let mut k = 0;
        let mut pick = |m: u8| {
            k += 1;
            choices[k % choices.len()] % m
        };
        let mut chunks: Vec<String> = Vec::new();
        let mut rest = &order[..];
        while !rest.is_empty() {
            let len = (2 + usize::from(pick(3))).min(rest.len());
            let (chunk, tail) = rest.split_at(len);
            rest = tail;
            let mut f = format!("p{}", chunk[0]);
            for &a in &chunk[1..] {
                let lit = if pick(4) == 0 { format!("!p{a}") } else { format!("p{a}") };
                f = if pick(2) == 0 { format!("({f}) & {lit}") } else { format!("({f}) | {lit}") };
            }
            chunks.push(f);
        }
        let mut f = format!("F ({})", chunks.pop().expect("at least one chunk"));
        while let Some(s) = chunks.pop() {
            f = match pick(3) {
                0 => format!("F (({s}) & {f})"),
                1 => format!("({s}) U ({f})"),
                _ => format!("({s}) & X ({f})"),
            };
        }
        f
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn automata_over_many_atoms_agree_with_the_evaluator(
        formula in (20usize..=40).prop_flat_map(random_cosafe),
        words in proptest::collection::vec(proptest::collection::vec(any::<u64>(), 1..7), 8),
    ) {
        let spec = tlc::load_formula(&Source::new("<formula>", formula.as_str())).unwrap();
        let root = spec.root().unwrap();
        let task = compile_task(&spec, root, DEFAULT_MAX_STATES).unwrap();
        let names: Vec<String> = spec.vars().iter().map(|v| v.name.clone()).collect();
        for word in words {
            // a free proposition p reads column p as p > 0
            let rows: Vec<Vec<f64>> = word
                .iter()
                .map(|&bits| {
                    names.iter().map(|n| {
                        let i: u32 = n[1..].parse().unwrap();
                        if bits >> i & 1 == 1 { 1.0 } else { -1.0 }
                    }).collect()
                })
                .collect();
            let trace = Trace::new(names.clone(), &rows);
            let expected = evaluate(&spec, root, &trace, Settings::default()).unwrap().satisfied;
            let mut q = 0;
            for row in &rows {
                let letter = task.atoms.iter().enumerate().fold(0u64, |l, (bit, atom)| {
                    let tlc::logic::Atom::Pred(p) = atom else { unreachable!() };
                    let holds = spec.pred(*p).eval(&|v| row[v.index()]).0;
                    l | u64::from(holds) << bit
                });
                q = task.automaton.step(q, letter);
            }
            prop_assert_eq!(task.automaton.is_accepting(q), expected, "{} on {:?}", formula, rows);
        }
    }
}

#[test]
fn an_artifact_with_40_predicates_trains_on_the_grid() {
    // 40 one-cell regions, two sub-tasks over 20 each, a root over both
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/specs/forty.tl");
    let dir = std::env::temp_dir().join(format!("tlc-scale-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("small.toml");
    std::fs::write(&config, "[q]\nupdates = 3000\nlog_every = 1000\nepsilon_steps = 2000\n")
        .unwrap();
    for flat in [false, true] {
        let fsa = dir.join(if flat { "flat.json" } else { "hier.json" });
        let mut compile = vec!["compile", path, "-o", fsa.to_str().unwrap()];
        if flat {
            compile.push("--flat");
        }
        let o =
            std::process::Command::new(env!("CARGO_BIN_EXE_tlc")).args(&compile).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let out = dir.join(if flat { "run-flat" } else { "run-hier" });
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_tlc"))
            .args(["train", "--env", "grid", "--fsa", fsa.to_str().unwrap()])
            .args(["--config", config.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.join("summary.json").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
