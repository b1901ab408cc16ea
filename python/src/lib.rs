//! `tlc._tlc`: the Rust half of the Python package `tlc` (PyO3). The Python half
//! (`python/tlc/`) adds the Gymnasium classes, named results and conversions; everything that
//! computes (compiling, checking, the automata, the rewards, the worlds) is here, through the
//! `tlc` library's public API.
//!
//! The bindings, by file: `errors` (the exceptions), `artifact` (the `Artifact` class),
//! `compiler` (compiling, importing, comparing and checking), `mdp` (what the augmented-MDP
//! classes share), `monitor` (`Monitor`, for wrappers) and `worlds` (`GridMdp`, `ParticleMdp`,
//! `ParticleVec`).

mod artifact;
mod compiler;
mod errors;
mod mdp;
mod monitor;
mod worlds;

use pyo3::prelude::*;

use artifact::PyArtifact;
use compiler::{check, compile, compile_formula, equiv, import_hoa, import_lomap};
use errors::{ArtifactError, HoaError, SpecError, TlcError, TooLargeError, TraceError, UsageError};
use monitor::Monitor;
use worlds::{GridMdp, ParticleMdp, ParticleVec};

/// The paper's grid spec (`fixtures/specs/grid.tl`), the default of `tlc/Grid-v0`.
const GRID_SPEC: &str = include_str!("../../fixtures/specs/grid.tl");
/// The paper's particle spec (`fixtures/specs/particle.tl`), the default of `tlc/Particle-v0`.
const PARTICLE_SPEC: &str = include_str!("../../fixtures/specs/particle.tl");

/// The Rust half of the `tlc` package.
#[pymodule]
fn _tlc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GRID_SPEC", GRID_SPEC)?;
    m.add("PARTICLE_SPEC", PARTICLE_SPEC)?;
    m.add("TlcError", py.get_type::<TlcError>())?;
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("ArtifactError", py.get_type::<ArtifactError>())?;
    m.add("HoaError", py.get_type::<HoaError>())?;
    m.add("TraceError", py.get_type::<TraceError>())?;
    m.add("TooLargeError", py.get_type::<TooLargeError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add_class::<PyArtifact>()?;
    m.add_class::<Monitor>()?;
    m.add_class::<GridMdp>()?;
    m.add_class::<ParticleMdp>()?;
    m.add_class::<ParticleVec>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(compile_formula, m)?)?;
    m.add_function(wrap_pyfunction!(import_hoa, m)?)?;
    m.add_function(wrap_pyfunction!(import_lomap, m)?)?;
    m.add_function(wrap_pyfunction!(equiv, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    Ok(())
}
