//! Semantics on finite trajectories (SPEC 2): the Boolean verdict and the robustness.
//!
//! [`evaluate`] is the evaluator the command line uses. It computes each operator's column over
//! a window of the trajectory with the backward recurrences that follow from the definitions
//! (`F`: suffix maximum; `U`: ρ(t) = max(ρψ(t), min(ρφ(t), ρ(t+1)))), in O(n) per operator. A
//! `T` with a temporal left operand judges that operand on windows, the children of hierarchical
//! tasks are judged on every prefix, and so is every task in [`prefix_verdicts`]: the `prefix`
//! module computes a formula's value on every prefix in one forward pass, O(n) too.
//! [`reference`] computes the same values straight from the definitions on the syntax tree, and
//! is the oracle the tests compare this evaluator (and later the automata) against.
//!
//! Conventions: ρ_max plays the role of ∞. A predicate's robustness is saturated to
//! [−ρ_max, ρ_max], `true` is ρ_max, `false` is −ρ_max, a max over an empty range is −ρ_max and
//! a min over an empty range is ρ_max. Saturation only matters when a predicate's margin exceeds
//! ρ_max (default 100); it makes `true`/`false` the top and bottom of every robustness value, so
//! that identities such as `true U φ = F φ` hold exactly.

mod prefix;
pub mod reference;
mod trace;

pub use trace::Trace;

use crate::error::{Error, ErrorKind, Result};
use crate::logic::{Atom, Formula, Literal, Node, Spec, TaskId};
use prefix::prefix_column;

/// Evaluation settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// ρ_max, the robustness of `true`; positive and finite.
    pub rho_max: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { rho_max: 100.0 }
    }
}

impl Settings {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if self.rho_max > 0.0 && self.rho_max.is_finite() {
            Ok(())
        } else {
            Err(Error::new(
                ErrorKind::Usage,
                format!("rho-max must be positive and finite, got {}", self.rho_max),
            ))
        }
    }
}

/// A trajectory's Boolean verdict and robustness for a task, at t = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// (s, 0) ⊨ φ.
    pub satisfied: bool,
    /// ρ(s, 0, φ).
    pub robustness: f64,
}

/// The verdict of `task` on `trace`.
///
/// ```
/// use tlc::span::Source;
/// use tlc::eval::{evaluate, Settings, Trace};
/// let spec = tlc::load_formula(&Source::new("-e", "F (x > 2)"))?;
/// let trace = Trace::new(vec!["x".into()], &[vec![0.0], vec![3.0], vec![1.0]]);
/// let v = evaluate(&spec, spec.root()?, &trace, Settings::default())?;
/// assert!(v.satisfied);
/// assert_eq!(v.robustness, 1.0);
/// # Ok::<(), tlc::Error>(())
/// ```
pub fn evaluate(spec: &Spec, task: TaskId, trace: &Trace, settings: Settings) -> Result<Verdict> {
    let f = &spec.task(task).formula;
    let (bools, robs) = columns(spec, task, trace, settings)?;
    Ok(Verdict {
        satisfied: value(&Boolean, &bools, f, trace.len()),
        robustness: value(&Robustness(settings.rho_max), &robs, f, trace.len()),
    })
}

/// The value of `f` at 0 on the whole trajectory of `n` steps: by the backward recurrences, or,
/// when a `T` has a temporal left operand (which the recurrences would judge on every window),
/// as the last entry of the forward pass.
fn value<D: Domain>(d: &D, cols: &Columns<D::V>, f: &Formula, n: usize) -> D::V {
    if has_temporal_window(f) {
        *prefix_column(d, cols, f, n).last().expect("a trajectory has a step")
    } else {
        window(d, cols, f, 0, n - 1)[0]
    }
}

/// Whether some `T` in `f` has a temporal left operand.
fn has_temporal_window(f: &Formula) -> bool {
    match f.node() {
        Node::True | Node::False | Node::Exists | Node::Lit(_) => false,
        Node::And(fs) | Node::Or(fs) => fs.iter().any(has_temporal_window),
        Node::Next(g) | Node::Eventually(g) => has_temporal_window(g),
        Node::Until(a, b) => has_temporal_window(a) || has_temporal_window(b),
        Node::Then(a, b) => !a.is_state_formula() || has_temporal_window(b),
        Node::Window(..) => true,
    }
}

/// The verdict of `task` on every prefix s_0 … s_t of `trace`, for t = 0 … n−1.
pub fn prefix_verdicts(
    spec: &Spec,
    task: TaskId,
    trace: &Trace,
    settings: Settings,
) -> Result<Vec<Verdict>> {
    let f = &spec.task(task).formula;
    let (bools, robs) = columns(spec, task, trace, settings)?;
    let b = prefix_column(&Boolean, &bools, f, trace.len());
    let r = prefix_column(&Robustness(settings.rho_max), &robs, f, trace.len());
    Ok(b.into_iter()
        .zip(r)
        .map(|(satisfied, robustness)| Verdict { satisfied, robustness })
        .collect())
}

/// The column of every var of `spec` in `trace`.
pub fn bind_vars(spec: &Spec, trace: &Trace) -> Result<Vec<usize>> {
    let names: Vec<String> = spec.vars().iter().map(|v| v.name.clone()).collect();
    bind_columns(&names, trace)
}

/// The column of each name of `vars` in `trace`.
pub fn bind_columns(vars: &[String], trace: &Trace) -> Result<Vec<usize>> {
    vars.iter()
        .map(|v| {
            trace.column(v).ok_or_else(|| {
                let names: Vec<String> = vars.iter().map(|v| format!("`{v}`")).collect();
                let message = format!("the trajectory has no column `{v}`");
                let help =
                    format!("the header must name every var the task reads: {}", names.join(", "));
                match trace.source() {
                    Some(src) => Error::at(
                        ErrorKind::BadTrace,
                        message,
                        src,
                        crate::span::Span::new(0, src.line(1).len()),
                        "header",
                    )
                    .with_help(help),
                    None => Error::new(ErrorKind::BadTrace, message).with_help(help),
                }
            })
        })
        .collect()
}

/// An ordered set of truth values with negation: Booleans, or robustness in [−ρ_max, ρ_max].
trait Domain {
    type V: Copy;
    fn top(&self) -> Self::V;
    fn bottom(&self) -> Self::V;
    fn meet(&self, a: Self::V, b: Self::V) -> Self::V;
    fn join(&self, a: Self::V, b: Self::V) -> Self::V;
    fn negate(&self, a: Self::V) -> Self::V;
    /// Whether `a` is the bottom (the identity of `join`).
    fn is_bottom(&self, a: Self::V) -> bool;
}

struct Boolean;

impl Domain for Boolean {
    type V = bool;
    fn top(&self) -> bool {
        true
    }
    fn bottom(&self) -> bool {
        false
    }
    fn meet(&self, a: bool, b: bool) -> bool {
        a && b
    }
    fn join(&self, a: bool, b: bool) -> bool {
        a || b
    }
    fn negate(&self, a: bool) -> bool {
        !a
    }
    fn is_bottom(&self, a: bool) -> bool {
        !a
    }
}

struct Robustness(f64);

impl Domain for Robustness {
    type V = f64;
    fn top(&self) -> f64 {
        self.0
    }
    fn bottom(&self) -> f64 {
        -self.0
    }
    fn meet(&self, a: f64, b: f64) -> f64 {
        a.min(b)
    }
    fn join(&self, a: f64, b: f64) -> f64 {
        a.max(b)
    }
    fn negate(&self, a: f64) -> f64 {
        -a
    }
    fn is_bottom(&self, a: f64) -> bool {
        a <= -self.0
    }
}

/// Every atom's value at every step of the trajectory.
struct Columns<V> {
    preds: Vec<Vec<V>>,
    tasks: Vec<Option<Vec<V>>>,
}

impl<V: Copy> Columns<V> {
    fn atom(&self, atom: Atom) -> &[V] {
        match atom {
            Atom::Pred(p) => &self.preds[p.index()],
            Atom::Task(t) => {
                self.tasks[t.index()].as_deref().expect("children are evaluated first")
            }
        }
    }
}

fn columns(
    spec: &Spec,
    task: TaskId,
    trace: &Trace,
    settings: Settings,
) -> Result<(Columns<bool>, Columns<f64>)> {
    settings.check()?;
    let cols = bind_vars(spec, trace)?;
    let n = trace.len();
    let mut bools = Columns { preds: Vec::new(), tasks: vec![None; spec.tasks().len()] };
    let mut robs = Columns { preds: Vec::new(), tasks: vec![None; spec.tasks().len()] };
    for (i, pred) in spec.preds().iter().enumerate() {
        let mut b = Vec::with_capacity(n);
        let mut r = Vec::with_capacity(n);
        for t in 0..n {
            let (holds, rho) = pred.eval(&|v| trace.value(t, cols[v.index()]));
            if rho.is_nan() {
                return Err(Error::new(
                    ErrorKind::NotFinite,
                    format!(
                        "predicate `{}` is not a number at step {t} (data row {})",
                        spec.pred_text(crate::logic::PredId(i as u32)),
                        t + 1
                    ),
                )
                .with_help("check for the square root of a negative number, 0/0 or inf - inf (an overflow) on this row"));
            }
            b.push(holds);
            r.push(rho.clamp(-settings.rho_max, settings.rho_max));
        }
        bools.preds.push(b);
        robs.preds.push(r);
    }
    let order = spec.task_order(task);
    for &child in &order[..order.len() - 1] {
        let f = &spec.task(child).formula;
        bools.tasks[child.index()] = Some(prefix_column(&Boolean, &bools, f, n));
        robs.tasks[child.index()] = Some(prefix_column(&Robustness(settings.rho_max), &robs, f, n));
    }
    Ok((bools, robs))
}

fn literal<D: Domain>(d: &D, cols: &Columns<D::V>, l: Literal, lo: usize, hi: usize) -> Vec<D::V> {
    let col = &cols.atom(l.atom)[lo..=hi];
    if l.negated {
        col.iter().map(|&v| d.negate(v)).collect()
    } else {
        col.to_vec()
    }
}

/// The value of `f` at every position lo … hi of the window s[lo..=hi] (index k is position
/// lo + k). Every operator looks only forward, so a position's value depends only on the part
/// of the window from that position on.
fn window<D: Domain>(d: &D, cols: &Columns<D::V>, f: &Formula, lo: usize, hi: usize) -> Vec<D::V> {
    let n = hi - lo + 1;
    match f.node() {
        Node::True | Node::Exists => vec![d.top(); n],
        Node::False => vec![d.bottom(); n],
        Node::Lit(l) => literal(d, cols, *l, lo, hi),
        Node::And(fs) | Node::Or(fs) => {
            let is_and = matches!(f.node(), Node::And(_));
            let mut out = window(d, cols, &fs[0], lo, hi);
            for g in &fs[1..] {
                for (o, v) in out.iter_mut().zip(window(d, cols, g, lo, hi)) {
                    *o = if is_and { d.meet(*o, v) } else { d.join(*o, v) };
                }
            }
            out
        }
        Node::Next(g) => {
            let sub = window(d, cols, g, lo, hi);
            (0..n).map(|k| if k + 1 < n { sub[k + 1] } else { d.bottom() }).collect()
        }
        Node::Eventually(g) => {
            let mut out = window(d, cols, g, lo, hi);
            for k in (0..n - 1).rev() {
                out[k] = d.join(out[k], out[k + 1]);
            }
            out
        }
        Node::Until(a, b) => {
            let sa = window(d, cols, a, lo, hi);
            let mut out = window(d, cols, b, lo, hi);
            for k in (0..n - 1).rev() {
                out[k] = d.join(out[k], d.meet(sa[k], out[k + 1]));
            }
            out
        }
        Node::Then(a, b) if a.is_state_formula() => {
            // The left operand judges one state, so φ T ψ is the join over t ≤ t'' < t' of
            // min(φ(t''), ψ(t')), which is F (φ & X F ψ) (min and max distribute).
            let sa = window(d, cols, a, lo, hi);
            let sb = window(d, cols, b, lo, hi);
            let mut out = vec![d.bottom(); n];
            let mut later_b = d.bottom();
            let mut acc = d.bottom();
            for k in (0..n).rev() {
                acc = d.join(acc, d.meet(sa[k], later_b));
                out[k] = acc;
                later_b = d.join(later_b, sb[k]);
            }
            out
        }
        Node::Then(..) | Node::Window(..) => {
            unreachable!("`T` over a temporal left operand is judged by the forward pass")
        }
    }
}
