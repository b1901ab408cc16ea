//! Run directories, the same for every learner and world (SPEC 9): the config actually used
//! (`config.toml`), `metrics.csv` (the columns of [`crate::runtime::learn::MetricsRow`],
//! environment steps the common axis), `summary.json`, the learned state (a Q-table or a PPO
//! checkpoint, with resume), evaluation, reward traces and plots.
//!
//! - [`grid`]: Q-learning runs ([`grid::train_grid`]) over the grid world;
//! - [`ppo`]: PPO runs over the grid or the particle world ([`ppo::train_ppo`],
//!   [`ppo::resume`], [`ppo::evaluate`]);
//! - [`metrics`]: reading `metrics.csv` back, and which learner wrote a directory;
//! - [`plots`]: the figures of a PPO run;
//! - [`study`]: a suite of tasks × settings × seeds, summarised with intervals.

pub mod grid;
pub mod metrics;
pub mod plots;
pub mod ppo;
pub mod study;
mod trace;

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
