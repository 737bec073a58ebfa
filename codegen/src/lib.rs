//! The terrain compiler: a small language for surfaces `f(x, y, z) = 0` → a hash-consed
//! expression graph → exact ∇f and Hessian → straight-line Rust (or an interpreter's tape).
//!
//! # The language
//!
//! A file (or one `surface! { … }`) holds `surface` items and helper `fn`s, in any order:
//!
//! ```text
//! /// Martian crater (paper, section 4.1).          ← doc comment, becomes the type's doc
//! surface Crater {
//!     param depth = 1.5;                             ← field of the generated struct
//!     param radius = 30;
//!     f = z + exp(depth * (1 - (x / radius)^2 - (y / radius)^2));
//! }
//!
//! fn blend(s, centre, width) = 0.5 * (1 + tanh((s - centre) / width));
//! ```
//!
//! - Statements of a surface: `param NAME = constant;` (a number, optionally negated, or any
//!   constant expression of numbers, `pi`, `e` and built-in functions, e.g. `pi / 18`),
//!   `let NAME = expr;`, and exactly one `f = expr;`. Derivatives are with respect to
//!   `x y z` only; params can be changed at run time.
//! - A surface body is a set of definitions: their order does not matter. `let`s and `f` see
//!   the coordinates `x y z`, the constants `pi e`, the surface's `param`s and its `let`s
//!   (a `let` may use any other `let`, earlier or later, but not itself through a cycle).
//!   Names are defined once: `x y z pi e f` cannot be redefined.
//! - `grid NAME = "file";` names an elevation grid (a terrain model: GeoTIFF, ESRI ASCII, or
//!   a built-in model), called as `NAME(u, v)` with `u` east and `v` north in metres from its
//!   south-west node: real ground blends with analytic terms, e.g.
//!   `f = z - relief * dem(x - 100, y) - 0.3 * exp(-((x-5)^2 + y^2) / 4);`. The value and
//!   derivatives through the grid are its bicubic spline's exact ones (the chain rule does the
//!   rest). `u` must be an affine function of `x` alone and `v` of `y` alone (constants and
//!   `param`s as coefficients), so that the grid covers a box of the x–y plane — the surface's
//!   domain, where a run stops ("left the terrain") instead of extrapolating. The compiler
//!   only names the file: the program loads it (relative to the `.surf` file's folder), and
//!   the generated type holds the spline as a field (`Name<T, C>`, made by `new` or `load`).
//! - `fn name(a, b) = expr;` defines a pure helper, inlined at each call. Its body sees only
//!   its arguments and `pi e` (pass `x` as an argument); it may call any `fn` of the file,
//!   but not itself, directly or through others (that would be infinite inlining).
//! - Numbers: `1`, `1.5`, `2e-3`, `1_000`. Operators, from loosest to tightest: `+ -`, then
//!   `* /`, then unary `-`, then `^` (right-associative). So `-x^2` is `-(x^2)`, `2^3^2` is
//!   `2^9`, `a*x^2` is `a*(x^2)` and `x^-2` is `x^(-2)`. Integer-literal exponents become
//!   `powi`, others `powf`; `e^u` is `exp(u)`.
//! - Functions: `exp ln sqrt sin cos tan tanh sinh cosh atan asin acos` and the file's `fn`s.
//!   Functions that are not twice continuously differentiable (`abs min max floor ceil
//!   round sign step …`) are rejected: the rolling contact needs a C² surface.
//! - Comments: `//` and `/* */`; `///` documents the next surface.
//!
//! Every mistake is reported with `file:line:column` and what was expected, all of them at
//! once (see [`Diagnostics`]); a surface whose `f` does not depend on `z` gets a warning.
//! No input panics the compiler: input past its limits is an error too (parentheses and
//! unary minus nested more than 64 deep, an expression more than 256 operators tall, a chain
//! of more than 32 `fn`s calling each other, delimiters nested more than 128 deep).
//!
//! # Entry points
//!
//! - [`compile`]: the text of a `.surf` file → [`Compiled`] (one [`ir::SurfaceIr`] per
//!   surface), or every error.
//! - [`compile_tokens`]: the same for the tokens of the `surface!` macro.
//! - [`folder::generate`]: a folder of `.surf` files → one Rust source with a registry (what
//!   `surfaces/build.rs` compiles the shipped terrains with).

// Front end: one module per stage; `compile` only chains them.
pub mod ast;
mod compile;
pub mod diagnostic;
mod lower;
mod parse;
mod sema;

pub mod graph;
pub mod ir;

pub use compile::{
    compile, compile_bytes, compile_tokens, outline_tokens, parse_only, surf_files, Compiled,
    Outline,
};
pub use diagnostic::{Diagnostic, Diagnostics, Severity};

// Back end.
pub mod diff;
pub mod emit;
pub mod eval;
pub mod folder;
pub mod grid;
pub mod interp;
pub mod opcount;
mod plan;
pub mod sexpr;
pub mod simplify;
