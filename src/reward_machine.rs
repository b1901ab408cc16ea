//! Reward machines in the text format of the reward_machines project (Toro Icarte et al.), as
//! its `RewardMachine` class reads them: the initial state, the list of terminal states, then
//! one `(u1, u2, 'dnf', ConstantRewardFunction(r))` per line. That class evaluates each line
//! with Python's `eval` (so a trailing `# comment` is allowed), skips lines out of terminal
//! states, sends every terminal state to one state `-1` (so two lines from one state into two
//! terminal states overwrite each other), keeps one line per (u1, u2) pair (a second one
//! overwrites the first), and, on a letter that no line out of the current state matches, goes
//! to `-1` ("falling off"). Reaching `-1` ends the episode (`done`). The reward of a step is
//! looked up by (u1, u2), so falling off from a state that has a line into a terminal state is
//! paid that line's reward; only from other states is it paid 0. Its `evaluate_dnf` splits on
//! `|` and `&` without trimming and tests a name by membership in the string of true
//! propositions, so names are single characters.
//!
//! So tlc writes:
//!
//! - DNFs without spaces (`a&!b|c`, `True`), atoms named with one character: if every atom name
//!   already is one distinct ASCII letter it is kept, otherwise atom i becomes the i-th of
//!   `a`..`z`, `A`..`Z`, and the first line's comment lists the mapping
//!   (`0 # initial state; atoms: a = r11, b = r12`);
//! - one terminal state, the accepting one; every line into it pays 1, every other line 0;
//! - **the trap as a non-terminal sink**: lines into it pay 0 and it keeps a `True` self-loop
//!   paying 0, so every state has a line for every letter and nothing ever falls off. Leaving
//!   the trap out (the class's own convention for failure: falling off is done) would be wrong
//!   here: falling off from a state with a line into the accepting state is paid that line's
//!   1, so a word entering the trap from such a state would count as accepted. The episode then
//!   runs on in the trap, paid 0, until the environment ends it; the first line's comment names
//!   the trap state, for a wrapper that wants tlc's `end_on_trap`;
//! - the class cannot start in a terminal state (it raises `KeyError: 0`). tlc's compiled
//!   automata never start in an accepting state (a trajectory has at least one state: `true` is
//!   a state 0 whose one line, `True`, enters the accepting state paying 1); an artifact whose
//!   initial state accepts is written the same way, a state 0 whose `True` line enters the
//!   terminal state 1 paying 1, so the first step is accepted as in `tlc check`;
//! - an automaton whose language is empty (its initial state is the trap) as that sink alone:
//!   no terminal state and one line `(0,0,'True',ConstantRewardFunction(0))`.
//!
//! An automaton whose accepting states are not absorbing (a finite-word DFA imported from HOA)
//! cannot be written: the class ends the episode at a terminal state.

use std::collections::BTreeMap;

use crate::automaton::{Automaton, GuardSyntax};
use crate::error::{Error, ErrorKind, Result};

/// The one-character names available: `a`..`z`, then `A`..`Z`.
const SHORT_NAMES: &str = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";

/// The one-character names of the atoms, and whether they differ from `names`. More atoms than
/// one-character names is an error.
pub fn letters(names: &[String]) -> Result<(Vec<String>, bool)> {
    let single = names.iter().all(|n| n.len() == 1 && n.chars().all(|c| c.is_ascii_alphabetic()));
    let mut distinct = names.to_vec();
    distinct.sort();
    distinct.dedup();
    if single && distinct.len() == names.len() {
        return Ok((names.to_vec(), false));
    }
    if names.len() > SHORT_NAMES.len() {
        return Err(Error::new(
            ErrorKind::Usage,
            format!(
                "{} atoms; a reward machine names each with one character, at most {}",
                names.len(),
                SHORT_NAMES.len()
            ),
        ));
    }
    Ok((SHORT_NAMES.chars().take(names.len()).map(|c| c.to_string()).collect(), true))
}

/// The automaton as a reward machine; see the module documentation for the conventions.
pub fn to_reward_machine(automaton: &Automaton, names: &[String]) -> Result<String> {
    let (short, mapped) = letters(names)?;
    let accepting: Vec<u32> =
        (0..automaton.len() as u32).filter(|&q| automaton.is_accepting(q)).collect();
    if let Some(e) = automaton
        .edges()
        .iter()
        .find(|e| automaton.is_accepting(e.from) && !automaton.is_accepting(e.to))
    {
        return Err(Error::new(
            ErrorKind::Usage,
            format!(
                "state {} accepts but has an edge to state {}, which does not; a reward \
                 machine ends the episode at its terminal state, so its accepting states must \
                 be absorbing",
                e.from, e.to
            ),
        )
        .with_help("compile the task with tlc: its accepting state is absorbing"));
    }
    let mut out = String::from("0 # initial state");
    if let Some(trap) = automaton.trap() {
        out.push_str(&format!("; trap: {trap}"));
    }
    if mapped {
        let pairs: Vec<String> =
            short.iter().zip(names).map(|(s, n)| format!("{s} = {n}")).collect();
        out.push_str(&format!("; atoms: {}", pairs.join(", ")));
    }
    out.push('\n');
    if automaton.is_accepting(0) {
        out.push_str("[1] # terminal states (the initial state accepts: any first step does)\n");
        out.push_str("(0,1,'True',ConstantRewardFunction(1))\n");
        return Ok(out);
    }
    if accepting.is_empty() {
        out.push_str("[] # terminal states: none, the language is empty\n");
        out.push_str("(0,0,'True',ConstantRewardFunction(0))\n");
        return Ok(out);
    }
    let terminal = accepting[0];
    out.push_str(&format!("[{terminal}] # terminal states: the accepting one\n"));
    // one line per (source, target), every accepting target merged into one
    let mut lines: BTreeMap<(u32, u32), Vec<String>> = BTreeMap::new();
    for e in automaton.edges() {
        if automaton.is_accepting(e.from) {
            continue;
        }
        let to = if automaton.is_accepting(e.to) { terminal } else { e.to };
        lines
            .entry((e.from, to))
            .or_default()
            .push(e.guard.write(&short, &GuardSyntax::REWARD_MACHINE));
    }
    for ((from, to), dnfs) in lines {
        let reward = u8::from(to == terminal);
        out.push_str(&format!(
            "({from},{to},'{}',ConstantRewardFunction({reward}))\n",
            dnfs.join("|")
        ));
    }
    Ok(out)
}
