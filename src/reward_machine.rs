//! Reward machines in the text format of the reward_machines project (Toro Icarte et al.): the
//! initial state, the list of terminal states, then one `(u1, u2, 'dnf', ConstantRewardFunction(r))`
//! per edge. That project evaluates each line with Python's `eval` (so a trailing `# comment` is
//! allowed), splits a DNF on `|` and `&` without trimming, and reads the true propositions as a
//! string of one-character names.
//!
//! So tlc writes DNFs without spaces (`a&!b|c`, `True`), and names atoms with one character: if
//! every atom name already is one distinct ASCII letter it is kept, otherwise atom i becomes the
//! i-th letter (`a`, `b`, ...) and the first line's comment lists the mapping
//! (`0 # initial state; atoms: a = r11, b = r12`). The reward is 1 on an edge that enters the
//! accepting state and 0 elsewhere. The terminal states are the accepting state and the trap;
//! no edge leaves a terminal state.

use crate::automaton::{Automaton, GuardSyntax};
use crate::error::{Error, ErrorKind, Result};

/// The most atoms a reward machine file can name: that project reads one character per
/// proposition, and tlc uses the letters `a`–`z`, then `A`–`Z`.
pub const RM_MAX_ATOMS: usize = 52;

/// The one-character names of the atoms, and whether they differ from `names`.
pub fn letters(names: &[String]) -> (Vec<String>, bool) {
    let single = names.iter().all(|n| n.len() == 1 && n.chars().all(|c| c.is_ascii_alphabetic()));
    let mut distinct = names.to_vec();
    distinct.sort();
    distinct.dedup();
    if single && distinct.len() == names.len() {
        return (names.to_vec(), false);
    }
    debug_assert!(names.len() <= RM_MAX_ATOMS);
    let letter = |i: usize| {
        let c = if i < 26 { b'a' + i as u8 } else { b'A' + (i - 26) as u8 };
        (c as char).to_string()
    };
    ((0..names.len()).map(letter).collect(), true)
}

/// The automaton as a reward machine; an error past [`RM_MAX_ATOMS`] atoms.
pub fn to_reward_machine(automaton: &Automaton, names: &[String]) -> Result<String> {
    if names.len() > RM_MAX_ATOMS {
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!(
                "{} atoms; a reward machine file names each with one character, so tlc writes at most {RM_MAX_ATOMS}",
                names.len()
            ),
        ));
    }
    let (short, mapped) = letters(names);
    let mut out = String::from("0 # initial state");
    if mapped {
        let pairs: Vec<String> =
            short.iter().zip(names).map(|(s, n)| format!("{s} = {n}")).collect();
        out.push_str(&format!("; atoms: {}", pairs.join(", ")));
    }
    out.push('\n');
    let terminal: Vec<u32> = (0..automaton.len() as u32)
        .filter(|&q| automaton.is_accepting(q) || automaton.trap() == Some(q))
        .collect();
    let list: Vec<String> = terminal.iter().map(u32::to_string).collect();
    out.push_str(&format!("[{}] # terminal states\n", list.join(", ")));
    for e in automaton.edges().iter().filter(|e| !terminal.contains(&e.from)) {
        let reward = u8::from(automaton.is_accepting(e.to));
        out.push_str(&format!(
            "({},{},'{}',ConstantRewardFunction({reward}))\n",
            e.from,
            e.to,
            e.guard.write(&short, &GuardSyntax::REWARD_MACHINE)
        ));
    }
    Ok(out)
}
