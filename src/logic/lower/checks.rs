//! The checks of lowering that look at a whole formula or spec (no mixing of operators
//! without parentheses, no cycles between tasks), and the helpers of its messages (operator
//! names, Spot's juxtaposed operators, the closest name for "did you mean").

use super::*;

/// How Spot would read `name` if it starts with operator capitals glued to an atom: `Fc` is
/// `F c`, `XFa` is `X F a`, `GFa` is `G F a` (Spot's lexer lets a name start with `F`, `G` or
/// `X` only before a digit; `U`, `W`, `R`, `M` start names). `None` for other names.
pub fn spot_juxtaposition(name: &str) -> Option<String> {
    let run = name.find(|c: char| !"FXG".contains(c)).unwrap_or(name.len());
    let rest = &name[run..];
    if run == 0 || !rest.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        return None;
    }
    let mut out: Vec<String> = name[..run].chars().map(|c| c.to_string()).collect();
    out.push(rest.to_string());
    Some(out.join(" "))
}

pub(super) fn op_name_unary(op: UnaryOp) -> (&'static str, &'static str) {
    match op {
        UnaryOp::Eventually => ("F", "`G`"),
        UnaryOp::Next => ("X", "a weak next"),
        UnaryOp::Not | UnaryOp::Always => unreachable!("handled by the caller"),
    }
}

pub(super) fn op_name_binary(op: BinaryOp) -> (&'static str, &'static str) {
    match op {
        BinaryOp::Until => ("U", "a release"),
        BinaryOp::Then => ("T", "its dual, an invariant"),
        BinaryOp::Implies => unreachable!("handled by the caller"),
    }
}

pub(super) fn check_not_mixed(
    source: &Arc<Source>,
    task: &Ident,
    uses: &[(Atom, Span)],
    l: &Lowerer,
) -> Result<()> {
    let pred = uses.iter().find(|(a, _)| matches!(a, Atom::Pred(_)));
    let child = uses.iter().find(|(a, _)| matches!(a, Atom::Task(_)));
    let (Some(&(Atom::Pred(p), pred_span)), Some(&(_, task_span))) = (pred, child) else {
        return Ok(());
    };
    let pred_text = &source.text()[pred_span.start..pred_span.end];
    let (shown, suggestion) = match &l.preds[p.index()].name {
        Some(name) => (name.clone(), format!("task {name}_task = F {name};")),
        None => (pred_text.to_string(), format!("task reached = F ({pred_text});")),
    };
    Err(Error::at(
        ErrorKind::MixedTask,
        format!("task `{}` mixes predicates and tasks", task.name),
        source,
        pred_span,
        "a predicate",
    )
    .with_note(task_span, "a task")
    .with_help(format!(
        "a hierarchical task's atoms are all tasks, and a task atom holds at step t when that \
         task is satisfied by s_0 … s_t (for good, once it is): no task means `{shown}` holds \
         now. `{suggestion}` means `{shown}` has held at some step so far; using it here keeps \
         the meaning only where `{shown}` is positive with nothing else due at the same step \
         (as in `F {shown}` or `F ({shown} & F child)`) and changes it elsewhere (in \
         `F (child & {shown})` it would no longer have to hold when `child` is done). \
         Otherwise write this task flat, over predicates only"
    )))
}

pub(super) fn check_task_cycles(
    source: &Arc<Source>,
    tasks: &[Task],
    uses: &[Vec<(Atom, Span)>],
) -> Result<()> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        t: usize,
        tasks: &[Task],
        uses: &[Vec<(Atom, Span)>],
        marks: &mut [Mark],
        stack: &mut Vec<usize>,
        source: &Arc<Source>,
    ) -> Result<()> {
        marks[t] = Mark::Open;
        stack.push(t);
        for &(atom, span) in &uses[t] {
            let Atom::Task(c) = atom else { continue };
            let c = c.index();
            match marks[c] {
                Mark::Done => {}
                Mark::New => visit(c, tasks, uses, marks, stack, source)?,
                Mark::Open => {
                    let start =
                        stack.iter().position(|&s| s == c).expect("open tasks are on the stack");
                    let mut path: Vec<&str> =
                        stack[start..].iter().map(|&s| tasks[s].name.as_str()).collect();
                    path.push(&tasks[c].name);
                    return Err(Error::at(
                        ErrorKind::Cycle,
                        format!("tasks depend on themselves: {}", path.join(" -> ")),
                        source,
                        span,
                        "this use closes the cycle",
                    )
                    .with_note(tasks[c].span, "declared here")
                    .with_help("a task cannot use itself, directly or through other tasks"));
                }
            }
        }
        stack.pop();
        marks[t] = Mark::Done;
        Ok(())
    }
    let mut marks = vec![Mark::New; tasks.len()];
    for t in 0..tasks.len() {
        if marks[t] == Mark::New {
            visit(t, tasks, uses, &mut marks, &mut Vec::new(), source)?;
        }
    }
    Ok(())
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a typo.
pub(super) fn closest<'c>(
    name: &str,
    candidates: impl Iterator<Item = &'c str>,
) -> Option<&'c str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, c)| c)
}

pub(super) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("phi1", "phi2"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(closest("Aa", ["A", "B", "phi1"].into_iter()), Some("A"));
        assert_eq!(closest("zzz", ["A", "B"].into_iter()), None);
    }
}
