//! Output files (issue 14, rows 2, 4 and 12): a run or a non-PNG is not replaced without
//! `--force`; a device, a FIFO or `/dev/stdout` is written through, not replaced by a regular
//! file; a symbolic link is written through to its target; a full disk leaves no temporary
//! file behind.

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn tlc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tlc runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tlc-output-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a scratch directory");
    d
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temporary paths")
}

fn ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

const SMALL: &str = "[q]\nupdates = 2000\nlog_every = 1000\n";

/// A small grid run in `dir/run`.
fn grid_run(dir: &Path) -> PathBuf {
    let cfg = dir.join("small.toml");
    std::fs::write(&cfg, SMALL).expect("config written");
    let run = dir.join("run");
    let args = ["train", "--env", "grid", "--fsa", "fixtures/specs/grid.tl", "--config", s(&cfg)];
    let mut args = args.to_vec();
    args.extend(["--out", s(&run)]);
    ok(&tlc(&args));
    run
}

/// Files in `dir` whose names say they are temporary.
fn temporaries(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for e in walk(dir) {
        let name = e.file_name().unwrap().to_string_lossy().into_owned();
        if name.contains(".tmp") {
            found.push(e.display().to_string());
        }
    }
    found
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        }
        out.push(p);
    }
    out
}

#[test]
fn runs_and_other_files_are_not_replaced_without_force() {
    let d = scratch("force");
    let run = grid_run(&d);
    let metrics = std::fs::read(run.join("metrics.csv")).expect("metrics");
    // plot -o onto a run's metrics.csv: it is also the plot's input, so that refusal comes first
    let o = tlc(&["plot", s(&run), "-o", s(&run.join("metrics.csv"))]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(run.join("metrics.csv")).unwrap(), metrics);
    // plot -o onto another file that is not a PNG
    let text = d.join("table.csv");
    std::fs::write(&text, "a,b\n").unwrap();
    let o = tlc(&["plot", s(&run), "-o", s(&text)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("exists and is not a PNG") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&text).unwrap(), b"a,b\n");
    // a PNG is replaced, and with --force anything
    ok(&tlc(&["plot", s(&run), "-o", s(&run.join("learning_curve.png"))]));
    let other = d.join("notes.txt");
    std::fs::write(&other, "keep me").unwrap();
    ok(&tlc(&["plot", s(&run), "-o", s(&other), "--force"]));
    assert!(std::fs::read(&other).unwrap().starts_with(b"\x89PNG"));
    // train --out onto an existing run: grid and PPO
    for env in ["grid", "particle"] {
        let spec = format!("fixtures/specs/{env}.tl");
        let o = tlc(&["train", "--env", env, "--fsa", &spec, "--out", s(&run)]);
        assert_eq!(o.status.code(), Some(2), "{env}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("already holds a run") && err.contains("--force"), "{err}");
    }
    assert_eq!(std::fs::read(run.join("metrics.csv")).unwrap(), metrics);
    let cfg = d.join("small.toml");
    let args = ["train", "--env", "grid", "--fsa", "fixtures/specs/grid.tl", "--config"];
    let mut args = args.to_vec();
    args.extend([s(&cfg), "--seed", "5", "--out", s(&run), "--force"]);
    ok(&tlc(&args));
    assert_ne!(std::fs::read(run.join("metrics.csv")).unwrap(), metrics, "replaced");
}

#[test]
fn special_files_and_links_are_written_through() {
    let d = scratch("special");
    let run = grid_run(&d);
    // a symbolic link: its target gets the output, the link stays a link
    let target = d.join("target.json");
    std::fs::write(&target, "old").unwrap();
    let link = d.join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    ok(&tlc(&["compile", "fixtures/specs/grid.tl", "-o", s(&link)]));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(&target).unwrap().contains("\"format\": \"tlc-fsa\""));
    let png_link = d.join("plot.png");
    let png_target = d.join("plot-target.png");
    std::os::unix::fs::symlink(&png_target, &png_link).unwrap();
    ok(&tlc(&["plot", s(&run), "-o", s(&png_link)]));
    assert!(std::fs::symlink_metadata(&png_link).unwrap().file_type().is_symlink());
    assert!(
        std::fs::read(&png_target).unwrap().starts_with(b"\x89PNG"),
        "a dangling link's target"
    );
    // /dev/stdout: the output arrives on standard output
    let o = tlc(&["compile", "fixtures/specs/grid.tl", "-o", "/dev/stdout"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"format\": \"tlc-fsa\""));
    // a FIFO: read by another process, still a FIFO afterwards
    let fifo = d.join("fifo");
    if Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
        let reader = Command::new("cat").arg(&fifo).stdout(Stdio::piped()).spawn().unwrap();
        ok(&tlc(&["compile", "fixtures/specs/grid.tl", "-o", s(&fifo)]));
        let read = reader.wait_with_output().unwrap();
        assert!(String::from_utf8_lossy(&read.stdout).contains("\"format\": \"tlc-fsa\""));
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    } else {
        eprintln!("note: mkfifo is not available; the FIFO case is skipped");
    }
    // a character device made with mknod (root only): the null device, still a device
    let dev = d.join("null");
    if Command::new("mknod").arg(&dev).args(["c", "1", "3"]).status().is_ok_and(|s| s.success()) {
        ok(&tlc(&["compile", "fixtures/specs/grid.tl", "-o", s(&dev)]));
        ok(&tlc(&["plot", s(&run), "-o", s(&dev)]));
        assert!(std::fs::metadata(&dev).unwrap().file_type().is_char_device());
    } else {
        eprintln!("note: mknod needs root; the device case is skipped");
    }
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
}

/// A full disk: a 64 KiB tmpfs (root only; skipped otherwise). Every write fails with "No
/// space left on device", exit 2, and leaves no temporary file.
#[test]
fn a_full_disk_leaves_no_temporary_files() {
    let d = scratch("full");
    let mnt = d.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", s(&mnt)])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("note: mounting a tmpfs needs root; the full-disk case is skipped");
        return;
    }
    let cfg = d.join("small.toml");
    std::fs::write(&cfg, SMALL).unwrap();
    let trace = mnt.join("trace.jsonl");
    let ppo = d.join("ppo.toml");
    std::fs::write(
        &ppo,
        "iterations = 2\nepisodes_per_iteration = 2\npolicy_hidden = [64]\nvalue_hidden = [64]\neval_episodes = 2\nhorizon = 30\n",
    )
    .unwrap();
    let cases: Vec<Vec<String>> = vec![
        vec!["compile", "fixtures/specs/particle.tl", "--flat", "-o", s(&mnt.join("flat.json"))],
        vec![
            "train",
            "--env",
            "grid",
            "--fsa",
            "fixtures/specs/grid.tl",
            "--config",
            s(&cfg),
            "--out",
            s(&mnt.join("run")),
        ],
        vec![
            "train",
            "--env",
            "grid",
            "--fsa",
            "fixtures/specs/grid.tl",
            "--config",
            s(&cfg),
            "--out",
            s(&d.join("run")),
            "--trace-rewards",
            s(&trace),
        ],
        vec![
            "train",
            "--env",
            "particle",
            "--fsa",
            "fixtures/specs/particle.tl",
            "--config",
            s(&ppo),
            "--out",
            s(&mnt.join("ppo")),
        ],
    ]
    .into_iter()
    .map(|c| c.into_iter().map(String::from).collect())
    .collect();
    let mut failures = Vec::new();
    for args in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = tlc(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        if o.status.code() != Some(2) || !err.contains("No space left on device") {
            failures.push(format!("{args:?}: exit {:?}, {err}", o.status.code()));
        }
        let left = temporaries(&mnt);
        if !left.is_empty() {
            failures.push(format!("{args:?} left {left:?}"));
        }
    }
    let _ = Command::new("umount").arg(&mnt).status();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
