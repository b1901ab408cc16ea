//! Writing automata as HOA v1, the way Spot writes deterministic Büchi automata.
//!
//! A co-safe DFA with its absorbing accepting state is also a deterministic Büchi automaton for
//! the same formula over infinite words, so the default view is Spot's `ltl2tgba -D -B` one:
//! `Acceptance: 1 Inf(0)` with the accepting state marked `{0}`. The same text is Spot's
//! `--to-finite` convention for DFAs (final states carry `{0}`), so both readings agree.

use crate::automaton::{Automaton, Guard, GuardSyntax, MAX_ATOMS};

/// Quotes a string for HOA (`"` and `\` escaped).
pub fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// A guard as a HOA label over AP indices: `0&!1 | 2`, `t`, `f`.
pub fn label(guard: &Guard) -> String {
    // Every atom an automaton can read (issue 26: this was 32, and `tlc hoa` panicked above).
    let indices: Vec<String> = (0..MAX_ATOMS).map(|i| i.to_string()).collect();
    guard.write(&indices, &GuardSyntax::HOA)
}

/// The automaton as one HOA v1 automaton named `name`, with `AP` in atom order.
pub fn to_hoa(name: &str, automaton: &Automaton, atom_names: &[String]) -> String {
    let mut out = String::from("HOA: v1\n");
    out.push_str(&format!("name: {}\n", quote(name)));
    out.push_str(&format!("States: {}\nStart: 0\n", automaton.len()));
    out.push_str(&format!("AP: {}", atom_names.len()));
    for n in atom_names {
        out.push(' ');
        out.push_str(&quote(n));
    }
    out.push('\n');
    out.push_str("acc-name: Buchi\nAcceptance: 1 Inf(0)\n");
    out.push_str("properties: trans-labels explicit-labels state-acc complete\n");
    out.push_str("properties: deterministic terminal\n");
    out.push_str("--BODY--\n");
    for q in 0..automaton.len() as u32 {
        let mark = if automaton.is_accepting(q) { " {0}" } else { "" };
        out.push_str(&format!("State: {q}{mark}\n"));
        for e in automaton.edges().iter().filter(|e| e.from == q) {
            out.push_str(&format!("[{}] {}\n", label(&e.guard), e.to));
        }
    }
    out.push_str("--END--\n");
    out
}
