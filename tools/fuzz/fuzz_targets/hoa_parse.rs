//! Any text given to the HOA parser either parses or fails with an error that renders; every
//! parsed automaton either converts to a DFA (under each reading) or is refused with an error
//! that renders; nothing may panic. A converted automaton written back as HOA parses again.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        checks::hoa_parse(text);
    }
});
