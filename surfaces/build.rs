//! Compiles every `surfaces/*.surf` into `$OUT_DIR/surfaces.rs` (pulled in by
//! `surfaces/src/lib.rs`, the `tumbleweed-surfaces` crate): for each surface the generated
//! struct and its `Surface` impl, then a registry of them for the command line
//! (`BUILTIN_SURFACES`) and dispatch macros (`with_builtin_surface!`,
//! `with_builtin_grid_surface_loaded_by!`) that monomorphize generic code over every compiled
//! surface.
//!
//! The work is `tumbleweed_codegen::folder::generate` (tested in `codegen/tests/folder.rs`);
//! this script writes its output and, on any error, prints the rendered diagnostics
//! (file:line:column, the source line, what was expected) and exits 1: no panic, no backtrace.

use std::path::PathBuf;

use tumbleweed_codegen::folder::{generate, Generated};

fn main() {
    // This crate is the repository's `surfaces/` folder: its parent is the repository, against
    // which the generated code names each file (`surfaces/crater.surf`).
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let root = dir.parent().unwrap_or(&dir).to_path_buf();
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    println!("cargo:rerun-if-changed={}", dir.display());
    println!("cargo:rerun-if-changed=build.rs");
    let on_input =
        &mut |path: &str| println!("cargo:rerun-if-changed={}", root.join(path).display());
    match generate(&root, on_input) {
        Ok(Generated { code, warnings }) => {
            for line in warnings.lines() {
                println!("cargo:warning={line}");
            }
            let target = out_dir.join("surfaces.rs");
            // Only rewrite on change, so that an unchanged file does not rebuild the crate.
            let unchanged = std::fs::read_to_string(&target).is_ok_and(|old| old == code);
            if !unchanged {
                if let Err(e) = std::fs::write(&target, code) {
                    fail(&format!("error: cannot write {}: {e}", target.display()));
                }
            }
        }
        Err(message) => fail(&message),
    }
}

/// Prints `message` where cargo shows it (stderr, and `cargo:warning=` lines, which cargo
/// prints even for a failing build script) and exits 1.
fn fail(message: &str) -> ! {
    eprintln!("{message}");
    for line in message.lines() {
        println!("cargo:warning={line}");
    }
    std::process::exit(1);
}
