//! Any text given to the Spot-syntax parser, under either reading of `X`, either fails with an
//! error that renders or gives a spec whose formula prints as tlc-syntax text that loads again
//! to the same formula; its automaton compiles or is refused with an error. Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tlc::artifact::Artifact;
use tlc::span::Source;
use tlc::syntax::spot::NextReading;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for x in [NextReading::Strong, NextReading::Weak] {
        let spec = match tlc::load_spot_formula(&Source::new("fuzz.spot", text), x) {
            Ok(spec) => spec,
            Err(e) => {
                let _ = e.render();
                continue;
            }
        };
        let printed = spec.formula_text(&spec.tasks()[0].formula);
        let again = tlc::load_formula(&Source::new("printed", printed.as_str()))
            .unwrap_or_else(|e| panic!("`{printed}` does not load again\n{}", e.render()));
        assert_eq!(again.formula_text(&again.tasks()[0].formula), printed);
        if let Err(e) = Artifact::compile(&spec, &[], spec.root().unwrap(), false, 2_000) {
            let _ = e.render();
        }
    }
});
