//! The `tlc` command line. Exit codes: 0 success, 1 a negative answer, 2 bad input or usage.

mod args;
mod cmd;
mod input;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

use args::{Cli, Command};

/// How a successful run ended.
pub enum Outcome {
    /// A positive answer (exit 0).
    Yes,
    /// A negative answer, such as "not satisfied" (exit 1).
    No,
}

/// Writes one line; a closed pipe is not an error.
pub fn print_line(out: &mut impl Write, line: &str) -> tlc::Result<()> {
    match writeln!(out, "{line}") {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(tlc::Error::new(tlc::ErrorKind::Io, format!("cannot write the output: {e}")))
        }
        _ => Ok(()),
    }
}

/// The largest `--timeout`, in seconds.
const MAX_TIMEOUT: f64 = 1e9;

fn run(cli: Cli) -> tlc::Result<Outcome> {
    let timeout = match cli.timeout {
        // A deadline past what the clock can hold would panic (issue 26: `--timeout 1e19`).
        Some(t) if t > MAX_TIMEOUT && t.is_finite() => {
            return Err(tlc::Error::new(
                tlc::ErrorKind::Usage,
                format!("--timeout {t} s is too large: at most {MAX_TIMEOUT:e} s (about 31 years)"),
            )
            .with_help("leave --timeout out to let a construction run without a deadline"))
        }
        Some(t) if t.is_finite() && t > 0.0 => Some(std::time::Duration::from_secs_f64(t)),
        Some(t) => {
            return Err(tlc::Error::new(
                tlc::ErrorKind::Usage,
                format!("--timeout must be a positive number of seconds, got {t}"),
            ))
        }
        None => None,
    };
    input::refuse_overwrite(&cli.command)?;
    tlc::automaton::set_deadline(timeout, std::io::IsTerminal::is_terminal(&std::io::stderr()));
    let mut out = std::io::stdout().lock();
    // past --timeout, a construction is cancelled in the middle of a step (automaton::limits)
    tlc::automaton::cancelled(|| match &cli.command {
        Command::Check(args) => cmd::check::run(args, &mut out),
        Command::Compile(args) => cmd::compile::run(args),
        Command::Stats(args) => cmd::stats::run(args),
        Command::Dot(args) => cmd::dot::run(args),
        Command::Hoa(args) => cmd::export::hoa(args),
        Command::Lomap(args) => cmd::export::lomap(args),
        Command::Rm(args) => cmd::export::reward_machine(args),
        Command::Equiv(args) => cmd::equiv::run(args, &mut out),
        Command::Import(args) => cmd::import::run(args),
        Command::Train(args) => cmd::train::run(args),
        Command::Study(args) => cmd::study::run(args, &mut out),
        Command::Plot(args) => cmd::plot::run(args),
        Command::Eval(args) => cmd::train::eval(args, &mut out),
        Command::Demo(args) => cmd::demo::run(args, &mut out),
    })
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(Outcome::Yes) => ExitCode::SUCCESS,
        Ok(Outcome::No) => ExitCode::from(1),
        Err(e) => {
            eprint!("{}", e.render());
            ExitCode::from(2)
        }
    }
}
