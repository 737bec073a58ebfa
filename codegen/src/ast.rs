//! The syntax tree of a `.surf` file (or of one `surface! { … }`), as the parser builds it:
//! names are not resolved yet, and every node keeps the span of its tokens.

use proc_macro2::Span;

/// A name and where it is written.
#[derive(Clone, Debug)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

/// A whole file: its items in source order.
#[derive(Clone, Debug, Default)]
pub struct File {
    pub items: Vec<Item>,
}

/// A top-level item.
#[derive(Clone, Debug)]
pub enum Item {
    Surface(SurfaceDef),
    Fn(FnDef),
}

/// `/// doc` `surface Name { statements }`.
#[derive(Clone, Debug)]
pub struct SurfaceDef {
    pub name: Name,
    /// The `///` lines, joined by `\n`, the space after `///` removed.
    pub doc: String,
    pub stmts: Vec<Stmt>,
    /// The text between the braces (dedented), for the generated doc comment.
    pub source: String,
    /// The span of the `surface` keyword (where "missing `f`" points).
    pub keyword: Span,
}

/// `fn name(a, b) = body;`: a pure helper, inlined where it is called.
#[derive(Clone, Debug)]
pub struct FnDef {
    pub name: Name,
    pub params: Vec<Name>,
    pub body: Expr,
}

/// A statement of a surface body.
#[derive(Clone, Debug)]
pub enum Stmt {
    /// `param name = constant;`
    Param { name: Name, value: Expr },
    /// `let name = expr;`
    Let { name: Name, value: Expr },
    /// `f = expr;` (`f` is the span of the `f`).
    F { f: Span, value: Expr },
    /// `grid name = "file";`: an elevation grid, called as `name(u, v)` in expressions.
    Grid {
        name: Name,
        /// The file, as written (resolved by the program against the `.surf`'s folder).
        path: String,
        /// The span of the string literal.
        path_span: Span,
    },
}

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    /// `^`, right-associative, binds tighter than unary minus.
    Pow,
}

impl BinOp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

/// An expression.
#[derive(Clone, Debug)]
pub enum Expr {
    /// A number literal; `integer` is set when it is written without `.` or exponent
    /// (`2`, not `2.0` or `2e0`) and fits an `i32` — such exponents become `powi`.
    Num {
        value: f64,
        integer: Option<i32>,
        span: Span,
    },
    /// A name: a coordinate, a constant, a parameter, a `let` or a function argument.
    Name(Name),
    /// `-operand` (`op` is the span of the minus).
    Neg { op: Span, operand: Box<Expr> },
    /// `lhs op rhs` (`op_span` is the span of the operator).
    Binary {
        op: BinOp,
        op_span: Span,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `name(args…)`.
    Call {
        name: Name,
        args: Vec<Expr>,
        /// The span of the parentheses.
        parens: Span,
        /// The span of the closing parenthesis.
        close: Span,
    },
    /// `(inner)`: kept so that spans and printing follow the source (`span` covers the
    /// parentheses, `close` is the closing one).
    Paren {
        inner: Box<Expr>,
        span: Span,
        close: Span,
    },
    /// Where a syntax error was reported: later stages accept it silently, so that one
    /// mistake gives one error.
    Error(Span),
}

impl Expr {
    /// A span that stands for the whole expression: its first token (joined with the last
    /// where proc-macro2 can join spans, i.e. outside of a proc-macro on stable Rust).
    pub fn span(&self) -> Span {
        let first = self.first_span();
        let last = self.last_span();
        first.join(last).unwrap_or(first)
    }

    fn first_span(&self) -> Span {
        match self {
            Expr::Num { span, .. } | Expr::Paren { span, .. } | Expr::Error(span) => *span,
            Expr::Name(name) | Expr::Call { name, .. } => name.span,
            Expr::Neg { op, .. } => *op,
            Expr::Binary { lhs, .. } => lhs.first_span(),
        }
    }

    /// The span of the last token of the expression.
    pub fn last_span(&self) -> Span {
        match self {
            Expr::Num { span, .. } | Expr::Error(span) => *span,
            Expr::Paren { close, .. } | Expr::Call { close, .. } => *close,
            Expr::Name(name) => name.span,
            Expr::Neg { operand, .. } => operand.last_span(),
            Expr::Binary { rhs, .. } => rhs.last_span(),
        }
    }

    /// The expression fully parenthesised, as an s-expression-like text for tests:
    /// `-x^2` prints as `(neg (^ x 2))`.
    pub fn to_sexpr(&self) -> String {
        match self {
            Expr::Num { value, .. } => format!("{value}"),
            Expr::Name(name) => name.text.clone(),
            Expr::Neg { operand, .. } => format!("(neg {})", operand.to_sexpr()),
            Expr::Binary { op, lhs, rhs, .. } => {
                format!("({} {} {})", op.symbol(), lhs.to_sexpr(), rhs.to_sexpr())
            }
            Expr::Call { name, args, .. } => {
                let mut s = format!("({}", name.text);
                for a in args {
                    s.push(' ');
                    s.push_str(&a.to_sexpr());
                }
                s.push(')');
                s
            }
            Expr::Paren { inner, .. } => inner.to_sexpr(),
            Expr::Error(_) => "<error>".into(),
        }
    }
}
