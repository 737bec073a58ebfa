//! The pipeline, stage after stage: lex → parse → check → lower. Each stage reports into one
//! [`Sink`] and goes on, so all the errors of a file come out together; lowering runs only on
//! a file without errors.

use proc_macro2::TokenStream;

use crate::diagnostic::{Diagnostic, Diagnostics, Sink};
use crate::ir::SurfaceIr;
use crate::{lower, parse, sema};

/// The surfaces of one file (or one `surface! { … }`), lowered, and the warnings about them.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// In source order.
    pub surfaces: Vec<SurfaceIr>,
    /// Warnings (the file compiled, but see these).
    pub warnings: Vec<Diagnostic>,
}

/// Compiles the text of a `.surf` file; `file_name` is what diagnostics print.
pub fn compile(src: &str, file_name: &str) -> Result<Compiled, Diagnostics> {
    let mut sink = Sink::new(file_name, Some(src));
    match parse::lex::lex(src, &mut sink) {
        Some(tokens) => pipeline(tokens, sink),
        None => Err(sink.finish().err().unwrap_or_default()),
    }
}

/// Compiles tokens (the input of the `surface!` macro): spans are the user's tokens.
pub fn compile_tokens(tokens: TokenStream, file_name: &str) -> Result<Compiled, Diagnostics> {
    pipeline(tokens, Sink::new(file_name, None))
}

/// The `.surf` files directly in `dir`, sorted by name: what `build.rs` compiles and what the
/// tests of the shipped terrains read.
pub fn surf_files(dir: &std::path::Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let mut paths = std::fs::read_dir(dir)?
        .map(|entry| entry.map(|e| e.path()))
        .collect::<std::io::Result<Vec<_>>>()?;
    paths.retain(|p| p.extension().is_some_and(|e| e == "surf"));
    paths.sort();
    Ok(paths)
}

/// Lexes and parses `src` only (no semantic checks): the syntax tree, for tests and tools.
pub fn parse_only(src: &str, file_name: &str) -> Result<crate::ast::File, Diagnostics> {
    let mut sink = Sink::new(file_name, Some(src));
    let file = parse::lex::lex(src, &mut sink).map(|tokens| parse::parse_file(tokens, &mut sink));
    sink.finish()?;
    Ok(file.unwrap_or_default())
}

/// What the `surface!` macro needs to emit stand-ins when compilation fails: each surface's
/// name and parameter names, as far as the input parses.
#[derive(Clone, Debug)]
pub struct Outline {
    /// The surface's name.
    pub name: String,
    /// Where the name is written.
    pub span: proc_macro2::Span,
    /// Its `param`s, in order.
    pub params: Vec<String>,
}

/// The [`Outline`]s of the surfaces in `tokens`, ignoring every error.
pub fn outline_tokens(tokens: TokenStream) -> Vec<Outline> {
    let mut sink = Sink::new("", None);
    parse::parse_file(tokens, &mut sink)
        .items
        .into_iter()
        .filter_map(|item| match item {
            crate::ast::Item::Surface(s) => Some(Outline {
                name: s.name.text,
                span: s.name.span,
                params: s
                    .stmts
                    .into_iter()
                    .filter_map(|stmt| match stmt {
                        crate::ast::Stmt::Param { name, .. } => Some(name.text),
                        _ => None,
                    })
                    .collect(),
            }),
            crate::ast::Item::Fn(_) => None,
        })
        .collect()
}

fn pipeline(tokens: TokenStream, mut sink: Sink) -> Result<Compiled, Diagnostics> {
    let file = parse::parse_file(tokens, &mut sink);
    let program = sema::check(&file, &mut sink);
    let surfaces = if sink.has_errors() {
        Vec::new()
    } else {
        lower::lower(&program, &mut sink)
    };
    let warnings = sink.finish()?;
    Ok(Compiled { surfaces, warnings })
}
