//! The lexer: proc-macro2's own (`TokenStream::from_str`), so that files and the macro share
//! one token language; this module only turns its one-bit `LexError` into a message that says
//! what is wrong at the position it points at.

use std::str::FromStr;

use proc_macro2::{Span, TokenStream};

use crate::diagnostic::{Diagnostic, NoteExt, Sink};

/// How many look-alike characters are replaced before the lexer gives up.
const MAX_REPAIRS: usize = 64;

/// Splits `src` into Rust tokens (comments dropped, `///` turned into `#[doc = "…"]`), or
/// reports why it cannot. proc-macro2 stops at the first lexer error; where that error is a
/// look-alike of an ASCII operator (`−`, `×`, `÷` pasted from typeset mathematics), it is
/// reported, replaced by the operator in place (columns stay the same) and lexing goes on, so
/// that the rest of the file is still checked. Other lexer errors end the compilation.
pub(crate) fn lex(src: &str, sink: &mut Sink) -> Option<TokenStream> {
    let mut text = src.to_owned();
    for _ in 0..MAX_REPAIRS {
        match TokenStream::from_str(&text) {
            Ok(tokens) => return Some(tokens),
            Err(err) => text = report(&text, err.span(), sink)?,
        }
    }
    None
}

/// Explains the lexer error at `span` from the character found there; returns the text with
/// that character replaced when it is a look-alike of an ASCII operator.
fn report(src: &str, span: Span, sink: &mut Sink) -> Option<String> {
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
        Some(c @ ('(' | '[' | '{' | ')' | ']' | '}')) if unbalanced(src, sink, span) => {
            let _ = c;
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
            let d = sink.error(
                span,
                format!("unexpected character {}", crate::diagnostic::shown_char(c)),
            );
            if let Some(ascii) = ascii_for(c) {
                d.add_help(format!("write `{ascii}`"));
                if let (1, Some(at)) = (
                    ascii.chars().count(),
                    byte_at(src, start.line, start.column),
                ) {
                    let mut repaired = src.to_owned();
                    repaired.replace_range(at..at + c.len_utf8(), ascii);
                    return Some(repaired);
                }
            } else {
                d.add_help(
                    "the language uses ASCII names, numbers, `+ - * / ^`, `( )`, `=`, `,` and `;`",
                );
            }
        }
    }
    None
}

/// The byte offset of the character at 1-based `line`, 0-based character `column`.
fn byte_at(src: &str, line: usize, column: usize) -> Option<usize> {
    let mut offset = 0;
    for (i, text) in src.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            return text.char_indices().nth(column).map(|(b, _)| offset + b);
        }
        offset += text.len();
    }
    None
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

/// Finds the delimiter that is not closed (or closed by the wrong kind) by scanning `src`
/// (skipping comments and strings), and reports it at its own position; `false` if the scan
/// finds nothing to say. proc-macro2 only tells where it gave up.
fn unbalanced(src: &str, sink: &mut Sink, span: Span) -> bool {
    let mut stack: Vec<(char, usize, usize)> = Vec::new();
    let (mut line, mut col) = (1usize, 1usize);
    let mut chars = src.chars().peekable();
    let mut block_depth = 0usize;
    let mut in_line_comment = false;
    let mut in_string = false;
    while let Some(c) = chars.next() {
        let here = (line, col);
        if c == '\n' {
            line += 1;
            col = 1;
            in_line_comment = false;
        } else {
            col += 1;
        }
        if in_line_comment {
            continue;
        }
        if block_depth > 0 {
            if c == '*' && chars.peek() == Some(&'/') {
                chars.next();
                col += 1;
                block_depth -= 1;
            } else if c == '/' && chars.peek() == Some(&'*') {
                chars.next();
                col += 1;
                block_depth += 1;
            }
            continue;
        }
        if in_string {
            if c == '\\' {
                if chars.next() == Some('\n') {
                    line += 1;
                    col = 1;
                } else {
                    col += 1;
                }
            } else if c == '"' {
                in_string = false;
            }
            continue;
        }
        match c {
            '/' if chars.peek() == Some(&'/') => in_line_comment = true,
            '/' if chars.peek() == Some(&'*') => {
                chars.next();
                col += 1;
                block_depth = 1;
            }
            '"' => in_string = true,
            '(' | '[' | '{' => stack.push((c, here.0, here.1)),
            ')' | ']' | '}' => {
                let open = match c {
                    ')' => '(',
                    ']' => '[',
                    _ => '{',
                };
                let opened_deeper = stack.iter().any(|&(o, _, _)| o == open);
                match stack.pop() {
                    Some((o, _, _)) if o == open => {}
                    // The innermost delimiter was never closed: `{ ( }`.
                    Some((o, l, k)) if opened_deeper => {
                        let file = sink_file(sink);
                        report_at(sink, span, l, k, format!("unclosed delimiter `{o}`")).add_note(
                            format!(
                                "`{c}` at {}:{}:{} closes it, but `{}` was expected",
                                file,
                                here.0,
                                here.1,
                                closing(o)
                            ),
                        );
                        return true;
                    }
                    // Nothing of this kind is open: a closing delimiter too many.
                    Some(_) | None => {
                        report_at(
                            sink,
                            span,
                            here.0,
                            here.1,
                            format!("unexpected closing delimiter `{c}`"),
                        )
                        .add_help(format!("no `{open}` before it is left open"));
                        return true;
                    }
                }
            }
            _ => {}
        }
    }
    match stack.pop() {
        Some((o, l, k)) => {
            report_at(sink, span, l, k, format!("unclosed delimiter `{o}`")).add_help(format!(
                "expected a matching `{}` before the end of the file",
                closing(o)
            ));
            true
        }
        None => false,
    }
}

fn closing(open: char) -> char {
    match open {
        '(' => ')',
        '[' => ']',
        _ => '}',
    }
}

fn sink_file(sink: &Sink) -> String {
    sink.file().to_owned()
}

/// An error at `line:column` (the lexer's span is elsewhere: spans cannot be made at will).
fn report_at(
    sink: &mut Sink,
    span: Span,
    line: usize,
    column: usize,
    message: String,
) -> &mut Diagnostic {
    let mut d = Diagnostic::error(span, sink.file(), message);
    d.line = line;
    d.column = column;
    d.width = 1;
    sink.push(d)
}
