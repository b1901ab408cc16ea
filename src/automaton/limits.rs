//! Bounds on automaton constructions: the number of states (`--max-states`), the command's
//! deadline (`--timeout`), and a progress line on standard error for long constructions.
//!
//! The deadline is kept by time, not by work: [`set_deadline`] starts a timer thread that
//! raises a flag when the time is up. [`Limits::check`] (once per state) then fails with an
//! error naming the states built, and [`poll`] (a relaxed load of the flag, cheap enough for
//! inner loops: the BDD operations, the guards, the artifact's serialisation) cancels a
//! construction in the middle of one costly step by unwinding with a private payload
//! ([`std::panic::resume_unwind`], which prints nothing). [`cancelled`] turns such an unwinding
//! back into the timeout error; the command line wraps each command in it. Without a deadline
//! (the library's default, and Python's) the flag is never raised and nothing unwinds.

use std::cell::Cell;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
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

/// Raised by the timer thread once the deadline has passed.
static EXPIRED: AtomicBool = AtomicBool::new(false);

/// The payload of the unwinding that [`poll`] starts past the deadline.
struct Expired;

/// What the process is doing, for the timeout's message ([`set_phase`]).
static PHASE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// The phases as the timeout's message names them, by [`Phase`].
const PHASES: [&str; 6] = [
    "in the middle of a step",
    "while reading the input",
    "while translating a formula",
    "while minimising or composing automata",
    "while computing guards",
    "while writing the output",
];

/// A phase of a command, named by the timeout's message.
#[derive(Clone, Copy, Debug)]
pub enum Phase {
    /// Parsing and lowering.
    Reading = 1,
    /// Formula to DFA.
    Translating = 2,
    /// Minimisation and composition.
    Minimising = 3,
    /// The guards of the edges.
    Guards = 4,
    /// Serialisation.
    Writing = 5,
}

/// Records the phase the process is in (one relaxed store).
pub fn set_phase(phase: Phase) {
    PHASE.store(phase as u8, Ordering::Relaxed);
}

/// Sets, once for the whole process, a deadline `timeout` from now for every construction
/// (exceeding it is an error naming the bound), and whether a construction that runs longer
/// than a second shows a progress line on standard error (the command line asks for it when
/// standard error is a terminal). Later calls change nothing.
pub fn set_deadline(timeout: Option<Duration>, progress: bool) {
    let deadline = timeout.and_then(|t| Some((Instant::now().checked_add(t)?, t)));
    if PROCESS.set(Process { deadline, progress }).is_err() {
        return;
    }
    if let Some((at, _)) = deadline {
        let timer = std::thread::Builder::new().name("tlc-deadline".into()).spawn(move || {
            loop {
                let now = Instant::now();
                if now >= at {
                    break;
                }
                std::thread::sleep(at - now);
            }
            EXPIRED.store(true, Ordering::Relaxed);
        });
        // without a thread, the deadline is still read by `Limits::check` every state
        drop(timer);
    }
}

/// Whether the process's deadline has passed.
pub fn expired() -> bool {
    EXPIRED.load(Ordering::Relaxed)
        || PROCESS.get().and_then(|p| p.deadline).is_some_and(|(at, _)| Instant::now() >= at)
}

/// Cancels the construction at hand (see the module documentation) once the deadline has
/// passed; otherwise does nothing. Cheap: one relaxed load.
#[inline]
pub fn poll() {
    if EXPIRED.load(Ordering::Relaxed) {
        cancel();
    }
}

#[cold]
#[inline(never)]
fn cancel() -> ! {
    std::panic::resume_unwind(Box::new(Expired))
}

/// The timeout error, or `None` without a deadline.
fn timeout_error(what: String) -> Option<Error> {
    let (_, timeout) = PROCESS.get()?.deadline?;
    Some(
        Error::new(
            ErrorKind::TooLarge,
            format!(
                "the construction did not finish within --timeout {} s ({what})",
                timeout.as_secs_f64()
            ),
        )
        .with_help("raise the bound with --timeout SECONDS, or split the task into smaller tasks"),
    )
}

/// Runs `f`; a construction in it cancelled by [`poll`] becomes the timeout error. Any other
/// panic goes on unwinding.
pub fn cancelled<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) if payload.is::<Expired>() => {
            let phase = usize::from(PHASE.load(Ordering::Relaxed)).min(PHASES.len() - 1);
            Err(timeout_error(format!("stopped {}", PHASES[phase])).unwrap_or_else(|| {
                Error::new(ErrorKind::TooLarge, "the construction was cancelled")
            }))
        }
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// Fails once the deadline has passed: for the ends of constructions and before output is
/// written, so that nothing computed past the deadline is kept.
pub fn check_deadline() -> Result<()> {
    if expired() {
        if let Some(e) = timeout_error("stopped before its output".to_string()) {
            return Err(e);
        }
    }
    Ok(())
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
        // the flag every state, the clock (for the progress line) every CLOCK_EVERY states
        if EXPIRED.load(Ordering::Relaxed) {
            self.clear();
            let queued = queued.map(|q| format!(", {q} queued")).unwrap_or_default();
            if let Some(e) = timeout_error(format!("{states} states built{queued}")) {
                return Err(e);
            }
        }
        if !calls.is_multiple_of(CLOCK_EVERY) {
            return Ok(());
        }
        let Some(process) = PROCESS.get() else { return Ok(()) };
        let now = Instant::now();
        if let Some((deadline, _)) = process.deadline {
            if now >= deadline {
                self.clear();
                let queued = queued.map(|q| format!(", {q} queued")).unwrap_or_default();
                if let Some(e) = timeout_error(format!("{states} states built{queued}")) {
                    return Err(e);
                }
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
