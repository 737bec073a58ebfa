//! The grid terms of a surface (`grid dem = "site.tif";` … `dem(x - 100, y)`), as the back
//! ends need them beyond the nodes themselves: where each grid lies in the x–y plane.
//!
//! The front end only accepts grid arguments `u = u0 + du·x`, `v = v0 + dv·y` (with constant
//! or `param` coefficients, see `lower::check_grid_calls`), so each call covers the box
//! [`tumbleweed_runtime::terrain::grid_domain`] computes from `u0, du, v0, dv`; the surface's
//! domain is the intersection of its calls' boxes. Both back ends evaluate `u0 = u(0)` and
//! `v0 = v(0)` at the origin and the slopes `du = ∂u/∂x`, `dv = ∂v/∂y` (which depend on
//! parameters at most) when asked for the domain.

use std::collections::BTreeSet;

use crate::diff::Differentiator;
use crate::graph::{Graph, Id, Node, Var};

/// One distinct grid call `grid(u, v)` of a surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridCall {
    /// The grid's index in [`crate::ir::SurfaceIr::grids`].
    pub grid: u16,
    /// The east argument and its slope `∂u/∂x`.
    pub u: Id,
    pub du: Id,
    /// The north argument and its slope `∂v/∂y`.
    pub v: Id,
    pub dv: Id,
}

impl GridCall {
    /// The four nodes the domain needs, `[u, du, v, dv]`.
    pub fn nodes(&self) -> [Id; 4] {
        [self.u, self.du, self.v, self.dv]
    }
}

/// The distinct grid calls `f` depends on (derivatives of a call count as the call), in node
/// order; their slopes are added to `graph`.
pub fn grid_calls(graph: &mut Graph, f: Id) -> Vec<GridCall> {
    let mut seen = BTreeSet::new();
    let mut calls = Vec::new();
    let mut d = Differentiator::default();
    for id in graph.cone(&[f]) {
        if let Node::Grid(r, u, v) = graph.node(id) {
            if seen.insert((r.grid, u, v)) {
                let du = d.derivative(graph, u, Var::X);
                let dv = d.derivative(graph, v, Var::Y);
                calls.push(GridCall {
                    grid: r.grid,
                    u,
                    du,
                    v,
                    dv,
                });
            }
        }
    }
    calls
}
