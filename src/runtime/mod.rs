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
/// either the old one or the new one, never half written, and no temporary file is left on an
/// error ([`crate::output::write`]).
pub(crate) fn write_atomic(dir: &Path, name: &str, text: &str) -> Result<()> {
    let path = dir.join(name);
    crate::output::write(&path, text.as_bytes())
        .map_err(|e| Error::new(ErrorKind::Io, format!("cannot write `{}`: {e}", path.display())))
}
