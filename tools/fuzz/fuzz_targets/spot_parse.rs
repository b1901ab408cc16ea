//! Any text given to the Spot-syntax parser, under either reading of `X`, either fails with an
//! error that renders or gives a spec whose formula prints as tlc-syntax text that loads again
//! to the same formula; its automaton compiles or is refused with an error. Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        checks::spot_parse(text);
    }
});
