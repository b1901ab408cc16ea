//! PPO runs on the particle world, for the reproduction protocol of SPEC 9/10 (not part of CI).
//!
//! ```text
//! cargo run --release --example ppo_repro -- SPEC.tl OUT_DIR [--flat] [--config run.toml]
//!     [--seed N] [--iterations N] [--every K]
//! ```
//!
//! Trains with `tlc::runtime::run::ppo::train_ppo`, prints a line every K iterations
//! (success fraction and episode length over the last K iterations, the action std, seconds
//! per iteration), and the final summary as JSON.

use std::path::PathBuf;
use std::time::Instant;

use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::learn::ppo::{IterationRow, PpoConfig};
use tlc::runtime::run::ppo::{train_ppo, World};
use tlc::span::Source;

fn main() {
    if let Err(e) = run() {
        eprintln!("{}", e.render());
        std::process::exit(2);
    }
}

fn run() -> tlc::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = || {
        tlc::Error::new(tlc::ErrorKind::Usage, "usage: ppo_repro SPEC.tl OUT_DIR [--flat] [--config run.toml] [--seed N] [--iterations N] [--every K]")
    };
    let (spec_path, out) = match (args.first(), args.get(1)) {
        (Some(s), Some(o)) => (s.clone(), PathBuf::from(o)),
        _ => return Err(usage()),
    };
    let mut flat = false;
    let mut config = PpoConfig::default();
    let mut every = 10usize;
    let mut i = 2;
    while i < args.len() {
        let value = || args.get(i + 1).cloned().ok_or_else(usage);
        let number = |v: String| v.parse::<u64>().map_err(|_| usage());
        match args[i].as_str() {
            "--flat" => {
                flat = true;
                i += 1;
                continue;
            }
            "--config" => {
                let path = value()?;
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    tlc::Error::new(tlc::ErrorKind::Io, format!("cannot read {path}: {e}"))
                })?;
                let seed = config.seed;
                config = PpoConfig::from_toml(&path, &text)?;
                if seed != 0 {
                    config.seed = seed;
                }
            }
            "--seed" => config.seed = number(value()?)?,
            "--iterations" => config.iterations = number(value()?)? as usize,
            "--every" => every = number(value()?)?.max(1) as usize,
            _ => return Err(usage()),
        }
        i += 2;
    }
    config.check()?;
    let text = std::fs::read_to_string(&spec_path).map_err(|e| {
        tlc::Error::new(tlc::ErrorKind::Io, format!("cannot read {spec_path}: {e}"))
    })?;
    let source = Source::new(spec_path.as_str(), text);
    let spec = tlc::load_spec(&source, &[])?;
    let artifact = Artifact::compile(&spec, &[], spec.root()?, flat, DEFAULT_MAX_STATES)?;
    let root = artifact.root.index();
    let start = Instant::now();
    let mut last = Instant::now();
    let mut window: Vec<IterationRow> = Vec::new();
    let mut progress = |row: &IterationRow| {
        window.push(row.clone());
        if window.len() == every {
            let k = window.len() as f64;
            let success = window.iter().map(|r| r.episodes.success_fraction).sum::<f64>() / k;
            let length = window.iter().map(|r| r.episodes.episode_length_mean).sum::<f64>() / k;
            let ret = window.iter().map(|r| r.episodes.mean_return).sum::<f64>() / k;
            println!(
                "iter {:4}  success {:.3}  length {:6.1}  return {:8.3}  std {:.3}  kl {:.4}  {:.3} s/iter",
                row.episodes.updates,
                success,
                length,
                ret,
                row.action_std,
                row.approx_kl,
                last.elapsed().as_secs_f64() / k
            );
            window.clear();
            last = Instant::now();
        }
    };
    let summary = train_ppo(World::Particle, &config, &artifact, root, &out, false, &mut progress)?;
    println!("{}", serde_json::to_string(&summary).expect("serializes"));
    println!("wall time {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
