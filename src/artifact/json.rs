//! The JSON layout of artifact version 1 (documented in `grammar/artifact-v1.md`).

use serde::ser::SerializeSeq;
use serde::{Deserialize, Serialize, Serializer};

/// A list written element by element with the deadline polled before each
/// ([`crate::automaton::poll`]): the serialisation of a huge automaton stays within
/// `--timeout`. The bytes are those of the derived serialisation.
fn polled<T: Serialize, S: Serializer>(items: &[T], s: S) -> Result<S::Ok, S::Error> {
    let mut seq = s.serialize_seq(Some(items.len()))?;
    for item in items {
        crate::automaton::poll();
        seq.serialize_element(item)?;
    }
    seq.end()
}

/// The format label every artifact starts with.
pub const FORMAT: &str = "tlc-fsa";
/// The version this tlc writes and reads.
pub const VERSION: u32 = 1;

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtifactJson {
    pub format: String,
    pub version: u32,
    pub source: SourceJson,
    pub vars: Vec<String>,
    pub consts: Vec<ConstJson>,
    pub predicates: Vec<PredicateJson>,
    pub tasks: Vec<TaskJson>,
    pub root: usize,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceJson {
    pub name: String,
    pub hash: String,
    pub overrides: Vec<ConstJson>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstJson {
    pub name: String,
    pub value: f64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredicateJson {
    pub name: Option<String>,
    pub text: String,
    pub lhs: ExprJson,
    pub op: String,
    pub rhs: ExprJson,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ExprJson {
    Num(f64),
    Var(usize),
    Neg(Box<ExprJson>),
    Add(Box<ExprJson>, Box<ExprJson>),
    Sub(Box<ExprJson>, Box<ExprJson>),
    Mul(Box<ExprJson>, Box<ExprJson>),
    Div(Box<ExprJson>, Box<ExprJson>),
    Call {
        name: String,
        args: Vec<ExprJson>,
    },
    /// `e ^ n`: `{"pow": [e, n]}`
    Pow(Box<ExprJson>, i32),
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskJson {
    pub name: String,
    pub formula: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub composition_of: Option<usize>,
    pub atoms: Vec<AtomJson>,
    pub atom_names: Vec<String>,
    pub automaton: AutomatonJson,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum AtomJson {
    Predicate(usize),
    Task(usize),
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonJson {
    pub initial: u32,
    #[serde(serialize_with = "polled")]
    pub states: Vec<StateJson>,
    #[serde(serialize_with = "polled")]
    pub edges: Vec<EdgeJson>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateJson {
    pub accepting: bool,
    pub trap: bool,
    pub progress: GuardJson,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardJson {
    pub guard: String,
    pub cubes: Vec<String>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeJson {
    pub from: u32,
    pub to: u32,
    pub guard: String,
    pub cubes: Vec<String>,
}
