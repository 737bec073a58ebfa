//! The tumbleweed program as a library: scenarios, the compiled terrains, outputs and plots.
//! `src/main.rs` is the command-line shell over it.
pub mod output;
pub mod scenario;
