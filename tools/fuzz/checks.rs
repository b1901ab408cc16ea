//! The checks of the fuzz targets, one function a target: each takes any text and panics only
//! when tlc breaks a promise (a panic of its own, or a round trip that does not hold). Shared
//! by the cargo-fuzz targets (`fuzz_targets/*.rs`, nightly) and the stable in-process loop
//! `examples/fuzz_stable.rs`, which include this file.

use tlc::artifact::Artifact;
use tlc::automaton::{shortest_difference, Automaton, Monitor};
use tlc::hoa::{parse_hoa, to_dfa, to_hoa, Reading};
use tlc::lomap::{from_lomap, to_lomap, write, LomapFormat};
use tlc::span::Source;
use tlc::syntax::spot::NextReading;

/// Any text given to the spec loader and to the formula loader either loads or fails with an
/// error that renders; a loaded spec prints every task's formula.
pub fn spec_parse(text: &str) {
    let src = Source::new("fuzz.tl", text);
    match tlc::load_spec(&src, &[]) {
        Ok(spec) => {
            for task in spec.tasks() {
                let _ = spec.formula_text(&task.formula);
            }
        }
        Err(e) => {
            let _ = e.render();
        }
    }
    match tlc::load_formula(&Source::new("<formula>", text)) {
        Ok(spec) => {
            for task in spec.tasks() {
                let _ = spec.formula_text(&task.formula);
            }
        }
        Err(e) => {
            let _ = e.render();
        }
    }
}

/// A formula that loads prints (`Spec::formula_text`) as text that loads again, and printing the
/// reloaded formula gives the same text: the printer's output is a fixpoint.
pub fn formula_roundtrip(text: &str) {
    let Ok(spec) = tlc::load_formula(&Source::new("<formula>", text)) else {
        return;
    };
    let printed = spec.formula_text(&spec.tasks()[0].formula);
    let again = match tlc::load_formula(&Source::new("<printed>", printed.as_str())) {
        Ok(again) => again,
        Err(e) => panic!(
            "printed formula does not load again\ninput:   {text:?}\nprinted: {printed:?}\n{}",
            e.render()
        ),
    };
    let reprinted = again.formula_text(&again.tasks()[0].formula);
    assert_eq!(
        printed, reprinted,
        "printing is not a fixpoint\ninput:   {text:?}\nprinted: {printed:?}\nreprinted: {reprinted:?}"
    );
}

/// Any text given to the Spot-syntax parser, under either reading of `X`, either fails with an
/// error that renders or gives a spec whose formula prints as tlc-syntax text that loads again
/// to the same formula; its automaton compiles or is refused with an error.
pub fn spot_parse(text: &str) {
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
}

/// Any text given to the HOA parser either parses or fails with an error that renders; every
/// parsed automaton either converts to a DFA (under each reading) or is refused with an error
/// that renders. A converted automaton written back as HOA parses again.
pub fn hoa_parse(text: &str) {
    let automata = match parse_hoa(&Source::new("fuzz.hoa", text)) {
        Ok(automata) => automata,
        Err(e) => {
            let _ = e.render();
            return;
        }
    };
    for aut in &automata {
        for reading in [Reading::Auto, Reading::Finite, Reading::Buchi] {
            match to_dfa(aut, reading, 2_000) {
                Ok(dfa) => {
                    let a = Automaton::new(&dfa);
                    let again = parse_hoa(&Source::new("emitted.hoa", to_hoa("x", &a, &aut.aps)))
                        .expect("tlc's own HOA output parses");
                    assert_eq!(again.len(), 1);
                }
                Err(e) => {
                    let _ = e.render();
                }
            }
        }
    }
}

/// Any text given to the Lomap reader (YAML or JSON) either fails with an error that renders or
/// gives an automaton that determinises (or is refused by its size bound); a determinised one,
/// written back as a Lomap file, reads again as the same language.
pub fn lomap_load(text: &str) {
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
}

/// Any text given to the artifact loader either fails with an error that renders, or gives an
/// artifact that writes (`to_json`) as JSON that loads again as an equal artifact, whose stated
/// spec rebuilds or fails with an error that renders, and whose root task's monitor steps.
pub fn artifact_load(text: &str) {
    let art = match Artifact::from_json(&Source::new("fuzz.json", text)) {
        Ok(art) => art,
        Err(e) => {
            let _ = e.render();
            return;
        }
    };
    let written = art.to_json();
    let again = match Artifact::from_json(&Source::new("written.json", written.as_str())) {
        Ok(again) => again,
        Err(e) => {
            panic!("the written artifact does not load again\n{}\nwritten:\n{written}", e.render())
        }
    };
    assert_eq!(art, again, "the written artifact loads as a different artifact");
    match art.spec() {
        Ok(spec) => {
            for task in spec.tasks() {
                let _ = spec.formula_text(&task.formula);
            }
        }
        Err(e) => {
            let _ = e.render();
        }
    }
    let automata = art.automata();
    let mut monitor = Monitor::new(&automata, art.root.index());
    for _ in 0..4 {
        let _ = monitor.step(|_| false);
    }
    let _ = monitor.is_accepting();
}
