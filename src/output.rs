//! Writing output files so that a failure never leaves a half-written file or a stray
//! temporary one, and a special file is never replaced (issue 14, rows 2 and 12).
//!
//! - A regular file, or a path that does not exist yet, is written to a temporary file beside
//!   it (`.NAME.tmpPID`) that is renamed over it: the file is the old one or the new one. The
//!   temporary file is removed on every error path (a full disk included). A temporary file of
//!   the same target left by a process that no longer runs (killed with `kill -9` in the middle
//!   of a write) is removed before the write (Linux: a process runs iff `/proc/PID` exists).
//! - A symbolic link is followed to its final target, which is written as above: the link
//!   stays a link.
//! - Anything else that exists (a character device such as `/dev/null` or `/dev/stdout`, a
//!   FIFO, a socket) is opened and written through directly: renaming a regular file over
//!   `/dev/full` would replace the device.

use std::io::Write;
use std::path::{Path, PathBuf};

/// `path` with every symbolic link followed (for a dangling link, the path it points to).
pub fn resolve(path: &Path) -> PathBuf {
    if let Ok(real) = std::fs::canonicalize(path) {
        return real;
    }
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => match std::fs::read_link(&p) {
                Ok(target) => {
                    p = match p.parent() {
                        Some(dir) if target.is_relative() => dir.join(target),
                        _ => target,
                    }
                }
                Err(_) => return p,
            },
            _ => return p,
        }
    }
    p
}

/// Whether `path` (links followed) exists and is neither a regular file nor a directory: a
/// device, a FIFO or a socket, written through rather than replaced.
pub fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Writes `bytes` to `path` as the module doc says.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if is_special(path) {
        return std::fs::OpenOptions::new().write(true).open(path)?.write_all(bytes);
    }
    write_with(path, |tmp| {
        let mut f = std::fs::File::create(tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })
}

/// Writes `path` as the module doc says, with `fill` writing the content into the file it is
/// given: a temporary file beside the target, renamed into place, or, for a special target, a
/// temporary file in the system's temporary directory whose bytes are then written through.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    // the system follows the links of a special file itself (`/dev/stdout` is a link to
    // `/proc/self/fd/1`, whose target is no path)
    let special = is_special(path);
    let target = if special { path.to_path_buf() } else { resolve(path) };
    let name = target
        .file_name()
        .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::InvalidInput))?
        .to_string_lossy()
        .into_owned();
    let tmp_name = format!(".{name}.tmp{}", std::process::id());
    let tmp =
        if special { std::env::temp_dir().join(tmp_name) } else { target.with_file_name(tmp_name) };
    if !special {
        remove_stale_temporaries(&target, &name);
    }
    let result = fill(&tmp).and_then(|()| {
        if special {
            let bytes = std::fs::read(&tmp)?;
            std::fs::OpenOptions::new().write(true).open(&target)?.write_all(&bytes)?;
            std::fs::remove_file(&tmp)
        } else {
            std::fs::rename(&tmp, &target)
        }
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Removes the temporary files `.NAME.tmpPID` beside `target` whose process `PID` no longer
/// runs (see the module documentation). Where the system has no `/proc`, nothing is removed.
fn remove_stale_temporaries(target: &Path, name: &str) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let prefix = format!(".{name}.tmp");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else { continue };
        let ours = pid == std::process::id().to_string();
        if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) || ours {
            continue;
        }
        if !proc.join(pid).exists() && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
