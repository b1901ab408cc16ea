//! Bounds on automaton constructions: the number of states (`--max-states`), the command's
//! deadline (`--timeout`), and a progress line on standard error for long constructions.

use std::cell::Cell;
use std::io::Write;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use super::dfa::too_many_states;
use crate::error::{Error, ErrorKind, Result};

/// What the command line sets once for the whole process.
#[derive(Clone, Copy, Debug)]
struct Process {
    deadline: Option<(Instant, Duration)>,
    progress: bool,
}

static PROCESS: OnceLock<Process> = OnceLock::new();

/// Sets, once for the whole process, a deadline `timeout` from now for every construction
/// (exceeding it is an error naming the bound), and whether a construction that runs longer
/// than a second shows a progress line on standard error (the command line asks for it when
/// standard error is a terminal). Later calls change nothing.
pub fn set_deadline(timeout: Option<Duration>, progress: bool) {
    let deadline = timeout.map(|t| (Instant::now() + t, t));
    let _ = PROCESS.set(Process { deadline, progress });
}

/// The bounds of one construction.
#[derive(Debug)]
pub struct Limits {
    max_states: usize,
    started: Instant,
    calls: Cell<u32>,
    shown: Cell<Option<Instant>>,
}

/// How often (in calls of [`Limits::check`]) the clock is read.
const CLOCK_EVERY: u32 = 64;

impl Limits {
    /// At most `max_states` states, within the process's deadline.
    pub fn new(max_states: usize) -> Limits {
        Limits { max_states, started: Instant::now(), calls: Cell::new(0), shown: Cell::new(None) }
    }

    /// The bound on states.
    pub fn max_states(&self) -> usize {
        self.max_states
    }

    /// Called for each state added: fails once `states` passes the bound, or past the
    /// deadline.
    pub fn check_states(&self, states: usize) -> Result<()> {
        if states > self.max_states {
            return Err(too_many_states(self.max_states));
        }
        self.tick(states, None)
    }

    /// Called once per state processed, with the states built and those still queued: fails
    /// past the bound or the deadline, and shows progress.
    pub fn check(&self, states: usize, queued: usize) -> Result<()> {
        if states > self.max_states {
            return Err(too_many_states(self.max_states));
        }
        self.tick(states, Some(queued))
    }

    fn tick(&self, states: usize, queued: Option<usize>) -> Result<()> {
        let calls = self.calls.get().wrapping_add(1);
        self.calls.set(calls);
        if !calls.is_multiple_of(CLOCK_EVERY) {
            return Ok(());
        }
        let Some(process) = PROCESS.get() else { return Ok(()) };
        let now = Instant::now();
        if let Some((deadline, timeout)) = process.deadline {
            if now >= deadline {
                self.clear();
                return Err(Error::new(
                    ErrorKind::TooLarge,
                    format!(
                        "the construction did not finish within --timeout {} s ({states} states built{})",
                        timeout.as_secs_f64(),
                        queued.map(|q| format!(", {q} queued")).unwrap_or_default()
                    ),
                )
                .with_help("raise the bound with --timeout SECONDS, or split the task into smaller tasks"));
            }
        }
        let due = match self.shown.get() {
            None => now.duration_since(self.started) >= Duration::from_secs(1),
            Some(last) => now.duration_since(last) >= Duration::from_millis(250),
        };
        if process.progress && due && queued.is_some() {
            let queued = queued.unwrap_or_default();
            let mut err = std::io::stderr().lock();
            let _ = write!(
                err,
                "\r\x1b[Ktlc: building an automaton: {states} states, {queued} queued, {:.1} s",
                now.duration_since(self.started).as_secs_f64()
            );
            let _ = err.flush();
            self.shown.set(Some(now));
        }
        Ok(())
    }

    fn clear(&self) {
        if self.shown.take().is_some() {
            let _ = write!(std::io::stderr(), "\r\x1b[K");
        }
    }
}

impl Drop for Limits {
    fn drop(&mut self) {
        self.clear();
    }
}
