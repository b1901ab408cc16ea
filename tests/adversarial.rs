//! The adversarial suite (issue 13): every input kind (spec, CSV trace, artifact, HOA, Lomap
//! file, TOML config, command-line arguments) empty, binary garbage, truncated, with NaN, ±inf
//! and 1e400, with CRLF and a BOM, replaced by a directory or an unreadable file; outputs into
//! missing or read-only directories; concurrent writers of one output; `kill -9` in the middle
//! of `compile` and `train`, then `--resume`. Each case must give a clear message (`error: …`,
//! located where a location applies) and exit 2, or work; never a panic (exit 101), a hang
//! (every run has a timeout) or a half-written file. The huge cases (10 MB lines, 10⁷-row CSV,
//! 10⁵-state HOA) are measured by `tools/adversarial/huge.sh`, not here.

use std::ffi::OsStr;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// How one run of the binary ended.
struct Run {
    args: String,
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn spawn(args: &[&OsStr]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(ROOT)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for `child`, killing it and failing the test if it runs past `timeout` (a hang).
fn finish(mut child: Child, args: String, timeout: Duration) -> Run {
    let mut pipes = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = pipes.0.read_to_end(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = pipes.1.read_to_end(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!("`tlc {args}` hung: still running after {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let text = |v: Vec<u8>| String::from_utf8_lossy(&v).into_owned();
    Run {
        args,
        code: status.code(),
        stdout: text(out.join().unwrap()),
        stderr: text(err.join().unwrap()),
    }
}

fn tlc_os(args: &[&OsStr]) -> Run {
    let shown = args.iter().map(|a| a.to_string_lossy()).collect::<Vec<_>>().join(" ");
    finish(spawn(args), shown, Duration::from_secs(60))
}

fn tlc(args: &[&str]) -> Run {
    tlc_os(&args.iter().map(OsStr::new).collect::<Vec<_>>())
}

/// One line on standard error, past the harness's capture of passing tests.
fn notice(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "note: {text}");
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tlc-adversarial-{}", std::process::id())).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Never a panic or a signal; exit 0, 1 or 2; an exit 2 says `error: …` and nothing panicked.
#[track_caller]
fn clean(r: &Run) {
    assert_ne!(r.code, Some(101), "`tlc {}` panicked:\n{}", r.args, r.stderr);
    assert!(
        matches!(r.code, Some(0..=2)),
        "`tlc {}` ended with {:?}:\n{}",
        r.args,
        r.code,
        r.stderr
    );
    assert!(!r.stderr.contains("panicked"), "`tlc {}`:\n{}", r.args, r.stderr);
    if r.code == Some(2) {
        let first = r.stderr.lines().next().unwrap_or("");
        assert!(
            first.starts_with("error: ") && first.len() > 10,
            "`tlc {}`: unclear message:\n{}",
            r.args,
            r.stderr
        );
    }
}

/// Exit 2 with a message that contains `says`.
#[track_caller]
fn refused(r: &Run, says: &str) {
    clean(r);
    assert_eq!(r.code, Some(2), "`tlc {}` was not refused:\n{}{}", r.args, r.stdout, r.stderr);
    assert!(r.stderr.contains(says), "`tlc {}`: expected `{says}` in:\n{}", r.args, r.stderr);
}

#[track_caller]
fn worked(r: &Run) {
    clean(r);
    assert_eq!(r.code, Some(0), "`tlc {}` failed:\n{}", r.args, r.stderr);
}

/// No temporary file of an atomic write is left in `dir` (nor below it).
#[track_caller]
fn no_debris(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        assert!(
            !(name.starts_with('.') && name.contains(".tmp")),
            "left behind: {}",
            e.path().display()
        );
        if e.file_type().unwrap().is_dir() {
            no_debris(&e.path());
        }
    }
}

/// A valid file of every input kind, written into `dir`.
struct Inputs {
    spec: PathBuf,
    csv: PathBuf,
    artifact: PathBuf,
    hoa: PathBuf,
    lomap: PathBuf,
    toml: PathBuf,
}

/// A grid config that trains in a fraction of a second.
const TINY: &str = "[q]\nupdates = 2000\nlog_every = 1000\n[mdp]\nhorizon = 30\n";

fn inputs(dir: &Path) -> Inputs {
    let spec = dir.join("grid.tl");
    std::fs::copy(Path::new(ROOT).join("fixtures/specs/grid.tl"), &spec).unwrap();
    let csv = dir.join("trace.csv");
    std::fs::copy(Path::new(ROOT).join("fixtures/traces/grid_success.csv"), &csv).unwrap();
    let artifact = dir.join("grid.json");
    worked(&tlc(&["compile", s(&spec), "-o", s(&artifact)]));
    let hoa = dir.join("phi2.hoa");
    worked(&tlc(&["hoa", s(&artifact), "--task", "phi2", "-o", s(&hoa)]));
    let lomap = dir.join("phi2.lomap.json");
    worked(&tlc(&["lomap", s(&artifact), "--task", "phi2", "--format", "json", "-o", s(&lomap)]));
    let toml = dir.join("tiny.toml");
    std::fs::write(&toml, TINY).unwrap();
    Inputs { spec, csv, artifact, hoa, lomap, toml }
}

/// The kinds, each with the command that reads a file of that kind (`{}` is the file).
fn kinds(i: &Inputs, dir: &Path) -> Vec<(&'static str, PathBuf, Vec<String>)> {
    let out = s(&dir.join("out.json")).to_string();
    let run = s(&dir.join("run")).to_string();
    let v = |a: &[&str]| a.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    vec![
        ("spec", i.spec.clone(), v(&["compile", "{}", "-o", &out])),
        ("CSV trace", i.csv.clone(), v(&["check", s(&i.spec), "{}"])),
        ("artifact", i.artifact.clone(), v(&["stats", "{}"])),
        ("artifact (train)", i.artifact.clone(), {
            v(&["train", "--env", "grid", "--fsa", "{}", "--config", s(&i.toml), "--out", &run])
        }),
        ("HOA", i.hoa.clone(), v(&["import", "{}", "-o", &out])),
        ("HOA (equiv)", i.hoa.clone(), v(&["equiv", "{}", s(&i.hoa)])),
        ("Lomap", i.lomap.clone(), v(&["import", "{}", "-o", &out])),
        ("TOML config", i.toml.clone(), {
            v(&[
                "train",
                "--env",
                "grid",
                "--fsa",
                s(&i.artifact),
                "--config",
                "{}",
                "--out",
                &run,
                "--force",
            ])
        }),
    ]
}

fn with_file(args: &[String], file: &Path) -> Vec<String> {
    args.iter().map(|a| if a == "{}" { s(file).to_string() } else { a.clone() }).collect()
}

fn run_with(args: &[String], file: &Path) -> Run {
    let args = with_file(args, file);
    tlc(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Bytes that are no text: NUL, invalid UTF-8, control characters (a fixed pseudo-random
/// sequence, so that a failure reproduces).
fn binary_garbage() -> Vec<u8> {
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    (0..4096)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect()
}

/// Valid UTF-8 that is no input of any kind.
const TEXT_GARBAGE: &str =
    "\u{0}{[@@ ﷽ \u{202e}]}}\"\\ --BODY-- State: [!] 0 1 = ; ;; ∧∨ \u{feff} F F F (\n";

#[test]
fn empty_garbage_and_truncated_inputs_are_refused_clearly() {
    let dir = scratch("garbage");
    let i = inputs(&dir);
    let bad = dir.join("bad");
    for (kind, valid, args) in kinds(&i, &dir) {
        let text = std::fs::read(&valid).unwrap();
        let mut cases: Vec<(String, Vec<u8>)> = vec![
            ("empty".into(), Vec::new()),
            ("binary garbage".into(), binary_garbage()),
            ("text garbage".into(), TEXT_GARBAGE.as_bytes().to_vec()),
        ];
        for cut in [text.len() / 3, text.len() / 2, text.len() - 2] {
            cases.push((format!("truncated at {cut}"), text[..cut].to_vec()));
        }
        for (what, bytes) in cases {
            std::fs::write(&bad, &bytes).unwrap();
            let r = run_with(&args, &bad);
            clean(&r);
            let empty_toml = kind == "TOML config" && what == "empty";
            if what.contains("garbage") || (what == "empty" && !empty_toml) {
                assert_eq!(r.code, Some(2), "{kind}, {what}: `tlc {}`:\n{}", r.args, r.stderr);
            }
            if empty_toml {
                // an empty config is every default: it works
                assert_eq!(r.code, Some(0), "{kind}, {what}: {}", r.stderr);
            }
            if what == "binary garbage" {
                assert!(r.stderr.contains("valid UTF-8"), "{kind}: {}", r.stderr);
            }
            let out = dir.join("out.json");
            if r.code != Some(0) {
                assert!(!out.exists(), "{kind}, {what}: a refused input left an output");
            }
            let _ = std::fs::remove_file(&out);
        }
    }
    no_debris(&dir);
}

#[test]
fn truncated_inputs_are_located() {
    let dir = scratch("truncated");
    let i = inputs(&dir);
    let cut = |p: &Path, n: usize, name: &str| {
        let text = std::fs::read_to_string(p).unwrap();
        let out = dir.join(name);
        std::fs::write(&out, &text[..n]).unwrap();
        out
    };
    let spec = cut(&i.spec, 200, "cut.tl");
    refused(&tlc(&["compile", s(&spec), "-o", s(&dir.join("x.json"))]), "cut.tl:");
    let art = cut(&i.artifact, 2000, "cut.json");
    refused(&tlc(&["stats", s(&art)]), "cut.json:");
    let hoa = cut(&i.hoa, 150, "cut.hoa");
    refused(&tlc(&["import", s(&hoa)]), "cut.hoa:");
    let csv = cut(&i.csv, 37, "cut.csv");
    refused(&tlc(&["check", s(&i.spec), s(&csv)]), "cut.csv:");
    let lomap = cut(&i.lomap, 300, "cut.lomap.json");
    refused(&tlc(&["import", s(&lomap)]), "line");
    let toml = dir.join("cut.toml");
    std::fs::write(&toml, "[q]\nupdates = [2000\n").unwrap();
    let r = tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&toml),
        "--out",
        s(&dir.join("r")),
    ]);
    refused(&r, "cut.toml:");
    assert!(!dir.join("x.json").exists() && !dir.join("r").exists());
}

#[test]
fn nan_infinities_and_1e400_are_refused_where_they_are() {
    let dir = scratch("numbers");
    let i = inputs(&dir);
    let out = dir.join("out.json");
    // a spec's constants, and numbers inline
    let spec = dir.join("n.tl");
    for (v, works) in [
        ("NaN", false),
        ("inf", false),
        ("-inf", false),
        ("1e400", false),
        ("-1e400", false),
        ("1e308", true),
    ] {
        std::fs::write(&spec, format!("var x, y;\nconst th = {v};\ntask main = F (x < th);\n"))
            .unwrap();
        let r = tlc(&["check", s(&spec), s(&i.csv)]);
        if works {
            clean(&r);
            assert_eq!(r.code, Some(0), "{v}: {}", r.stderr);
        } else {
            refused(&r, "n.tl:2:");
        }
        std::fs::write(&spec, format!("var x;\ntask main = F (x < {v});\n")).unwrap();
        let r = tlc(&["compile", s(&spec), "-o", s(&out)]);
        if works {
            worked(&r);
            std::fs::remove_file(&out).unwrap();
        } else {
            refused(&r, "n.tl:2:")
        }
    }
    // a trajectory's values
    let csv = dir.join("n.csv");
    for v in ["NaN", "nan", "inf", "-inf", "+inf", "1e400", "-1e400", "0x10", "1,5"] {
        std::fs::write(&csv, format!("x,y\n1,{v}\n")).unwrap();
        refused(&tlc(&["check", s(&i.spec), s(&csv)]), "n.csv:2:");
    }
    std::fs::write(&csv, "x,y\n1e308,-1e308\n").unwrap();
    clean(&tlc(&["check", s(&i.spec), s(&csv)]));
    // an overflow in a predicate (inf - inf) is named, with what to look for
    std::fs::write(&spec, "var x;\ntask main = F (x * 1e308 * 10 - x * 1e308 * 10 < 1);\n")
        .unwrap();
    std::fs::write(&csv, "x\n1\n").unwrap();
    let r = tlc(&["check", s(&spec), s(&csv)]);
    refused(&r, "is not a number at step 0");
    assert!(r.stderr.contains("inf - inf"), "{}", r.stderr);
    // an artifact's numbers
    let text = std::fs::read_to_string(&i.artifact).unwrap();
    assert!(text.contains("1.5"));
    let art = dir.join("n.json");
    for v in ["1e400", "NaN", "-Infinity", "1.5e99999"] {
        std::fs::write(&art, text.replacen("1.5", v, 1)).unwrap();
        refused(&tlc(&["stats", s(&art)]), "n.json:");
    }
    // HOA numbers
    let hoa = std::fs::read_to_string(&i.hoa).unwrap();
    let h = dir.join("n.hoa");
    for (from, to) in [
        ("States: 3", "States: 99999999999999999999999"),
        ("Start: 0", "Start: 4294967296"),
        ("AP: 2", "AP: 1e400"),
        ("Acceptance: 1", "Acceptance: 18446744073709551616"),
    ] {
        assert!(hoa.contains(from), "{from}: {hoa}");
        std::fs::write(&h, hoa.replacen(from, to, 1)).unwrap();
        refused(&tlc(&["import", s(&h), "-o", s(&out)]), "n.hoa:");
    }
    // Lomap numbers: a bit out of range, a weight that is no number
    let lomap = std::fs::read_to_string(&i.lomap).unwrap();
    let l = dir.join("n.lomap.json");
    for (from, to) in [
        ("\"weight\": 0", "\"weight\": 1e400"),
        ("\"D\": 2", "\"D\": 1e400"),
        ("\"D\": 2", "\"D\": -1"),
        ("\"D\": 2", "\"D\": 18446744073709551616"),
    ] {
        assert!(lomap.contains(from), "{from}: {lomap}");
        std::fs::write(&l, lomap.replacen(from, to, 1)).unwrap();
        refused(&tlc(&["import", s(&l), "-o", s(&out)]), "n.lomap.json");
    }
    // config values: every one located on its line
    let toml = dir.join("n.toml");
    for field in [
        "[q]\nlearning_rate",
        "[q]\ngamma",
        "[mdp]\nw",
        "[mdp]\nrho_max",
        "[mdp]\nhorizon",
        "[q]\nupdates",
    ] {
        for v in ["nan", "inf", "-inf", "1e400", "-1"] {
            std::fs::write(&toml, format!("{field} = {v}\n")).unwrap();
            let r = tlc(&[
                "train",
                "--env",
                "grid",
                "--fsa",
                s(&i.artifact),
                "--config",
                s(&toml),
                "--out",
                s(&dir.join("r")),
            ]);
            refused(&r, "n.toml:2:");
            let key = field.split('\n').nth(1).unwrap();
            assert!(r.stderr.lines().next().unwrap().contains(key), "{field} = {v}: {}", r.stderr);
        }
    }
    // command-line numbers
    let grid = s(&i.spec);
    let csv = s(&i.csv);
    for args in [
        vec!["check", grid, csv, "--rho-max", "nan"],
        vec!["check", grid, csv, "--rho-max", "inf"],
        vec!["check", grid, csv, "--rho-max", "1e400"],
        vec!["check", grid, csv, "--rho-max", "-1"],
        vec!["check", grid, csv, "--set", "th=nan"],
        vec!["check", grid, csv, "--set", "th=-inf"],
        vec!["check", grid, csv, "--set", "th=1e400"],
        vec!["compile", grid, "--max-states", "1e400"],
        vec!["compile", grid, "--max-states", "-1"],
        vec!["compile", grid, "--max-states", "99999999999999999999999"],
        vec!["train", "--env", "grid", "--fsa", grid, "--seed", "-1", "--out", "r"],
        vec!["train", "--env", "grid", "--fsa", grid, "--seed", "1e400", "--out", "r"],
        vec!["demo", "--seeds", "nan"],
        vec!["eval", "r", "--episodes", "inf"],
    ] {
        let r = tlc(&args);
        assert_eq!(r.code, Some(2), "{args:?}: {}", r.stderr);
        clean(&r);
    }
    assert!(!out.exists() && !dir.join("r").exists() && !Path::new(ROOT).join("r").exists());
}

#[test]
fn numbers_near_the_float_limits_print_short() {
    // `1e300` in a spec is written back as `1e300`, not as three hundred digits
    let dir = scratch("print");
    let spec = dir.join("e.tl");
    std::fs::write(&spec, "var x;\ntask main = F (x < 1e300 + x * 1e-300);\n").unwrap();
    let r = tlc(&["compile", s(&spec)]);
    worked(&r);
    assert!(r.stdout.contains("\"text\": \"x < 1e300 + x * 1e-300\""), "{}", r.stdout);
    assert!(!r.stdout.contains("00000000000000000000"), "{}", r.stdout);
    // and it reads back: check the artifact
    let art = dir.join("e.json");
    std::fs::write(&art, &r.stdout).unwrap();
    std::fs::write(dir.join("t.csv"), "x\n1\n").unwrap();
    worked(&tlc(&["check", s(&art), s(&dir.join("t.csv"))]));
}

/// The same inputs with CRLF line ends give the same answers.
#[test]
fn crlf_line_ends_work() {
    let dir = scratch("crlf");
    let i = inputs(&dir);
    let crlf = |p: &Path| {
        let text = std::fs::read_to_string(p).unwrap().replace('\n', "\r\n");
        let out = p.with_file_name(format!("crlf-{}", p.file_name().unwrap().to_string_lossy()));
        std::fs::write(&out, text).unwrap();
        out
    };
    let (spec, csv) = (crlf(&i.spec), crlf(&i.csv));
    let lf = tlc(&["check", s(&i.spec), s(&i.csv), "--json"]);
    worked(&lf);
    let r = tlc(&["check", s(&spec), s(&csv), "--json"]);
    worked(&r);
    assert_eq!(r.stdout, lf.stdout);
    let stats = |p: &Path| {
        let r = tlc(&["stats", s(p)]);
        worked(&r);
        r.stdout
    };
    assert_eq!(stats(&crlf(&i.artifact)), stats(&i.artifact));
    for file in [crlf(&i.hoa), crlf(&i.lomap)] {
        let out = dir.join("imported.json");
        worked(&tlc(&["import", s(&file), "-o", s(&out)]));
        worked(&tlc(&["equiv", s(&out), &format!("{}#phi2", s(&i.artifact))]));
    }
    let toml = crlf(&i.toml);
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&toml),
        "--out",
        s(&dir.join("run")),
    ]));
    let used = std::fs::read_to_string(dir.join("run/config.toml")).unwrap();
    assert!(used.contains("updates = 2000"), "{used}");
}

/// A UTF-8 byte order mark before any input is read past (or named).
#[test]
fn a_byte_order_mark_is_read() {
    let dir = scratch("bom");
    let i = inputs(&dir);
    let bom = |p: &Path| {
        let mut bytes = b"\xef\xbb\xbf".to_vec();
        bytes.extend(std::fs::read(p).unwrap());
        let out = p.with_file_name(format!("bom-{}", p.file_name().unwrap().to_string_lossy()));
        std::fs::write(&out, bytes).unwrap();
        out
    };
    worked(&tlc(&["check", s(&bom(&i.spec)), s(&bom(&i.csv))]));
    worked(&tlc(&["stats", s(&bom(&i.artifact))]));
    worked(&tlc(&["import", s(&bom(&i.hoa))]));
    worked(&tlc(&["import", s(&bom(&i.lomap))]));
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&bom(&i.toml)),
        "--out",
        s(&dir.join("run")),
    ]));
}

#[test]
fn a_directory_or_an_unreadable_file_instead_of_a_file() {
    let dir = scratch("notafile");
    let i = inputs(&dir);
    let folder = dir.join("folder.json");
    std::fs::create_dir_all(&folder).unwrap();
    let locked = dir.join("locked");
    for (kind, _, args) in kinds(&i, &dir) {
        refused(&run_with(&args, &folder), "Is a directory");
        // unreadable: as root, permissions do not stop a read
        std::fs::copy(&i.spec, &locked).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
        if std::fs::read(&locked).is_ok() {
            if kind == "spec" {
                notice("running as root, an unreadable file cannot be made: that case is skipped");
            }
        } else {
            refused(&run_with(&args, &locked), "Permission denied");
        }
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o644)).unwrap();
    }
    // a run directory that is a file, and `plot` of a file
    refused(&tlc(&["plot", s(&i.spec)]), "metrics.csv");
    refused(&tlc(&["eval", s(&i.spec)]), "");
    let r = tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&i.toml),
        "--out",
        s(&i.csv),
    ]);
    refused(&r, "trace.csv");
    assert_eq!(
        std::fs::read(&i.csv).unwrap(),
        std::fs::read(Path::new(ROOT).join("fixtures/traces/grid_success.csv")).unwrap()
    );
}

#[test]
fn outputs_into_missing_read_only_or_odd_places() {
    let dir = scratch("outputs");
    let i = inputs(&dir);
    let missing = dir.join("no/such/dir/out.json");
    let (spec, art) = (s(&i.spec), s(&i.artifact));
    for args in [
        vec!["compile", spec, "-o", s(&missing)],
        vec!["hoa", art, "-o", s(&missing)],
        vec!["dot", art, "-o", s(&missing)],
        vec!["lomap", art, "-o", s(&missing)],
        vec!["rm", art, "-o", s(&missing)],
        vec!["import", s(&i.hoa), "-o", s(&missing)],
        vec!["compile", spec, "-o", "/proc/tlc-out.json"],
    ] {
        refused(&tlc(&args), "cannot write");
    }
    // plot: a plain message, not the drawing backend's debug dump
    let run = dir.join("run");
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        art,
        "--config",
        s(&i.toml),
        "--out",
        s(&run),
    ]));
    let r = tlc(&["plot", s(&run), "-o", s(&dir.join("no/such.png"))]);
    refused(&r, "No such file or directory");
    assert!(!r.stderr.contains("ImageError") && !r.stderr.contains("Os {"), "{}", r.stderr);
    // a run directory that cannot be made
    refused(
        &tlc(&["train", "--env", "grid", "--fsa", art, "--out", "/proc/tlc-run"]),
        "cannot write",
    );
    refused(&tlc(&["demo", "--seeds", "1", "--out", "/proc/tlc-demo"]), "cannot write");
    // a run directory below a missing one is made
    let deep = dir.join("a/b/c");
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        art,
        "--config",
        s(&i.toml),
        "--out",
        s(&deep),
    ]));
    // an existing directory as the output file
    refused(&tlc(&["compile", spec, "-o", s(&dir)]), "Is a directory");
    // an empty path: never the working directory
    refused(&tlc(&["compile", spec, "-o", ""]), "empty");
    refused(
        &tlc(&["train", "--env", "grid", "--fsa", art, "--config", s(&i.toml), "--out", ""]),
        "empty",
    );
    refused(&tlc(&["demo", "--out", ""]), "empty");
    // read-only: as root the permission does not apply
    let ro = dir.join("read-only");
    std::fs::create_dir_all(&ro).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), "").is_ok() {
        notice("running as root, a read-only directory is writable: that case is skipped");
    } else {
        refused(&tlc(&["compile", spec, "-o", s(&ro.join("out.json"))]), "Permission denied");
        refused(
            &tlc(&[
                "train",
                "--env",
                "grid",
                "--fsa",
                art,
                "--config",
                s(&i.toml),
                "--out",
                s(&ro.join("run")),
            ]),
            "Permission denied",
        );
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    no_debris(&dir);
}

/// `plot -o DIR`: refused, and its temporary file is not left in DIR's parent.
#[test]
fn a_plot_onto_a_directory_leaves_nothing() {
    let dir = scratch("plot-onto-dir");
    let i = inputs(&dir);
    let run = dir.join("run");
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&i.toml),
        "--out",
        s(&run),
    ]));
    refused(&tlc(&["plot", s(&run), "-o", s(&dir)]), "Is a directory");
    // the temporary file would be named after the target, beside it (other tests write
    // their own temporary files in the same parent meanwhile)
    for e in std::fs::read_dir(dir.parent().unwrap()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with(".plot-onto-dir"), "left behind: {name}");
    }
    no_debris(&dir);
}

#[test]
fn concurrent_writers_of_one_output() {
    let dir = scratch("concurrent");
    let i = inputs(&dir);
    // compile: every writer succeeds, and the file is one of theirs, whole
    let out = dir.join("same.json");
    let specs = [
        Path::new(ROOT).join("fixtures/specs/grid.tl"),
        Path::new(ROOT).join("fixtures/specs/grid_flat.tl"),
    ];
    let expected: Vec<String> = specs
        .iter()
        .map(|p| {
            let r = tlc(&["compile", s(p)]);
            worked(&r);
            r.stdout
        })
        .collect();
    let children: Vec<(Child, String)> = (0..8)
        .map(|k| {
            let args = ["compile", s(&specs[k % 2]), "-o", s(&out)];
            (spawn(&args.map(OsStr::new)), args.join(" "))
        })
        .collect();
    for (child, args) in children {
        worked(&finish(child, args, Duration::from_secs(60)));
    }
    assert!(expected.contains(&std::fs::read_to_string(&out).unwrap()), "a mixed artifact");
    // plot: every writer succeeds and the PNG is whole
    let run = dir.join("run");
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&i.toml),
        "--out",
        s(&run),
    ]));
    let png = dir.join("same.png");
    let children: Vec<(Child, String)> = (0..4)
        .map(|_| {
            let args = ["plot", s(&run), "-o", s(&png)];
            (spawn(&args.map(OsStr::new)), args.join(" "))
        })
        .collect();
    for (child, args) in children {
        worked(&finish(child, args, Duration::from_secs(60)));
    }
    let alone = dir.join("alone.png");
    worked(&tlc(&["plot", s(&run), "-o", s(&alone)]));
    assert_eq!(std::fs::read(&png).unwrap(), std::fs::read(&alone).unwrap());
    // train: one run holds the directory, the others are refused; its files are one run's
    let shared = dir.join("shared-run");
    let children: Vec<(Child, String)> = (1..=4)
        .map(|seed| {
            let seed = seed.to_string();
            let args = [
                "train",
                "--env",
                "grid",
                "--fsa",
                s(&i.artifact),
                "--config",
                s(&i.toml),
                "--seed",
                &seed,
                "--out",
                s(&shared),
            ];
            (spawn(&args.map(OsStr::new)), args.join(" "))
        })
        .collect();
    let mut winners = Vec::new();
    for (seed, (child, args)) in (1..=4).zip(children) {
        let r = finish(child, args, Duration::from_secs(60));
        clean(&r);
        match r.code {
            Some(0) => winners.push(seed),
            _ => assert!(
                r.stderr.contains("is being written by another tlc process"),
                "{}",
                r.stderr
            ),
        }
    }
    assert!(!winners.is_empty());
    let last = *winners.last().unwrap();
    let alone = dir.join(format!("seed{last}"));
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&i.artifact),
        "--config",
        s(&i.toml),
        "--seed",
        &last.to_string(),
        "--out",
        s(&alone),
    ]));
    if winners.len() == 1 {
        for f in ["config.toml", "metrics.csv", "summary.json", "qtable.json"] {
            assert_eq!(
                std::fs::read(shared.join(f)).unwrap(),
                std::fs::read(alone.join(f)).unwrap(),
                "{f}"
            );
        }
    }
    no_debris(&dir);
}

/// Kills `child` with SIGKILL once `ready` holds (or after `limit`).
fn kill_when(mut child: Child, ready: impl Fn() -> bool, limit: Duration) -> bool {
    let start = Instant::now();
    while !ready() && start.elapsed() < limit {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let running = child.try_wait().unwrap().is_none();
    child.kill().unwrap(); // SIGKILL
    let _ = child.wait();
    running
}

#[test]
fn kill_9_in_the_middle_of_compile_leaves_the_old_file() {
    let dir = scratch("kill-compile");
    let out = dir.join("fsa.json");
    std::fs::write(&out, "the previous artifact").unwrap();
    // 2^12 states: long enough to be killed in the middle
    let formula = (1..=12).map(|k| format!("F p{k}")).collect::<Vec<_>>().join(" & ");
    let child = spawn(&["compile", "-e", &formula, "-o", s(&out)].map(OsStr::new));
    let killed = kill_when(child, || false, Duration::from_millis(400));
    assert!(killed, "the compile finished before it could be killed");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "the previous artifact");
    no_debris(&dir);
}

#[test]
fn kill_9_in_the_middle_of_train_then_resume() {
    let dir = scratch("kill-train");
    let art = dir.join("particle.json");
    worked(&tlc(&["compile", &format!("{ROOT}/fixtures/specs/particle.tl"), "-o", s(&art)]));
    let config = dir.join("ppo.toml");
    std::fs::write(
        &config,
        "seed = 3\niterations = 30\nepisodes_per_iteration = 3\nhorizon = 25\nminibatch = 32\n\
         epochs = 2\npolicy_hidden = [16, 8]\nvalue_hidden = [16]\ncheckpoint_every = 1\n\
         eval_episodes = 4\nthreads = 1\n",
    )
    .unwrap();
    let train = |out: &Path, resume: bool| {
        let mut args = vec![
            "train",
            "--env",
            "particle",
            "--fsa",
            s(&art),
            "--config",
            s(&config),
            "--out",
            s(out),
        ];
        if resume {
            args.push("--resume");
        }
        args.iter().map(|a| a.to_string()).collect::<Vec<_>>()
    };
    let whole = dir.join("whole");
    let args = train(&whole, false);
    worked(&tlc(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    // killed once a few checkpoints are written
    let cut = dir.join("cut");
    let args = train(&cut, false);
    let child = spawn(&args.iter().map(OsStr::new).collect::<Vec<_>>());
    let metrics = cut.join("metrics.csv");
    let ready = || std::fs::read_to_string(&metrics).is_ok_and(|m| m.lines().count() > 4);
    assert!(kill_when(child, ready, Duration::from_secs(60)), "the run ended before the kill");
    // what is there is whole: the checkpoint and the metrics of one iteration
    let rows = std::fs::read_to_string(&metrics).unwrap().lines().count() - 1;
    assert!((4..30).contains(&rows), "{rows} rows");
    let checkpoint: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cut.join("checkpoint.json")).unwrap()).unwrap();
    // metrics.csv is written just before the checkpoint: the kill may fall between the two
    let at = checkpoint["iteration"].as_u64().unwrap() as usize;
    assert!(at + 1 >= rows && at <= rows, "checkpoint at {at}, {rows} rows of metrics");
    assert!(!cut.join("summary.json").exists());
    // a damaged checkpoint is refused by its path, and the run is left as it was
    let saved = std::fs::read(cut.join("checkpoint.json")).unwrap();
    std::fs::write(cut.join("checkpoint.json"), &saved[..saved.len() / 2]).unwrap();
    let r = tlc(&train(&cut, true).iter().map(String::as_str).collect::<Vec<_>>());
    refused(&r, &format!("{}: not a checkpoint", s(&cut.join("checkpoint.json"))));
    std::fs::write(cut.join("checkpoint.json"), &saved).unwrap();
    // --resume finishes it, byte for byte the uninterrupted run
    let args = train(&cut, true);
    worked(&tlc(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    for f in ["metrics.csv", "checkpoint.json", "summary.json", "config.toml", "fsa.json"] {
        assert_eq!(
            std::fs::read(cut.join(f)).unwrap(),
            std::fs::read(whole.join(f)).unwrap(),
            "{f}"
        );
    }
    // a grid run killed in the middle leaves no half-written file, and runs again
    let grid = dir.join("grid.json");
    worked(&tlc(&["compile", &format!("{ROOT}/fixtures/specs/grid.tl"), "-o", s(&grid)]));
    let run = dir.join("grid-run");
    let child =
        spawn(&["train", "--env", "grid", "--fsa", s(&grid), "--out", s(&run)].map(OsStr::new));
    kill_when(child, || false, Duration::from_millis(300));
    if run.exists() {
        for e in std::fs::read_dir(&run).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            match p.extension().and_then(|x| x.to_str()) {
                Some("json") if !name.starts_with('.') => {
                    serde_json::from_slice::<serde_json::Value>(&std::fs::read(&p).unwrap())
                        .unwrap();
                }
                Some("toml") if !name.starts_with('.') => {
                    toml::from_str::<toml::Value>(&std::fs::read_to_string(&p).unwrap()).unwrap();
                }
                _ => {}
            }
        }
    }
    // (a fast build may have written the run's metrics before the kill: --force replaces them)
    let tiny = dir.join("tiny.toml");
    std::fs::write(&tiny, TINY).unwrap();
    worked(&tlc(&[
        "train",
        "--env",
        "grid",
        "--fsa",
        s(&grid),
        "--config",
        s(&tiny),
        "--out",
        s(&run),
        "--force",
    ]));
}

#[test]
fn command_line_arguments() {
    let dir = scratch("args");
    let i = inputs(&dir);
    let grid = s(&i.spec);
    // not UTF-8
    use std::os::unix::ffi::OsStrExt;
    let bad = OsStr::from_bytes(b"\xff\xfe.tl");
    for args in [
        vec![OsStr::new("compile"), bad],
        vec![
            OsStr::new("check"),
            OsStr::new(grid),
            OsStr::new(s(&i.csv)),
            OsStr::new("--task"),
            bad,
        ],
    ] {
        refused(&tlc_os(&args), "UTF-8");
    }
    // no subcommand: the usage, exit 2
    let r = tlc(&[]);
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("Usage: tlc"), "{}", r.stderr);
    for args in [
        vec!["--nope"],
        vec!["compile"],
        vec!["compile", grid, "-o"],
        vec!["compile", grid, "-e", "F a"],
        vec!["compile", "-e", ""],
        vec!["compile", "-e", "F"],
        vec!["check", "-", "-"],
        vec!["train", "--env", "maze", "--fsa", grid, "--out", "r"],
        vec!["train", "--env", "particle", "--learner", "q", "--fsa", grid, "--out", "r"],
        vec!["train", "--env", "grid", "--resume", "--out", "r"],
        vec!["equiv", grid],
        vec!["plot"],
        vec!["import", grid, "--reading", "weird"],
        vec!["stats", grid, "--set", "th"],
        vec!["stats", grid, "--set", "=1"],
        vec!["stats", grid, "--set", "th=1=2"],
    ] {
        let r = tlc(&args);
        assert_eq!(r.code, Some(2), "{args:?}: {}", r.stderr);
        clean(&r);
    }
    // many repetitions of an option
    let mut args = vec!["stats".to_string(), grid.to_string()];
    for _ in 0..5000 {
        args.extend(["--set".to_string(), "th=2".to_string()]);
    }
    worked(&tlc(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    assert!(!dir.join("r").exists() && !Path::new(ROOT).join("r").exists());
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let dir = scratch("deep");
    let i = inputs(&dir);
    let deep = |open: &str, inner: &str, close: &str| {
        format!("{}{inner}{}", open.repeat(100_000), close.repeat(100_000))
    };
    let file = dir.join("deep.json");
    for text in [
        deep("[", "", "]"),
        deep("{\"a\":", "1", "}"),
        format!("{{\"format\": {}}}", deep("[", "", "]")),
    ] {
        std::fs::write(&file, text).unwrap();
        let r = tlc(&["stats", s(&file)]);
        refused(&r, "deep.json");
        refused(&tlc(&["import", s(&file)]), "deep.json");
    }
    let toml = dir.join("deep.toml");
    for text in [
        format!("x = {}", deep("[", "", "]")),
        format!("x = {}", deep("{a=", "1", "}")),
        format!("[{}b]", "a.".repeat(100_000)),
    ] {
        std::fs::write(&toml, text).unwrap();
        let r = tlc(&[
            "train",
            "--env",
            "grid",
            "--fsa",
            s(&i.artifact),
            "--config",
            s(&toml),
            "--out",
            s(&dir.join("r")),
        ]);
        refused(&r, "deep.toml:1:");
    }
    let spec = dir.join("deep.tl");
    std::fs::write(&spec, format!("var x;\ntask main = {};\n", deep("F (", "x < 1", ")"))).unwrap();
    refused(&tlc(&["compile", s(&spec)]), "deep.tl:2:");
    std::fs::write(
        &spec,
        format!("var x;\npred p = {} < 1;\ntask main = F p;\n", deep("abs(", "x", ")")),
    )
    .unwrap();
    refused(&tlc(&["compile", s(&spec)]), "deep.tl:2:");
}

/// Found by `tools/adversarial/huge.sh`, kept small here.
#[test]
fn long_tokens_wide_headers_and_huge_networks() {
    let dir = scratch("long");
    let i = inputs(&dir);
    // a 200 kB token is quoted by its first characters, not whole
    let long = "z".repeat(200_000);
    let spec = dir.join("long.tl");
    std::fs::write(&spec, format!("{}\n{long}\n", std::fs::read_to_string(&i.spec).unwrap()))
        .unwrap();
    let r = tlc(&["compile", s(&spec)]);
    refused(&r, "long.tl:");
    assert!(r.stderr.len() < 2000, "{} bytes of message", r.stderr.len());
    let csv = dir.join("long.csv");
    std::fs::write(&csv, format!("x,y\n1,{}\n", "7".repeat(200_000))).unwrap();
    let r = tlc(&["check", s(&i.spec), s(&csv)]);
    refused(&r, "long.csv:2:3");
    assert!(r.stderr.len() < 2000, "{} bytes of message", r.stderr.len());
    // a header of 10^5 columns is read in linear time (it was quadratic: 10^6 took minutes)
    let n = 100_000;
    let header: String = (0..n).map(|k| format!(",c{k}")).collect();
    std::fs::write(&csv, format!("x,y{header}\n1,7{}\n", ",0".repeat(n))).unwrap();
    let start = Instant::now();
    clean(&tlc(&["check", s(&i.spec), s(&csv)]));
    assert!(start.elapsed() < Duration::from_secs(30), "{:?}", start.elapsed());
    // networks too large for memory are refused by name (10^6 layers took gigabytes)
    let art = dir.join("particle.json");
    worked(&tlc(&["compile", &format!("{ROOT}/fixtures/specs/particle.tl"), "-o", s(&art)]));
    let toml = dir.join("net.toml");
    for hidden in [vec![8; 65], vec![4096; 4], vec![8; 100_000]] {
        let list = hidden.iter().map(|w| w.to_string()).collect::<Vec<_>>().join(", ");
        std::fs::write(&toml, format!("iterations = 1\npolicy_hidden = [{list}]\n")).unwrap();
        let r = tlc(&[
            "train",
            "--env",
            "particle",
            "--fsa",
            s(&art),
            "--config",
            s(&toml),
            "--out",
            s(&dir.join("r")),
        ]);
        refused(&r, "policy_hidden: at most 64 layers");
        assert!(r.stderr.contains("net.toml:2:"), "{}", r.stderr);
    }
    assert!(!dir.join("r").exists());
}

/// SPEC 14: robustness of hierarchical specs in time linear in the trajectory. `check` of the
/// hierarchical grid task needs each child on every prefix; when that was done prefix by prefix
/// (O(n²)), 10⁴ rows took 10 s and 2·10⁴ rows 43 s in release. One forward pass (src/eval/
/// prefix.rs) reads 2·10⁴ rows in well under a second, also in debug.
#[test]
fn hierarchical_check_is_linear_in_the_trajectory() {
    let dir = scratch("linear");
    let i = inputs(&dir);
    let csv = dir.join("long.csv");
    let rows: String = (0..20_000).map(|k| format!("{},{}\n", k % 9, (k / 9) % 9)).collect();
    std::fs::write(&csv, format!("x,y\n{rows}")).unwrap();
    let start = Instant::now();
    worked(&tlc(&["check", s(&i.spec), s(&csv)]));
    assert!(start.elapsed() < Duration::from_secs(5), "{:?} for 2·10^4 rows", start.elapsed());
}

// ---------------------------------------------------------------------------------------------
// Issue 26: artifacts that no reader loaded, readers without a size budget, a --timeout that
// did not bound the work, and leftovers.

/// A spec whose one predicate nests `levels` times as `wrap` says (`{}` is the inner text).
fn nested_spec(levels: usize, wrap: &str) -> String {
    let mut e = "x".to_string();
    for _ in 0..levels {
        e = wrap.replace("{}", &e);
    }
    format!("var x; pred A = {e} < 3; task main = F A;\n")
}

/// Row 1: what `tlc compile` writes, `tlc stats` (and every other reader) loads, up to the
/// spec's own nesting limit; past it, the artifact reader names the limit where it is met.
#[test]
fn deep_predicates_round_trip_through_artifacts() {
    let dir = scratch("deep-predicates");
    let cases = [
        ("abs26", nested_spec(26, "abs({} - 1)")),
        ("minus63", nested_spec(63, "({} - 1)")),
        // the deepest the parser accepts of each shape
        ("abs-limit", nested_spec(127, "abs({} - 1)")),
        ("minus-limit", nested_spec(254, "({} - 1)")),
        ("neg-limit", nested_spec(254, "-{}")),
    ];
    for (name, spec) in cases {
        let tl = dir.join(format!("{name}.tl"));
        let json = dir.join(format!("{name}.json"));
        std::fs::write(&tl, &spec).unwrap();
        worked(&tlc(&["compile", s(&tl), "-o", s(&json)]));
        let stats = tlc(&["stats", s(&json)]);
        worked(&stats);
        assert!(stats.stdout.contains("main"), "{}", stats.stdout);
        worked(&tlc(&["check", s(&json), "fixtures/traces/grid_success.csv"]).pipe_ok_or_1());
    }
    // one level past the parser's limit: the spec is refused, not the artifact
    let tl = dir.join("past.tl");
    std::fs::write(&tl, nested_spec(256, "({} - 1)")).unwrap();
    refused(&tlc(&["compile", s(&tl), "-o", s(&dir.join("past.json"))]), "nested too deeply");
    // an artifact edited to nest deeper than tlc writes: refused at the bracket, not a crash
    let json = std::fs::read_to_string(dir.join("minus63.json")).unwrap();
    let deep = format!("{}{}", "[".repeat(5000), "]".repeat(5000));
    let edited = dir.join("edited.json");
    std::fs::write(&edited, json.replacen("\"vars\": [", &format!("\"vars\": [{deep}, "), 1))
        .unwrap();
    let r = tlc(&["stats", s(&edited)]);
    refused(&r, "nested too deeply");
    assert!(r.stderr.contains("levels deep") && r.stderr.contains('^'), "{}", r.stderr);
}

trait ExitOk {
    /// `tlc check` ends 0 or 1 (the verdict); either is a success here.
    fn pipe_ok_or_1(self) -> Self;
}

impl ExitOk for Run {
    fn pipe_ok_or_1(mut self) -> Self {
        if self.code == Some(1) {
            self.code = Some(0);
        }
        self
    }
}

/// Runs `tlc` with its address space limited to `mb` megabytes (`ulimit -v`), and the time it
/// took.
fn tlc_limited(args: &[&str], mb: u64) -> (Run, Duration) {
    let mut all: Vec<&OsStr> = vec![
        OsStr::new("-c"),
        OsStr::new("ulimit -v $0 && exec \"$@\""),
        OsStr::new(""),
        OsStr::new(env!("CARGO_BIN_EXE_tlc")),
    ];
    let limit = (mb * 1024).to_string();
    all[2] = OsStr::new(&limit);
    all.extend(args.iter().map(OsStr::new));
    let child = Command::new("sh")
        .args(&all)
        .current_dir(ROOT)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let r = finish(child, args.join(" "), Duration::from_secs(60));
    (r, start.elapsed())
}

/// Row 6: tiny hostile files (a billion-laughs Lomap YAML, HOA that declares two billion or
/// thirty million states over two) are refused within a second and in modest memory.
#[test]
fn tiny_hostile_files_have_a_size_budget() {
    let dir = scratch("size-budget");
    // 9 levels of 9 aliases each: 9^9 (387 million) copies of `lol`
    let mut yaml = String::from("a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n");
    for i in 1..=9 {
        let p = i - 1;
        yaml.push_str(&format!(
            "a{i}: &a{i} [*a{p}, *a{p}, *a{p}, *a{p}, *a{p}, *a{p}, *a{p}, *a{p}, *a{p}]\n"
        ));
    }
    yaml.push_str("props: {a: 1}\ngraph: {nodes: {q: {}}, edges: []}\ninit: {q: 1}\nfinal: []\n");
    let laughs = dir.join("laughs.yaml");
    std::fs::write(&laughs, &yaml).unwrap();
    assert!(yaml.len() < 1024, "{}", yaml.len());
    let two_states = |declared: u64| {
        format!(
            "HOA: v1\nStates: {declared}\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
             State: 0\n[0] 1\n[!0] 0\nState: 1 {{0}}\n[t] 1\n--END--\n"
        )
    };
    let huge = dir.join("huge.hoa");
    std::fs::write(&huge, two_states(2_000_000_000)).unwrap();
    let large = dir.join("large.hoa");
    std::fs::write(&large, two_states(30_000_000)).unwrap();
    let out = dir.join("out.json");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["import", s(&laughs), "-o", s(&out)], "aliases"),
        (vec!["equiv", s(&laughs), "tlc:F a"], "aliases"),
        (vec!["import", s(&huge), "-o", s(&out)], "--max-states"),
        (vec!["import", s(&large), "-o", s(&out)], "--max-states"),
        (vec!["equiv", s(&huge), "tlc:F a"], "--max-states"),
    ];
    for (args, says) in cases {
        let (r, took) = tlc_limited(&args, 256);
        refused(&r, says);
        assert!(took < Duration::from_secs(1), "`tlc {}` took {took:?}", r.args);
        assert!(!out.exists());
    }
    // the same budgets for the library's readers (Python's import_hoa / import_lomap)
    let source = tlc::span::Source::new("huge.hoa", two_states(2_000_000_000));
    let parsed = tlc::hoa::parse_hoa(&source).unwrap();
    let e =
        tlc::hoa::to_dfa(&parsed[0], tlc::hoa::Reading::Auto, tlc::automaton::DEFAULT_MAX_STATES)
            .unwrap_err();
    assert!(e.message().contains("2000000000 states"), "{}", e.message());
    let e = tlc::lomap::from_lomap(&tlc::span::Source::new("laughs.yaml", yaml)).unwrap_err();
    assert!(e.message().contains("aliases"), "{}", e.message());
}

/// `F p1 & F p2 & … & F pn`.
fn conj_f(n: usize) -> String {
    (1..=n).map(|i| format!("F p{i}")).collect::<Vec<_>>().join(" & ")
}

/// Row 7: `--timeout 2` stops each costly construction within 3 s of wall time, with exit 2
/// and no output file: a state whose expansion is costly (16 disjoined pairs), guards of a
/// 30-atom formula, 100 000 inline comparisons, and the serialisation of conj-F 16 (65 536
/// states and 3^16 edges, when the construction itself finishes in time). The clock is read
/// by time (a timer thread), not by states.
#[test]
fn timeout_bounds_every_construction() {
    let dir = scratch("timeout");
    let pairs = (0..16).map(|i| format!("(F a{i} & F b{i})")).collect::<Vec<_>>().join(" | ");
    // a guard over 30 atoms with 2^15 prime implicants (a conjunction of 15 disjunctions)
    let cnf = (1..=15).map(|i| format!("(a{i} | b{i})")).collect::<Vec<_>>().join(" & ");
    let cnf = format!("F ({cnf})");
    let comparisons = (0..100_000).map(|i| format!("F (x > {i})")).collect::<Vec<_>>().join(" & ");
    let comparisons_file = dir.join("comparisons.tl");
    std::fs::write(&comparisons_file, format!("var x;\ntask main = {comparisons};\n")).unwrap();
    let cases: Vec<(&str, Vec<String>)> = vec![
        ("conj-F 16", vec!["-e".into(), conj_f(16)]),
        ("16 disjoined pairs", vec!["-e".into(), pairs]),
        ("a 30-atom guard", vec!["-e".into(), cnf]),
        ("100 000 comparisons", vec![s(&comparisons_file).to_string()]),
    ];
    for (what, input) in cases {
        let out = dir.join("out.json");
        let mut args: Vec<&str> = vec!["compile"];
        args.extend(input.iter().map(String::as_str));
        args.extend(["-o", s(&out), "--timeout", "2"]);
        let start = Instant::now();
        let r = finish(
            spawn(&args.iter().map(OsStr::new).collect::<Vec<_>>()),
            format!("compile {what} --timeout 2"),
            Duration::from_secs(60),
        );
        let took = start.elapsed();
        clean(&r);
        assert_eq!(r.code, Some(2), "{what}: {}", r.stderr);
        assert!(took < Duration::from_secs(3), "{what}: stopped after {took:?}:\n{}", r.stderr);
        assert!(!out.exists(), "{what}: an output file was written");
        no_debris(&dir);
        notice(&format!("{what}: exit 2 after {took:.2?}: {}", r.stderr.lines().next().unwrap()));
    }
}

/// Row 7: a `--timeout` too large for the clock is refused by every command, not a panic.
#[test]
fn timeout_too_large_is_refused_by_every_command() {
    let dir = scratch("timeout-large");
    let i = inputs(&dir);
    let out = s(&dir.join("out")).to_string();
    let commands: Vec<Vec<&str>> = vec![
        vec!["compile", "-e", "F a", "-o", "-"],
        vec!["check", s(&i.spec), s(&i.csv)],
        vec!["stats", s(&i.artifact)],
        vec!["dot", s(&i.artifact)],
        vec!["hoa", s(&i.artifact)],
        vec!["lomap", s(&i.artifact)],
        vec!["rm", s(&i.artifact)],
        vec!["import", s(&i.hoa), "-o", &out],
        vec!["equiv", s(&i.hoa), s(&i.hoa)],
        vec![
            "train",
            "--env",
            "grid",
            "--fsa",
            s(&i.artifact),
            "--config",
            s(&i.toml),
            "--out",
            &out,
        ],
        vec!["demo", "--out", &out],
    ];
    for c in commands {
        for t in ["1e19", "1e300"] {
            let mut args = c.clone();
            args.extend(["--timeout", t]);
            refused(&tlc(&args), "--timeout");
        }
    }
    assert!(!dir.join("out").exists());
}

/// Row 12: a temporary file left by a process killed in the middle of a write is removed by
/// the next write of the same output; one of a process that still runs is not.
#[test]
fn stale_temporaries_of_dead_processes_are_removed() {
    let dir = scratch("stale");
    let out = dir.join("out.json");
    // above the kernel's largest PID (2^22), so no process has it
    let dead = dir.join(".out.json.tmp4194400");
    let alive = dir.join(format!(".out.json.tmp{}", std::process::id()));
    let other = dir.join(".other.json.tmp4194400");
    for f in [&dead, &alive, &other] {
        std::fs::write(f, "half a file").unwrap();
    }
    worked(&tlc(&["compile", "-e", "F a", "-o", s(&out)]));
    assert!(out.exists());
    assert!(!dead.exists(), "the dead process's temporary file is still there");
    assert!(alive.exists(), "a running process's temporary file was removed");
    assert!(other.exists(), "another output's temporary file was removed");
}

/// Row 12: `tlc demo` refuses an existing, non-empty --out unless --force, as `tlc train`
/// refuses an existing run.
#[test]
fn demo_refuses_an_existing_directory() {
    let dir = scratch("demo-existing");
    let out = dir.join("tlc-demo");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let r = tlc(&["demo", "--seeds", "1", "--out", s(&out)]);
    refused(&r, "already exists and is not empty");
    assert!(r.stderr.contains("--force"), "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
}
