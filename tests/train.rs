//! `tlc train --env grid`: the run directory, reproducibility, and checked configs.

use std::process::Command;

fn tlc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("tlc-train-{}-{name}", std::process::id()))
}

fn config(body: &str) -> std::path::PathBuf {
    let path =
        dir(&format!("{:x}.toml", body.len() * 31 + body.bytes().map(usize::from).sum::<usize>()));
    std::fs::write(&path, body).unwrap();
    path
}

/// `tlc train --env grid` on the grid spec with a config, an optional seed and a run directory.
fn train_grid(
    cfg: &std::path::Path,
    seed: Option<&str>,
    out: &std::path::Path,
) -> std::process::Output {
    let mut args = vec!["train", "--env", "grid", "--fsa", "fixtures/specs/grid.tl"];
    args.extend(["--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    if let Some(seed) = seed {
        args.extend(["--seed", seed]);
    }
    tlc(&args)
}

const SMALL: &str =
    "[q]\nupdates = 20000\nlog_every = 2000\nlearning_rate = 0.3\nepsilon_steps = 15000\n";

#[test]
fn the_same_seed_gives_the_same_metrics_byte_for_byte() {
    let cfg = config(SMALL);
    let (a, b, c) = (dir("a"), dir("b"), dir("c"));
    for (out, seed) in [(&a, "3"), (&b, "3"), (&c, "4")] {
        let o = train_grid(&cfg, Some(seed), out);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(read(&a, "metrics.csv"), read(&b, "metrics.csv"));
    assert_eq!(read(&a, "summary.json"), read(&b, "summary.json"));
    assert_ne!(read(&a, "metrics.csv"), read(&c, "metrics.csv"), "another seed, another run");
    // the config actually used is saved, seed included, and reads back
    let used = String::from_utf8(read(&a, "config.toml")).unwrap();
    assert!(used.contains("seed = 3") && used.contains("updates = 20000"), "{used}");
    let metrics = String::from_utf8(read(&a, "metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 1 + 10);
    assert!(metrics.starts_with("updates,env_steps,episodes,episode_length_mean,episode_length_std,success_fraction,mean_return\n"));
    let summary: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    assert_eq!(summary["episodes"], 50);
    assert_eq!(summary["hierarchical"], true);
    assert!(summary["success_rate"].as_f64().unwrap() >= 0.0);
}

#[test]
fn configs_are_checked_before_training() {
    for (body, message) in [
        ("[q]\nlearning_rate = 2\n", "q.learning_rate: must be in (0, 1]"),
        ("[q]\nlearnin_rate = 0.1\n", "unknown field `learnin_rate`"),
        ("[mdp]\nhorizon = 0\n", "mdp.horizon: must be positive"),
        ("[mdp]\nreward = \"shaped\"\n", "unknown variant `shaped`"),
        ("size = 1\n", "size: must be in 2..=64"),
    ] {
        let cfg = config(body);
        let o = train_grid(&cfg, None, &dir("x"));
        assert_eq!(o.status.code(), Some(2), "{body}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(message), "{body}: {err}");
    }
    let p = dir("p");
    let mut args = vec!["train", "--env", "particle", "--fsa", "fixtures/specs/particle.tl"];
    args.extend(["--algo", "q", "--out", p.to_str().unwrap()]);
    let o = tlc(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("learned with PPO"));
    let o = tlc(&["train", "--env", "particle", "--resume", "--out", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no checkpoint to resume from"));
    assert!(!p.exists(), "a refused run leaves nothing behind");
}

/// The PPO machinery through the command line (learning is `tests/ppo.rs`'s): train, evaluate,
/// and a run stopped halfway and resumed that ends with the uninterrupted run's metrics.
#[test]
fn particle_runs_train_evaluate_and_resume() {
    let body = "iterations = 4\nepisodes_per_iteration = 2\npolicy_hidden = [8]\nvalue_hidden = [8]\ncheckpoint_every = 2\neval_episodes = 3\nhorizon = 30\n";
    let whole = config(body);
    let half = config(&body.replace("iterations = 4", "iterations = 2"));
    let (a, b) = (dir("ppo-a"), dir("ppo-b"));
    let train = |cfg: &std::path::Path, out: &std::path::Path, resume: bool| {
        let mut args = vec!["train", "--env", "particle", "--fsa", "fixtures/specs/particle.tl"];
        args.extend(["--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        if resume {
            args.push("--resume");
        }
        let o = tlc(&args);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let line = train(&whole, &a, false);
    assert!(line.starts_with("main: success "), "{line}");
    train(&half, &b, false);
    train(&whole, &b, true);
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(read(&a, "metrics.csv"), read(&b, "metrics.csv"));
    assert_eq!(read(&a, "summary.json"), read(&b, "summary.json"));
    for png in ["learning_curve.png", "trajectories.png"] {
        assert!(read(&a, png).starts_with(b"\x89PNG"), "{png}");
    }
    let o = tlc(&["eval", a.to_str().unwrap(), "--episodes", "3", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let saved: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    assert_eq!(s, saved, "the first evaluation episodes are summary.json's");
    let o = tlc(&["eval", dir("nowhere").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

fn summary(out: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap()
}

/// SPEC 10 on the grid: both variants at 100% success with zero optimality gap, over 3 seeds,
/// with configs/grid-shortest.toml (the paper's settings do not get there: see that file).
#[test]
fn grid_results_reach_the_optimum() {
    let cfg = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/grid-shortest.toml");
    for spec in ["fixtures/specs/grid.tl", "fixtures/specs/grid_flat.tl"] {
        for seed in ["0", "1", "2"] {
            let out = dir(&format!("spec10-{}-{seed}", spec.len()));
            let o = tlc(&[
                "train",
                "--env",
                "grid",
                "--fsa",
                spec,
                "--config",
                cfg.to_str().unwrap(),
                "--seed",
                seed,
                "--out",
                out.to_str().unwrap(),
            ]);
            assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
            let s = summary(&out);
            assert_eq!(s["hierarchical"], spec == "fixtures/specs/grid.tl");
            assert_eq!(s["success_rate"], 1.0, "{spec} seed {seed}");
            for e in s["evaluation"].as_array().unwrap() {
                assert_eq!(e["length"], e["optimal"], "{spec} seed {seed}: {e}");
            }
            assert_eq!(s["optimality_gap_mean"], 0.0);
        }
    }
}

/// Issue 14, row 1: tasks with an avoid region (`fixtures/specs/avoid.tl`, the stricter
/// hierarchy `avoid_hierarchical.tl`, whose way from A to B goes round the wall, and
/// `avoid_child.tl`, whose sub-task has the trap) reach 100% at
/// the optimal length with the shipped configs/grid-shortest.toml over 3 seeds (before it was
/// changed: 0% on the hierarchy, the greedy policy standing still); and the paper's reward
/// (learning rate 1) now finishes the flat one: before the trap penalty its greedy policy
/// walked into the wall from half the starts (0.50 success).
#[test]
fn the_avoid_tasks_reach_the_optimum_and_the_paper_reward_no_longer_pays_for_the_trap() {
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/grid-shortest.toml");
    let paper = config("[mdp]\nreward = \"paper\"\n[q]\nlearning_rate = 1.0\n");
    let runs = [
        (shipped.as_path(), "avoid", ["0", "1", "2"].as_slice(), 0.0),
        (shipped.as_path(), "avoid_hierarchical", &["0", "1", "2"], 0.0),
        (shipped.as_path(), "avoid_child", &["0", "1", "2"], 0.0),
        (&paper, "avoid", &["0"], 0.1),
    ];
    for (cfg, spec, seeds, gap) in runs {
        for &seed in seeds {
            let out = dir(&format!("{spec}-{}-{seed}", cfg.display().to_string().len()));
            let spec_path = format!("fixtures/specs/{spec}.tl");
            let mut args = vec!["train", "--env", "grid", "--fsa", &spec_path, "--config"];
            args.extend([cfg.to_str().unwrap(), "--seed", seed, "--out", out.to_str().unwrap()]);
            let o = tlc(&args);
            assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
            let s = summary(&out);
            assert_eq!(s["success_rate"], 1.0, "{spec} with {} seed {seed}", cfg.display());
            assert!(s["optimality_gap_mean"].as_f64().unwrap() <= gap, "{s}");
        }
    }
}

#[test]
fn runs_have_plots_and_the_reward_trace_adds_up_to_the_returns() {
    let cfg = config(SMALL);
    let (out, trace) = (dir("plots"), dir("trace.jsonl"));
    let mut args = vec!["train", "--env", "grid", "--fsa", "fixtures/specs/grid.tl"];
    args.extend(["--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    args.extend(["--trace-rewards", trace.to_str().unwrap()]);
    let o = tlc(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for png in ["learning_curve.png", "trajectories.png", "arrow_maps.png"] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 1000, "{png}");
    }
    // One line a step; the episodes that ended in the first 2000 updates have the mean return
    // of the first metrics row.
    let text = std::fs::read_to_string(&trace).unwrap();
    let steps: Vec<serde_json::Value> =
        text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(steps.len(), 20000);
    let (mut returns, mut ret) = (Vec::new(), 0.0);
    for s in &steps[..2000] {
        let r = s["reward"].as_f64().unwrap();
        let (sparse, dense) = (s["sparse"].as_f64().unwrap(), s["dense"].as_f64().unwrap());
        assert!((r - sparse - dense).abs() < 1e-12, "{s}");
        assert_eq!(s["states_before"].as_array().unwrap().len(), 3);
        ret += r;
        if s["terminated"] == true || s["truncated"] == true {
            returns.push(ret);
            ret = 0.0;
        }
    }
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let first: Vec<f64> =
        metrics.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first[2], returns.len() as f64, "episodes in the first row");
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    assert!((first[6] - mean).abs() < 1e-9, "{} vs {mean}", first[6]);
    // literals name predicates of the spec
    assert!(steps.iter().all(|s| s["literal"].is_null()
        || ["A", "B", "C", "D", "!A", "!B", "!C", "!D"].contains(&s["literal"].as_str().unwrap())));

    // tlc plot overlays runs
    let png = dir("overlay.png");
    let o =
        tlc(&["plot", out.to_str().unwrap(), out.to_str().unwrap(), "-o", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let o = tlc(&[
        "plot",
        "--pool",
        out.to_str().unwrap(),
        out.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // without a font, plots are drawn without text
    let bare = dir("bare.png");
    let o = Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(["plot", out.to_str().unwrap(), "-o", bare.to_str().unwrap()])
        .env("TLC_FONT", "none")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&bare).unwrap().starts_with(b"\x89PNG"));
    let o = tlc(&["plot", dir("nowhere").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("metrics.csv"));
}

#[test]
fn arrow_states_are_checked() {
    let cfg = config("[q]\nupdates = 1000\n[plot]\narrow_states = [[0, 0]]\n");
    let o = train_grid(&cfg, None, &dir("arrows"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("plot.arrow_states: [0, 0]"));
}

#[test]
fn demo_prints_the_table_and_writes_the_plots() {
    let out = dir("demo");
    let o = tlc(&["demo", "--seeds", "1", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    // what works leads, the paper's settings follow as the comparison, each row with a reason
    let rows: Vec<&str> =
        table.lines().filter(|l| l.starts_with("| ") && !l.contains("---")).collect();
    let cells = |r: &str| {
        r.trim_matches(|c| c == '|' || c == ' ')
            .split(" | ")
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    let order: Vec<(String, String)> =
        rows[1..].iter().map(|r| (cells(r)[0].clone(), cells(r)[1].clone())).collect();
    let expected = [
        ("shortest", "hierarchical"),
        ("shortest", "flat"),
        ("paper", "hierarchical"),
        ("paper", "flat"),
    ];
    assert_eq!(order, expected.map(|(s, v)| (s.to_string(), v.to_string())), "{table}");
    assert_eq!(cells(rows[0]).last().unwrap(), "why");
    for r in &rows[1..] {
        assert!(cells(r).last().unwrap().len() > 40, "a reason on every row: {r}");
    }
    assert!(table.contains("| shortest | hierarchical | 1.00 |"), "{table}");
    assert!(table.contains("| shortest | flat | 1.00 |"), "{table}");
    // it ends by pointing to the plots it wrote, each of which exists
    let plots: Vec<&str> = table
        .lines()
        .skip_while(|l| *l != "Plots:")
        .skip(1)
        .filter_map(|l| l.trim_start().split("  ").next().filter(|p| p.ends_with(".png")))
        .collect();
    assert_eq!(plots.len(), 5, "{table}");
    for p in &plots {
        assert!(std::path::Path::new(p).exists(), "{p}");
    }
    for f in ["learning_curves_paper.png", "learning_curves_shortest.png"] {
        assert!(plots.contains(&out.join(f).to_str().unwrap()), "{f}: {table}");
    }
    assert!(out.join("paper-flat-seed0/summary.json").exists());
}

/// Issue 14, row 3: a predicate that holds on every cell leaves no start cell: a clear error,
/// exit 2, not a panic.
#[test]
fn a_predicate_true_on_every_cell_is_an_error_not_a_panic() {
    let spec = dir("everywhere.tl");
    std::fs::write(
        &spec,
        "var x, y; pred safe = x >= 0; pred goal = abs(x-8)+abs(y-8) < 0.5; task main = safe U goal;",
    )
    .unwrap();
    let out = dir("everywhere");
    let o = tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no start cell") && err.contains("`safe` holds on every cell"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists());
}

/// Issue 14, row 9: evaluation keeps only what the plots need. With an unreachable goal and
/// the longest horizon allowed, each evaluation path stops at the first repeated state (the
/// greedy policy cycles from there), so it is never longer than the states; a longer horizon
/// is refused, naming the limit.
#[test]
fn evaluation_memory_does_not_grow_with_the_horizon() {
    use tlc::runtime::mdp::MAX_HORIZON;
    use tlc::runtime::run::grid::GridConfig;
    let text = "var x, y; pred goal = x > 100; task main = F goal;";
    let spec = tlc::load_spec(&tlc::span::Source::new("unreachable.tl", text), &[]).unwrap();
    let art = tlc::artifact::Artifact::compile(
        &spec,
        &[],
        spec.root().unwrap(),
        false,
        tlc::automaton::DEFAULT_MAX_STATES,
    )
    .unwrap();
    let mut run = GridConfig::default();
    run.mdp.horizon = Some(MAX_HORIZON);
    run.q.updates = 2000;
    run.q.log_every = 1000;
    run.eval_episodes = 5;
    let out = dir("long-horizon");
    let summary =
        tlc::runtime::run::grid::train_grid(&art, art.root.index(), &run, &out, None, |_| {})
            .unwrap();
    let states = 81 * 2;
    for e in &summary.evaluation {
        assert!(!e.success);
        assert_eq!(e.length, MAX_HORIZON, "the episode still counts as running to the horizon");
        assert!(e.path.len() <= states + 1, "{} cells kept", e.path.len());
    }
    let cfg = config(&format!("[mdp]\nhorizon = {}\n", MAX_HORIZON + 1));
    let o = train_grid(&cfg, None, &dir("too-long"));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("mdp.horizon: must be at most 100000"), "{err}");
}

/// PPO on the grid (`--learner ppo`, a categorical policy) through the command line: the run
/// directory says its world and horizon, `tlc eval` reads it, and `--resume` with a new
/// `--config` (only `iterations` raised) needs no `--fsa` (issue 26, row 8).
#[test]
fn ppo_runs_on_the_grid_and_resumes_with_a_new_config() {
    let body = "iterations = 2\nepisodes_per_iteration = 2\npolicy_hidden = [8]\nvalue_hidden = [8]\ncheckpoint_every = 1\neval_episodes = 3\n";
    let (cfg, more) = (config(body), config(&body.replace("iterations = 2", "iterations = 3")));
    let out = dir("grid-ppo");
    let mut args = vec!["train", "--env", "grid", "--learner", "ppo"];
    args.extend(["--fsa", "fixtures/specs/grid.tl", "--config", cfg.to_str().unwrap()]);
    args.extend(["--out", out.to_str().unwrap()]);
    let o = tlc(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    assert_eq!(read("world.txt"), "grid\n");
    assert!(read("config.toml").contains("[mdp]") && read("config.toml").contains("horizon = 100"));
    assert_eq!(read("metrics.csv").lines().count(), 1 + 2);
    for png in ["learning_curve.png", "trajectories.png"] {
        assert!(out.join(png).exists(), "{png}");
    }
    let o = tlc(&["eval", out.to_str().unwrap(), "--episodes", "3", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"success_rate\""));
    let mut args = vec!["train", "--env", "grid", "--learner", "ppo", "--resume"];
    args.extend(["--config", more.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let o = tlc(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read("metrics.csv").lines().count(), 1 + 3);
    // the run is a grid run: resuming it as a particle run is refused
    let mut args = vec!["train", "--env", "particle", "--resume", "--out", out.to_str().unwrap()];
    args.extend(["--config", more.to_str().unwrap()]);
    let o = tlc(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds a grid run"));
}
