//! A stable-Rust, in-process mutation fuzzer for the targets of `tools/fuzz` (which need
//! cargo-fuzz and a nightly-only libFuzzer build): the same checks (`tools/fuzz/checks.rs`,
//! which both include), run on random mutations of the corpus (byte edits, tokens
//! of the target's language, splices of two inputs), with no coverage feedback. A panic is
//! caught and its input saved under `tools/fuzz/artifacts/TARGET/`; the input being run is
//! kept in `artifacts/TARGET/current` so that an abort (a stack overflow) leaves it behind; an
//! input that runs longer than 10 s is saved as `slow-*`.
//!
//! ```text
//! cargo run --release --example fuzz_stable -- TARGET SECONDS [SEED]
//! ```
//!
//! TARGET is `spec_parse`, `formula_roundtrip`, `spot_parse`, `hoa_parse`, `lomap_load` or
//! `artifact_load`.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[path = "../tools/fuzz/checks.rs"]
mod checks;

/// Tokens of each target's language, inserted by the mutator.
fn tokens(target: &str) -> Vec<&'static str> {
    let formula = [
        "F ",
        "G ",
        "X ",
        "U ",
        " T ",
        "!",
        "&",
        "|",
        "->",
        "(",
        ")",
        "true",
        "false",
        " a",
        " b",
        "x < 1",
        "x >= -2.5",
        "abs(",
        "sqrt(",
        "max(",
        "min(",
        "norm(",
        ",",
        "-",
        "*",
        "/",
        "+",
        "1e308",
        "0",
        "◇",
        "□",
        "¬",
        "∧",
        "∨",
        "→",
        "○",
        "\r",
        "\n",
        "\t",
        "//",
        "/*",
        "*/",
    ];
    let spec = ["var x, y;", "const c = 2;", "pred A = ", "task main = ", "task t = ", ";", "="];
    let spot = ["W ", "R ", "M ", "<->", "xor", "^", "[]", "<>", "1", "0", "\"a b\"", "{", "}"];
    let hoa = [
        "HOA: v1\n",
        "States: ",
        "Start: ",
        "AP: ",
        "Acceptance: ",
        "acc-name: ",
        "Buchi",
        "Inf(",
        "Fin(",
        "t",
        "f",
        "--BODY--\n",
        "--END--\n",
        "State: ",
        "[",
        "]",
        "{0}",
        "&",
        "|",
        "!",
        "@a",
        "Alias: ",
        "properties: ",
        "\"p\"",
        "2000000000",
        "4294967296",
        " 0 ",
        " 1 ",
    ];
    let lomap = [
        "!Fsa\n",
        "props:",
        "graph:",
        "nodes:",
        "edges:",
        "init:",
        "final:",
        "!!set",
        "input:",
        "&a ",
        "*a",
        "- ",
        ": ",
        "{",
        "}",
        "[",
        "]",
        "null",
        "9223372036854775808",
        "1",
        "2",
        "'T0_init'",
        "\n  ",
        "!!python/tuple",
        "tlc_atoms:",
    ];
    let artifact = [
        "\"format\"",
        "\"tlc-fsa\"",
        "\"version\"",
        "\"tasks\"",
        "\"automaton\"",
        "\"states\"",
        "\"edges\"",
        "\"cubes\"",
        "\"guard\"",
        "\"trap\"",
        "\"accepting\"",
        "\"progress\"",
        "\"atoms\"",
        "\"atom_names\"",
        "\"predicate\"",
        "\"task\"",
        "\"composition_of\"",
        "\"num\"",
        "\"var\"",
        "\"neg\"",
        "\"add\"",
        "\"sub\"",
        "\"call\"",
        "\"args\"",
        ":",
        ",",
        "{",
        "}",
        "[",
        "]",
        "null",
        "true",
        "false",
        "1e999",
        "4294967296",
        "\"10-\"",
        "\"1\"",
        "\"formula\"",
        "\"root\"",
        "\"<\"",
    ];
    match target {
        "spec_parse" => formula.iter().chain(&spec).copied().collect(),
        "formula_roundtrip" => formula.to_vec(),
        "spot_parse" => formula.iter().chain(&spot).copied().collect(),
        "hoa_parse" => hoa.to_vec(),
        "lomap_load" => lomap.to_vec(),
        _ => artifact.to_vec(),
    }
}

/// A char boundary of `s` at or before `i`.
fn floor(s: &[u8], mut i: usize) -> usize {
    i = i.min(s.len());
    while i > 0 && i < s.len() && (s[i] & 0xC0) == 0x80 {
        i -= 1;
    }
    i
}

fn mutate(rng: &mut StdRng, input: &[u8], pool: &[Vec<u8>], tokens: &[&str]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..rng.gen_range(1..=4) {
        let len = out.len();
        let at = floor(&out, rng.gen_range(0..=len));
        match rng.gen_range(0..9) {
            0 if len > 0 => {
                let end = floor(&out, (at + rng.gen_range(1..=16)).min(len));
                out.drain(at..end.max(at));
            }
            1 | 2 => {
                let t = tokens[rng.gen_range(0..tokens.len())];
                out.splice(at..at, t.bytes());
            }
            3 if len > 0 => {
                // duplicate a range
                let end = floor(&out, (at + rng.gen_range(1..=64)).min(len));
                let piece = out[at..end.max(at)].to_vec();
                let to = floor(&out, rng.gen_range(0..=len));
                out.splice(to..to, piece);
            }
            4 if !pool.is_empty() => {
                // splice in a piece of another input
                let other = &pool[rng.gen_range(0..pool.len())];
                let from = floor(other, rng.gen_range(0..=other.len()));
                let to = floor(other, (from + rng.gen_range(1..=256)).min(other.len()));
                out.splice(at..at, other[from..to.max(from)].iter().copied());
            }
            5 if len > 0 => {
                // an ASCII byte replaced
                if out[at.min(len - 1)] < 0x80 {
                    out[at.min(len - 1)] = rng.gen_range(0x20..0x7f);
                }
            }
            6 => {
                // a digit run made extreme
                let digits =
                    ["0", "1", "255", "256", "65536", "4294967295", "18446744073709551616", "-1"];
                out.splice(at..at, digits[rng.gen_range(0..digits.len())].bytes());
            }
            7 if len > 0 => {
                // truncate
                out.truncate(at);
            }
            _ => {
                // repeat a token many times (nesting, long chains)
                let t = tokens[rng.gen_range(0..tokens.len())];
                let n = rng.gen_range(2..300);
                out.splice(at..at, t.repeat(n).into_bytes());
            }
        }
    }
    if out.len() > 64 * 1024 {
        out.truncate(floor(&out, 64 * 1024));
    }
    out
}

fn hash(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let target = args.get(1).expect("TARGET SECONDS [SEED]").clone();
    let seconds: u64 = args.get(2).and_then(|s| s.parse().ok()).expect("SECONDS");
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let run: fn(&str) = match target.as_str() {
        "spec_parse" => checks::spec_parse,
        "formula_roundtrip" => checks::formula_roundtrip,
        "spot_parse" => checks::spot_parse,
        "hoa_parse" => checks::hoa_parse,
        "lomap_load" => checks::lomap_load,
        "artifact_load" => checks::artifact_load,
        other => panic!("unknown target {other}"),
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/fuzz");
    let mut pool: Vec<Vec<u8>> = Vec::new();
    for dir in [root.join("corpus").join(&target), root.join("crashes").join(&target)] {
        if let Ok(entries) = std::fs::read_dir(&dir) {
            for e in entries.flatten() {
                if let Ok(bytes) = std::fs::read(e.path()) {
                    pool.push(bytes);
                }
            }
        }
    }
    if pool.is_empty() {
        pool.push(Vec::new());
    }
    let seeds = pool.len();
    let out_dir: PathBuf = root.join("artifacts").join(&target);
    std::fs::create_dir_all(&out_dir).unwrap();
    let current = out_dir.join("current");
    // panics are recorded, not printed
    let message: Arc<Mutex<String>> = Arc::new(Mutex::new(String::new()));
    {
        let message = Arc::clone(&message);
        std::panic::set_hook(Box::new(move |info| {
            *message.lock().unwrap() = info.to_string();
        }));
    }
    // the watchdog: an execution past 10 s is saved as slow
    let started = Arc::new(AtomicU64::new(0));
    let epoch = Instant::now();
    {
        let (started, current, out_dir) = (Arc::clone(&started), current.clone(), out_dir.clone());
        std::thread::spawn(move || {
            let mut reported = 0;
            loop {
                std::thread::sleep(Duration::from_secs(1));
                let s = started.load(Ordering::Relaxed);
                let now = epoch.elapsed().as_millis() as u64;
                if s != 0 && s != reported && now - s > 10_000 {
                    reported = s;
                    let bytes = std::fs::read(&current).unwrap_or_default();
                    let path = out_dir.join(format!("slow-{:016x}", hash(&bytes)));
                    let _ = std::fs::write(&path, &bytes);
                    eprintln!("slow input (> 10 s): {}", path.display());
                }
            }
        });
    }
    let tokens = tokens(&target);
    let mut rng = StdRng::seed_from_u64(seed);
    let deadline = Instant::now() + Duration::from_secs(seconds);
    let (mut runs, mut crashes, mut kept) = (0u64, 0u64, 0usize);
    let mut seen_crashes = std::collections::HashSet::new();
    let start = Instant::now();
    while Instant::now() < deadline {
        let base = &pool[rng.gen_range(0..pool.len())];
        let input = mutate(&mut rng, base, &pool, &tokens);
        let Ok(text) = std::str::from_utf8(&input) else { continue };
        // (written for an abort to leave behind; cheap beside an execution)
        let _ = std::fs::write(&current, &input);
        started.store(epoch.elapsed().as_millis().max(1) as u64, Ordering::Relaxed);
        let result = catch_unwind(AssertUnwindSafe(|| run(text)));
        started.store(0, Ordering::Relaxed);
        runs += 1;
        if result.is_err() {
            crashes += 1;
            let m = message.lock().unwrap().clone();
            let first = m.lines().next().unwrap_or("").to_string();
            let path = out_dir.join(format!("crash-{:016x}", hash(&input)));
            std::fs::write(&path, &input).unwrap();
            if seen_crashes.insert(first.clone()) {
                eprintln!("crash: {}\n  {m}", path.display());
            }
        } else if rng.gen_range(0..8) == 0 && pool.len() < seeds + 20_000 {
            // a random walk: some mutants become bases
            pool.push(input);
            kept += 1;
        }
    }
    let _ = std::fs::remove_file(&current);
    println!(
        "{target}: {runs} executions in {:.0} s ({:.0}/s), {crashes} crashing ({} distinct messages), {seeds} seeds, {kept} mutants kept",
        start.elapsed().as_secs_f64(),
        runs as f64 / start.elapsed().as_secs_f64(),
        seen_crashes.len()
    );
}
