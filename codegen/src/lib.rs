//! The terrain compiler (language → expression graph → Rust).

pub mod graph;
pub mod ir;
