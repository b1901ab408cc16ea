//! `tlc equiv A B`: language equivalence of two automata, with a shortest distinguishing
//! trajectory.

use std::io::Write;

use tlc::artifact::Artifact;
use tlc::automaton::{omega_difference, shortest_difference, Alphabet, Dfa};
use tlc::hoa::{parse_hoa, resolve, to_dfa, Reading};
use tlc::{Error, ErrorKind, Result};

use crate::args::EquivArgs;
use crate::cmd::import::is_hoa;
use crate::input::{artifact_of, is_artifact, read_source};
use crate::Outcome;

/// A DFA over named atoms, and how to call it in messages.
struct Language {
    dfa: Dfa,
    names: Vec<String>,
    label: String,
    /// Read as a Büchi automaton: compare over infinite words.
    omega: bool,
}

/// `fsa.json`, `fsa.json#TASK`, `aut.hoa`, `aut.hoa#N`, or a Lomap-style file.
fn load(spec: &str, reading: Reading, max_states: usize) -> Result<Language> {
    let (path, task) = match spec.rsplit_once('#') {
        Some((p, t)) if !t.is_empty() => (p, Some(t)),
        _ => (spec, None),
    };
    let source = read_source(path)?;
    if is_hoa(source.text()) {
        let automata = parse_hoa(&source)?;
        let index: usize = match task {
            Some(t) => t.parse().map_err(|_| {
                Error::new(
                    ErrorKind::Usage,
                    format!(
                        "`{spec}`: after `#`, give the automaton's index in the stream (from 0)"
                    ),
                )
            })?,
            None => 0,
        };
        let aut = automata.get(index).ok_or_else(|| {
            Error::new(
                ErrorKind::Usage,
                format!("`{path}` holds {} automata; there is no #{index}", automata.len()),
            )
        })?;
        let omega = resolve(aut, reading) == Reading::Buchi;
        return Ok(Language {
            dfa: to_dfa(aut, reading, max_states)?,
            names: aut.aps.clone(),
            label: format!("{path}#{index}"),
            omega,
        });
    }
    if !is_artifact(&source) {
        // a spec: compiled on the fly (its root task, or `#TASK`)
        return language(&artifact_of(&source, max_states)?, task, path);
    }
    let value: Option<serde_json::Value> = serde_json::from_str(source.text()).ok();
    let is_lomap =
        value.as_ref().is_some_and(|v| v.get("graph").is_some() && v.get("format").is_none());
    if is_lomap {
        if task.is_some() {
            return Err(Error::new(
                ErrorKind::Usage,
                format!(
                    "`{spec}`: a Lomap file holds one automaton; drop `#{}`",
                    task.unwrap_or_default()
                ),
            ));
        }
        let (names, nfa) = tlc::lomap::from_lomap(&source)?;
        return Ok(Language {
            dfa: nfa.determinize(max_states)?,
            names,
            label: path.to_string(),
            omega: false,
        });
    }
    language(&Artifact::from_json(&source)?, task, path)
}

/// The language of an artifact's task (`None`: its root).
fn language(art: &Artifact, task: Option<&str>, path: &str) -> Result<Language> {
    let t = art.select_task(task)?;
    let task = &art.tasks[t.index()];
    Ok(Language {
        dfa: task.automaton.automaton.dfa().clone(),
        names: task.atom_names.clone(),
        label: format!("{path}#{}", task.name),
        omega: false,
    })
}

pub fn run(args: &EquivArgs, out: &mut impl Write) -> Result<Outcome> {
    let a = load(&args.a, args.reading.into(), args.bound.max_states)?;
    let b = load(&args.b, args.reading.into(), args.bound.max_states)?;
    if a.omega || b.omega {
        return omega(&a, &b, out);
    }
    let (_, word) = shortest_difference(&a.dfa, &a.names, &b.dfa, &b.names);
    let Some(word) = word else {
        crate::print_line(out, &format!("equivalent: {} and {}", a.label, b.label))?;
        return Ok(Outcome::Yes);
    };
    let alphabet = Alphabet::new(&a.names, &b.names);
    let (yes, no) = accepter(&a, &b, &alphabet, &word);
    let mut text = format!("not equivalent: {yes} accepts this trajectory, {no} does not\n");
    for (t, &l) in word.iter().enumerate() {
        text.push_str(&format!("step {t}: {}\n", alphabet.text(l)));
    }
    crate::print_line(out, text.trim_end())?;
    Ok(Outcome::No)
}

/// The labels of the side that accepts after `word`, then of the other.
fn accepter<'a>(
    a: &'a Language,
    b: &'a Language,
    alphabet: &Alphabet,
    word: &[u32],
) -> (&'a str, &'a str) {
    let a_accepts = a.dfa.is_accepting(a.dfa.run(word.iter().map(|&l| alphabet.restrict(0, l))));
    if a_accepts {
        (&a.label, &b.label)
    } else {
        (&b.label, &a.label)
    }
}

/// Comparison over infinite words (a HOA input read as a Büchi automaton; the other side's
/// accepting state is absorbing, as tlc's are), with a lasso as the witness.
fn omega(a: &Language, b: &Language, out: &mut impl Write) -> Result<Outcome> {
    let (_, lasso) = omega_difference(&a.dfa, &a.names, &b.dfa, &b.names);
    let Some((prefix, cycle)) = lasso else {
        crate::print_line(
            out,
            &format!("equivalent over infinite words: {} and {}", a.label, b.label),
        )?;
        return Ok(Outcome::Yes);
    };
    let alphabet = Alphabet::new(&a.names, &b.names);
    let (yes, no) = accepter(a, b, &alphabet, &prefix);
    let mut text =
        format!("not equivalent over infinite words: {yes} accepts this word, {no} does not\n");
    for (t, &l) in prefix.iter().enumerate() {
        text.push_str(&format!("step {t}: {}\n", alphabet.text(l)));
    }
    text.push_str("then forever:\n");
    for (t, &l) in cycle.iter().enumerate() {
        text.push_str(&format!("  step {}: {}\n", prefix.len() + t, alphabet.text(l)));
    }
    crate::print_line(out, text.trim_end())?;
    Ok(Outcome::No)
}
