//! Any text given to the Lomap reader (YAML or JSON) either fails with an error that renders or
//! gives an automaton that determinises (or is refused by its size bound); a determinised one,
//! written back as a Lomap file, reads again as the same language. Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tlc::automaton::{shortest_difference, Automaton};
use tlc::lomap::{from_lomap, to_lomap, write, LomapFormat};
use tlc::span::Source;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let (names, nfa) = match from_lomap(&Source::new("fuzz.yaml", text)) {
        Ok(read) => read,
        Err(e) => {
            let _ = e.render();
            return;
        }
    };
    let dfa = match nfa.determinize(2_000) {
        Ok(dfa) => dfa,
        Err(e) => {
            let _ = e.render();
            return;
        }
    };
    let a = Automaton::new(&dfa);
    let value = to_lomap("fuzz", &a, &names).expect("at most 12 atoms were read");
    for format in [LomapFormat::Yaml, LomapFormat::Json] {
        let written = write(&value, format);
        let (again, nfa) = from_lomap(&Source::new("written", written.as_str()))
            .unwrap_or_else(|e| panic!("tlc's own Lomap file does not read\n{}", e.render()));
        let b = nfa.determinize(2_000).expect("the same size");
        let (_, word) = shortest_difference(a.dfa(), &names, &b, &again);
        assert_eq!(word, None, "written and read again: another language");
    }
});
