//! Reading an artifact back ([`Artifact::from_json`]): the nesting check, the format label and
//! version, then every structure, reference and stored flag validated, errors by JSON path.

use std::sync::Arc;

use super::json::*;
use super::*;

impl Artifact {
    /// Reads and validates an artifact; errors name the JSON path of what is wrong.
    ///
    /// Every artifact `tlc compile` writes reads back: a predicate's expression may nest as
    /// deep as the spec language lets it ([`crate::syntax::NEST_LIMIT`] levels), which in JSON
    /// is up to [`JSON_NEST_LIMIT`] levels, far past serde_json's own recursion limit (128).
    /// The text is checked against that limit first (an error located at the first bracket
    /// past it), then read without serde_json's limit on a stack of its own.
    pub fn from_json(source: &Arc<Source>) -> Result<Artifact> {
        check_json_nesting(source)?;
        stacker::grow(READ_STACK, || Artifact::read_json(source))
    }

    fn read_json(source: &Arc<Source>) -> Result<Artifact> {
        if source.text().trim().is_empty() {
            return Err(Error::new(
                ErrorKind::BadArtifact,
                format!(
                    "{}: the file is empty, where an artifact (JSON) was expected",
                    source.name()
                ),
            )
            .with_help("an artifact is what `tlc compile SPEC.tl -o fsa.json` writes"));
        }
        let value: serde_json::Value = {
            use serde::Deserialize;
            let mut de = serde_json::Deserializer::from_str(source.text());
            // the depth was checked by `check_json_nesting`, and the stack is ours
            de.disable_recursion_limit();
            serde_json::Value::deserialize(&mut de).and_then(|v| de.end().map(|()| v))
        }
        .map_err(|e| {
            // serde_json counts lines from 1 and columns in bytes from 1
            let lines = source.text().split('\n').count();
            let line_start = source.line_start(e.line().clamp(1, lines));
            let offset = source.clamp(line_start + e.column().saturating_sub(1));
            Error::at(
                ErrorKind::BadArtifact,
                format!("malformed JSON: {e}"),
                source,
                Span::new(offset, offset + 1),
                "here",
            )
        })?;
        let bad = |path: &str, message: String| {
            Error::new(ErrorKind::BadArtifact, format!("{}: {path}: {message}", source.name()))
        };
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(other) => {
                return Err(bad("$.format", format!("expected \"{FORMAT}\", found \"{other}\"")))
            }
            None => {
                return Err(bad(
                    "$.format",
                    format!("missing: a tlc artifact starts with \"format\": \"{FORMAT}\""),
                )
                .with_help("write artifacts with `tlc compile`"))
            }
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == u64::from(VERSION) => {}
            Some(v) => {
                return Err(bad(
                    "$.version",
                    format!("version {v} is not supported; this tlc reads version {VERSION}"),
                )
                .with_help("compile the spec again with this tlc"))
            }
            None => return Err(bad("$.version", "missing or not a number".to_string())),
        }
        let json: ArtifactJson = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            bad(&format!("$.{path}"), e.into_inner().to_string())
        })?;
        Loader { bad: &bad }.artifact(json)
    }
}

/// The deepest JSON nesting an artifact may have: an expression level takes at most 3 JSON
/// levels (`{"call": {"args": [...]}}`), below 4 of the artifact itself (`$`, `predicates`,
/// one predicate, `lhs`), with room for the loader to name an expression too deep by its path.
pub const JSON_NEST_LIMIT: usize = 3 * (crate::syntax::NEST_LIMIT + 4) + 8;

/// The stack [`Artifact::from_json`] reads on (the reader and the drop of the JSON tree
/// recurse once per level).
const READ_STACK: usize = 64 << 20;

/// Fails, located, at the first `[` or `{` nested deeper than [`JSON_NEST_LIMIT`] (outside
/// strings).
fn check_json_nesting(source: &Arc<Source>) -> Result<()> {
    let (mut depth, mut in_string, mut escaped) = (0usize, false, false);
    for (i, b) in source.text().bytes().enumerate() {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match b {
            b'"' => in_string = true,
            b'[' | b'{' => {
                depth += 1;
                if depth > JSON_NEST_LIMIT {
                    return Err(Error::at(
                        ErrorKind::TooDeep,
                        "the artifact's JSON is nested too deeply",
                        source,
                        Span::new(i, i + 1),
                        format!("more than {JSON_NEST_LIMIT} levels deep"),
                    )
                    .with_help(format!(
                        "tlc writes at most {JSON_NEST_LIMIT} levels (expressions nest at most {} levels in a spec): the file was not written by tlc compile, or was edited",
                        crate::syntax::NEST_LIMIT
                    )));
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

struct Loader<'a> {
    bad: &'a dyn Fn(&str, String) -> Error,
}

impl Loader<'_> {
    fn artifact(&self, json: ArtifactJson) -> Result<Artifact> {
        let bad = self.bad;
        for (i, v) in json.vars.iter().enumerate() {
            if json.vars[..i].contains(v) {
                return Err(bad(&format!("$.vars[{i}]"), format!("var `{v}` appears twice")));
            }
        }
        let mut preds = Vec::new();
        let mut pred_texts = Vec::new();
        for (i, p) in json.predicates.iter().enumerate() {
            let path = format!("$.predicates[{i}]");
            let op = match p.op.as_str() {
                "<" => CmpOp::Lt,
                "<=" => CmpOp::Le,
                ">" => CmpOp::Gt,
                ">=" => CmpOp::Ge,
                other => {
                    return Err(bad(
                        &format!("{path}.op"),
                        format!("`{other}` is not one of <, <=, >, >="),
                    ))
                }
            };
            let lhs = self.expr(&p.lhs, &format!("{path}.lhs"), json.vars.len())?;
            let rhs = self.expr(&p.rhs, &format!("{path}.rhs"), json.vars.len())?;
            let pred = Predicate { name: p.name.clone(), lhs, op, rhs };
            // the text is what `check` and `stats` show and re-read; the expression is what the
            // runtime evaluates: they must agree, or the file was edited by hand
            let derived = pred.text(&|v| json.vars[v.index()].clone());
            if derived != p.text {
                return Err(bad(
                    &format!("{path}.text"),
                    format!(
                        "`{}` does not match the predicate's expression (lhs, op, rhs), which reads `{derived}`: the file was edited after tlc wrote it",
                        p.text
                    ),
                )
                .with_help("compile the spec again (`tlc compile SPEC.tl -o ...`), or edit the text and the expression alike"));
            }
            preds.push(pred);
            pred_texts.push(p.text.clone());
        }
        let n_tasks = json.tasks.len();
        if json.root >= n_tasks {
            return Err(bad(
                "$.root",
                format!("task {} does not exist (the artifact has {n_tasks})", json.root),
            ));
        }
        let mut tasks = Vec::new();
        for (i, t) in json.tasks.iter().enumerate() {
            let path = format!("$.tasks[{i}]");
            if json.tasks[..i].iter().any(|u| u.name == t.name) {
                return Err(bad(
                    &format!("{path}.name"),
                    format!("task `{}` appears twice", t.name),
                ));
            }
            tasks.push(self.task(t, &path, preds.len(), n_tasks)?);
        }
        // tasks read tasks: no cycles
        fn depth(
            tasks: &[CompiledTask],
            t: usize,
            open: &mut Vec<usize>,
        ) -> std::result::Result<(), usize> {
            if open.contains(&t) {
                return Err(t);
            }
            open.push(t);
            for a in &tasks[t].automaton.atoms {
                if let Atom::Task(c) = a {
                    depth(tasks, c.index(), open)?;
                }
            }
            open.pop();
            Ok(())
        }
        for t in 0..tasks.len() {
            if let Err(c) = depth(&tasks, t, &mut Vec::new()) {
                return Err(bad(
                    &format!("$.tasks[{c}].atoms"),
                    format!("task `{}` depends on itself", tasks[c].name),
                ));
            }
        }
        Ok(Artifact {
            source_name: json.source.name,
            source_hash: json.source.hash,
            overrides: json.source.overrides.into_iter().map(|c| (c.name, c.value)).collect(),
            vars: json.vars,
            consts: json.consts.into_iter().map(|c| (c.name, c.value)).collect(),
            preds,
            pred_texts,
            tasks,
            root: TaskId(json.root as u32),
        })
    }

    fn expr(&self, e: &ExprJson, path: &str, vars: usize) -> Result<Expr> {
        self.expr_at(e, path, vars, 1)
    }

    /// An expression `depth` levels deep (1 for a predicate's side).
    fn expr_at(&self, e: &ExprJson, path: &str, vars: usize, depth: usize) -> Result<Expr> {
        if depth > crate::syntax::NEST_LIMIT {
            return Err((self.bad)(
                path,
                format!(
                    "the expression nests more than {} levels, the spec language's limit",
                    crate::syntax::NEST_LIMIT
                ),
            )
            .with_help("tlc never writes such an expression: the file was edited"));
        }
        let sub = |e: &ExprJson, p: &str| self.expr_at(e, &format!("{path}.{p}"), vars, depth + 1);
        Ok(match e {
            ExprJson::Num(v) if v.is_finite() => Expr::Num(*v),
            ExprJson::Num(_) => {
                return Err((self.bad)(&format!("{path}.num"), "not a finite number".into()))
            }
            ExprJson::Var(v) if *v < vars => Expr::Var(VarId(*v as u32)),
            ExprJson::Var(v) => {
                return Err((self.bad)(
                    &format!("{path}.var"),
                    format!("var {v} does not exist (the artifact has {vars})"),
                ))
            }
            ExprJson::Neg(a) => Expr::Neg(Box::new(sub(a, "neg")?)),
            ExprJson::Add(a, b) => {
                Expr::Binary(ArithOp::Add, Box::new(sub(a, "add[0]")?), Box::new(sub(b, "add[1]")?))
            }
            ExprJson::Sub(a, b) => {
                Expr::Binary(ArithOp::Sub, Box::new(sub(a, "sub[0]")?), Box::new(sub(b, "sub[1]")?))
            }
            ExprJson::Mul(a, b) => {
                Expr::Binary(ArithOp::Mul, Box::new(sub(a, "mul[0]")?), Box::new(sub(b, "mul[1]")?))
            }
            ExprJson::Div(a, b) => {
                Expr::Binary(ArithOp::Div, Box::new(sub(a, "div[0]")?), Box::new(sub(b, "div[1]")?))
            }
            ExprJson::Pow(a, n) if n.unsigned_abs() <= crate::logic::MAX_EXPONENT as u32 => {
                Expr::Pow(Box::new(sub(a, "pow[0]")?), *n)
            }
            ExprJson::Pow(_, n) => {
                return Err((self.bad)(
                    &format!("{path}.pow[1]"),
                    format!("exponent {n} is outside -{m}..={m}", m = crate::logic::MAX_EXPONENT),
                ))
            }
            ExprJson::Call { name, args } => {
                let f = Func::from_name(name).ok_or_else(|| {
                    (self.bad)(&format!("{path}.call.name"), format!("unknown function `{name}`"))
                })?;
                let args = args
                    .iter()
                    .enumerate()
                    .map(|(i, a)| sub(a, &format!("call.args[{i}]")))
                    .collect::<Result<Vec<_>>>()?;
                // the arities the parser allows, from its table of functions
                let arity = crate::syntax::FUNCTIONS.iter().find(|(n, _, _)| n == name);
                if !arity.is_some_and(|&(_, min, max)| (min..=max).contains(&args.len())) {
                    return Err((self.bad)(
                        &format!("{path}.call.args"),
                        format!("wrong number of arguments for `{name}`"),
                    ));
                }
                Expr::Call(f, args)
            }
        })
    }

    fn task(
        &self,
        t: &TaskJson,
        path: &str,
        n_preds: usize,
        n_tasks: usize,
    ) -> Result<CompiledTask> {
        let bad = self.bad;
        let mut atoms = Vec::new();
        for (j, a) in t.atoms.iter().enumerate() {
            atoms.push(match *a {
                AtomJson::Predicate(p) if p < n_preds => Atom::Pred(PredId(p as u32)),
                AtomJson::Task(c) if c < n_tasks => Atom::Task(TaskId(c as u32)),
                AtomJson::Predicate(p) => {
                    return Err(bad(
                        &format!("{path}.atoms[{j}]"),
                        format!("predicate {p} does not exist (the artifact has {n_preds})"),
                    ))
                }
                AtomJson::Task(c) => {
                    return Err(bad(
                        &format!("{path}.atoms[{j}]"),
                        format!("task {c} does not exist (the artifact has {n_tasks})"),
                    ))
                }
            });
        }
        if atoms.len() > MAX_ATOMS {
            return Err(bad(
                &format!("{path}.atoms"),
                format!("{} atoms; an automaton reads at most {MAX_ATOMS}", atoms.len()),
            ));
        }
        if t.atom_names.len() != atoms.len() {
            return Err(bad(
                &format!("{path}.atom_names"),
                format!("{} names for {} atoms", t.atom_names.len(), atoms.len()),
            ));
        }
        let composition_of = match t.composition_of {
            Some(c) if c < n_tasks => Some(TaskId(c as u32)),
            Some(c) => {
                return Err(bad(
                    &format!("{path}.composition_of"),
                    format!("task {c} does not exist"),
                ))
            }
            None => None,
        };
        let k = atoms.len();
        let names = &t.atom_names;
        let a = &t.automaton;
        let apath = format!("{path}.automaton");
        if a.states.is_empty() {
            return Err(bad(
                &format!("{apath}.states"),
                "an automaton has at least one state".into(),
            ));
        }
        if a.initial != 0 {
            return Err(bad(
                &format!("{apath}.initial"),
                "the initial state is state 0 in version 1".into(),
            ));
        }
        let guard = |cubes: &[String], gpath: &str, text: &str| -> Result<Guard> {
            let mut parsed = Vec::new();
            for (c, pattern) in cubes.iter().enumerate() {
                match Cube::from_pattern(pattern) {
                    Some(cube) if pattern.len() == k => parsed.push(cube),
                    _ => {
                        return Err(bad(
                            &format!("{gpath}.cubes[{c}]"),
                            format!(
                            "`{pattern}` is not a cube over {k} atoms (one of 0, 1, - per atom)"
                        ),
                        ))
                    }
                }
            }
            let g = Guard::from_cubes(parsed);
            if g.text(names) != text {
                return Err(bad(
                    &format!("{gpath}.guard"),
                    format!("`{text}` does not match its cubes, which read `{}`", g.text(names)),
                ));
            }
            Ok(g)
        };
        let mut edges = Vec::new();
        for (e, edge) in a.edges.iter().enumerate() {
            let g = guard(&edge.cubes, &format!("{apath}.edges[{e}]"), &edge.guard)?;
            edges.push(Edge { from: edge.from, to: edge.to, guard: g });
        }
        let accepting: Vec<bool> = a.states.iter().map(|s| s.accepting).collect();
        let automaton = Automaton::from_edges(k, accepting, edges, names).map_err(
            |(edge, message)| match edge {
                Some(e) => bad(&format!("{apath}.edges[{e}]"), message),
                None => bad(&format!("{apath}.edges"), message),
            },
        )?;
        for (q, s) in a.states.iter().enumerate() {
            let spath = format!("{apath}.states[{q}]");
            let is_trap = automaton.trap() == Some(q as u32);
            if s.trap != is_trap {
                let why = if s.trap {
                    "is marked trap but is not a rejecting sink"
                } else {
                    "is the rejecting sink but is not marked trap"
                };
                return Err(bad(&format!("{spath}.trap"), format!("state {q} {why}")));
            }
            let stored = guard(&s.progress.cubes, &format!("{spath}.progress"), &s.progress.guard)?;
            if stored.letters(k) != automaton.progress_letters(q as u32) {
                let derived = automaton.progress_guard(q as u32);
                return Err(bad(
                    &format!("{spath}.progress"),
                    format!(
                        "does not match the edges that leave state {q}, which give `{}`",
                        derived.text(names)
                    ),
                ));
            }
        }
        Ok(CompiledTask {
            name: t.name.clone(),
            formula: t.formula.clone(),
            composition_of,
            automaton: TaskAutomaton { atoms, automaton },
            atom_names: t.atom_names.clone(),
        })
    }
}
