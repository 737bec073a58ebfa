//! The data-driven suite of mistakes (ISLE's `fail/` tests): every `tests/fail/*.surf` must fail
//! to compile, every `tests/warn/*.surf` must compile with warnings, each with exactly the
//! diagnostics its header lists:
//!
//! ```text
//! // error 5:35: unknown name `radus`
//! //   help: did you mean `radius`?
//! ```
//!
//! (`severity line:column: message`, then any notes that must be among the diagnostic's
//! notes). One `#[test]` per file; `all_files_are_listed` makes sure none is forgotten.
//! `TUMBLEWEED_BLESS=1 cargo test --test diagnostics` rewrites the headers from the actual
//! output, to be reviewed in the diff.

use std::path::{Path, PathBuf};

use tumbleweed_codegen::{compile_bytes, Diagnostic, Severity};

/// One expected diagnostic.
#[derive(Debug, PartialEq)]
struct Expected {
    severity: Severity,
    line: usize,
    column: usize,
    message: String,
    notes: Vec<String>,
}

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

/// The header's expectations.
fn expectations(src: &str) -> Vec<Expected> {
    let mut out: Vec<Expected> = Vec::new();
    for line in src.lines() {
        let Some(rest) = line.strip_prefix("// ") else {
            continue;
        };
        if let Some(note) = rest.strip_prefix("  ") {
            if let Some(last) = out.last_mut() {
                last.notes.push(note.to_owned());
            }
            continue;
        }
        let (severity, rest) = if let Some(r) = rest.strip_prefix("error ") {
            (Severity::Error, r)
        } else if let Some(r) = rest.strip_prefix("warning ") {
            (Severity::Warning, r)
        } else {
            continue;
        };
        let Some((position, message)) = rest.split_once(": ") else {
            continue;
        };
        let Some((line, column)) = position.split_once(':') else {
            continue;
        };
        out.push(Expected {
            severity,
            line: line.parse().expect("line number in a test header"),
            column: column.parse().expect("column number in a test header"),
            message: message.to_owned(),
            notes: Vec::new(),
        });
    }
    out
}

fn header_line(d: &Diagnostic) -> String {
    format!("// {} {}:{}: {}", d.severity, d.line, d.column, d.message)
}

/// Rewrites the header of `path` from `actual`.
fn bless(path: &Path, src: &str, actual: &[Diagnostic]) {
    let mut body: Vec<&str> = src.lines().collect();
    let keep_from = body
        .iter()
        .position(|l| {
            !(l.starts_with("// error ") || l.starts_with("// warning ") || l.starts_with("//   "))
        })
        .unwrap_or(body.len());
    let mut header = Vec::new();
    for d in actual {
        header.push(header_line(d));
        for n in &d.notes {
            header.push(format!("//   {n}"));
        }
    }
    let rest = body.split_off(keep_from);
    let text = header
        .iter()
        .map(String::as_str)
        .chain(rest)
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(path, text + "\n").expect("write blessed test file");
}

fn run(kind: &str, name: &str) {
    let path = dir().join(kind).join(format!("{name}.surf"));
    // Bytes, not text: some files are deliberately not UTF-8.
    let bytes = std::fs::read(&path).expect("read the test file");
    let src = String::from_utf8_lossy(&bytes).into_owned();
    let file_name = format!("{kind}/{name}.surf");
    let actual: Vec<Diagnostic> = match compile_bytes(&bytes, &file_name) {
        Ok(compiled) => {
            assert_eq!(kind, "warn", "{file_name} compiled, but should fail");
            compiled.warnings
        }
        Err(diagnostics) => {
            assert_eq!(
                kind,
                "fail",
                "{file_name} should compile with warnings, but fails:\n{}",
                diagnostics.render(&src)
            );
            diagnostics.0
        }
    };
    if std::env::var_os("TUMBLEWEED_BLESS").is_some() {
        assert!(
            std::str::from_utf8(&bytes).is_ok(),
            "{file_name} is not UTF-8: write its header by hand"
        );
        bless(&path, &src, &actual);
        return;
    }
    let expected = expectations(&src);
    assert!(
        !expected.is_empty(),
        "{file_name} has no `// error …` header"
    );
    let rendered: Vec<String> = actual.iter().map(header_line).collect();
    assert_eq!(
        actual.len(),
        expected.len(),
        "{file_name}: expected {} diagnostics, got:\n{}",
        expected.len(),
        rendered.join("\n")
    );
    for (a, e) in actual.iter().zip(&expected) {
        assert_eq!(
            (a.severity, a.line, a.column, a.message.as_str()),
            (e.severity, e.line, e.column, e.message.as_str()),
            "{file_name}"
        );
        for note in &e.notes {
            assert!(
                a.notes.contains(note),
                "{file_name}: `{}` lacks the note `{note}`; it has {:?}",
                a.message,
                a.notes
            );
        }
    }
    // The rendering carries the position and the source line of each diagnostic.
    let text = tumbleweed_codegen::Diagnostics(actual.clone()).render(&src);
    for a in &actual {
        assert!(text.contains(&format!("--> {file_name}:{}:{}", a.line, a.column)));
    }
}

macro_rules! cases {
    ($kind:literal: $($name:ident),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                run($kind, stringify!($name));
            }
        )*
    };
}

mod fail {
    use super::run;
    cases!("fail":
        unknown_name, unknown_function, log_is_ln, arity_builtin, arity_fn, duplicate_param,
        duplicate_fn, duplicate_surface, missing_f, repeated_f, let_cycle, let_self,
        fn_recursion, fn_mutual_recursion, non_c2_abs, non_c2_others, division_by_zero,
        constant_f, lex_bad_char, lex_lookalikes, lex_unclosed, lex_stray_close, lex_block_comment,
        missing_semicolon, unexpected_token, juxtaposition, power_star, param_not_constant,
        reserved_names, fn_sees_only_args, invalid_number, many_errors, keyword_param,
        domain, value_called, function_as_value, bad_item, unknown_statement, empty_parens,
        fn_arguments, builtin_fn_name, too_deep, unicode_pi, lex_superscript,
        non_ascii_name, non_ascii_use, no_surface, lex_nul, not_utf8, grid_arity, grid_not_affine, grid_as_value,
        grid_file, grid_in_fn,
    );
}

mod warn {
    use super::run;
    cases!("warn": no_z, unused, lowercase_name, unused_grid);
}

/// Every `.surf` file of `fail/` and `warn/` has its `#[test]` above.
#[test]
fn all_files_are_listed() {
    let source = std::fs::read_to_string(dir().join("diagnostics.rs")).expect("read this file");
    for kind in ["fail", "warn"] {
        for entry in std::fs::read_dir(dir().join(kind)).expect("list the test folder") {
            let path = entry.expect("directory entry").path();
            if path.extension().is_some_and(|e| e == "surf") {
                let stem = path
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .expect("UTF-8 file name")
                    .to_owned();
                let listed = source
                    .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .any(|w| w == stem);
                assert!(listed, "{kind}/{stem}.surf has no test in diagnostics.rs");
            }
        }
    }
}
