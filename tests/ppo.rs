//! PPO on the particle world: the config, the run directory, reproducibility across threads,
//! checkpoint and resume, divergence, and (ignored by default) learning an easy task.

use std::path::{Path, PathBuf};

use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::learn::ppo::{AutomatonEncoding, PpoConfig};
use tlc::runtime::run::ppo::{self, evaluate, particle_trainer, World};
use tlc::span::Source;

fn artifact_of(name: &str, text: &str) -> Artifact {
    let spec = tlc::load_spec(&Source::new(name, text), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap()
}

fn particle() -> Artifact {
    let path = "fixtures/specs/particle.tl";
    artifact_of(path, &std::fs::read_to_string(path).unwrap())
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tlc-ppo-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A machinery-sized run: tiny networks, short episodes.
fn small() -> PpoConfig {
    PpoConfig {
        seed: 7,
        iterations: 4,
        episodes_per_iteration: 3,
        horizon: Some(25),
        minibatch: 16,
        epochs: 2,
        policy_hidden: vec![16, 8],
        value_hidden: vec![16],
        checkpoint_every: 1,
        eval_episodes: 4,
        ..PpoConfig::default()
    }
}

fn read(d: &Path, f: &str) -> Vec<u8> {
    std::fs::read(d.join(f)).unwrap_or_else(|e| panic!("{}: {e}", d.join(f).display()))
}

#[test]
fn defaults_are_table_1_and_sb3() {
    let c = PpoConfig::default();
    assert_eq!((c.learning_rate, c.gamma, c.gae_lambda), (1e-4, 0.98, 0.98));
    assert_eq!(
        (
            c.settings(World::Particle.horizon()).horizon,
            c.episodes_per_iteration,
            c.minibatch,
            c.epochs
        ),
        (150, 10, 64, 10)
    );
    assert_eq!((c.clip, c.vf_coef, c.ent_coef, c.iterations, c.mdp.w), (0.2, 0.1, 0.14, 700, 0.2));
    assert_eq!((c.max_grad_norm, c.adam_eps, c.log_std_init), (0.5, 1e-5, 0.0));
    assert!(c.normalize_advantage && c.bootstrap_truncated);
    assert_eq!(c.policy_hidden, [300, 200, 100]);
    assert_eq!(c.automaton_encoding, AutomatonEncoding::Integer);
    // the TOML of the defaults reads back to them
    assert_eq!(PpoConfig::from_toml("run.toml", &c.to_toml()).unwrap(), c);
}

#[test]
fn bad_configs_name_the_field() {
    for (text, field) in [
        ("clip = 1.5\n", "clip"),
        ("gamma = 2.0\n", "gamma"),
        ("minibatch = 0\n", "minibatch"),
        ("learning_rate = -1.0\n", "learning_rate"),
        ("policy_hidden = []\n", "policy_hidden"),
        ("log_std_min = 1.0\nlog_std_max = 0.0\n", "log_std_min"),
        ("[mdp]\nw = -1.0\n", "mdp.w"),
        ("clips = 0.1\n", "clips"),
        ("epochs = \"ten\"\n", "epochs"),
        ("automaton_encoding = \"binary\"\n", "automaton_encoding"),
    ] {
        let e = PpoConfig::from_toml("run.toml", text).unwrap_err();
        assert!(e.message().contains(field), "{text:?}: {}", e.message());
        // located on the line that sets it
        let key = field.rsplit('.').next().unwrap();
        let line = text.lines().position(|l| l.starts_with(key)).unwrap() + 1;
        let at = e.location().unwrap_or_default();
        assert!(at.starts_with(&format!("run.toml:{line}:")), "{text:?}: {}", e.render());
    }
    let ok = PpoConfig::from_toml("run.toml", "ent_coef = 0.0\n[mdp]\nreward = \"potential\"\n");
    assert_eq!(ok.unwrap().ent_coef, 0.0);
}

#[test]
fn train_checkpoint_resume_and_evaluate() {
    let art = particle();
    let root = art.root.index();
    let (a, b) = (dir("whole"), dir("resumed"));
    let mut rows = 0;
    let whole =
        ppo::train_ppo(World::Particle, &small(), &art, root, &a, false, &mut |_| rows += 1)
            .unwrap();
    assert_eq!(rows, 4);
    for f in ["config.toml", "metrics.csv", "checkpoint.json", "summary.json", "fsa.json"] {
        assert!(a.join(f).exists(), "{f}");
    }
    let metrics = String::from_utf8(read(&a, "metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 1 + 4);
    assert!(metrics.starts_with("updates,env_steps,episodes,episode_length_mean,"));
    assert_eq!((whole.episodes, whole.iterations, whole.task.as_str()), (4, 4, "main"));
    assert!(whole.hierarchical);

    // stop after 2 iterations, then resume to 4: the same bytes as the uninterrupted run
    let first = PpoConfig { iterations: 2, ..small() };
    ppo::train_ppo(World::Particle, &first, &art, root, &b, false, &mut |_| {}).unwrap();
    let resumed = ppo::resume(&b, Some(4), &mut |_| {}).unwrap();
    assert_eq!(resumed, whole);
    for f in ["metrics.csv", "checkpoint.json", "summary.json", "config.toml"] {
        assert_eq!(read(&a, f), read(&b, f), "{f}");
    }
    // evaluation of the saved run reproduces the summary
    assert_eq!(evaluate(&a, 4).unwrap(), whole);
    // a resume with another config is refused
    let other = PpoConfig { clip: 0.3, ..small() };
    let e = ppo::train_ppo(World::Particle, &other, &art, root, &b, true, &mut |_| {}).unwrap_err();
    assert!(e.message().contains("another config"), "{}", e.message());
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn runs_do_not_depend_on_the_thread_count_and_the_seed_matters() {
    let art = particle();
    let root = art.root.index();
    let run = |threads: usize, seed: u64| {
        let mut t =
            particle_trainer(&PpoConfig { threads, seed, iterations: 2, ..small() }, &art, root)
                .unwrap();
        t.iteration().unwrap();
        t.iteration().unwrap();
        (t.metrics_csv(), t.checkpoint_json())
    };
    let one = run(1, 7);
    assert_eq!(one, run(2, 7));
    assert_eq!(one, run(3, 7));
    assert_ne!(one.0, run(2, 8).0);
}

#[test]
fn one_hot_and_flat_runs_work() {
    let path = "fixtures/specs/particle_flat.tl";
    let flat = artifact_of(path, &std::fs::read_to_string(path).unwrap());
    let cfg = PpoConfig { iterations: 1, automaton_encoding: AutomatonEncoding::OneHot, ..small() };
    let mut t = particle_trainer(&cfg, &flat, flat.root.index()).unwrap();
    assert_eq!(t.observation_size(), 18 + 48, "one block of the 48 flat states (no trap)");
    t.iteration().unwrap();
    let hier = particle();
    let cfg = PpoConfig { iterations: 1, relative_positions: true, ..small() };
    let mut t = particle_trainer(&cfg, &hier, hier.root.index()).unwrap();
    assert_eq!(t.observation_size(), 22, "four automata as integers");
    t.iteration().unwrap();
    // an evaluation episode step by step: it starts at rest away from every sub-region, moves
    // like the world, and the automaton states have one entry per task
    let tr = t.record(0);
    let subs = *t.env().sub_regions();
    let positions: Vec<[f64; 2]> = tr.observations.iter().map(|o| [o[0], o[1]]).collect();
    assert_eq!(positions.len(), tr.automaton_states.len());
    assert!(positions.len() == 26 || tr.success, "the horizon is 25 steps");
    assert!(subs.iter().all(|s| { (s[0] - positions[0][0]).hypot(s[1] - positions[0][1]) >= 0.1 }));
    assert!(tr.automaton_states.iter().all(|q| q.len() == 4));
    assert_eq!(tr, t.record(0), "the same episode twice");
}

#[test]
fn divergence_stops_with_an_error_and_keeps_the_last_good_checkpoint() {
    let art = particle();
    // a huge step on a large entropy bonus drives the log-std past f32's exp range
    let cfg = PpoConfig {
        iterations: 20,
        learning_rate: 1.0,
        ent_coef: 100.0,
        minibatch: 4,
        epochs: 5,
        ..small()
    };
    let d = dir("nan");
    let e = ppo::train_ppo(World::Particle, &cfg, &art, art.root.index(), &d, false, &mut |_| {})
        .unwrap_err();
    assert!(e.message().contains("not finite"), "{}", e.message());
    assert_eq!(e.kind(), tlc::ErrorKind::Diverged);
    let saved = String::from_utf8(read(&d, "checkpoint.json")).unwrap();
    assert!(!saved.is_empty());
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "a temporary file is left: {names:?}");
    // the kept checkpoint is a good one: it loads and evaluates
    let s = evaluate(&d, 2).unwrap();
    assert!(s.iterations >= 1 && s.iterations < 20, "{s:?}");
    std::fs::remove_dir_all(d).unwrap();
}

/// `F r11` alone on the particle world: from chance to a high success rate in a small budget
/// (measured: 0 before, 0.98 after; about 3 s in release). With the paper's flat reward
/// instead of the potential-based one, the same run reaches 0.88: the deterministic policy comes
/// to rest about 0.1 outside the sub-region (tools/ppo-repro/README.md).
#[test]
#[ignore = "learning test: cargo test --release -- --ignored"]
fn learns_an_easy_task() {
    let text = std::fs::read_to_string("fixtures/specs/particle.tl").unwrap();
    let text = text.replace("task main = F R1 & F R2 & F R3;", "task main = F r11;");
    let art = artifact_of("easy.tl", &text);
    let mut cfg = PpoConfig::from_toml(
        "easy.toml",
        "iterations = 300\nent_coef = 0.0\nlearning_rate = 3e-4\n\
         policy_hidden = [64, 64]\nvalue_hidden = [64, 64]\n[mdp]\nreward = \"potential\"\n",
    )
    .unwrap();
    cfg.eval_episodes = 50;
    let mut t = particle_trainer(&cfg, &art, art.root.index()).unwrap();
    let before = t.evaluate(50).success_rate;
    for _ in 0..cfg.iterations {
        t.iteration().unwrap();
    }
    let after = t.evaluate(50);
    eprintln!("success before {before}, after {after:?}");
    assert!(before <= 0.2, "the untrained policy is at chance: {before}");
    assert!(after.success_rate >= 0.9, "{after:?}");
}

#[test]
fn target_kl_stops_the_epochs_early_on_any_thread_count() {
    let art = particle();
    let run = |threads: usize, target_kl: Option<f64>| {
        let cfg = PpoConfig { threads, target_kl, epochs: 8, iterations: 2, ..small() };
        let mut t = particle_trainer(&cfg, &art, art.root.index()).unwrap();
        t.iteration().unwrap();
        t.iteration().unwrap();
        (t.rows().last().unwrap().gradient_steps, t.checkpoint_json())
    };
    let (full, _) = run(2, None);
    let (early, one) = run(1, Some(1e-6));
    assert!(early < full, "{early} < {full}");
    assert_eq!((early, one), run(2, Some(1e-6)));
    assert!(PpoConfig::from_toml("run.toml", "target_kl = 0.0\n").is_err());
}

/// A grid config that sets one field of a table keeps the grid's defaults for the rest of it
/// (not the table type's own, which are the paper's).
#[test]
fn a_partial_table_keeps_the_grid_defaults() {
    use tlc::runtime::mdp::RewardName;
    use tlc::runtime::run::grid::GridConfig;
    let c = GridConfig::from_toml(
        "run.toml",
        "[mdp]\nend_on_trap = false\n[q]\nseed_is_not_here = 1\n",
    );
    let e = c.unwrap_err().render();
    assert!(e.contains("seed_is_not_here") && e.contains("run.toml"), "{e}");
    let c = GridConfig::from_toml("run.toml", "[mdp]\nend_on_trap = false\n[q]\ngamma = 0.9\n")
        .unwrap();
    let d = GridConfig::default();
    assert!(!c.mdp.end_on_trap && c.q.gamma == 0.9);
    assert_eq!((c.mdp.reward, c.mdp.w), (RewardName::Acceptance, 0.0));
    assert_eq!((c.q.learning_rate, c.q.initial, c.q.updates), (1.0, 1.0, 300_000));
    assert_eq!(GridConfig { mdp: d.mdp, q: d.q, ..c.clone() }, d);
    // a value out of range is still located on its line
    let e = GridConfig::from_toml("run.toml", "[q]\nlearning_rate = 2.0\n").unwrap_err().render();
    assert!(e.contains("q.learning_rate") && e.contains("learning_rate = 2.0"), "{e}");
}

/// The shipped paper configs are the paper's settings (SPEC 9): the particle's are today's
/// defaults; the grid's were until the grid study (issue 29), whose settings
/// (`configs/grid-shortest.toml`) are the grid's defaults now.
#[test]
fn the_paper_configs_are_the_papers_and_the_shortest_the_grid_defaults() {
    let text = std::fs::read_to_string("configs/paper-particle.toml").unwrap();
    let mut c = PpoConfig::from_toml("configs/paper-particle.toml", &text).unwrap();
    assert_eq!(c.mdp.horizon, Some(150));
    c.mdp.horizon = None;
    assert_eq!(c, PpoConfig::default());
    // read over the particle world's defaults (guidance on), the paper's file is still the paper's
    use tlc::runtime::run::ppo::World;
    let mut over =
        PpoConfig::from_toml_over("paper-particle.toml", &text, &World::Particle.ppo_defaults())
            .unwrap();
    over.mdp.horizon = None;
    assert_eq!(over, PpoConfig::default());
    // the particle world's defaults are configs/particle-guidance.toml; the grid's the paper's
    let text = std::fs::read_to_string("configs/particle-guidance.toml").unwrap();
    let g = PpoConfig::from_toml("configs/particle-guidance.toml", &text).unwrap();
    assert_eq!(g, World::Particle.ppo_defaults());
    assert_eq!(World::Grid.ppo_defaults(), PpoConfig::default());
    let text = std::fs::read_to_string("configs/paper-grid.toml").unwrap();
    let mut g =
        tlc::runtime::run::grid::GridConfig::from_toml("configs/paper-grid.toml", &text).unwrap();
    assert_eq!(g.mdp.horizon, Some(100));
    g.mdp.horizon = None;
    assert_eq!(g, tlc::runtime::run::grid::GridConfig::paper());
    // the paper's values are the learner's and the MDP's own defaults, whatever the world's
    assert_eq!(g.q, tlc::runtime::learn::qlearn::QConfig::default());
    assert_eq!(g.mdp, tlc::runtime::mdp::MdpConfig::default());
    let text = std::fs::read_to_string("configs/grid-shortest.toml").unwrap();
    let s = tlc::runtime::run::grid::GridConfig::from_toml("configs/grid-shortest.toml", &text)
        .unwrap();
    assert_eq!(s, tlc::runtime::run::grid::GridConfig::default());
}
