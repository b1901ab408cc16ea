//! The compiler at scale (SPEC 14): one table, printed in one run, of the time tlc takes to
//! compile each formula of the reference families to its minimal DFA, beside ltlf2dfa with
//! MONA (when `tools/.venv` has it, as `tools/crosscheck-ltlf2dfa` installs it) and Spot's LTLf
//! pipeline (`ltlfilt --from-ltlf | ltl2tgba -D -B | autfilt --to-finite`, when `SPOT_BIN`
//! names the folder of Spot's binaries). Run through `tools/scale`.
//!
//! Families: conj-F `F p1 & … & F pn` (2^n states), sequence `F (p1 & F (p2 & … F pn))` and
//! until-chain `p1 U (p2 U (… U pn))` (n + 1), the disjunction of pairs
//! `(F a1 & F b1) | … | (F an & F bn)`, and random co-safe formulas over 16 and 32 atoms. tlc's
//! time is the median of repeated in-process compilations (parse, translate, minimise, guards);
//! the peers' is one process each, with a time limit. A family stops growing once a row of it
//! takes longer than `--budget` seconds (default 20); the random formulas are compiled one per
//! child process, each stopped after the budget. `--tail` prints only the particle flat
//! composition and the corpus throughput, `--random` only the random rows, and
//! `--formula F [--max-states N]` times one formula.

use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use tlc::automaton::{compile_task, DEFAULT_MAX_STATES};
use tlc::span::Source;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let budget = args
        .iter()
        .position(|a| a == "--budget")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(20.0);
    let root = env!("CARGO_MANIFEST_DIR");
    let ltlf2dfa = format!("{root}/tools/.venv/bin/python");
    let ltlf2dfa = std::path::Path::new(&ltlf2dfa).exists().then_some(ltlf2dfa);
    let spot = std::env::var("SPOT_BIN").ok();
    let limit = Duration::from_secs_f64(budget.max(1.0));

    if let Some(formula) = args.iter().position(|a| a == "--formula").and_then(|i| args.get(i + 1))
    {
        let max_states = args
            .iter()
            .position(|a| a == "--max-states")
            .and_then(|i| args.get(i + 1))
            .and_then(|s| s.parse::<usize>().ok())
            .unwrap_or(DEFAULT_MAX_STATES * 10);
        match time_tlc(formula, max_states) {
            Some((secs, states, edges)) => println!("{states} states, {edges} edges: {secs:.6} s"),
            None => println!("error"),
        }
        return;
    }
    if args.iter().any(|a| a == "--random") {
        random_rows(budget, limit);
        return;
    }
    if args.iter().any(|a| a == "--tail") {
        particle_flat(root);
        corpus(root);
        return;
    }
    println!("| family | n | states | edges | tlc (s) | ltlf2dfa+MONA (s) | Spot LTLf (s) |");
    println!("|---|---|---|---|---|---|---|");
    let families: Vec<Family> = vec![
        ("conj-F", (4..=20).collect(), conj_f),
        ("sequence", vec![4, 8, 12, 16, 24, 32, 48, 64], sequence),
        ("until-chain", vec![4, 8, 12, 16, 24, 32, 48, 64], until_chain),
        ("pairs", (2..=8).collect(), pairs),
    ];
    for (family, sizes, make) in families {
        let mut peers_alive = (true, true);
        for n in sizes {
            let formula = make(n);
            let Some((secs, states, edges)) = time_tlc(&formula, DEFAULT_MAX_STATES * 10) else {
                println!("| {family} | {n} | – | – | error | | |");
                break;
            };
            let mona = match (&ltlf2dfa, peers_alive.0) {
                (Some(py), true) => run_ltlf2dfa(py, &formula, limit),
                _ => None,
            };
            let spot_t = match (&spot, peers_alive.1) {
                (Some(bin), true) => run_spot(bin, &formula, limit),
                _ => None,
            };
            peers_alive.0 &= mona.is_some_and(|t| t < budget);
            peers_alive.1 &= spot_t.is_some_and(|t| t < budget);
            println!(
                "| {family} | {n} | {states} | {edges} | {secs:.6} | {} | {} |",
                peer_cell(ltlf2dfa.is_some(), mona, budget),
                peer_cell(spot.is_some(), spot_t, budget)
            );
            if secs > budget {
                break;
            }
        }
    }
    random_rows(budget, limit);
    particle_flat(root);
    corpus(root);
}

/// The rows of random co-safe formulas over 16 and 32 atoms: the median of 10 formulas each.
fn random_rows(budget: f64, limit: Duration) {
    for atoms in [16, 32] {
        let mut rng = rand::rngs::StdRng::seed_from_u64(atoms as u64);
        let mut times = Vec::new();
        let mut max_states = 0;
        let (mut over_states, mut over_time) = (0, 0);
        for _ in 0..10 {
            let f = random_cosafe(&mut rng, atoms);
            match time_in_child(&f, DEFAULT_MAX_STATES, limit) {
                Outcome::Done(secs, states) => {
                    times.push(secs);
                    max_states = max_states.max(states);
                }
                Outcome::OverStates => over_states += 1,
                Outcome::OverTime => over_time += 1,
            }
        }
        times.sort_by(f64::total_cmp);
        let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        let mut beyond = Vec::new();
        if over_states > 0 {
            beyond.push(format!("{over_states} over {DEFAULT_MAX_STATES} states"));
        }
        if over_time > 0 {
            beyond.push(format!("{over_time} over {budget:.0} s"));
        }
        let beyond =
            if beyond.is_empty() { String::new() } else { format!(" ({})", beyond.join(", ")) };
        println!(
            "| random ({} formulas, median){beyond} | {atoms} atoms | ≤ {max_states} | | {median:.6} | | |",
            times.len()
        );
    }
}

/// A family of formulas: its name, the sizes to try, and the formula of each size.
type Family = (&'static str, Vec<usize>, fn(usize) -> String);

fn peer_cell(present: bool, t: Option<f64>, budget: f64) -> String {
    match (present, t) {
        (false, _) => "not installed".into(),
        (true, Some(t)) => format!("{t:.3}"),
        (true, None) => format!("> {budget:.0} or skipped"),
    }
}

/// The median seconds of compiling `formula` with at most `max_states` states, with its states
/// and edges (SPEC 3 counts); `None` if it fails (for example past `max_states`).
fn time_tlc(formula: &str, max_states: usize) -> Option<(f64, usize, usize)> {
    let once = || -> Option<(f64, usize, usize)> {
        let start = Instant::now();
        let spec = tlc::load_formula(&Source::new("<formula>", formula)).ok()?;
        let task = compile_task(&spec, spec.root().ok()?, max_states).ok()?;
        let stats = task.automaton.stats();
        Some((start.elapsed().as_secs_f64(), stats.states_total, stats.edges_total))
    };
    let first = once()?;
    let mut times = vec![first.0];
    let mut spent = first.0;
    while spent < 0.5 && times.len() < 15 {
        let t = once()?.0;
        spent += t;
        times.push(t);
    }
    times.sort_by(f64::total_cmp);
    Some((times[times.len() / 2], first.1, first.2))
}

/// How a compilation in a child process ended.
enum Outcome {
    /// Its median seconds and its states.
    Done(f64, usize),
    /// It failed: more states than allowed.
    OverStates,
    /// It ran past the time limit and was stopped.
    OverTime,
}

/// Compiles `formula` in a child process (this program with `--formula`) with at most
/// `max_states` states, stopped after `limit`: one formula cannot hold up a row.
fn time_in_child(formula: &str, max_states: usize, limit: Duration) -> Outcome {
    let exe = std::env::current_exe().expect("the path of this program");
    let spawned = Command::new(exe)
        .args(["--formula", formula, "--max-states", &max_states.to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut child) = spawned else { return Outcome::OverStates };
    if wait_with_limit(&mut child, limit).is_none() {
        return Outcome::OverTime;
    }
    let mut out = String::new();
    let _ = child.stdout.take().map(|mut o| std::io::Read::read_to_string(&mut o, &mut out));
    // "S states, E edges: T s", or "error"
    let states = out.split(' ').next().and_then(|s| s.parse::<usize>().ok());
    let secs = out.rsplit(": ").next().and_then(|s| s.trim().trim_end_matches(" s").parse().ok());
    match (states, secs) {
        (Some(states), Some(secs)) => Outcome::Done(secs, states),
        _ => Outcome::OverStates,
    }
}

fn run_with_limit(mut cmd: Command, limit: Duration) -> Option<f64> {
    let start = Instant::now();
    let mut child = cmd.stdout(Stdio::null()).stderr(Stdio::null()).spawn().ok()?;
    let status = wait_with_limit(&mut child, limit)?;
    status.success().then(|| start.elapsed().as_secs_f64())
}

/// Waits for `child`, killing it once `limit` has passed: its exit status, or `None` if it
/// was stopped.
fn wait_with_limit(child: &mut std::process::Child, limit: Duration) -> Option<ExitStatus> {
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return Some(status),
            Ok(None) if start.elapsed() <= limit => std::thread::sleep(Duration::from_millis(5)),
            _ => {
                let _ = child.kill();
                let _ = child.wait();
                return None;
            }
        }
    }
}

fn run_ltlf2dfa(python: &str, formula: &str, limit: Duration) -> Option<f64> {
    let mut cmd = Command::new(python);
    cmd.args([
        "-c",
        "import sys; from ltlf2dfa.parser.ltlf import LTLfParser; LTLfParser()(sys.argv[1]).to_dfa()",
        formula,
    ]);
    run_with_limit(cmd, limit)
}

fn run_spot(bin: &str, formula: &str, limit: Duration) -> Option<f64> {
    let mut cmd = Command::new("sh");
    cmd.args([
        "-c",
        &format!(
            "{bin}/ltlfilt --from-ltlf -f \"$1\" | {bin}/ltl2tgba -D -B | {bin}/autfilt --to-finite --stats=%s"
        ),
        "sh",
        formula,
    ]);
    run_with_limit(cmd, limit)
}

fn conj_f(n: usize) -> String {
    (1..=n).map(|i| format!("F p{i}")).collect::<Vec<_>>().join(" & ")
}

fn sequence(n: usize) -> String {
    let mut f = format!("F p{n}");
    for i in (1..n).rev() {
        f = format!("F (p{i} & {f})");
    }
    f
}

fn until_chain(n: usize) -> String {
    let mut f = format!("p{n}");
    for i in (1..n).rev() {
        f = format!("p{i} U ({f})");
    }
    f
}

fn pairs(n: usize) -> String {
    (1..=n).map(|i| format!("(F a{i} & F b{i})")).collect::<Vec<_>>().join(" | ")
}

/// A random co-safe formula in which each of `atoms` atoms occurs: a tree of `&`, `|`, `U`,
/// `F` and `X` whose leaves are the atoms (shuffled), some negated.
fn random_cosafe(rng: &mut impl Rng, atoms: usize) -> String {
    let mut leaves: Vec<String> = (0..atoms)
        .map(|i| if rng.gen_bool(0.2) { format!("!p{i}") } else { format!("p{i}") })
        .collect();
    for i in (1..leaves.len()).rev() {
        leaves.swap(i, rng.gen_range(0..=i));
    }
    fn build(rng: &mut impl Rng, leaves: &[String]) -> String {
        if leaves.len() == 1 {
            return match rng.gen_range(0..4) {
                0 => format!("F {}", leaves[0]),
                1 => format!("X {}", leaves[0]),
                _ => leaves[0].clone(),
            };
        }
        let mid = rng.gen_range(1..leaves.len());
        let (l, r) = (build(rng, &leaves[..mid]), build(rng, &leaves[mid..]));
        match rng.gen_range(0..6) {
            0 | 1 => format!("({l}) & ({r})"),
            2 => format!("({l}) | ({r})"),
            3 => format!("F (({l}) & ({r}))"),
            _ => format!("({l}) U ({r})"),
        }
    }
    // co-safe: negation stays on atoms, and every operator here is co-safe
    let f = build(rng, &leaves);
    format!("F ({f})")
}

fn particle_flat(root: &str) {
    let path = format!("{root}/fixtures/specs/particle.tl");
    let text = std::fs::read_to_string(&path).expect("the particle spec");
    let run = || {
        let start = Instant::now();
        let spec = tlc::load_spec(&Source::new("particle.tl", text.as_str()), &[]).unwrap();
        let root = spec.root().unwrap();
        tlc::automaton::compile_flat(&spec, root, DEFAULT_MAX_STATES).unwrap();
        start.elapsed().as_secs_f64()
    };
    let mut times: Vec<f64> = (0..21).map(|_| run()).collect();
    times.sort_by(f64::total_cmp);
    println!(
        "\nparticle flat (fixtures/specs/particle.tl --flat): {:.6} s (median of 21)",
        times[10]
    );
}

fn corpus(root: &str) {
    let path = format!("{root}/../shared/oracle/spot/corpus/formulas.txt");
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!("corpus: {path} is absent; skipped");
        return;
    };
    let formulas: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut rates = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        for f in &formulas {
            let spec = tlc::load_formula(&Source::new("<formula>", *f)).unwrap();
            compile_task(&spec, spec.root().unwrap(), DEFAULT_MAX_STATES).unwrap();
        }
        rates.push(formulas.len() as f64 / start.elapsed().as_secs_f64());
    }
    rates.sort_by(f64::total_cmp);
    println!(
        "corpus ({} Spot formulas, one process): {:.0} formulas/s (median of 5)",
        formulas.len(),
        rates[2]
    );
}
