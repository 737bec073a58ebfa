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
use proc_macro2::Span;

use crate::diff::Differentiator;
use crate::graph::{Func, Graph, GridRef, Id, Node, Var};
use crate::ir::SurfaceIr;
use crate::sema::{resolved, Program, RExpr, RFn, RSurface};

/// Lowers every surface of `program` (which has no errors).
pub(crate) fn lower(program: &Program, sink: &mut Sink) -> Vec<SurfaceIr> {
    program
        .surfaces
        .iter()
        .map(|s| {
            let (mut ir, calls) = surface(&program.fns, s);
            check_dependence(&ir, s, sink);
            check_grid_calls(&mut ir, &calls, sink);
            ir
        })
        .collect()
}

/// One surface.
fn surface(fns: &[RFn], s: &RSurface) -> (SurfaceIr, Vec<(Id, Span)>) {
    let mut l = Lowerer {
        fns,
        graph: Graph::new(),
        lets: Vec::with_capacity(s.lets.len()),
        inlined: HashMap::new(),
        grid_calls: Vec::new(),
    };
    // `lets` are in dependency order, so each one's uses are already built.
    for value in &s.lets {
        let id = l.expr(value);
        l.lets.push(id);
    }
    let f = l.expr(&s.f);
    let calls = std::mem::take(&mut l.grid_calls);
    let ir = SurfaceIr {
        name: s.name.clone(),
        doc: s.doc.clone(),
        params: s.params.clone(),
        grids: s.grids.clone(),
        source: s.source.clone(),
        graph: l.graph,
        f,
    };
    (ir, calls)
}

/// Reports a grid called at arguments that do not map the grid onto a box of the x–y plane.
///
/// The first argument must be an affine function of `x` alone (`x`, `x - 100`, `s * x + x0`
/// with constants and `param`s), the second one of `y` alone: then the grid covers a box,
/// the surface's [`tumbleweed_runtime::Domain`], and a run stops where the terrain ends
/// instead of extrapolating the spline.
fn check_grid_calls(ir: &mut SurfaceIr, calls: &[(Id, Span)], sink: &mut Sink) {
    let mut d = Differentiator::default();
    for &(id, span) in calls {
        let Node::Grid(r, u, v) = ir.graph.node(id) else {
            continue;
        };
        let name = ir
            .grids
            .get(usize::from(r.grid))
            .map_or("?", |g| g.name.as_str())
            .to_owned();
        for (which, arg, var, others) in [
            ("first", u, Var::X, [Var::Y, Var::Z]),
            ("second", v, Var::Y, [Var::X, Var::Z]),
        ] {
            let slope = d.derivative(&mut ir.graph, arg, var);
            let g = &ir.graph;
            let affine = g.depends_on(arg, var)
                && !others.iter().any(|&o| g.depends_on(arg, o))
                && !Var::ALL.iter().any(|&o| g.depends_on(slope, o));
            if !affine {
                let c = var.name();
                sink.error(
                    span,
                    format!(
                        "the {which} argument of grid `{name}` must be `{c}`, shifted or scaled (like `{c} - 100` or `2 * {c}`)"
                    ),
                )
                .add_note(format!(
                    "the grid's {} coordinate must be an affine function of {c} alone (constants and `param`s allowed), so that the terrain covers a box of the x–y plane and a run stops at its edge",
                    if var == Var::X { "east" } else { "north" }
                ));
            }
        }
    }
}

struct Lowerer<'a> {
    fns: &'a [RFn],
    graph: Graph,
    /// The node of each `let`, in [`RSurface::lets`] order.
    lets: Vec<Id>,
    /// Inlined calls: the same `fn` on the same argument nodes is built once.
    inlined: HashMap<(usize, Vec<Id>), Id>,
    /// Each grid call's node and where it is written.
    grid_calls: Vec<(Id, Span)>,
}

/// A step of the iterative lowering (an explicit stack instead of recursion, so that long
/// chains of inlined `fn`s cannot overflow the thread's stack).
enum Task<'e> {
    /// Lower `e` in argument environment `env`, pushing its node on the value stack.
    Visit(&'e RExpr, usize),
    /// `e`'s operands are on the value stack: build its node.
    Build(&'e RExpr),
    /// The body of an inlined call is on the value stack: remember it for `key`.
    EndCall((usize, Vec<Id>)),
}

impl Lowerer<'_> {
    /// The node of `e` (outside any `fn`).
    fn expr(&mut self, e: &RExpr) -> Id {
        // Argument environments of the `fn` bodies being inlined; 0 is the surface's (none).
        let mut envs: Vec<Vec<Id>> = vec![Vec::new()];
        let mut values: Vec<Id> = Vec::new();
        let mut tasks = vec![Task::Visit(e, 0)];
        while let Some(task) = tasks.pop() {
            match task {
                Task::Visit(e, env) => match e {
                    RExpr::Neg(a) | RExpr::Builtin(_, a) => {
                        tasks.push(Task::Build(e));
                        tasks.push(Task::Visit(a, env));
                    }
                    RExpr::Bin(BinOp::Pow, base, exponent)
                        if integer_literal(exponent).is_some() =>
                    {
                        tasks.push(Task::Build(e));
                        tasks.push(Task::Visit(base, env));
                    }
                    RExpr::Bin(BinOp::Pow, base, exponent) if resolved::is_e(base) => {
                        tasks.push(Task::Build(e));
                        tasks.push(Task::Visit(exponent, env));
                    }
                    RExpr::Bin(_, a, b) | RExpr::Grid(_, a, b, _) => {
                        tasks.push(Task::Build(e));
                        tasks.push(Task::Visit(b, env));
                        tasks.push(Task::Visit(a, env));
                    }
                    RExpr::User(_, args) => {
                        tasks.push(Task::Build(e));
                        tasks.extend(args.iter().rev().map(|a| Task::Visit(a, env)));
                    }
                    leaf => {
                        let id = self.leaf(leaf, &envs[env]);
                        values.push(id);
                    }
                },
                Task::Build(e) => {
                    let mut pop = || {
                        values
                            .pop()
                            .unwrap_or_else(|| self.graph.constant(f64::NAN))
                    };
                    let id = match e {
                        RExpr::Neg(_) => {
                            let a = pop();
                            self.graph.neg(a)
                        }
                        RExpr::Builtin(func, _) => {
                            let a = pop();
                            self.graph.call(*func, a)
                        }
                        RExpr::Bin(BinOp::Pow, base, exponent) => {
                            if let Some(n) = integer_literal(exponent) {
                                let a = pop();
                                self.graph.powi(a, n)
                            } else if resolved::is_e(base) {
                                let b = pop();
                                self.graph.call(Func::Exp, b)
                            } else {
                                let b = pop();
                                let a = pop();
                                self.graph.powf(a, b)
                            }
                        }
                        RExpr::Bin(op, _, _) => {
                            let b = pop();
                            let a = pop();
                            match op {
                                BinOp::Add => self.graph.add(a, b),
                                BinOp::Sub => self.graph.sub(a, b),
                                BinOp::Mul => self.graph.mul(a, b),
                                BinOp::Div => self.graph.div(a, b),
                                BinOp::Pow => self.graph.powf(a, b),
                            }
                        }
                        RExpr::Grid(k, _, _, span) => {
                            let b = pop();
                            let a = pop();
                            let r = GridRef::value(u16::try_from(*k).unwrap_or(u16::MAX));
                            let id = self.graph.grid(r, a, b);
                            self.grid_calls.push((id, *span));
                            id
                        }
                        RExpr::User(k, args) => {
                            let at = values.len().saturating_sub(args.len());
                            let ids: Vec<Id> = values.split_off(at);
                            let key = (*k, ids);
                            if let Some(&id) = self.inlined.get(&key) {
                                values.push(id);
                            } else if let Some(def) = self.fns.get(*k) {
                                envs.push(key.1.clone());
                                tasks.push(Task::EndCall(key));
                                tasks.push(Task::Visit(&def.body, envs.len() - 1));
                            } else {
                                values.push(self.graph.constant(f64::NAN));
                            }
                            continue;
                        }
                        leaf => self.leaf(leaf, &[]),
                    };
                    values.push(id);
                }
                Task::EndCall(key) => {
                    if let Some(&id) = values.last() {
                        self.inlined.insert(key, id);
                    }
                }
            }
        }
        values
            .pop()
            .unwrap_or_else(|| self.graph.constant(f64::NAN))
    }

    /// The node of a leaf (a number, constant, coordinate, param, let or argument).
    fn leaf(&mut self, e: &RExpr, args: &[Id]) -> Id {
        match e {
            RExpr::Num { value, .. } => self.graph.constant(*value),
            RExpr::Const(c) => self.graph.constant(c.value()),
            RExpr::Var(v) => self.graph.var(*v),
            RExpr::Param(i) => self.graph.param(*i),
            RExpr::Let(k) => self
                .lets
                .get(*k)
                .copied()
                .unwrap_or_else(|| self.graph.constant(f64::NAN)),
            RExpr::Arg(k) => args
                .get(*k)
                .copied()
                .unwrap_or_else(|| self.graph.constant(f64::NAN)),
            // Sema resolved every name and ordered the lets, so the indices above exist, and
            // nothing else reaches here; a NaN would only stand for a bug, never for a value.
            _ => self.graph.constant(f64::NAN),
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
            | Node::Powf(a, b)
            | Node::Grid(_, a, b) => {
                mark(a);
                mark(b);
            }
            Node::Neg(a) | Node::Powi(a, _) | Node::Call(_, a) => mark(a),
        }
    }
    vars
}
