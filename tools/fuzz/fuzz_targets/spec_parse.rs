//! Any text given to the spec loader and to the formula loader either loads or fails with an
//! error that renders; a loaded spec prints every task's formula. Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        checks::spec_parse(text);
    }
});
