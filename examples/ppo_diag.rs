//! Where the deterministic policy of a saved PPO run fails: for each failed evaluation
//! episode, the final position, speed, and distance to every sub-region centre.
//!
//! `cargo run --release --example ppo_diag -- RUN_DIR [EPISODES]`

use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first() else {
        eprintln!("usage: ppo_diag RUN_DIR [EPISODES]");
        std::process::exit(2);
    };
    let episodes = args.get(1).and_then(|n| n.parse().ok()).unwrap_or(50);
    use tlc::runtime::run::ppo::{open_run, OpenRun};
    let mut t = match open_run(std::path::Path::new(dir)) {
        Ok(OpenRun::Particle(t)) => t,
        Ok(OpenRun::Grid(_)) => {
            eprintln!("{dir}: a grid run; ppo_diag reads particle runs");
            std::process::exit(2);
        }
        Err(e) => {
            eprintln!("{}", e.render());
            std::process::exit(2);
        }
    };
    let mut out = std::io::stdout().lock();
    let mut failures = 0;
    for e in 0..episodes {
        let tr = t.record(e);
        if tr.success {
            continue;
        }
        failures += 1;
        let positions: Vec<[f64; 2]> = tr.observations.iter().map(|o| [o[0], o[1]]).collect();
        let n = positions.len();
        let p = positions[n - 1];
        let q = positions[n.saturating_sub(2)];
        let speed = (p[0] - q[0]).hypot(p[1] - q[1]) / 0.1;
        let d: Vec<String> = t
            .env()
            .sub_regions()
            .iter()
            .map(|s| format!("{:.3}", (p[0] - s[0]).hypot(p[1] - s[1])))
            .collect();
        // a closed pipe (`| head`) ends the listing quietly
        let line = writeln!(
            out,
            "episode {e}: end ({:+.3}, {:+.3}) speed {speed:.3} states {:?} distances {}",
            p[0],
            p[1],
            tr.automaton_states[n - 1],
            d.join(" ")
        );
        if line.is_err() {
            return;
        }
    }
    let _ = writeln!(out, "{failures} of {episodes} failed");
}
