//! `tlc check`: the verdict and robustness of a trajectory, and the automaton's verdict beside
//! the evaluator's.

use std::io::Write;

use tlc::artifact::Artifact;
use tlc::automaton::Monitor;
use tlc::eval::{evaluate, Settings, Trace};
use tlc::{Error, ErrorKind, Result};

use crate::args::CheckArgs;
use crate::input::{is_artifact, overrides, read_source};
use crate::Outcome;

pub fn run(args: &CheckArgs, out: &mut impl Write) -> Result<Outcome> {
    let overrides = overrides(&args.spec)?;
    if args.inputs.iter().filter(|p| *p == "-").count() > 1 {
        return Err(Error::new(ErrorKind::Usage, "only one input can be read from standard input"));
    }
    let max = args.bound.max_states;
    let (spec, artifact, trace_path) = match (&args.formula, args.inputs.as_slice()) {
        (Some(formula), [trace]) => {
            if !overrides.is_empty() {
                return Err(Error::new(
                    ErrorKind::Usage,
                    "--set needs a spec file; a bare formula has no constants",
                ));
            }
            let spec = args.syntax.load(formula)?;
            let artifact = Artifact::compile(&spec, &[], spec.root()?, false, max)?;
            (Ok(spec), artifact, trace)
        }
        (None, [input, trace]) => {
            args.syntax.only_with_formula()?;
            let source = read_source(input)?;
            if is_artifact(&source) {
                if !overrides.is_empty() {
                    return Err(Error::new(
                        ErrorKind::Usage,
                        "--set applies to specs; an artifact's constants are fixed",
                    ));
                }
                let artifact = Artifact::from_json(&source)?;
                (artifact.spec(), artifact, trace)
            } else {
                let spec = tlc::load_spec(&source, &overrides)?;
                let artifact = Artifact::compile(&spec, &overrides, spec.root()?, false, max)?;
                (Ok(spec), artifact, trace)
            }
        }
        (Some(_), _) => {
            return Err(Error::new(
                ErrorKind::Usage,
                "with -e, give only the trajectory: tlc check -e 'FORMULA' TRACE.csv",
            ))
        }
        (None, _) => {
            return Err(Error::new(
                ErrorKind::Usage,
                "give a spec and a trajectory: tlc check SPEC.tl TRACE.csv",
            )
            .with_help("or a bare formula: tlc check -e 'F a' TRACE.csv"))
        }
    };
    let task = artifact.select_task(args.task.as_deref())?;
    let compiled = &artifact.tasks[task.index()];
    // A flat composition is judged by the evaluator through the task it composes.
    let judged = &artifact.tasks[compiled.composition_of.unwrap_or(task).index()];
    let trace = Trace::from_csv(&read_source(trace_path)?)?;
    let automata = artifact.automata();
    let accepting =
        Monitor::new(&automata, task.index()).run(&artifact.preds, &artifact.vars, &trace)?;
    let accepted = *accepting.last().expect("a trajectory has a state");
    let accepted_at = accepting.iter().position(|&a| a);
    let name = &compiled.name;
    // An imported automaton has no formula: only its verdict is known, not a robustness.
    let (satisfied, robustness) = match &judged.formula {
        Some(_) => {
            let spec = spec?;
            let spec_task = spec.select_task(Some(&judged.name))?;
            let v = evaluate(&spec, spec_task, &trace, Settings { rho_max: args.rho_max })?;
            (v.satisfied, Some(v.robustness))
        }
        None => (accepted, None),
    };
    if accepted != satisfied {
        return Err(Error::new(
            ErrorKind::Internal,
            format!(
                "task {name}: the automaton {} but the evaluator says {}: this is a bug in tlc",
                if accepted { "accepts" } else { "rejects" },
                if satisfied { "satisfied" } else { "not satisfied" },
            ),
        )
        .with_help("please report it with the spec and the trajectory"));
    }
    let text = if args.json {
        serde_json::json!({
            "task": name,
            "satisfied": satisfied,
            "robustness": robustness,
            "accepted": accepted,
            "accepted_at": accepted_at,
            "steps": trace.len(),
        })
        .to_string()
    } else {
        let word = if satisfied { "satisfied" } else { "not satisfied" };
        let at = match accepted_at {
            Some(t) => format!(", accepted from step {t}"),
            None => String::new(),
        };
        let robustness = match robustness {
            Some(r) => format!("robustness {r}"),
            None => "robustness unknown (no formula)".to_string(),
        };
        format!("task {name}: {word}, {robustness} ({} steps{at})", trace.len())
    };
    crate::print_line(out, &text)?;
    Ok(if satisfied { Outcome::Yes } else { Outcome::No })
}
