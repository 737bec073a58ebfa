//! The lexer: proc-macro2's own (`TokenStream::from_str`), so that files and the macro share
//! one token language; this module only turns its one-bit `LexError` into a message that says
//! what is wrong at the position it points at.

use std::str::FromStr;

use proc_macro2::{Span, TokenStream};

use crate::diagnostic::{NoteExt, Sink};

/// Splits `src` into Rust tokens (comments dropped, `///` turned into `#[doc = "…"]`), or
/// reports the one lexer error there is (proc-macro2 stops at the first).
pub(crate) fn lex(src: &str, sink: &mut Sink) -> Option<TokenStream> {
    match TokenStream::from_str(src) {
        Ok(tokens) => Some(tokens),
        Err(err) => {
            report(src, err.span(), sink);
            None
        }
    }
}

/// Explains the lexer error at `span` from the character found there.
fn report(src: &str, span: Span, sink: &mut Sink) {
    let start = span.start();
    let rest = src
        .lines()
        .nth(start.line.saturating_sub(1))
        .map(|line| line.chars().skip(start.column).collect::<String>())
        .unwrap_or_default();
    let mut chars = rest.chars();
    let first = chars.next();
    let second = chars.next();
    match first {
        None => {
            sink.error(span, "unexpected end of file");
        }
        Some(c @ ('(' | '[' | '{')) => {
            let close = match c {
                '(' => ')',
                '[' => ']',
                _ => '}',
            };
            sink.error(span, format!("unclosed delimiter `{c}`"))
                .add_help(format!(
                    "expected a matching `{close}` before the end of the file"
                ));
        }
        Some(c @ (')' | ']' | '}')) => {
            sink.error(span, format!("unexpected closing delimiter `{c}`"))
                .add_help("it closes nothing, or a delimiter of another kind: check that every `(`, `[` and `{` before it is closed by its own kind");
        }
        Some('"') => {
            sink.error(span, "unterminated string literal");
        }
        Some('/') if second == Some('*') => {
            sink.error(span, "unterminated block comment")
                .add_help("close it with `*/`");
        }
        Some(c) if c.is_ascii_digit() => {
            sink.error(span, "invalid number")
                .add_help("numbers are decimal, like `1`, `1.5` or `2e-3`");
        }
        Some(c) => {
            let d = sink.error(span, format!("unexpected character `{c}`"));
            if let Some(ascii) = ascii_for(c) {
                d.add_help(format!("write `{ascii}`"));
            } else {
                d.add_help(
                    "the language uses ASCII names, numbers, `+ - * / ^`, `( )`, `=`, `,` and `;`",
                );
            }
        }
    }
}

/// The ASCII spelling of a few look-alike characters pasted from typeset mathematics.
fn ascii_for(c: char) -> Option<&'static str> {
    Some(match c {
        '\u{2212}' | '\u{2013}' | '\u{2014}' => "-",
        '\u{00d7}' | '\u{00b7}' | '\u{22c5}' | '\u{2217}' => "*",
        '\u{00f7}' | '\u{2215}' => "/",
        '\u{00b2}' => "^2",
        '\u{00b3}' => "^3",
        '\u{221a}' => "sqrt(…)",
        _ => return None,
    })
}
