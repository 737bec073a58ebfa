//! The reference evaluator: every node of a graph, one after the other, in `f64` with the
//! standard library's functions. Slow (it allocates a value per node) and simple, so that tests
//! can hold the interpreter and the generated code against it.

use tumbleweed_runtime::terrain::SharedSpline;

use crate::graph::{Graph, Node};
use crate::simplify::apply;

/// The value of every node of `graph` at `point = [x, y, z]`, with parameter `i` equal to
/// `params[i]` (NaN where `params` is too short), indexed by [`crate::graph::Id::index`].
/// Grid nodes are NaN (see [`evaluate_with_grids`]).
pub fn evaluate(graph: &Graph, point: [f64; 3], params: &[f64]) -> Vec<f64> {
    evaluate_with_grids(graph, point, params, &[])
}

/// [`evaluate`] with the surface's grids: `Node::Grid` of grid `k` reads `grids[k]` (NaN for a
/// grid not given, or a derivative above the second order).
pub fn evaluate_with_grids(
    graph: &Graph,
    point: [f64; 3],
    params: &[f64],
    grids: &[SharedSpline],
) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::with_capacity(graph.len());
    for &node in graph.nodes() {
        let val = |id: crate::graph::Id| v[id.index()];
        let value = match node {
            Node::Const(c) => c.0,
            Node::Var(var) => point[var as usize],
            Node::Param(i) => params.get(i as usize).copied().unwrap_or(f64::NAN),
            Node::Add(a, b) => val(a) + val(b),
            Node::Sub(a, b) => val(a) - val(b),
            Node::Mul(a, b) => val(a) * val(b),
            Node::Div(a, b) => val(a) / val(b),
            Node::Neg(a) => -val(a),
            Node::Powi(a, n) => val(a).powi(n),
            Node::Powf(a, b) => val(a).powf(val(b)),
            Node::Call(f, a) => apply(f, val(a)),
            Node::Grid(r, a, b) => match (grids.get(usize::from(r.grid)), r.part()) {
                (Some(spline), Some(k)) => {
                    let e = spline.eval(val(a), val(b));
                    [e.h, e.hx, e.hy, e.hxx, e.hxy, e.hyy][k]
                }
                _ => f64::NAN,
            },
        };
        v.push(value);
    }
    v
}
