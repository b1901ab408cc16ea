//! The `tlc` binary: exit codes (0 satisfied, 1 not satisfied, 2 bad input), output formats,
//! standard input, and errors on standard error.

use std::io::Write;
use std::process::{Command, Output, Stdio};

mod common;

fn tlc(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    // a run that fails before it reads its input closes the pipe: not the harness's concern
    if let Err(e) = input.write_all(stdin.unwrap_or("").as_bytes()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    drop(input);
    child.wait_with_output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap()
}

const GRID: &str = "fixtures/specs/grid.tl";
const SUCCESS: &str = "fixtures/traces/grid_success.csv";
const WRONG_ORDER: &str = "fixtures/traces/grid_wrong_order.csv";

#[test]
fn satisfied_exits_0() {
    let out = tlc(&["check", GRID, SUCCESS], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout),
        "task main: satisfied, robustness 1.5 (25 steps, accepted from step 23)\n"
    );
}

#[test]
fn not_satisfied_exits_1() {
    let out = tlc(&["check", GRID, WRONG_ORDER], None);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stdout).starts_with("task main: not satisfied, robustness -"));
}

#[test]
fn json_has_satisfied_and_robustness() {
    let out = tlc(&["check", GRID, WRONG_ORDER, "--task", "phi1", "--json"], None);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["task"], "phi1");
    assert_eq!(v["satisfied"], true);
    assert_eq!(v["robustness"], 1.5);
    assert_eq!(v["steps"], 25);
}

#[test]
fn flat_and_hierarchical_agree_on_the_fixtures() {
    for trace in [SUCCESS, WRONG_ORDER] {
        let h = tlc(&["check", GRID, trace, "--json"], None);
        let f = tlc(&["check", "fixtures/specs/grid_flat.tl", trace, "--json"], None);
        let h: serde_json::Value = serde_json::from_slice(&h.stdout).unwrap();
        let f: serde_json::Value = serde_json::from_slice(&f.stdout).unwrap();
        assert_eq!(h["satisfied"], f["satisfied"], "{trace}");
    }
}

#[test]
fn bare_formula_and_stdin() {
    let out = tlc(&["check", "-e", "F (x < 2) & F y > 6", "-"], Some("x,y\n5,5\n1,7\n"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout),
        "task main: satisfied, robustness 1 (2 steps, accepted from step 1)\n"
    );
    let out = tlc(&["check", "-", SUCCESS], Some("var x; task t = F (x > 100);"));
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn set_overrides_a_constant() {
    // with th = 0.5 the trajectory still passes through every region's centre: 0.5 - 0
    let out = tlc(&["check", GRID, SUCCESS, "--set", "th=0.5", "--json"], None);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["robustness"], 0.5);
    let out = tlc(&["check", GRID, SUCCESS, "--set", "nope=1"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("the spec has no const `nope`"));
}

#[test]
fn bad_input_exits_2_with_a_located_error() {
    let out = tlc(&["check", "fixtures/errors/unknown_name.tl", SUCCESS], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let expected = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/errors/unknown_name.err"),
    )
    .unwrap()
    .replace("unknown_name.tl", "fixtures/errors/unknown_name.tl");
    assert_eq!(text(&out.stderr), expected);

    let out = tlc(&["check", GRID, "fixtures/errors/bad_number.csv"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("fixtures/errors/bad_number.csv:3:3"));

    let out = tlc(&["check", GRID, "no/such/file.csv"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("cannot read `no/such/file.csv`"));
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["check"][..],
        &["check", GRID][..],
        &["check", "-e", "F a", GRID, SUCCESS][..],
        &["check", GRID, SUCCESS, "--task", "nope"][..],
        &["check", GRID, SUCCESS, "--rho-max", "0"][..],
        &["frobnicate"][..],
    ] {
        let out = tlc(args, None);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out.stderr));
    }
}

#[test]
fn deep_formula_on_the_command_line_is_an_error() {
    // one argument is limited to 128 KiB by the kernel: 60000 levels
    let deep = format!("{}a{}", "(".repeat(60_000), ")".repeat(60_000));
    let out = tlc(&["check", "-e", &deep, "-"], Some("a\n1\n"));
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("input nested too deeply"));
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tlc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stats(args: &[&str]) -> Vec<(String, u64, u64, u64, u64)> {
    let out = tlc(args, None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let n = |k: &str| t[k].as_u64().unwrap();
            (
                t["name"].as_str().unwrap().to_string(),
                n("states"),
                n("edges"),
                n("states_total"),
                n("edges_total"),
            )
        })
        .collect()
}

#[test]
fn stats_reproduce_the_papers_table() {
    // SPEC 3: (states, edges, edges_total) of the six automata
    let grid = tmp("grid_flat.json");
    let out = tlc(&["compile", "fixtures/specs/grid_flat.tl", "-o", grid.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let rows = stats(&["stats", grid.to_str().unwrap(), "--json"]);
    assert_eq!(rows, [("main".to_string(), 6, 17, 6, 18)]);

    let particle = tmp("particle.json");
    let out = tlc(
        &["compile", "fixtures/specs/particle.tl", "--flat", "-o", particle.to_str().unwrap()],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let rows = stats(&["stats", particle.to_str().unwrap(), "--json"]);
    let expected = [
        ("R1", 4, 8, 4, 9),
        ("R2", 3, 5, 3, 6),
        ("R3", 4, 8, 4, 9),
        ("main", 8, 26, 8, 27),
        ("main.flat", 48, 485, 48, 486),
    ];
    let expected: Vec<_> =
        expected.iter().map(|&(n, a, b, c, d)| (n.to_string(), a, b, c, d)).collect();
    assert_eq!(rows, expected);

    let rows = stats(&["stats", "fixtures/specs/particle_flat.tl", "--json"]);
    assert_eq!(rows, [("main".to_string(), 48, 485, 48, 486)]);
}

#[test]
fn compile_is_deterministic_and_check_reads_artifacts() {
    let (a, b) = (tmp("a.json"), tmp("b.json"));
    for path in [&a, &b] {
        let out = tlc(&["compile", GRID, "-o", path.to_str().unwrap()], None);
        assert_eq!(out.status.code(), Some(0));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let out = tlc(&["check", a.to_str().unwrap(), WRONG_ORDER, "--json"], None);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["satisfied"].clone(), v["accepted"].clone()), (false.into(), false.into()));
    assert_eq!(v["accepted_at"], serde_json::Value::Null);
    let out = tlc(&["check", a.to_str().unwrap(), SUCCESS, "--json", "--task", "phi2"], None);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["accepted_at"], 23);
    // the flat composition is checked through the task it composes
    let flat = tmp("flat.json");
    tlc(&["compile", GRID, "--flat", "-o", flat.to_str().unwrap()], None);
    let out = tlc(&["check", flat.to_str().unwrap(), SUCCESS, "--json"], None);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["task"], "main.flat");
    assert_eq!((v["accepted"].clone(), v["accepted_at"].clone()), (true.into(), 23.into()));
}

#[test]
fn compile_errors_leave_no_file() {
    let path = tmp("never.json");
    let out =
        tlc(&["compile", "fixtures/errors/unknown_name.tl", "-o", path.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(!path.exists());
    let out = tlc(
        &[
            "compile",
            "fixtures/specs/particle_flat.tl",
            "--max-states",
            "10",
            "-o",
            path.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("the automaton has more than 10 states"));
    assert!(!path.exists());
    let out = tlc(&["stats", "fixtures/artifacts/invalid/not_complete.json"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("$.tasks[1].automaton.edges: not complete"));
}

#[test]
fn dot_has_a_cluster_per_task() {
    let out = tlc(&["dot", GRID], None);
    assert_eq!(out.status.code(), Some(0));
    let dot = text(&out.stdout);
    assert_eq!(dot.matches("subgraph cluster_").count(), 3);
    assert!(dot.contains("label=\"phi2: F (C & F D)\""));
    assert!(dot.contains("t1_q0 -> t1_q1 [label=\"C & !D\"];"));
    assert!(dot.contains("shape=doublecircle"));
    let out = tlc(&["dot", "-e", "a", "-"], None);
    assert_eq!(out.status.code(), Some(2), "dot reads a file; -e is not an option of dot");
    let out = tlc(&["dot", "-", "--task", "main"], Some("var x; task main = x > 1;"));
    let dot = text(&out.stdout);
    assert!(dot.contains("fillcolor=lightgrey"), "the trap is greyed: {dot}");
    assert!(!dot.contains("subgraph"));
}

#[test]
fn equiv_of_flat_compositions_and_lomap_files() {
    let (h, f) = (tmp("h.json"), tmp("f.json"));
    tlc(&["compile", GRID, "--flat", "-o", h.to_str().unwrap()], None);
    tlc(&["compile", "fixtures/specs/grid_flat.tl", "-o", f.to_str().unwrap()], None);
    let out = tlc(&["equiv", h.to_str().unwrap(), f.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).starts_with("equivalent: "));
    // phi1 = F A | F B against the whole task: one state in A alone tells them apart
    let phi1 = format!("{}#phi1", h.to_str().unwrap());
    let out = tlc(&["equiv", &phi1, f.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(1));
    let out_text = text(&out.stdout);
    assert!(out_text.contains("#phi1 accepts this trajectory"), "{out_text}");
    assert!(out_text.ends_with("step 0: A & !B & !C & !D\n"), "{out_text}");
    let lomap = tmp("phi1.lomap.json");
    let out =
        tlc(&["lomap", h.to_str().unwrap(), "--task", "phi1", "-o", lomap.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(0));
    let out = tlc(&["equiv", lomap.to_str().unwrap(), &phi1], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = tlc(&["equiv", lomap.to_str().unwrap(), "no/such.json"], None);
    assert_eq!(out.status.code(), Some(2));
    let out = tlc(&["equiv", &format!("{}#nope", h.to_str().unwrap()), f.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("the artifact has no task `nope`"));
}

/// `tlc equiv` across the styles: specs, formulas in Spot's and tlc's syntax, Lomap YAML and
/// JSON, HOA, artifacts, all in one command line.
#[test]
fn equiv_across_styles() {
    let (fsa, yaml, json, hoa) = (tmp("x.json"), tmp("x.yaml"), tmp("x.lomap.json"), tmp("x.hoa"));
    let p = |p: &std::path::PathBuf| p.to_str().unwrap().to_string();
    let out = tlc(&["compile", "--syntax", "spot", "-e", "F(a & XFb)", "-o", &p(&fsa)], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(tlc(&["lomap", &p(&fsa), "-o", &p(&yaml)], None).status.code(), Some(0));
    let out = tlc(&["lomap", &p(&fsa), "--format", "json", "-o", &p(&json)], None);
    assert_eq!(out.status.code(), Some(0));
    assert!(std::fs::read_to_string(&yaml).unwrap().starts_with("!Fsa\n"));
    assert!(std::fs::read_to_string(&json).unwrap().starts_with('{'));
    assert_eq!(tlc(&["hoa", &p(&fsa), "-o", &p(&hoa)], None).status.code(), Some(0));
    let fsa_main = format!("{}#main", p(&fsa));
    for (a, b) in [
        ("spot:F(a & XFb)", fsa_main.as_str()),
        (&p(&yaml), "tlc:F (a & X F b)"),
        (&p(&json), &p(&yaml)),
        (&p(&hoa), &p(&yaml)),
        ("fixtures/specs/grid.tl#phi2", "spot:F(C & FD)"),
    ] {
        let out = tlc(&["equiv", a, b], None);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{a} {b}: {}{}",
            text(&out.stdout),
            text(&out.stderr)
        );
    }
    let out = tlc(&["equiv", "spot:F(a & Fb)", &p(&yaml)], None);
    assert_eq!(out.status.code(), Some(1), "X makes the difference");
    assert_eq!(tlc(&["equiv", "spot:G a", &p(&yaml)], None).status.code(), Some(2));
    let out = tlc(&["equiv", &format!("{}#0", p(&yaml)), &p(&fsa)], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("a Lomap file holds one automaton"));
    // an imported Lomap YAML file is the same automaton
    let imported = tmp("imported.json");
    assert_eq!(tlc(&["import", &p(&yaml), "-o", &p(&imported)], None).status.code(), Some(0));
    assert_eq!(tlc(&["equiv", &p(&imported), &fsa_main], None).status.code(), Some(0));
    // Spot's weak X is refused outside a negation; the default reads it as strong
    let out = tlc(&["compile", "--syntax", "spot", "--spot-x", "weak", "-e", "X a"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("Spot's weak `X` is not co-safe"));
    let out = tlc(&["compile", GRID, "--syntax", "spot"], None);
    assert_eq!(out.status.code(), Some(2), "a spec file is in tlc's syntax");
    let out = tlc(&["check", "--syntax", "spot", "-e", "XFa", "-"], Some("a\n0\n1\n"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn import_and_equiv_with_spot_files() {
    let Some(shared) = common::shared_dir() else { return };
    let spot = shared.join("oracle/spot");
    let spot = spot.to_str().unwrap();
    let phi2 = tmp("phi2.json");
    let out = tlc(
        &["import", &format!("{spot}/paper/phi2.finite.hoa"), "-o", phi2.to_str().unwrap()],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let rows = stats(&["stats", phi2.to_str().unwrap(), "--json"]);
    assert_eq!(rows, [("automaton0".to_string(), 3, 5, 3, 6)]);
    // the imported automaton checks trajectories over its APs (free propositions c, d)
    let out = tlc(&["check", phi2.to_str().unwrap(), "-", "--json"], Some("c,d\n1,0\n0,1\n"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (v["accepted"].clone(), v["robustness"].clone()),
        (true.into(), serde_json::Value::Null)
    );
    // finite files compare on finite words; Büchi files over infinite words
    let ours = tmp("104.json");
    tlc(
        &[
            "compile",
            "-e",
            "(X(X((!(c)) U (!(a))))) U ((a) | (d) | (F(a)))",
            "-o",
            ours.to_str().unwrap(),
        ],
        None,
    );
    let out =
        tlc(&["equiv", &format!("{spot}/corpus/104.finite.hoa"), ours.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let out = tlc(
        &[
            "equiv",
            "--reading",
            "buchi",
            &format!("{spot}/corpus/104.buchi.hoa"),
            ours.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    assert!(text(&out.stdout).starts_with("equivalent over infinite words"));
    // read on finite words, the Büchi automaton's good prefixes are not tlc's trajectories
    let out = tlc(
        &[
            "equiv",
            "--reading",
            "finite",
            &format!("{spot}/corpus/104.buchi.hoa"),
            ours.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).ends_with("step 0: !a & !c & !d\nstep 1: !a & !c & d\n"),
        "{}",
        text(&out.stdout)
    );
    // refused by name
    let out = tlc(&["import", &format!("{spot}/hoa-features/cobuchi_trans_acc.hoa")], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("acceptance `co-Buchi` is not supported"));
    let out = tlc(
        &[
            "equiv",
            &format!("{spot}/hoa-features/multi_automaton_stream.hoa#1"),
            ours.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("not co-safe"), "{}", text(&out.stderr));
    // HOA out, HOA in
    let hoa = tmp("grid.hoa");
    tlc(&["hoa", GRID, "--task", "phi2", "-o", hoa.to_str().unwrap()], None);
    let art = tmp("grid.json");
    tlc(&["compile", GRID, "-o", art.to_str().unwrap()], None);
    let out =
        tlc(&["equiv", hoa.to_str().unwrap(), &format!("{}#phi2", art.to_str().unwrap())], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
}

#[test]
fn no_command_writes_over_its_own_input() {
    let dir = tmp("overwrite");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("g.tl");
    let original =
        std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(GRID)).unwrap();
    std::fs::write(&spec, &original).unwrap();
    let art = dir.join("g.json");
    assert_eq!(
        tlc(&["compile", spec.to_str().unwrap(), "-o", art.to_str().unwrap()], None).status.code(),
        Some(0)
    );
    let artifact = std::fs::read(&art).unwrap();
    // the same file by another name: a symbolic link and a hard link
    let (sym, hard) = (dir.join("sym.json"), dir.join("hard.json"));
    let _ = std::fs::remove_file(&sym);
    let _ = std::fs::remove_file(&hard);
    std::os::unix::fs::symlink(&spec, &sym).unwrap();
    std::fs::hard_link(&spec, &hard).unwrap();
    let dotted = format!("{}/./g.tl", dir.display());
    let s = spec.to_str().unwrap();
    let a = art.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["compile", s, "-o", s], "is the input"),
        (vec!["compile", s, "--output", &dotted], "is the input"),
        (vec!["compile", s, "-o", sym.to_str().unwrap()], "(a symbolic link to it)"),
        (vec!["compile", s, "-o", hard.to_str().unwrap()], "(a hard link to it)"),
        (vec!["hoa", s, "-o", hard.to_str().unwrap()], "(a hard link to it)"),
        (vec!["dot", a, "-o", a], "is the input"),
        (vec!["lomap", s, "-o", sym.to_str().unwrap()], "symbolic link"),
        (vec!["rm", a, "-o", a], "is the input"),
        (vec!["import", a, "-o", a], "is the input"),
        (
            vec!["train", "--env", "grid", "--fsa", s, "--trace-rewards", s, "--out", a],
            "is the input",
        ),
        (vec!["train", "--env", "grid", "--fsa", a, "--out", a], "is the input"),
    ];
    for (args, says) in &cases {
        let out = tlc(args, None);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("writing it would destroy the input") && err.contains(says),
            "{args:?}: {err}"
        );
        assert_eq!(std::fs::read(&spec).unwrap(), original, "{args:?} changed the spec");
        assert_eq!(std::fs::read(&art).unwrap(), artifact, "{args:?} changed the artifact");
    }
    // a run directory's files are inputs of `plot` and of a train that reads its config
    let run = dir.join("run");
    let r = run.to_str().unwrap();
    let config = dir.join("tiny.toml");
    std::fs::write(&config, "[q]\nupdates = 2000\nlog_every = 1000\n").unwrap();
    let out = tlc(
        &["train", "--env", "grid", "--fsa", a, "--config", config.to_str().unwrap(), "--out", r],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let metrics = std::fs::read(run.join("metrics.csv")).unwrap();
    let run_config = run.join("config.toml");
    for args in [
        vec!["plot", r, "-o", run.join("metrics.csv").to_str().unwrap()],
        vec!["plot", r, "-o", r],
        vec![
            "train",
            "--env",
            "grid",
            "--fsa",
            a,
            "--config",
            run_config.to_str().unwrap(),
            "--out",
            r,
        ],
    ] {
        let out = tlc(&args, None);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out.stderr));
        assert!(text(&out.stderr).contains("would destroy the input"), "{args:?}");
        assert_eq!(std::fs::read(run.join("metrics.csv")).unwrap(), metrics, "{args:?}");
    }
    // a grid run does not write fsa.json: its artifact may live in the run directory
    let inside = run.join("fsa.json");
    std::fs::copy(&art, &inside).unwrap();
    let out = tlc(
        &[
            "train",
            "--env",
            "grid",
            "--fsa",
            inside.to_str().unwrap(),
            "--config",
            config.to_str().unwrap(),
            "--out",
            r,
            "--force",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn a_long_compile_is_stopped_by_its_timeout_and_writes_nothing() {
    // F p1 & … & F p18 has 2^18 states: far more than a second's work
    let formula = (1..=18).map(|i| format!("F p{i}")).collect::<Vec<_>>().join(" & ");
    let dir = std::env::temp_dir().join(format!("tlc-cli-timeout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("fsa.json");
    let start = std::time::Instant::now();
    let o = tlc(
        &[
            "compile",
            "-e",
            &formula,
            "-o",
            out.to_str().unwrap(),
            "--timeout",
            "1",
            "--max-states",
            "1000000",
        ],
        None,
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--timeout 1 s") && err.contains("raise the bound"), "{err}");
    assert!(!out.exists(), "no output file");
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "no temporary file either");
    // the bound is checked as the construction goes, not only at its end
    assert!(start.elapsed() < std::time::Duration::from_secs(60));
    let o = tlc(&["compile", "-e", "F a", "-o", "-", "--timeout", "0"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("positive number of seconds"));
}

#[test]
fn a_hierarchy_is_equivalent_to_its_flat_composition() {
    // issue 14, row 5: equiv reads a hierarchy's children as what they are, not free inputs
    let dir = std::env::temp_dir().join(format!("tlc-cli-hier-equiv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (h, f) = (dir.join("gh.json"), dir.join("gf.json"));
    for (out, flat) in [(&h, false), (&f, true)] {
        let mut args = vec!["compile", "fixtures/specs/grid.tl", "-o", out.to_str().unwrap()];
        if flat {
            args.push("--flat");
        }
        let o = tlc(&args, None);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    }
    let o = tlc(&["equiv", f.to_str().unwrap(), h.to_str().unwrap()], None);
    assert_eq!(o.status.code(), Some(0), "{}{}", text(&o.stdout), text(&o.stderr));
    assert!(text(&o.stdout).starts_with("equivalent"), "{}", text(&o.stdout));
    // and against the hand-written flat formula of the paper, and a different task
    let o = tlc(&["equiv", h.to_str().unwrap(), "fixtures/specs/grid_flat.tl"], None);
    assert_eq!(o.status.code(), Some(0), "{}{}", text(&o.stdout), text(&o.stderr));
    let o = tlc(&["equiv", &format!("{}#phi2", h.to_str().unwrap()), f.to_str().unwrap()], None);
    assert_eq!(o.status.code(), Some(1), "{}{}", text(&o.stdout), text(&o.stderr));
}

/// Issue 26, row 9: the README's `tlc equiv spec.tl#main lomap.yaml` holds for the README's
/// grid spec: `tlc lomap`, `tlc hoa` and `tlc rm` export a hierarchy as its flat composition
/// and say so.
#[test]
fn exports_of_a_hierarchy_are_its_flat_composition() {
    let (fsa, flat_fsa) = (tmp("i26-grid.json"), tmp("i26-grid-flat.json"));
    let p = |p: &std::path::PathBuf| p.to_str().unwrap().to_string();
    assert_eq!(tlc(&["compile", GRID, "-o", &p(&fsa)], None).status.code(), Some(0));
    let out = tlc(&["compile", GRID, "--flat", "-o", &p(&flat_fsa)], None);
    assert_eq!(out.status.code(), Some(0));
    for art in [&fsa, &flat_fsa] {
        let (yaml, json, hoa, rm) =
            (tmp("i26-lomap.yaml"), tmp("i26-lomap.json"), tmp("i26.hoa"), tmp("i26.rm"));
        // the README's commands
        assert_eq!(tlc(&["lomap", &p(art), "-o", &p(&yaml)], None).status.code(), Some(0));
        let out = tlc(&["lomap", &p(art), "--format", "json", "-o", &p(&json)], None);
        assert_eq!(out.status.code(), Some(0));
        assert_eq!(tlc(&["hoa", &p(art), "-o", &p(&hoa)], None).status.code(), Some(0));
        let yaml_text = std::fs::read_to_string(&yaml).unwrap();
        let hoa_text = std::fs::read_to_string(&hoa).unwrap();
        if art == &fsa {
            assert!(
                yaml_text.starts_with("# tlc: the flat composition of hierarchical task `main`"),
                "{yaml_text}"
            );
            assert!(
                hoa_text.contains("/* tlc: the flat composition of hierarchical task `main`"),
                "{hoa_text}"
            );
            assert!(hoa_text.contains("name: \"main.flat (flat composition)\""), "{hoa_text}");
            assert_eq!(hoa_text.matches("HOA: v1").count(), 1, "one automaton: {hoa_text}");
            assert_eq!(tlc(&["rm", &p(art), "-o", &p(&rm)], None).status.code(), Some(0));
            let rm_text = std::fs::read_to_string(&rm).unwrap();
            assert!(rm_text.lines().next().unwrap().contains("flat composition"), "{rm_text}");
        }
        assert!(std::fs::read_to_string(&json).unwrap().contains("\"name\": \"main.flat\""));
        for exported in [&yaml, &json, &hoa] {
            let spec_main = format!("{GRID}#main");
            let out = tlc(&["equiv", &spec_main, &p(exported)], None);
            assert_eq!(
                out.status.code(),
                Some(0),
                "{} {}: {}{}",
                p(art),
                p(exported),
                text(&out.stdout),
                text(&out.stderr)
            );
        }
        // a sub-task alone is still itself
        let out = tlc(&["hoa", &p(art), "--task", "phi2", "-o", &p(&hoa)], None);
        assert_eq!(out.status.code(), Some(0));
        let hoa_text = std::fs::read_to_string(&hoa).unwrap();
        assert!(!hoa_text.contains("flat composition"), "{hoa_text}");
        let out = tlc(&["equiv", &format!("{GRID}#phi2"), &p(&hoa)], None);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    }
}

/// Issue 26, row 5: every writer handles an automaton of 64 atoms (`tlc hoa` panicked above
/// 32); the writers with a smaller limit of their own say so.
#[test]
fn writers_handle_64_atoms() {
    let (f, hoa) = (tmp("i26-forty.json"), tmp("i26-forty.hoa"));
    let p = |p: &std::path::PathBuf| p.to_str().unwrap().to_string();
    let out = tlc(&["compile", "--flat", "fixtures/specs/forty.tl", "-o", &p(&f)], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = tlc(&["hoa", &p(&f), "-o", &p(&hoa)], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = tlc(&["equiv", &p(&hoa), &format!("{}#main.flat", p(&f))], None);
    assert_eq!(out.status.code(), Some(0), "{}{}", text(&out.stdout), text(&out.stderr));
    // 64 atoms, the most an automaton reads
    let formula = (0..64).map(|i| format!("F p{i}")).collect::<Vec<_>>().join(" | ");
    let (wide, wide_hoa) = (tmp("i26-wide.json"), tmp("i26-wide.hoa"));
    let out = tlc(&["compile", "-e", &formula, "-o", &p(&wide)], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = tlc(&["hoa", &p(&wide), "-o", &p(&wide_hoa)], None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let hoa_text = std::fs::read_to_string(&wide_hoa).unwrap();
    assert!(hoa_text.contains("AP: 64") && hoa_text.contains("63"), "{hoa_text}");
    let out = tlc(&["equiv", &p(&wide_hoa), &format!("tlc:{formula}")], None);
    assert_eq!(out.status.code(), Some(0), "{}{}", text(&out.stdout), text(&out.stderr));
    let w = p(&wide);
    for args in [vec!["dot", w.as_str(), "-o", "-"], vec!["stats", w.as_str()]] {
        let out = tlc(&args, None);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", text(&out.stderr));
    }
    // Lomap lists every valuation (at most 16 atoms), reward machines name atoms by letters
    // (at most 52): refusals that say so, not panics
    for (cmd, says) in [("lomap", "at most 16 atoms"), ("rm", "52")] {
        let out = tlc(&[cmd, &p(&wide), "-o", "-"], None);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {}", text(&out.stderr));
        assert!(text(&out.stderr).contains(says), "{cmd}: {}", text(&out.stderr));
    }
}

/// Issue 26, row 10: messages that say what is wrong.
#[test]
fn messages_say_what_is_wrong() {
    let p = |p: &std::path::PathBuf| p.to_str().unwrap().to_string();
    let err = |o: &Output| text(&o.stderr);
    // `^`: powers are in the language since issue 27 (row 10), with integer exponents
    let o = tlc(&["compile", "-", "-o", "-"], Some("var x; pred A = x^2 < 3; task main = F A;"));
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let o = tlc(&["compile", "-", "-o", "-"], Some("var x; pred A = x^0.5 < 3; task main = F A;"));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("the exponent of `^` is 0.5, not an integer") && err(&o).contains("sqrt"),
        "{}",
        err(&o)
    );
    // a reward machine given to `tlc import`
    let (fsa, rm, out) = (tmp("i26-msg.json"), tmp("i26-msg.rm"), tmp("i26-msg-out.json"));
    assert_eq!(
        tlc(&["compile", "-e", "F (a & X F b)", "-o", &p(&fsa)], None).status.code(),
        Some(0)
    );
    assert_eq!(tlc(&["rm", &p(&fsa), "-o", &p(&rm)], None).status.code(), Some(0));
    let o = tlc(&["import", &p(&rm), "-o", &p(&out)], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("looks like a reward machine") && !err(&o).contains("malformed YAML"),
        "{}",
        err(&o)
    );
    assert!(!out.exists());
    // `[q] log_every = 0`: that field, located
    let cfg = tmp("i26-log-every.toml");
    std::fs::write(&cfg, "[q]\nupdates = 100\nlog_every = 0\n").unwrap();
    let o = tlc(
        &[
            "train",
            "--env",
            "grid",
            "--fsa",
            &p(&fsa),
            "--config",
            &p(&cfg),
            "--out",
            &p(&tmp("i26-run")),
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("q.log_every: must be positive"), "{}", err(&o));
    assert!(err(&o).contains("log_every = 0") && err(&o).contains('^'), "{}", err(&o));
    // Lomap `props: {H: 2^63}` (9223372036854775808) is a bit; 2^64 is out of range
    let lomap = |bit: &str| {
        format!(
            "props: {{H: {bit}}}\ngraph:\n  nodes: {{q0: {{}}, q1: {{}}}}\n  edges:\n  - [q0, q1, {{input: !!set {{{bit}: null}}}}]\n  - [q0, q0, {{input: !!set {{0: null}}}}]\n  - [q1, q1, {{input: !!set {{0: null, {bit}: null}}}}]\ninit: {{q0: 1}}\nfinal: !!set {{q1: null}}\n"
        )
    };
    let yaml = tmp("i26-bits.yaml");
    std::fs::write(&yaml, lomap("9223372036854775808")).unwrap();
    let o = tlc(&["equiv", &p(&yaml), "tlc:F H"], None);
    assert_eq!(o.status.code(), Some(0), "{}{}", text(&o.stdout), err(&o));
    std::fs::write(&yaml, lomap("18446744073709551616")).unwrap();
    let o = tlc(&["equiv", &p(&yaml), "tlc:F H"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("$.props.H") && err(&o).contains("out of range"), "{}", err(&o));
    std::fs::write(&yaml, lomap("3")).unwrap();
    let o = tlc(&["equiv", &p(&yaml), "tlc:F H"], None);
    assert!(err(&o).contains("`3` is not a power of two"), "{}", err(&o));
    // `tlc dot` of an imported HOA is no flat composition
    let (hoa, imported) = (tmp("i26-dot.hoa"), tmp("i26-dot.json"));
    assert_eq!(tlc(&["hoa", &p(&fsa), "-o", &p(&hoa)], None).status.code(), Some(0));
    assert_eq!(tlc(&["import", &p(&hoa), "-o", &p(&imported)], None).status.code(), Some(0));
    let o = tlc(&["dot", &p(&imported)], None);
    assert_eq!(o.status.code(), Some(0));
    assert!(!text(&o.stdout).contains("flat composition"), "{}", text(&o.stdout));
    assert!(text(&o.stdout).contains("(imported automaton)"), "{}", text(&o.stdout));
    // `--reading` with no HOA operand
    let o = tlc(&["equiv", "--reading", "buchi", "tlc:F a", "spot:F a"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("--reading applies to HOA automata"), "{}", err(&o));
    let o = tlc(&["equiv", "--reading", "buchi", &p(&hoa), "spot:F(a & XFb)"], None);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    // an edited formula: the artifact is inconsistent, by JSON path (not a bug in tlc)
    let grid = tmp("i26-edited.json");
    assert_eq!(tlc(&["compile", GRID, "-o", &p(&grid)], None).status.code(), Some(0));
    let edited =
        std::fs::read_to_string(&grid).unwrap().replace("\"F (C & F D)\"", "\"F (D & F C)\"");
    std::fs::write(&grid, edited).unwrap();
    let o = tlc(&["check", &p(&grid), SUCCESS, "--task", "phi2"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("$.tasks[1].formula") && err(&o).contains("inconsistent"),
        "{}",
        err(&o)
    );
    assert!(!err(&o).contains("bug in tlc"), "{}", err(&o));
}
