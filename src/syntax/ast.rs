//! The abstract syntax tree: what the text says, with a span on every node.
//!
//! The tree keeps the user's operators (`!`, `->`, `G`) and parentheses-free structure; the
//! normalised form lives in [`crate::logic`]. Conjunctions and disjunctions are n-ary so that a
//! long chain `a & b & c & ...` is one flat node, not a deep tree.

use crate::span::Span;

/// A name as written.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it is written.
    pub span: Span,
}

/// A whole spec file: declarations in any order.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecAst {
    /// The declarations, in file order.
    pub decls: Vec<Decl>,
}

/// One declaration, ending with `;`.
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    /// What is declared.
    pub kind: DeclKind,
    /// From the keyword to the `;`.
    pub span: Span,
}

/// The four sorts of declaration.
#[derive(Clone, Debug, PartialEq)]
pub enum DeclKind {
    /// `var x, y;`
    Var(Vec<Ident>),
    /// `const th = 1.5;`
    Const {
        /// The constant's name.
        name: Ident,
        /// Its value, an expression over numbers and other constants.
        value: ExprAst,
    },
    /// `pred A = abs(x - 1) < th;`
    Pred {
        /// The predicate's name.
        name: Ident,
        /// Its comparison.
        body: Comparison,
    },
    /// `task main = F phi1 & F phi2;`
    Task {
        /// The task's name.
        name: Ident,
        /// Its formula.
        body: FormulaAst,
    },
}

/// Arithmetic operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ArithOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// An arithmetic expression.
#[derive(Clone, Debug, PartialEq)]
pub struct ExprAst {
    /// Its shape.
    pub kind: ExprKind,
    /// Its extent, parentheses included.
    pub span: Span,
}

/// The shapes of arithmetic expressions.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A literal number.
    Num(f64),
    /// A var or const.
    Name(Ident),
    /// `-e`
    Neg(Box<ExprAst>),
    /// `e1 op e2`
    Binary(ArithOp, Box<ExprAst>, Box<ExprAst>),
    /// `e ^ n` (also `e ** n`): the exponent an integer constant, checked when lowered
    Power(Box<ExprAst>, Box<ExprAst>),
    /// `abs(e)`, `min(e, ...)`, ...
    Call(Ident, Vec<ExprAst>),
}

/// Comparison operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CmpOp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

impl CmpOp {
    /// The operator as written.
    pub fn as_str(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }
}

/// `e1 OP e2`.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Left side.
    pub lhs: ExprAst,
    /// The operator.
    pub op: CmpOp,
    /// Right side.
    pub rhs: ExprAst,
    /// Whole extent.
    pub span: Span,
}

/// Unary formula operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `!`
    Not,
    /// `F`
    Eventually,
    /// `X` (strong next)
    Next,
    /// `G` (not co-safe; accepted by the parser so that the error can say why)
    Always,
}

/// Binary formula operators other than `&` and `|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `->`
    Implies,
    /// `U`
    Until,
    /// `T`
    Then,
}

/// `&` or `|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NaryOp {
    /// `&`
    And,
    /// `|`
    Or,
}

/// A temporal-logic formula.
#[derive(Clone, Debug, PartialEq)]
pub struct FormulaAst {
    /// Its shape.
    pub kind: FormulaKind,
    /// Its extent.
    pub span: Span,
}

/// The shapes of formulas.
#[derive(Clone, Debug, PartialEq)]
pub enum FormulaKind {
    /// `true` or `false`.
    Const(bool),
    /// A predicate, a task or (in a bare formula) a free proposition.
    Atom(Ident),
    /// An inline comparison, `F (x < 3)`.
    Compare(Comparison),
    /// `op arg`.
    Unary {
        /// The operator.
        op: UnaryOp,
        /// Where the operator is written.
        op_span: Span,
        /// Its operand.
        arg: Box<FormulaAst>,
    },
    /// `lhs op rhs`.
    Binary {
        /// The operator.
        op: BinaryOp,
        /// Where the operator is written.
        op_span: Span,
        /// Left operand.
        lhs: Box<FormulaAst>,
        /// Right operand.
        rhs: Box<FormulaAst>,
    },
    /// `a & b & ...` or `a | b | ...`, at least two operands.
    Nary {
        /// The operator.
        op: NaryOp,
        /// The operands, in order.
        operands: Vec<FormulaAst>,
    },
}
