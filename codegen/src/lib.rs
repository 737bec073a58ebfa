//! The terrain compiler (language → expression graph → Rust).

pub mod graph;
pub mod ir;

// Back end.
pub mod diff;
pub mod eval;
pub mod sexpr;
pub mod simplify;
