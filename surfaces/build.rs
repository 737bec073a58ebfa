//! Compiles every `surfaces/*.surf` into `$OUT_DIR/surfaces.rs` (pulled in by
//! `surfaces/src/lib.rs`, the `tumbleweed-surfaces` crate): for each surface the generated
//! struct and its `Surface` impl, then a registry of them for the command line
//! (`BUILTIN_SURFACES`) and dispatch macros (`with_builtin_surface!`,
//! `with_builtin_grid_surface_loaded_by!`) that monomorphize generic code over every compiled
//! surface.
//!
//! On any error it prints the rendered diagnostics (file:line:column, the source line, what
//! was expected) and exits 1: no panic, no backtrace. (`codegen/tests/parse_build_script.rs`
//! includes this file to test [`generate`].)

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use tumbleweed_codegen::emit::{emit_to_string, EmitOptions};
use tumbleweed_codegen::ir::SurfaceIr;
use tumbleweed_codegen::Diagnostics;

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

/// What [`generate`] makes: the Rust source and the rendered warnings.
pub(crate) struct Generated {
    pub(crate) code: String,
    pub(crate) warnings: String,
}

/// A compiled surface and where it comes from.
struct Entry {
    ir: SurfaceIr,
    /// `surfaces/crater.surf`.
    file: String,
}

/// Compiles `root/surfaces/*.surf` (sorted by name) and generates the code; `on_input` is told
/// each file read. `Err` holds every error of every file, rendered.
pub(crate) fn generate(root: &Path, on_input: &mut dyn FnMut(&str)) -> Result<Generated, String> {
    let dir = root.join("surfaces");
    let paths = tumbleweed_codegen::surf_files(&dir)
        .map_err(|e| format!("error: cannot read {}: {e}", dir.display()))?;

    let mut errors = String::new();
    let mut warnings = String::new();
    let mut entries: Vec<Entry> = Vec::new();
    for path in &paths {
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        let file = format!("surfaces/{stem}.surf");
        on_input(&file);
        let src = match std::fs::read_to_string(path) {
            Ok(src) => src,
            Err(e) => {
                let _ = writeln!(errors, "error: cannot read {file}: {e}\n");
                continue;
            }
        };
        match tumbleweed_codegen::compile(&src, &file) {
            Ok(compiled) => {
                if !compiled.warnings.is_empty() {
                    warnings.push_str(&Diagnostics(compiled.warnings).render(&src));
                }
                match &compiled.surfaces[..] {
                    [ir] if ir.name.to_lowercase() == stem => entries.push(Entry {
                        ir: ir.clone(),
                        file,
                    }),
                    [ir] => {
                        let _ = writeln!(
                            errors,
                            "error: {file} defines surface `{}`, so the file must be named \
                             surfaces/{}.surf\n",
                            ir.name,
                            ir.name.to_lowercase()
                        );
                    }
                    surfaces => {
                        let _ = writeln!(
                            errors,
                            "error: {file} defines {} surfaces; the files of surfaces/ hold \
                             exactly one each\n",
                            surfaces.len()
                        );
                    }
                }
            }
            Err(diagnostics) => errors.push_str(&diagnostics.render(&src)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let surfaces: Vec<SurfaceIr> = entries.iter().map(|e| e.ir.clone()).collect();
    let mut code = String::from(
        "// Generated by surfaces/build.rs from surfaces/*.surf; included by surfaces/src/lib.rs.\n\n",
    );
    code.push_str(&emit_to_string(&surfaces, &EmitOptions::default()));
    code.push_str(&registry(&entries));
    Ok(Generated { code, warnings })
}

/// `BuiltinSurface`, `BUILTIN_SURFACES` and `with_builtin_surface!`; surfaces with `grid`s
/// (which have no `Default`: their grids are loaded when they are made) are listed apart, in
/// `BUILTIN_GRID_SURFACES` and `with_builtin_grid_surface_loaded_by!`.
fn registry(entries: &[Entry]) -> String {
    let (grid, plain): (Vec<&Entry>, Vec<&Entry>) =
        entries.iter().partition(|e| !e.ir.grids.is_empty());
    let mut out = plain_registry(&plain);
    out.push_str(&grid_registry(&grid));
    out
}

/// `const NAME: &[BuiltinSurface] = &[…];` of `entries`.
fn entries_const(out: &mut String, name: &str, entries: &[&Entry]) {
    let _ = writeln!(out, "pub const {name}: &[BuiltinSurface] = &[");
    for e in entries {
        let params: Vec<String> =
            e.ir.params
                .iter()
                .map(|p| format!("({:?}, {:?})", p.name, p.default))
                .collect();
        let _ = writeln!(
            out,
            "    BuiltinSurface {{\n        key: {:?},\n        type_name: {:?},\n        file: {:?},\n        doc: {:?},\n        params: &[{}],\n    }},",
            e.ir.name.to_lowercase(),
            e.ir.name,
            e.file,
            e.ir.doc,
            params.join(", ")
        );
    }
    out.push_str("];\n");
}

/// `BUILTIN_GRID_SURFACES` and `with_builtin_grid_surface_loaded_by!`.
fn grid_registry(entries: &[&Entry]) -> String {
    let mut out = String::from("\n/// Every compiled terrain with `grid`s, sorted by key.\n");
    entries_const(&mut out, "BUILTIN_GRID_SURFACES", entries);
    out.push_str(
        r#"
/// Runs `body` with `s` bound to the `f64` instance (coefficients `C`) of the built-in surface
/// with grids `key`, each grid loaded by `load(surf, name, file)` (`surf` the `.surf` file's
/// path, a `&Path`; `name` and `file` as the surface declares them; it returns
/// `Result<spline, E>`): `None` for an unknown key, `Some(Err(…))` if a grid cannot be loaded,
/// else `Some(Ok(body))`. The program passes its terrain loader (`tumbleweed::surfaces`'
/// `with_builtin_grid_surface!`).
#[macro_export]
macro_rules! with_builtin_grid_surface_loaded_by {
    ($key:expr, $coefficients:ty, $load:expr, |$s:pat_param| $body:expr) => {
        match $key {
"#,
    );
    for e in entries {
        let _ = writeln!(
            out,
            "            {:?} => ::core::option::Option::Some(\n                $crate::{}::<f64, $coefficients>::load(|name, file| {{\n                    ($load)(\n                        ::std::path::Path::new($crate::REPOSITORY).join({:?}).as_path(),\n                        name,\n                        file,\n                    )\n                }})\n                .map(|$s| $body),\n            ),",
            e.ir.name.to_lowercase(),
            e.ir.name,
            e.file,
        );
    }
    out.push_str(
        r#"            _ => ::core::option::Option::None,
        }
    };
}
"#,
    );
    out
}

/// `BuiltinSurface`, `BUILTIN_SURFACES` and `with_builtin_surface!` of the surfaces without
/// grids.
fn plain_registry(entries: &[&Entry]) -> String {
    let mut out = String::from(
        r#"
/// A terrain compiled from `surfaces/`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuiltinSurface {
    /// The surface's name in lower case (`crater`, `wavefield`): the file's stem, and the name
    /// the command line and scenario files use.
    pub key: &'static str,
    /// The name of the generated type (`Crater`, `WaveField`).
    pub type_name: &'static str,
    /// The `.surf` file, relative to the repository.
    pub file: &'static str,
    /// The surface's doc comment.
    pub doc: &'static str,
    /// Its parameters and their default values, in order of declaration.
    pub params: &'static [(&'static str, f64)],
}

/// Every compiled terrain without grids, sorted by key.
"#,
    );
    entries_const(&mut out, "BUILTIN_SURFACES", entries);
    out.push_str(
        r#"
/// Runs `body` with `s` bound to the default-valued `f64` instance of the built-in surface
/// `key` (a `&str`, one of [`BUILTIN_SURFACES`]' keys): `Some(body)`, or `None` for an unknown
/// key. Each arm is its own monomorphization, so generic code over `S: Surface<f64>` runs on
/// the generated code directly:
///
/// ```text
/// use tumbleweed_surfaces::with_builtin_surface;
/// let result = with_builtin_surface!(key, |s| run(&s));
/// ```
#[macro_export]
macro_rules! with_builtin_surface {
    ($key:expr, |$s:pat_param| $body:expr) => {
        match $key {
"#,
    );
    for e in entries {
        let _ = writeln!(
            out,
            "            {:?} => {{\n                let $s = $crate::{}::<f64>::default();\n                ::core::option::Option::Some($body)\n            }}",
            e.ir.name.to_lowercase(),
            e.ir.name
        );
    }
    out.push_str(
        r#"            _ => ::core::option::Option::None,
        }
    };
}
"#,
    );
    out
}
