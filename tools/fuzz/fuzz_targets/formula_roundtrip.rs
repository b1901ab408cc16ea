//! A formula that loads prints (`Spec::formula_text`) as text that loads again, and printing the
//! reloaded formula gives the same text: the printer's output is a fixpoint.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        checks::formula_roundtrip(text);
    }
});
