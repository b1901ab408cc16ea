//! `tlc study` end to end on a tiny suite (seconds): every task × variant × settings × seed
//! trained, the results summarised over the seeds, the figures drawn, and a second run reading
//! the runs back instead of training them again.

use std::process::Command;

use tlc::runtime::run::study::mean_interval;

fn tlc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn a_small_study_runs_end_to_end_and_resumes() {
    let dir = std::env::temp_dir().join(format!("tlc-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    std::fs::write(
        dir.join("q.toml"),
        "eval_episodes = 5\n[mdp]\nreward = \"acceptance\"\nw = 0.0\n[q]\nupdates = 4000\nlog_every = 1000\nlearning_rate = 1.0\ninitial = 1.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("ppo.toml"),
        "iterations = 2\nepisodes_per_iteration = 2\npolicy_hidden = [8]\nvalue_hidden = [8]\neval_episodes = 3\n",
    )
    .unwrap();
    let suite = format!(
        "seeds = [0, 1]\n[[tasks]]\nname = \"paper\"\nspec = \"{root}/fixtures/specs/grid.tl\"\n\
         [[tasks]]\nname = \"avoid\"\nspec = \"{root}/fixtures/specs/avoid.tl\"\nvariants = [\"flat\"]\n\
         [[tasks]]\nname = \"particle\"\nspec = \"{root}/fixtures/specs/particle.tl\"\nvariants = [\"hierarchical\"]\nworld = \"particle\"\n\
         [[settings]]\nname = \"q\"\nlearner = \"q\"\nconfig = \"q.toml\"\n\
         [[settings]]\nname = \"ppo\"\nlearner = \"ppo\"\nconfig = \"ppo.toml\"\n"
    );
    std::fs::write(dir.join("suite.toml"), suite).unwrap();
    let out = dir.join("out");
    let (suite, out_s) = (dir.join("suite.toml"), out.to_str().unwrap().to_string());
    let o = tlc(&["study", suite.to_str().unwrap(), "--out", &out_s]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    // (paper: hierarchical and flat; avoid: flat) × 2 settings, and the particle task's PPO
    // settings (Q-learning runs on the grid only)
    assert_eq!(results.as_array().unwrap().len(), 3 * 2 + 1);
    assert!(out.join("runs/particle-hierarchical-ppo-seed1/summary.json").exists());
    assert!(!out.join("runs/particle-hierarchical-q-seed0").exists());
    for row in results.as_array().unwrap() {
        assert_eq!(row["runs"].as_array().unwrap().len(), 2, "{row}");
        let (lo, hi) = (
            row["success_interval"][0].as_f64().unwrap(),
            row["success_interval"][1].as_f64().unwrap(),
        );
        let mean = row["success_mean"].as_f64().unwrap();
        assert!(0.0 <= lo && lo <= mean && mean <= hi && hi <= 1.0, "{row}");
    }
    let md = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(md.starts_with("Reproduce: `tlc study "), "{md}");
    assert_eq!(
        md.lines().filter(|l| l.starts_with("| paper ") || l.starts_with("| avoid ")).count(),
        6
    );
    for figure in ["paper.png", "avoid.png", "particle.png"] {
        assert!(std::fs::read(out.join(figure)).unwrap().starts_with(b"\x89PNG"), "{figure}");
    }
    // a second run reads the runs back: nothing is trained again
    let metrics = out.join("runs/paper-flat-q-seed1/metrics.csv");
    let before = std::fs::metadata(&metrics).unwrap().modified().unwrap();
    let o = tlc(&["study", suite.to_str().unwrap(), "--out", &out_s]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::metadata(&metrics).unwrap().modified().unwrap(), before);
    assert_eq!(std::fs::read_to_string(out.join("results.md")).unwrap(), md);
    // a settings file edited since: its runs are trained again, the others read back
    let ppo_metrics = out.join("runs/paper-flat-ppo-seed1/metrics.csv");
    let ppo_before = std::fs::metadata(&ppo_metrics).unwrap().modified().unwrap();
    let q = std::fs::read_to_string(dir.join("q.toml")).unwrap();
    std::fs::write(dir.join("q.toml"), q.replace("updates = 4000", "updates = 5000")).unwrap();
    let o = tlc(&["study", suite.to_str().unwrap(), "--out", &out_s]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let config = std::fs::read_to_string(out.join("runs/paper-flat-q-seed1/config.toml")).unwrap();
    assert!(config.contains("updates = 5000"), "{config}");
    assert_eq!(std::fs::metadata(&ppo_metrics).unwrap().modified().unwrap(), ppo_before);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_suite_is_refused_with_its_location() {
    let dir = std::env::temp_dir().join(format!("tlc-study-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let suite = dir.join("suite.toml");
    std::fs::write(&suite, "seeds = [0]\n[[tasks]]\nname = \"a\"\nspec = \"x.tl\"\n[[settings]]\nname = \"s\"\nlearner = \"sarsa\"\n").unwrap();
    let o = tlc(&["study", suite.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("suite.toml:7") && err.contains("sarsa"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn intervals_follow_students_t() {
    assert_eq!(mean_interval(&[1.0, 1.0, 1.0]), (1.0, (1.0, 1.0)));
    let (m, (lo, hi)) = mean_interval(&[0.5, 0.7]);
    // mean 0.6, s = 0.1414, t(1) = 12.706: the half width 1.27 is clipped to [0, 1]
    assert!((m - 0.6).abs() < 1e-12 && lo == 0.0 && hi == 1.0);
    let (m, (lo, hi)) = mean_interval(&[0.2, 0.4, 0.6, 0.8, 1.0]);
    // s² = 0.4 / 4 = 0.1, t(4) = 2.776
    let half = 2.776 * (0.1f64 / 5.0).sqrt();
    assert!(
        (m - 0.6).abs() < 1e-12
            && (lo - (0.6 - half)).abs() < 1e-9
            && (hi - (0.6 + half)).abs() < 1e-9
    );
}
