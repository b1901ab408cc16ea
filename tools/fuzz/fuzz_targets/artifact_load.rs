//! Any text given to the artifact loader either fails with an error that renders, or gives an
//! artifact that writes (`to_json`) as JSON that loads again as an equal artifact, whose stated
//! spec rebuilds or fails with an error that renders, and whose root task's monitor steps.
//! Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        checks::artifact_load(text);
    }
});
