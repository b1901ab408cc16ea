//! Stage 5: FSA-augmented MDPs and the environments they are built over (SPEC 7, 8).

pub mod env;
pub mod grid;
pub mod mdp;
pub mod observed;
pub mod particle;
pub mod particle_plots;
pub mod ppo;
pub mod ppo_train;
pub mod qlearn;
pub mod train;

use std::path::Path;

use crate::error::{Error, ErrorKind, Result};

/// Writes `text` to `dir/name` through a temporary file and a rename, so that the file is
/// either the old one or the new one, never half written.
pub(crate) fn write_atomic(dir: &Path, name: &str, text: &str) -> Result<()> {
    let io = |path: &Path, e: std::io::Error| {
        Error::new(ErrorKind::Io, format!("cannot write `{}`: {e}", path.display()))
    };
    let (path, tmp) = (dir.join(name), dir.join(format!(".{name}.tmp")));
    std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, &path).map_err(|e| io(&path, e))
}
