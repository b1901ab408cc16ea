//! `tlc check`: the verdict and robustness of a trajectory, and the automaton's verdict beside
//! the evaluator's.

use std::io::Write;

use tlc::artifact::{Artifact, Judgement};
use tlc::eval::{Settings, Trace};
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
    // whether the artifact was read from a file (rather than compiled by this run)
    let mut read = false;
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
                read = true;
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
    let trace = Trace::from_csv(&read_source(trace_path)?)?;
    let Judgement { satisfied, robustness, accepted, accepted_at } =
        artifact.judge(spec, task, &trace, Settings { rho_max: args.rho_max })?;
    let name = &artifact.tasks[task.index()].name;
    if accepted != satisfied && read {
        // the formula stored beside the automaton no longer states the automaton's language
        let judged = artifact.tasks[task.index()].composition_of.unwrap_or(task).index();
        return Err(Error::new(
            ErrorKind::BadArtifact,
            format!(
                "{}: $.tasks[{judged}].formula: the task's automaton {} the trajectory but its formula `{}` is {} by it: the artifact is inconsistent (edited after tlc wrote it)",
                artifact_name(&args.inputs),
                if accepted { "accepts" } else { "rejects" },
                artifact.tasks[judged].formula.as_deref().unwrap_or(""),
                if satisfied { "satisfied" } else { "not satisfied" },
            ),
        )
        .with_help("compile the spec again (`tlc compile SPEC.tl -o ...`) rather than edit an artifact"));
    }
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

/// The artifact's name in messages: the first input.
fn artifact_name(inputs: &[String]) -> &str {
    inputs.first().map_or("the artifact", String::as_str)
}
