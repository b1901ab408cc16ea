//! `tlc compile`: spec to artifact.

use tlc::artifact::Artifact;
use tlc::{Error, ErrorKind, Result};

use crate::args::CompileArgs;
use crate::input::{overrides, read_source, write_output};
use crate::Outcome;

pub fn run(args: &CompileArgs) -> Result<Outcome> {
    let overrides = overrides(&args.input.set)?;
    let spec = match (&args.input.formula, &args.input.spec) {
        (Some(f), None) => {
            if !overrides.is_empty() {
                return Err(Error::new(
                    ErrorKind::Usage,
                    "--set needs a spec file; a bare formula has no constants",
                ));
            }
            args.input.syntax.load(f)?
        }
        (None, Some(path)) => {
            args.input.syntax.only_with_formula()?;
            tlc::load_spec(&read_source(path)?, &overrides)?
        }
        _ => unreachable!("clap requires exactly one of SPEC and -e"),
    };
    let root = spec.select_task(args.task.as_deref())?;
    let artifact = Artifact::compile(&spec, &overrides, root, args.flat, args.bound.max_states)?;
    write_output(&args.output, &artifact.to_json())?;
    Ok(Outcome::Yes)
}
