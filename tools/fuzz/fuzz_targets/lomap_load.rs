//! Any text given to the Lomap reader (YAML or JSON) either fails with an error that renders or
//! gives an automaton that determinises (or is refused by its size bound); a determinised one,
//! written back as a Lomap file, reads again as the same language. Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        checks::lomap_load(text);
    }
});
