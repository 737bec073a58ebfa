//! The tumbleweed program as a library: scenarios, the compiled terrains, runs, outputs and
//! plots. `src/main.rs` is the command-line shell over [`commands`].
pub mod commands;
pub mod input;
pub mod output;
pub mod plot;
pub mod replay;
pub mod run;
pub mod scenario;
pub mod study;
pub mod surfaces;
pub mod terrain;
pub mod toml_lines;
