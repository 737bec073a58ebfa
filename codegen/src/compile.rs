//! The pipeline, stage after stage: lex → parse → check → lower. Each stage reports into one
//! [`Sink`] and goes on, so all the errors of a file come out together; lowering runs only on
//! a file without errors.

use proc_macro2::TokenStream;

use crate::diagnostic::{Diagnostic, Diagnostics, NoteExt, Sink};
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

/// Compiles the bytes of a `.surf` file: as [`compile`], after checking that they are UTF-8
/// text (an error at the line and column of the first byte that is not).
pub fn compile_bytes(bytes: &[u8], file_name: &str) -> Result<Compiled, Diagnostics> {
    match crate::diagnostic::utf8_text(bytes) {
        Ok(src) => compile(src, file_name),
        Err(bad) => {
            let lossy = String::from_utf8_lossy(bytes);
            Err(Diagnostics(vec![bad
                .diagnostic(file_name)
                .with_source(&lossy)]))
        }
    }
}

/// Compiles tokens (the input of the `surface!` macro): spans are the user's tokens.
pub fn compile_tokens(tokens: TokenStream, file_name: &str) -> Result<Compiled, Diagnostics> {
    pipeline(tokens, Sink::new(file_name, None))
}

/// The `.surf` files directly in `dir`, sorted by name: what `surfaces/build.rs` compiles and what the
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
    ascii_names(&file, &mut sink);
    let has_surface = file
        .items
        .iter()
        .any(|item| matches!(item, crate::ast::Item::Surface(_)));
    if !has_surface && !sink.has_errors() {
        let mut d = Diagnostic::error(
            proc_macro2::Span::call_site(),
            sink.file(),
            "the file defines no surface",
        )
        .help("a terrain file holds at least one `surface Name { f = …; }`");
        (d.line, d.column) = (1, 1);
        sink.push(d);
    }
    let program = sema::check(&file, &mut sink);
    let surfaces = if sink.has_errors() {
        Vec::new()
    } else {
        lower::lower(&program, &mut sink)
    };
    let warnings = sink.finish()?;
    Ok(Compiled { surfaces, warnings })
}

/// Names are ASCII (letters, digits, `_`), as the language documents; proc-macro2's lexer
/// accepts any Unicode identifier, so every name a file defines (surfaces, `fn`s and their
/// arguments, `param`s and `let`s) is checked here, for files and the macro alike. A use of a
/// non-ASCII name is then an unknown name (`π` gets its own help there).
fn ascii_names(file: &crate::ast::File, sink: &mut Sink) {
    use crate::ast::{Item, Stmt};
    let mut names: Vec<&crate::ast::Name> = Vec::new();
    for item in &file.items {
        match item {
            Item::Fn(def) => {
                names.push(&def.name);
                names.extend(&def.params);
            }
            Item::Surface(def) => {
                names.push(&def.name);
                names.extend(def.stmts.iter().filter_map(|stmt| match stmt {
                    Stmt::Param { name, .. } | Stmt::Let { name, .. } | Stmt::Grid { name, .. } => {
                        Some(name)
                    }
                    Stmt::F { .. } => None,
                }));
            }
        }
    }
    for name in names {
        if !name.text.is_ascii() {
            sink.error(name.span, format!("the name `{}` is not ASCII", name.text))
                .add_help("names are made of ASCII letters, digits and `_`");
        }
    }
}
