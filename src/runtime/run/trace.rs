//! The reward trace of a Q-learning run (`tlc train --trace-rewards FILE`): one JSON object per
//! training step, written through a temporary file renamed into place when training ends.

use std::path::Path;

use crate::error::{Error, ErrorKind, Result};
use crate::runtime::learn::qlearn::StepView;

/// Writes the reward trace (`--trace-rewards`): one JSON object a step, to a temporary file
/// renamed into place when training ends (a link is followed; a device or FIFO is written
/// directly; the temporary file is removed on any error).
pub(super) struct Tracer {
    path: std::path::PathBuf,
    /// The temporary file, `None` when writing straight into a special file.
    tmp: Option<std::path::PathBuf>,
    out: std::io::BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
}

impl Tracer {
    pub(super) fn create(path: &Path) -> Result<Tracer> {
        let fail = |e: std::io::Error| {
            Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", path.display()))
        };
        let special = crate::output::is_special(path);
        let target = if special { path.to_path_buf() } else { crate::output::resolve(path) };
        let (file, tmp) = if special {
            (std::fs::OpenOptions::new().write(true).open(&target).map_err(fail)?, None)
        } else {
            let name = target.file_name().and_then(|n| n.to_str()).unwrap_or("trace");
            let tmp = target.with_file_name(format!(".{name}.tmp{}", std::process::id()));
            (std::fs::File::create(&tmp).map_err(fail)?, Some(tmp))
        };
        let out = std::io::BufWriter::new(file);
        Ok(Tracer { path: target, tmp, out, error: None })
    }

    /// Records one step; `cell` is the grid cell reached.
    pub(super) fn record(&mut self, step: &StepView, cell: (i64, i64), pred_names: &[String]) {
        use std::io::Write;
        if self.error.is_some() {
            return;
        }
        let t = step.transition;
        let literal = t.witness.map(|(p, positive)| {
            format!("{}{}", if positive { "" } else { "!" }, pred_names[p.index()])
        });
        let line = serde_json::json!({
            "episode": step.episode,
            "step": step.step,
            "action": step.action,
            "cell": [cell.0, cell.1],
            "states_before": step.before,
            "states": step.after,
            "root_edge": [t.root_edge.0, t.root_edge.1],
            "sparse": t.sparse,
            "dense": t.dense,
            "reward": t.reward,
            "literal": literal,
            "terminated": t.end.terminated,
            "truncated": t.end.truncated,
        });
        if let Err(e) = writeln!(self.out, "{line}") {
            self.error = Some(e);
        }
    }

    pub(super) fn finish(mut self) -> Result<()> {
        use std::io::Write;
        let path = self.path.clone();
        let io = |e: std::io::Error| {
            Error::new(ErrorKind::Io, format!("cannot write to `{}`: {e}", path.display()))
        };
        let result = match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        }
        .and_then(|()| match &self.tmp {
            Some(tmp) => std::fs::rename(tmp, &self.path),
            None => Ok(()),
        });
        if result.is_err() {
            if let Some(tmp) = &self.tmp {
                let _ = std::fs::remove_file(tmp);
            }
        }
        result.map_err(io)
    }
}

impl Drop for Tracer {
    /// A run that fails before `finish` leaves no temporary file (after a rename there is none).
    fn drop(&mut self) {
        if let Some(tmp) = &self.tmp {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
