//! What the front end (parser, semantic checks, lowering) hands to the back end
//! (differentiation, simplification, emission, interpretation): one lowered surface.

use crate::graph::{Graph, Id};

/// A `param NAME = value;` of a surface.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamDef {
    /// The parameter's name; also the name of the generated struct's field.
    pub name: String,
    /// The value the file gives (the generated `Default`).
    pub default: f64,
}

/// A `grid NAME = "file";` of a surface: an elevation model whose bicubic spline `NAME(u, v)`
/// is part of `f`. The front end only names the file; whoever evaluates the surface loads it
/// (the program through its terrain-model readers, against the `.surf` file's folder).
#[derive(Clone, Debug, PartialEq)]
pub struct GridDef {
    /// The grid's name; also the name of the generated struct's field.
    pub name: String,
    /// The file, as written.
    pub path: String,
}

/// One `surface` item, lowered: user `fn`s inlined, `let`s substituted, `f` a node of `graph`.
#[derive(Clone, Debug)]
pub struct SurfaceIr {
    /// The surface's name (a Rust type name).
    pub name: String,
    /// Its `///` doc comment, lines joined by `\n`, without the slashes.
    pub doc: String,
    /// Its parameters, in order of declaration; `Node::Param(i)` is `params[i]`.
    pub params: Vec<ParamDef>,
    /// Its grids, in order of declaration; `GridRef::grid == k` is `grids[k]`.
    pub grids: Vec<GridDef>,
    /// The source text of the surface's body, for the generated doc comment.
    pub source: String,
    /// The graph holding `f` (derivatives are added to it by the back end).
    pub graph: Graph,
    /// The node of `f`.
    pub f: Id,
}
