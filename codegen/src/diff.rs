//! Symbolic differentiation with respect to the coordinates, into the same graph.
//!
//! The derivative of a node is built from its children's derivatives by the chain rule, and
//! every rule reuses the node's own value where the derivative contains it, so that the
//! gradient and the Hessian share the function's subexpressions:
//!
//! | node | derivative |
//! |---|---|
//! | `exp u` | `exp(u) · u'` (the same node) |
//! | `ln u` | `u' / u` |
//! | `√u` | `u' / (2 √u)` |
//! | `sin u`, `cos u` | `cos(u) u'`, `−sin(u) u'` |
//! | `tan u` | `(1 + tan² u) u'` |
//! | `tanh u` | `(1 − tanh² u) u'` |
//! | `sinh u`, `cosh u` | `cosh(u) u'`, `sinh(u) u'` |
//! | `atan u` | `u' / (1 + u²)` |
//! | `asin u`, `acos u` | `±u' / √(1 − u²)` |
//! | `a / b` | `(a' − (a/b) b') / b` (reuses the quotient) |
//! | `a^n` | `n a^(n−1) a'` |
//! | `a^b` | `a^b (b' ln a + b a'/a)`; `b a^(b−1) a'` for a constant `b` |
//! | `h(u, v)` (a grid) | `h_u(u, v) u' + h_v(u, v) v'`, the spline's own derivatives |
//!
//! A grid's derivatives are the spline's exact ones up to the second order (all that f, ∇f
//! and the Hessian need); a third derivative through a grid is NaN, never a wrong number.
//!
//! Nodes that do not depend on the variable have derivative 0 without looking inside, and the
//! simplifier removes the zeros as they are made. Derivatives are computed bottom-up over the
//! cone of the target (no recursion), memoised per `(node, variable)` so the Hessian reuses the
//! gradient's work.

use std::collections::HashMap;

use crate::graph::{Func, Graph, GridRef, Id, Node, Var};

/// f, its gradient and the 6 distinct entries of its Hessian, all nodes of one graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Derivatives {
    /// f itself.
    pub f: Id,
    /// `[∂f/∂x, ∂f/∂y, ∂f/∂z]`.
    pub grad: [Id; 3],
    /// `[xx, xy, xz, yy, yz, zz]`: the upper triangle of the Hessian, row by row.
    pub hessian: [Id; 6],
}

impl Derivatives {
    /// The Hessian entry `(i, j)` (either order).
    pub fn hessian_entry(&self, i: usize, j: usize) -> Id {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        // Row starts of the packed upper triangle of a 3×3 matrix.
        const ROW: [usize; 3] = [0, 3, 5];
        self.hessian[ROW[i] + (j - i)]
    }

    /// Whether `f = z − h(x, y)` (`Surface::HEIGHT_FIELD`): `∂f/∂z` simplified to the
    /// constant 1 and the Hessian's entries in z to 0.
    pub fn is_height_field(&self, graph: &Graph) -> bool {
        let [_, _, xz, _, yz, zz] = self.hessian;
        graph.is_const(self.grad[2], 1.0) && [xz, yz, zz].iter().all(|&h| graph.is_const(h, 0.0))
    }

    /// f, ∇f and the Hessian in one list: `[f, gx, gy, gz, hxx, hxy, hxz, hyy, hyz, hzz]`.
    pub fn outputs(&self) -> [Id; 10] {
        let [gx, gy, gz] = self.grad;
        let [a, b, c, d, e, h] = self.hessian;
        [self.f, gx, gy, gz, a, b, c, d, e, h]
    }
}

/// f, ∇f and the 6 distinct Hessian entries of `f`, added to `graph`.
pub fn derivatives(graph: &mut Graph, f: Id) -> Derivatives {
    let mut d = Differentiator::default();
    let grad = Var::ALL.map(|v| d.derivative(graph, f, v));
    let mut hessian = [f; 6];
    let mut k = 0;
    for (i, &gi) in grad.iter().enumerate() {
        for &vj in &Var::ALL[i..] {
            hessian[k] = d.derivative(graph, gi, vj);
            k += 1;
        }
    }
    Derivatives { f, grad, hessian }
}

/// `∂f/∂var`, added to `graph`.
pub fn derivative(graph: &mut Graph, f: Id, var: Var) -> Id {
    Differentiator::default().derivative(graph, f, var)
}

/// Memoised differentiation: `∂node/∂var` for every `(node, var)` asked so far.
#[derive(Debug, Default)]
pub struct Differentiator {
    memo: HashMap<(Id, Var), Id>,
}

impl Differentiator {
    /// `∂target/∂var`.
    pub fn derivative(&mut self, g: &mut Graph, target: Id, var: Var) -> Id {
        if let Some(&d) = self.memo.get(&(target, var)) {
            return d;
        }
        let zero = g.constant(0.0);
        // Children come before parents, so one ascending pass over the cone suffices.
        for id in g.cone(&[target]) {
            if self.memo.contains_key(&(id, var)) {
                continue;
            }
            let d = if g.depends_on(id, var) {
                self.rule(g, id, var)
            } else {
                zero
            };
            self.memo.insert((id, var), d);
        }
        self.memo[&(target, var)]
    }

    fn rule(&self, g: &mut Graph, id: Id, var: Var) -> Id {
        let d = |x: Id| self.memo[&(x, var)];
        match g.node(id) {
            Node::Const(_) | Node::Param(_) => g.constant(0.0),
            Node::Var(v) => g.constant(if v == var { 1.0 } else { 0.0 }),
            Node::Add(a, b) => g.add(d(a), d(b)),
            Node::Sub(a, b) => g.sub(d(a), d(b)),
            Node::Neg(a) => g.neg(d(a)),
            Node::Mul(a, b) => {
                let l = g.mul(d(a), b);
                let r = g.mul(a, d(b));
                g.add(l, r)
            }
            Node::Div(a, b) => {
                // (a' - q b') / b with q = a / b, the node itself.
                let qb = g.mul(id, d(b));
                let num = g.sub(d(a), qb);
                g.div(num, b)
            }
            Node::Powi(a, n) => {
                let p = g.powi(a, n - 1);
                let c = g.constant(f64::from(n));
                let cp = g.mul(c, p);
                g.mul(cp, d(a))
            }
            Node::Powf(a, b) => {
                let (da, db) = (d(a), d(b));
                if g.is_const(db, 0.0) {
                    // b a^(b-1) a'.
                    let one = g.constant(1.0);
                    let bm1 = g.sub(b, one);
                    let p = g.powf(a, bm1);
                    let bp = g.mul(b, p);
                    g.mul(bp, da)
                } else {
                    // a^b (b' ln a + b a' / a).
                    let ln = g.call(Func::Ln, a);
                    let t1 = g.mul(db, ln);
                    let bda = g.mul(b, da);
                    let t2 = g.div(bda, a);
                    let s = g.add(t1, t2);
                    g.mul(id, s)
                }
            }
            Node::Grid(r, u, v) => {
                let (du, dv) = (d(u), d(v));
                let mut partial = |r: GridRef| {
                    if r.dx + r.dy > GridRef::MAX_ORDER {
                        g.constant(f64::NAN)
                    } else {
                        g.grid(r, u, v)
                    }
                };
                let hu = partial(GridRef { dx: r.dx + 1, ..r });
                let hv = partial(GridRef { dy: r.dy + 1, ..r });
                let l = g.mul(hu, du);
                let r = g.mul(hv, dv);
                g.add(l, r)
            }
            Node::Call(func, u) => {
                let du = d(u);
                let outer = outer_derivative(g, func, id, u);
                match outer {
                    Outer::Times(k) => g.mul(k, du),
                    Outer::Over(k) => g.div(du, k),
                }
            }
        }
    }
}

/// `func'(u)` as a factor (`Times`) or a divisor (`Over`) of `u'`.
enum Outer {
    Times(Id),
    Over(Id),
}

/// The derivative of `func` at `u`, reusing `value = func(u)`.
fn outer_derivative(g: &mut Graph, func: Func, value: Id, u: Id) -> Outer {
    let one = g.constant(1.0);
    match func {
        Func::Exp => Outer::Times(value),
        Func::Ln => Outer::Over(u),
        Func::Sqrt => {
            let two = g.constant(2.0);
            Outer::Over(g.mul(two, value))
        }
        Func::Sin => Outer::Times(g.call(Func::Cos, u)),
        Func::Cos => {
            let s = g.call(Func::Sin, u);
            Outer::Times(g.neg(s))
        }
        Func::Tan => {
            let t2 = g.powi(value, 2);
            Outer::Times(g.add(one, t2))
        }
        Func::Tanh => {
            let t2 = g.powi(value, 2);
            Outer::Times(g.sub(one, t2))
        }
        Func::Sinh => Outer::Times(g.call(Func::Cosh, u)),
        Func::Cosh => Outer::Times(g.call(Func::Sinh, u)),
        Func::Atan => {
            let u2 = g.powi(u, 2);
            Outer::Over(g.add(one, u2))
        }
        Func::Asin | Func::Acos => {
            let u2 = g.powi(u, 2);
            let r = g.sub(one, u2);
            let s = g.call(Func::Sqrt, r);
            if func == Func::Asin {
                Outer::Over(s)
            } else {
                Outer::Over(g.neg(s))
            }
        }
    }
}
