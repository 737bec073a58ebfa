//! Lowering: a checked surface → an [`ir::SurfaceIr`] whose `f` is a node of an expression
//! graph, built only through the [`Graph`] builder methods (which simplify as they go).
//! User `fn`s are inlined, `let`s substituted (each built once and shared), parameters become
//! `Node::Param(i)`, `pi` and `e` constants, integer-literal exponents `powi`, other exponents
//! `powf`, and `e^u` is `exp(u)`.
//!
//! After lowering, `f` is checked to depend on the coordinates: not at all is an error (∇f = 0
//! everywhere, no surface), not on `z` a warning.

use std::collections::HashMap;

use crate::ast::BinOp;
use crate::diagnostic::{NoteExt, Sink};
use crate::graph::{Func, Graph, Id, Node, Var};
use crate::ir::SurfaceIr;
use crate::sema::{resolved, Program, RExpr, RFn, RSurface};

/// Lowers every surface of `program` (which has no errors).
pub(crate) fn lower(program: &Program, sink: &mut Sink) -> Vec<SurfaceIr> {
    program
        .surfaces
        .iter()
        .map(|s| {
            let ir = surface(&program.fns, s);
            check_dependence(&ir, s, sink);
            ir
        })
        .collect()
}

/// One surface.
fn surface(fns: &[RFn], s: &RSurface) -> SurfaceIr {
    let mut l = Lowerer {
        fns,
        graph: Graph::new(),
        lets: Vec::with_capacity(s.lets.len()),
        inlined: HashMap::new(),
    };
    // `lets` are in dependency order, so each one's uses are already built.
    for value in &s.lets {
        let id = l.expr(value, &[]);
        l.lets.push(id);
    }
    let f = l.expr(&s.f, &[]);
    SurfaceIr {
        name: s.name.clone(),
        doc: s.doc.clone(),
        params: s.params.clone(),
        source: s.source.clone(),
        graph: l.graph,
        f,
    }
}

struct Lowerer<'a> {
    fns: &'a [RFn],
    graph: Graph,
    /// The node of each `let`, in [`RSurface::lets`] order.
    lets: Vec<Id>,
    /// Inlined calls: the same `fn` on the same argument nodes is built once.
    inlined: HashMap<(usize, Vec<Id>), Id>,
}

impl Lowerer<'_> {
    /// The node of `e`, with `args` the argument nodes of the enclosing `fn`.
    fn expr(&mut self, e: &RExpr, args: &[Id]) -> Id {
        match e {
            RExpr::Num { value, .. } => self.graph.constant(*value),
            RExpr::Const(c) => self.graph.constant(c.value()),
            RExpr::Var(v) => self.graph.var(*v),
            RExpr::Param(i) => self.graph.param(*i),
            // Sema resolved every name and ordered the lets, so these indices exist; a NaN
            // constant would only stand for a bug, never for a value of the user's.
            RExpr::Let(k) => self
                .lets
                .get(*k)
                .copied()
                .unwrap_or_else(|| self.graph.constant(f64::NAN)),
            RExpr::Arg(k) => args
                .get(*k)
                .copied()
                .unwrap_or_else(|| self.graph.constant(f64::NAN)),
            RExpr::Error => self.graph.constant(f64::NAN),
            RExpr::Neg(a) => {
                let a = self.expr(a, args);
                self.graph.neg(a)
            }
            RExpr::Builtin(func, a) => {
                let a = self.expr(a, args);
                self.graph.call(*func, a)
            }
            RExpr::Bin(BinOp::Pow, base, exponent) => {
                if let Some(n) = integer_literal(exponent) {
                    let base = self.expr(base, args);
                    self.graph.powi(base, n)
                } else if resolved::is_e(base) {
                    let exponent = self.expr(exponent, args);
                    self.graph.call(Func::Exp, exponent)
                } else {
                    let base = self.expr(base, args);
                    let exponent = self.expr(exponent, args);
                    self.graph.powf(base, exponent)
                }
            }
            RExpr::Bin(op, a, b) => {
                let a = self.expr(a, args);
                let b = self.expr(b, args);
                match op {
                    BinOp::Add => self.graph.add(a, b),
                    BinOp::Sub => self.graph.sub(a, b),
                    BinOp::Mul => self.graph.mul(a, b),
                    BinOp::Div => self.graph.div(a, b),
                    BinOp::Pow => self.graph.powf(a, b),
                }
            }
            RExpr::User(k, call_args) => {
                let ids: Vec<Id> = call_args.iter().map(|a| self.expr(a, args)).collect();
                if let Some(&id) = self.inlined.get(&(*k, ids.clone())) {
                    return id;
                }
                let Some(def) = self.fns.get(*k) else {
                    return self.graph.constant(f64::NAN);
                };
                let id = self.expr(&def.body, &ids);
                self.inlined.insert((*k, ids), id);
                id
            }
        }
    }
}

/// `n` if `e` is an integer literal, possibly negated: `2`, `-3`, `(-1)`.
fn integer_literal(e: &RExpr) -> Option<i32> {
    match e {
        RExpr::Num { integer, .. } => *integer,
        RExpr::Neg(a) => integer_literal(a)?.checked_neg(),
        _ => None,
    }
}

/// Reports an `f` that does not depend on the coordinates.
fn check_dependence(ir: &SurfaceIr, s: &RSurface, sink: &mut Sink) {
    let used = used_vars(&ir.graph, ir.f);
    let on = |v: Var| used.contains(&v);
    if !Var::ALL.into_iter().any(on) {
        sink.error(
            s.f_span,
            format!("`f` of surface `{}` does not depend on x, y or z", s.name),
        )
        .add_note("∇f = 0 everywhere, so `f = 0` defines no surface to roll on");
    } else if !on(Var::Z) {
        sink.warning(s.f_span, format!("`f` of surface `{}` does not depend on z", s.name))
            .add_note("it is not a terrain you can roll on unless ∇f ≠ 0 is otherwise guaranteed along the path (∂f/∂z = 0: the surface is a vertical wall)")
            .add_help("for a height field z = h(x, y) write `f = z - h`");
    }
}

/// The coordinates the node `root` depends on (children come before parents, so one backward
/// sweep over the graph marks everything below `root`).
fn used_vars(graph: &Graph, root: Id) -> Vec<Var> {
    let nodes = graph.nodes();
    let mut live = vec![false; nodes.len()];
    let mut vars = Vec::new();
    if let Some(l) = live.get_mut(root.index()) {
        *l = true;
    }
    for i in (0..nodes.len()).rev() {
        if !live[i] {
            continue;
        }
        let mut mark = |id: Id| {
            if let Some(l) = live.get_mut(id.index()) {
                *l = true;
            }
        };
        match nodes[i] {
            Node::Var(v) => vars.push(v),
            Node::Const(_) | Node::Param(_) => {}
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Powf(a, b) => {
                mark(a);
                mark(b);
            }
            Node::Neg(a) | Node::Powi(a, _) | Node::Call(_, a) => mark(a),
        }
    }
    vars
}
