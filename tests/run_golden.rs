//! Seeded training runs through the CLI, recorded byte for byte: the digests of `metrics.csv`,
//! `summary.json` and the learned state (`qtable.json` of a Q-learning run, `checkpoint.json`
//! of a PPO run) must stay those in `fixtures/runs/golden.txt`. Written before the runtime was
//! split into env/mdp/learn/run (issue 28), so that the move provably changes no run.
//!
//! Grid runs: Q-learning, flat and hierarchical, under every reward. Particle runs: PPO for 3
//! iterations, flat and hierarchical, with the paper's settings and with the guidance config
//! (networks and episode counts cut down so that the suite stays fast in debug builds).
//!
//! `TLC_BLESS=1 cargo test --test run_golden` rewrites the file: do so only for a change that is
//! meant to change runs, and say so in the commit.

use std::path::{Path, PathBuf};
use std::process::Command;

const GOLDEN: &str = "fixtures/runs/golden.txt";

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// FNV-1a, 64 bits: a digest that is the same on every machine and needs no dependency.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

struct Run {
    name: String,
    args: Vec<String>,
    config: String,
    files: [&'static str; 3],
}

fn runs() -> Vec<Run> {
    let mut runs = Vec::new();
    for reward in ["paper", "potential", "acceptance", "progress"] {
        for (variant, spec) in [("flat", "grid_flat.tl"), ("hier", "grid.tl")] {
            runs.push(Run {
                name: format!("grid-q-{variant}-{reward}"),
                args: vec!["--env".into(), "grid".into(), "--fsa".into(), format!("fixtures/specs/{spec}")],
                config: format!(
                    "seed = 7\neval_episodes = 20\n[mdp]\nreward = \"{reward}\"\nw = 0.2\n[q]\nupdates = 30000\nlog_every = 3000\nlearning_rate = 0.3\nepsilon_steps = 20000\ninitial = 0.0\n"
                ),
                files: ["metrics.csv", "summary.json", "qtable.json"],
            });
        }
    }
    let small = "seed = 5\niterations = 3\nepisodes_per_iteration = 4\neval_episodes = 4\nthreads = 2\npolicy_hidden = [32, 16]\nvalue_hidden = [32, 16]\nminibatch = 64\nepochs = 3\n";
    // guidance spelled out: the particle world's default has it on since issue 29
    for (config, extra) in [("paper", "guidance = false\n"), ("guidance", "guidance = true\n")] {
        for (variant, spec) in [("flat", "particle_flat.tl"), ("hier", "particle.tl")] {
            runs.push(Run {
                name: format!("particle-ppo-{variant}-{config}"),
                args: vec![
                    "--env".into(),
                    "particle".into(),
                    "--fsa".into(),
                    format!("fixtures/specs/{spec}"),
                ],
                config: format!("{small}{extra}"),
                files: ["metrics.csv", "summary.json", "checkpoint.json"],
            });
        }
    }
    runs
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("tlc-golden-{}-{name}", std::process::id()))
}

/// Runs `run` and returns its golden lines (`run file digest`).
fn record(run: &Run) -> Vec<String> {
    let out = scratch(&run.name);
    let _ = std::fs::remove_dir_all(&out);
    let config = scratch(&format!("{}.toml", run.name));
    std::fs::write(&config, &run.config).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tlc"))
        .arg("train")
        .args(&run.args)
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .current_dir(repo())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}: {}", run.name, String::from_utf8_lossy(&o.stderr));
    let lines = run
        .files
        .iter()
        .map(|f| {
            let bytes =
                std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", run.name));
            format!("{} {f} {:016x}", run.name, fnv1a(&bytes))
        })
        .collect();
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&config);
    lines
}

#[test]
fn seeded_runs_write_the_recorded_bytes() {
    let runs = runs();
    // two at a time: each PPO run already uses two threads
    let mut got: Vec<String> = Vec::new();
    for pair in runs.chunks(2) {
        let lines: Vec<Vec<String>> = std::thread::scope(|s| {
            let handles: Vec<_> = pair.iter().map(|r| s.spawn(move || record(r))).collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        got.extend(lines.into_iter().flatten());
    }
    let path = repo().join(GOLDEN);
    if std::env::var_os("TLC_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let mut text = String::from(
            "# run file fnv1a-64; written by `TLC_BLESS=1 cargo test --test run_golden`\n",
        );
        got.iter().for_each(|l| text.push_str(&format!("{l}\n")));
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{GOLDEN}: {e}"));
    let want: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    let differ: Vec<String> = want
        .iter()
        .zip(&got)
        .filter(|(w, g)| *w != g)
        .map(|(w, g)| format!("recorded {w}\n     got {g}"))
        .collect();
    assert_eq!(want.len(), got.len(), "{GOLDEN} lists other runs");
    assert!(differ.is_empty(), "runs changed:\n{}", differ.join("\n"));
}
