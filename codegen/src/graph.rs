//! The expression graph: a flat, hash-consed arena of nodes whose children always come before
//! their parents, indexed by [`Id`] (a `u32`). Structural sharing — and so common-subexpression
//! elimination across f, ∇f and the Hessian — is free, and the node order is an emission order.
//!
//! The builder methods (`add`, `mul`, …) are the only way nodes get in; the simplifier hooks
//! into them (see `simplify`), so every graph is kept simplified as it is built.

use std::collections::HashMap;

/// Index of a node in a [`Graph`]. Children always have smaller ids than their parents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    /// The id as an index into [`Graph::nodes`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The three coordinates a surface depends on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    X,
    Y,
    Z,
}

impl Var {
    /// `[X, Y, Z]`, in the order of ∇f's components.
    pub const ALL: [Var; 3] = [Var::X, Var::Y, Var::Z];

    /// `x`, `y` or `z`.
    pub fn name(self) -> &'static str {
        match self {
            Var::X => "x",
            Var::Y => "y",
            Var::Z => "z",
        }
    }
}

/// The elementary functions of the language: all of them C^∞ on their domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    Exp,
    Ln,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Tanh,
    Sinh,
    Cosh,
    Atan,
    Asin,
    Acos,
}

impl Func {
    /// Every function, in a fixed order.
    pub const ALL: [Func; 12] = [
        Func::Exp,
        Func::Ln,
        Func::Sqrt,
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Tanh,
        Func::Sinh,
        Func::Cosh,
        Func::Atan,
        Func::Asin,
        Func::Acos,
    ];

    /// The function's name in the language.
    pub fn name(self) -> &'static str {
        match self {
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sqrt => "sqrt",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Tanh => "tanh",
            Func::Sinh => "sinh",
            Func::Cosh => "cosh",
            Func::Atan => "atan",
            Func::Asin => "asin",
            Func::Acos => "acos",
        }
    }

    /// The function called `name`, if the language has one.
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// A constant, hashed and compared by its bits so that nodes can be hash-consed.
#[derive(Clone, Copy, Debug)]
pub struct Const(pub f64);

impl PartialEq for Const {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_bits() == other.0.to_bits()
    }
}
impl Eq for Const {}
impl std::hash::Hash for Const {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state)
    }
}

/// One node of the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    Const(Const),
    Var(Var),
    /// The surface's parameter number `.0` (in the order of declaration).
    Param(u32),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    /// `a^n` with an integer exponent.
    Powi(Id, i32),
    /// `a^b` with a non-integer or non-constant exponent.
    Powf(Id, Id),
    Call(Func, Id),
}

/// A hash-consed expression graph.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// All nodes, children before parents.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node `id`.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Inserts `node` as it is (no simplification), or returns the id it already has.
    /// Its children must already be in the graph.
    pub fn insert(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id =
            Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds u32::MAX nodes"));
        self.nodes.push(node);
        self.index.insert(node, id);
        id
    }

    /// The constant `value`.
    pub fn constant(&mut self, value: f64) -> Id {
        self.insert(Node::Const(Const(value)))
    }

    /// The coordinate `var`.
    pub fn var(&mut self, var: Var) -> Id {
        self.insert(Node::Var(var))
    }

    /// The surface parameter number `index`.
    pub fn param(&mut self, index: u32) -> Id {
        self.insert(Node::Param(index))
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.insert(Node::Add(a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.insert(Node::Sub(a, b))
    }

    /// `a * b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.insert(Node::Mul(a, b))
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        self.insert(Node::Div(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.insert(Node::Neg(a))
    }

    /// `a^n`, `n` an integer.
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        self.insert(Node::Powi(a, n))
    }

    /// `a^b`.
    pub fn powf(&mut self, a: Id, b: Id) -> Id {
        self.insert(Node::Powf(a, b))
    }

    /// `func(a)`.
    pub fn call(&mut self, func: Func, a: Id) -> Id {
        self.insert(Node::Call(func, a))
    }
}
