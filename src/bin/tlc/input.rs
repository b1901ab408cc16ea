//! Reading inputs (a path, or `-` for standard input) and writing outputs atomically.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use tlc::artifact::Artifact;
use tlc::logic::parse_override;
use tlc::span::Source;
use tlc::{Error, ErrorKind, Result};

use crate::args::{Command, EnvArg, LearnerArg, LomapArgs, SpecArgs};

/// Reads `path` (or standard input for `-`) into a source named after it.
pub fn read_source(path: &str) -> Result<Arc<Source>> {
    let (name, text) = if path == "-" {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| Error::new(ErrorKind::Io, format!("cannot read standard input: {e}")))?;
        ("<stdin>".to_string(), text)
    } else {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::new(ErrorKind::Io, format!("cannot read `{path}`: {e}")))?;
        (path.to_string(), text)
    };
    Ok(Source::new(name, text))
}

/// The `--set` overrides.
pub fn overrides(args: &SpecArgs) -> Result<Vec<(String, f64)>> {
    args.set.iter().map(|s| parse_override(s)).collect()
}

/// Whether a source holds an artifact rather than a spec: by the file's extension first
/// (`.json` an artifact, `.tl` a spec, whatever they hold, so an empty `fsa.json` is reported
/// as an empty artifact), else by its content (JSON starts with `{`).
pub fn is_artifact(source: &Source) -> bool {
    match std::path::Path::new(source.name()).extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => true,
        Some(e) if e.eq_ignore_ascii_case("tl") => false,
        _ => source.text().trim_start().starts_with('{'),
    }
}

/// An artifact read from `path`, or compiled from the spec there.
pub fn artifact(path: &str, set: &SpecArgs, max_states: usize) -> Result<Artifact> {
    let source = read_source(path)?;
    if is_artifact(&source) {
        if !set.set.is_empty() {
            return Err(Error::new(
                ErrorKind::Usage,
                "--set applies to specs; an artifact's constants are fixed",
            )
            .with_help("compile the spec again with --set"));
        }
        return Artifact::from_json(&source);
    }
    let overrides = overrides(set)?;
    let spec = tlc::load_spec(&source, &overrides)?;
    Artifact::compile(&spec, &overrides, spec.root()?, false, max_states)
}

/// Writes `text` to `path` (standard output for `-`): through a temporary file and a rename
/// for a regular file, so that a failed run never leaves a half-written file; through a link
/// to its target; directly into a device or FIFO ([`tlc::output`]).
pub fn write_output(path: &str, text: &str) -> Result<()> {
    let io = |e: std::io::Error| Error::new(ErrorKind::Io, format!("cannot write `{path}`: {e}"));
    if path == "-" {
        return match std::io::stdout().lock().write_all(text.as_bytes()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(io(e)),
            _ => Ok(()),
        };
    }
    // nothing computed past --timeout is written
    tlc::automaton::check_deadline()?;
    tlc::output::write(std::path::Path::new(path), text.as_bytes()).map_err(io)
}

/// The files a command reads and the files it writes (`-` and absent options left out), for
/// [`refuse_overwrite`]. A run directory (`train --out`) writes the files of SPEC 9 in it; on
/// `--resume` its `config.toml` and `fsa.json` are the run's own, read and written back.
pub fn files(command: &Command) -> (Vec<PathBuf>, Vec<PathBuf>) {
    fn paths<'a>(v: impl IntoIterator<Item = Option<&'a str>>) -> Vec<PathBuf> {
        v.into_iter().flatten().filter(|p| *p != "-").map(PathBuf::from).collect()
    }
    match command {
        Command::Compile(a) => (paths([a.input.spec.as_deref()]), paths([Some(&*a.output)])),
        Command::Dot(a)
        | Command::Hoa(a)
        | Command::Lomap(LomapArgs { export: a, .. })
        | Command::Rm(a) => (paths([Some(&*a.input)]), paths([Some(&*a.output)])),
        Command::Import(a) => (paths([Some(&*a.input)]), paths([Some(&*a.output)])),
        Command::Plot(a) => {
            let mut inputs = Vec::new();
            for dir in &a.runs {
                let dir = Path::new(dir);
                inputs.extend([
                    dir.to_path_buf(),
                    dir.join("metrics.csv"),
                    dir.join("summary.json"),
                ]);
            }
            (inputs, paths([Some(&*a.output)]))
        }
        Command::Study(a) => (paths([Some(&*a.suite)]), paths([Some(&*a.out)])),
        Command::Train(a) => {
            let inputs = paths([a.fsa.as_deref(), a.config.as_deref()]);
            let out = Path::new(&a.out);
            let mut outputs = vec![out.to_path_buf()];
            outputs.extend(paths([a.trace_rewards.as_deref()]));
            let written: &[&str] = match (a.env, a.learner) {
                (EnvArg::Grid, None | Some(LearnerArg::Q)) => &GRID_RUN_FILES,
                _ => &PPO_RUN_FILES,
            };
            for name in written {
                if !(a.resume && matches!(*name, "config.toml" | "fsa.json")) {
                    outputs.push(out.join(name));
                }
            }
            (inputs, outputs)
        }
        Command::Check(_) | Command::Stats(_) | Command::Equiv(_) | Command::Eval(_) => {
            (Vec::new(), Vec::new())
        }
        Command::Demo(a) => (Vec::new(), vec![PathBuf::from(&a.out)]),
    }
}

/// What `tlc train` writes in its run directory: a Q-learning run, a PPO run.
const GRID_RUN_FILES: [&str; 7] = [
    "config.toml",
    "metrics.csv",
    "summary.json",
    "qtable.json",
    "learning_curve.png",
    "trajectories.png",
    "arrow_maps.png",
];
const PPO_RUN_FILES: [&str; 9] = [
    "config.toml",
    "fsa.json",
    "task.txt",
    "world.txt",
    "metrics.csv",
    "checkpoint.json",
    "summary.json",
    "learning_curve.png",
    "trajectories.png",
];

/// Refuses, before anything is read, a command that would write over one of its own inputs:
/// an output that is an input, by name or through a symbolic or hard link (same device and
/// inode). Only regular files and directories count as inputs (`/dev/stdin` is no file to lose).
/// An empty path is refused too (`--out ''` would write into the working directory).
pub fn refuse_overwrite(command: &Command) -> Result<()> {
    let (inputs, outputs) = files(command);
    if inputs.iter().chain(&outputs).any(|p| p.as_os_str().is_empty()) {
        return Err(Error::new(ErrorKind::Usage, "a file or directory argument is empty")
            .with_help("give a path (or `-` for standard input or output)"));
    }
    for output in &outputs {
        for input in &inputs {
            if same_file(input, output) {
                let (i, o) = (input.display(), output.display());
                let link = if std::fs::symlink_metadata(output).is_ok_and(|m| m.is_symlink()) {
                    " (a symbolic link to it)"
                } else if std::fs::canonicalize(input).ok() != std::fs::canonicalize(output).ok() {
                    " (a hard link to it)"
                } else {
                    ""
                };
                let what = format!(
                    "the output `{o}` is the input `{i}`{link}: writing it would destroy the input"
                );
                return Err(Error::new(ErrorKind::Usage, what)
                    .with_help("choose another output file; nothing was read or written"));
            }
        }
    }
    Ok(())
}

/// Whether `a` and `b` are the same existing regular file or directory.
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        return false;
    };
    if !(ma.is_file() || ma.is_dir()) {
        return false;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = mb;
        matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
    }
}

/// Creates the run directory `dir` and holds it for this process, so that two runs never write
/// one directory at once (their files would mix): a second `tlc` that asks for it is refused.
/// The lock (`flock` on the directory) ends with the process, even when it is killed; on a file
/// system without locks the run goes ahead unguarded.
pub fn lock_dir(dir: &Path) -> Result<DirLock> {
    let io = |e: std::io::Error| {
        Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", dir.display()))
    };
    let created = (!dir.exists()).then(|| dir.to_path_buf());
    std::fs::create_dir_all(dir).map_err(io)?;
    let handle = std::fs::File::open(dir).map_err(io)?;
    let lock = |file| DirLock { _file: file, created };
    match handle.try_lock() {
        Ok(()) => Ok(lock(handle)),
        Err(std::fs::TryLockError::WouldBlock) => Err(Error::new(
            ErrorKind::Usage,
            format!("`{}` is being written by another tlc process", dir.display()),
        )
        .with_help("wait for it to finish, or choose another directory")),
        // a file system without locks: run unguarded rather than not at all
        Err(std::fs::TryLockError::Error(_)) => Ok(lock(handle)),
    }
}

/// A run directory held by [`lock_dir`]; a directory it made and nothing was written into is
/// removed again when it is dropped (a run that failed before writing leaves nothing).
pub struct DirLock {
    _file: std::fs::File,
    created: Option<PathBuf>,
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if let Some(dir) = &self.created {
            // fails, as it should, once the directory holds anything
            let _ = std::fs::remove_dir(dir);
        }
    }
}
