//! Newcomer friction (issue 14, row 13): the console never prints NaN, `tlc eval` on a grid
//! run says it is for PPO runs, `tlc plot` does not put grid updates and PPO iterations on one
//! axis. (The mixed-task hint is `fixtures/errors/mixed_task.err`.)

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tlc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tlc runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tlc-newcomer-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a scratch directory");
    d
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temporary paths")
}

/// A grid run of `spec` with few updates in `dir/run`; its console line.
fn grid_run(dir: &Path, spec: &str) -> (PathBuf, String) {
    let cfg = dir.join("small.toml");
    std::fs::write(&cfg, "[q]\nupdates = 2000\nlog_every = 1000\n").expect("config written");
    let run = dir.join("run");
    let o = tlc(&["train", "--env", "grid", "--fsa", spec, "--config", s(&cfg), "--out", s(&run)]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    (run, String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn no_successful_episode_prints_a_dash_not_nan() {
    let d = scratch("gap");
    let spec = d.join("unreachable.tl");
    std::fs::write(&spec, "var x, y; pred goal = x > 100; task main = F goal;").unwrap();
    let (run, line) = grid_run(&d, s(&spec));
    assert!(line.contains("optimality gap – (no successful episode)"), "{line}");
    assert!(!line.contains("NaN"), "{line}");
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    assert!(summary.contains("\"optimality_gap_mean\": null"), "{summary}");
}

#[test]
fn eval_of_a_grid_run_says_it_is_for_ppo_runs() {
    let d = scratch("eval");
    let (run, _) = grid_run(&d, "fixtures/specs/grid.tl");
    let o = tlc(&["eval", s(&run)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("is a Q-learning run: `tlc eval` evaluates PPO runs"), "{err}");
    assert!(err.contains("summary.json") && !err.contains("unknown field"), "{err}");
}

/// Every learner's metrics have environment steps, the axis of every learning curve: a
/// Q-learning run and a PPO run go on one figure (they once did not share an axis, and were
/// refused).
#[test]
fn plot_draws_q_learning_and_ppo_runs_on_one_axis() {
    let d = scratch("mix");
    let (grid, _) = grid_run(&d, "fixtures/specs/grid.tl");
    // a PPO run directory: its metrics are what matter here
    let ppo = d.join("ppo");
    std::fs::create_dir_all(&ppo).unwrap();
    std::fs::copy(grid.join("metrics.csv"), ppo.join("metrics.csv")).unwrap();
    std::fs::write(ppo.join("checkpoint.json"), "{}").unwrap();
    // the success rate is a curve of its own, beside the length (issue 26 row 11): the
    // metrics' `success_fraction`, point for point
    let curve = tlc::runtime::run::metrics::read_curve(&grid).unwrap();
    let metrics = std::fs::read_to_string(grid.join("metrics.csv")).unwrap();
    let header: Vec<&str> = metrics.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "success_fraction").unwrap();
    let success: Vec<f64> =
        metrics.lines().skip(1).map(|l| l.split(',').nth(col).unwrap().parse().unwrap()).collect();
    assert_eq!(curve.points.iter().map(|p| p.success).collect::<Vec<_>>(), success);
    let out = d.join("mixed.png");
    let o = tlc(&["plot", s(&grid), s(&ppo), "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&out).unwrap().starts_with(b"\x89PNG"));
    // a metrics file without the common axis is refused by name
    std::fs::write(ppo.join("metrics.csv"), "updates,episode_length_mean\n1,2\n").unwrap();
    let o = tlc(&["plot", s(&ppo), "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no column `env_steps`"));
}

/// The README's config listings are the defaults, field for field: the grid's (after "Every
/// config field has a default: the study's") and PPO's (after "each documented on its
/// field").
#[test]
fn the_readme_lists_every_config_field_with_its_default() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md");
    let block = |after: &str| {
        let at = readme.find(after).unwrap_or_else(|| panic!("README: no `{after}`"));
        let start = at + readme[at..].find("```toml\n").expect("a toml block") + 8;
        let end = start + readme[start..].find("```").expect("its end");
        readme[start..end].to_string()
    };
    let grid = block("Every config field has a default: the study's");
    let parsed = tlc::runtime::run::grid::GridConfig::from_toml("README", &grid)
        .unwrap_or_else(|e| panic!("{}", e.render()));
    assert_eq!(parsed, tlc::runtime::run::grid::GridConfig::default());
    let ppo = block("each documented on its field");
    let parsed = tlc::runtime::learn::ppo::PpoConfig::from_toml("README", &ppo)
        .unwrap_or_else(|e| panic!("{}", e.render()));
    assert_eq!(parsed, tlc::runtime::learn::ppo::PpoConfig::default());
    // every field is listed (commented-out optional ones count)
    let json = serde_json::to_value(tlc::runtime::learn::ppo::PpoConfig::default()).unwrap();
    for field in json.as_object().unwrap().keys() {
        assert!(ppo.contains(&format!("{field} =")) || field == "mdp", "README lacks `{field}`");
    }
}
