//! The expression graph: a flat, hash-consed arena of nodes whose children always come before
//! their parents, indexed by [`Id`] (a `u32`). Structural sharing — and so common-subexpression
//! elimination across f, ∇f and the Hessian — is free, and the node order is an emission order.
//!
//! The builder methods (`add`, `mul`, …) are the only way nodes get in; the simplifier hooks
//! into them (see [`crate::simplify`]), so every graph is kept simplified as it is built: the
//! front end's lowering and the differentiation both get it. [`Graph::insert`] is the raw,
//! unsimplified door (used by tests as the reference).
//!
//! Commutative operands are put in a canonical order — constants first, then by a structural
//! hash that does not depend on ids — so `a + b` and `b + a` are one node, and a graph printed
//! and parsed again (see [`crate::sexpr`]) is the same graph whatever order nodes were made in.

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

/// A partial derivative of one of a surface's elevation grids (`grid NAME = "file";`):
/// `∂^(dx+dy) h / ∂u^dx ∂v^dy` of grid number `grid`, `h(u, v)` its bicubic spline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GridRef {
    /// The grid's index in [`crate::ir::SurfaceIr::grids`].
    pub grid: u16,
    /// Order of the derivative along the grid's first coordinate (east).
    pub dx: u8,
    /// Order of the derivative along the grid's second coordinate (north).
    pub dy: u8,
}

impl GridRef {
    /// The highest derivative order the spline evaluates (h, ∇h and the Hessian): enough for
    /// f, ∇f and the Hessian of any expression, which is all the back ends ask for.
    pub const MAX_ORDER: u8 = 2;

    /// `h` itself of grid `grid`.
    pub fn value(grid: u16) -> Self {
        GridRef { grid, dx: 0, dy: 0 }
    }

    /// Which of the spline's six outputs this is: `h hx hy hxx hxy hyy` → `0 … 5`; `None`
    /// above the second order.
    pub fn part(self) -> Option<usize> {
        match (self.dx, self.dy) {
            (0, 0) => Some(0),
            (1, 0) => Some(1),
            (0, 1) => Some(2),
            (2, 0) => Some(3),
            (1, 1) => Some(4),
            (0, 2) => Some(5),
            _ => None,
        }
    }

    /// The name of the output in [`tumbleweed_runtime::terrain::HeightEval`].
    pub fn field(self) -> Option<&'static str> {
        self.part()
            .map(|k| ["h", "hx", "hy", "hxx", "hxy", "hyy"][k])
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
    /// A grid's spline (or one of its derivatives, see [`GridRef`]) at `(u, v)`.
    Grid(GridRef, Id, Id),
}

/// A hash-consed expression graph.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    /// Per node: a structural hash (independent of ids) and the set of coordinates it depends on.
    meta: Vec<Meta>,
}

/// What the graph remembers of each node besides the node itself.
#[derive(Clone, Copy, Debug)]
struct Meta {
    /// A hash of the node's structure (its kind and its children's hashes), not of its ids.
    hash: u64,
    /// Bit `i` set when the node depends on coordinate `Var::ALL[i]`.
    vars: u8,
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

    /// The value of `id` if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.0),
            _ => None,
        }
    }

    /// Whether `id` is the constant `value`.
    pub fn is_const(&self, id: Id, value: f64) -> bool {
        self.as_const(id) == Some(value)
    }

    /// Whether the node `id` depends on the coordinate `var`.
    pub fn depends_on(&self, id: Id, var: Var) -> bool {
        self.meta[id.index()].vars & var_bit(var) != 0
    }

    /// The structural hash of `id`: equal for structurally equal nodes of different graphs.
    pub fn structural_hash(&self, id: Id) -> u64 {
        self.meta[id.index()].hash
    }

    /// Inserts `node` as it is (no simplification), or returns the id it already has.
    /// Its children must already be in the graph.
    pub fn insert(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id =
            Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds u32::MAX nodes"));
        let meta = self.meta_of(node);
        self.nodes.push(node);
        self.meta.push(meta);
        self.index.insert(node, id);
        id
    }

    fn meta_of(&self, node: Node) -> Meta {
        let m = |id: Id| self.meta[id.index()];
        let (tag, payload, kids): (u64, u64, [Option<Id>; 2]) = match node {
            Node::Const(c) => (1, c.0.to_bits(), [None, None]),
            Node::Var(v) => (2, v as u64, [None, None]),
            Node::Param(i) => (3, u64::from(i), [None, None]),
            Node::Add(a, b) => (4, 0, [Some(a), Some(b)]),
            Node::Sub(a, b) => (5, 0, [Some(a), Some(b)]),
            Node::Mul(a, b) => (6, 0, [Some(a), Some(b)]),
            Node::Div(a, b) => (7, 0, [Some(a), Some(b)]),
            Node::Neg(a) => (8, 0, [Some(a), None]),
            Node::Powi(a, n) => (9, n as u32 as u64, [Some(a), None]),
            Node::Powf(a, b) => (10, 0, [Some(a), Some(b)]),
            Node::Call(f, a) => (11, f as u64, [Some(a), None]),
            Node::Grid(r, a, b) => (
                12,
                u64::from(r.grid) << 16 | u64::from(r.dx) << 8 | u64::from(r.dy),
                [Some(a), Some(b)],
            ),
        };
        let mut hash = mix(tag.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ payload);
        let mut vars = match node {
            Node::Var(v) => var_bit(v),
            _ => 0,
        };
        for kid in kids.into_iter().flatten() {
            hash = mix(hash ^ m(kid).hash.rotate_left(17));
            vars |= m(kid).vars;
        }
        Meta { hash, vars }
    }

    /// The constant `value`. `-0.0` is stored as `0.0` (they differ only in the sign of a zero,
    /// which no surface depends on), so that there is one zero.
    pub fn constant(&mut self, value: f64) -> Id {
        let value = if value == 0.0 { 0.0 } else { value };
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

    /// `a + b`, simplified.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        crate::simplify::add(self, a, b)
    }

    /// `a - b`, simplified.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        crate::simplify::sub(self, a, b)
    }

    /// `a * b`, simplified.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        crate::simplify::mul(self, a, b)
    }

    /// `a / b`, simplified.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        crate::simplify::div(self, a, b)
    }

    /// `-a`, simplified.
    pub fn neg(&mut self, a: Id) -> Id {
        crate::simplify::neg(self, a)
    }

    /// `a^n`, `n` an integer, simplified.
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        crate::simplify::powi(self, a, n)
    }

    /// `a^b`, simplified (an integer constant `b` gives [`Graph::powi`]).
    pub fn powf(&mut self, a: Id, b: Id) -> Id {
        crate::simplify::powf(self, a, b)
    }

    /// `func(a)`, simplified.
    pub fn call(&mut self, func: Func, a: Id) -> Id {
        crate::simplify::call(self, func, a)
    }

    /// `h(u, v)` (or the derivative `r` names) of a grid. Not simplified: a spline has no
    /// algebra to fold.
    pub fn grid(&mut self, r: GridRef, u: Id, v: Id) -> Id {
        self.insert(Node::Grid(r, u, v))
    }

    /// The ids `roots` depend on (themselves included), ascending: children before parents.
    pub fn cone(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.node(id).children());
        }
        (0..self.len())
            .filter(|&i| seen[i])
            .map(|i| Id(i as u32))
            .collect()
    }
}

impl Node {
    /// The node's children, in order (at most two).
    pub fn children(self) -> impl Iterator<Item = Id> {
        let (a, b) = match self {
            Node::Const(_) | Node::Var(_) | Node::Param(_) => (None, None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                (Some(a), Some(b))
            }
            Node::Powf(a, b) | Node::Grid(_, a, b) => (Some(a), Some(b)),
            Node::Neg(a) | Node::Powi(a, _) | Node::Call(_, a) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }
}

fn var_bit(var: Var) -> u8 {
    1 << (var as u8)
}

/// A 64-bit finaliser (splitmix64): deterministic across runs, unlike `RandomState`.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
