//! `tlc equiv A B`: language equivalence of two automata, with a shortest distinguishing
//! trajectory.

use std::io::Write;

use tlc::artifact::Artifact;
use tlc::automaton::{omega_difference, shortest_difference, Alphabet, Dfa};
use tlc::hoa::{is_hoa, parse_hoa, resolve, to_dfa, Reading};
use tlc::{Error, ErrorKind, Result};

use crate::args::{EquivArgs, SyntaxArg, SyntaxArgs};
use crate::input::{is_artifact, read_source};
use crate::Outcome;

/// A DFA over named atoms, and how to call it in messages.
struct Language {
    dfa: Dfa,
    names: Vec<String>,
    label: String,
    /// Read as a Büchi automaton: compare over infinite words.
    omega: bool,
    /// Read from a HOA file (the only input `--reading` applies to).
    hoa: bool,
}

/// One operand of `tlc equiv`, in any of the three styles:
///
/// - `spot:FORMULA` (Spot's syntax, `X` read as `--spot-x` says) or `tlc:FORMULA` (tlc's);
/// - `fsa.json` or `fsa.json#TASK` (an artifact: its root, or the task), `spec.tl` or
///   `spec.tl#TASK` (a spec, compiled);
/// - `aut.hoa` or `aut.hoa#N` (the N-th automaton of the stream, from 0);
/// - a Lomap file, YAML or JSON (one automaton, so no `#`).
fn load(operand: &str, args: &EquivArgs) -> Result<Language> {
    let (reading, max_states) = (args.reading.into(), args.bound.max_states);
    for (prefix, syntax) in [("spot:", SyntaxArg::Spot), ("tlc:", SyntaxArg::Tlc)] {
        if let Some(formula) = operand.strip_prefix(prefix) {
            let syntax_args = SyntaxArgs { syntax, spot_x: args.spot_x };
            let spec = syntax_args.load(formula)?;
            let art = Artifact::compile(&spec, &[], spec.root()?, false, max_states)?;
            let mut language = task_language(&art, None, operand, max_states)?;
            language.label = operand.to_string();
            return Ok(language);
        }
    }
    let (path, task) = match operand.rsplit_once('#') {
        Some((p, t)) if !t.is_empty() => (p, Some(t)),
        _ => (operand, None),
    };
    let source = read_source(path)?;
    if is_hoa(source.text()) {
        let automata = parse_hoa(&source)?;
        let index: usize = match task {
            Some(t) => t.parse().map_err(|_| {
                Error::new(
                    ErrorKind::Usage,
                    format!(
                        "`{operand}`: after `#`, give the automaton's index in the stream (from 0)"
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
            hoa: true,
        });
    }
    if tlc::lomap::is_lomap(source.text()) {
        if let Some(t) = task {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("`{operand}`: a Lomap file holds one automaton; drop `#{t}`"),
            ));
        }
        let (names, nfa) = tlc::lomap::from_lomap(&source)?;
        return Ok(Language {
            dfa: nfa.determinize(max_states)?,
            names,
            label: path.to_string(),
            omega: false,
            hoa: false,
        });
    }
    let art = if is_artifact(&source) {
        Artifact::from_json(&source)?
    } else {
        let spec = tlc::load_spec(&source, &[])?;
        let root = spec.select_task(task)?;
        Artifact::compile(&spec, &[], root, false, max_states)?
    };
    task_language(&art, task, path, max_states)
}

/// The language of a task of an artifact (the root by default).
fn task_language(
    art: &Artifact,
    task: Option<&str>,
    path: &str,
    max_states: usize,
) -> Result<Language> {
    let t = art.select_task(task)?;
    let task = &art.tasks[t.index()];
    let label = format!("{path}#{}", task.name);
    if let Some(flat) = art.flat_task(t, max_states)? {
        // a hierarchy reads its children's acceptance, not free inputs: compare its flat
        // equivalent over predicates
        return Ok(Language {
            dfa: flat.automaton.automaton.dfa().clone(),
            names: flat.atom_names,
            label,
            omega: false,
            hoa: false,
        });
    }
    Ok(Language {
        dfa: task.automaton.automaton.dfa().clone(),
        names: task.atom_names.clone(),
        label,
        omega: false,
        hoa: false,
    })
}

pub fn run(args: &EquivArgs, out: &mut impl Write) -> Result<Outcome> {
    let a = load(&args.a, args)?;
    let b = load(&args.b, args)?;
    if !a.hoa && !b.hoa && !matches!(args.reading, crate::args::ReadingArg::Auto) {
        return Err(Error::new(
            ErrorKind::Usage,
            format!(
                "--reading applies to HOA automata, and neither `{}` nor `{}` is one",
                args.a, args.b
            ),
        )
        .with_help(
            "formulas, specs, artifacts and Lomap files are read over finite words: drop --reading",
        ));
    }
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
    word: &[u64],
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
