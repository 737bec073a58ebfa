//! The parser: Rust tokens → [`ast::File`]. Items and statements here, expressions (with the
//! language's own precedence table) in [`expr`].
//!
//! Errors are reported to the [`Sink`] and the parser recovers at statement boundaries (`;`,
//! or the next `param`/`let`/`f =`) inside a surface, and at item boundaries (`surface`, `fn`,
//! doc comment) outside, so that every syntax error of a file is reported. A statement whose
//! expression is broken is kept, its value replaced by [`ast::Expr::Error`], so that its name
//! stays defined and later stages do not report a cascade of "unknown name" errors.

pub(crate) mod expr;
pub(crate) mod lex;
pub(crate) mod stream;

use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};

use crate::ast::{self, Expr, FnDef, Item, Name, Stmt, SurfaceDef};
use crate::diagnostic::{NoteExt, Sink};
use crate::sema::suggest;
use stream::{nested, run, PResult, Stream};

/// Parses a whole file (or macro input).
pub(crate) fn parse_file(tokens: TokenStream, sink: &mut Sink) -> ast::File {
    let end = tokens
        .clone()
        .into_iter()
        .last()
        .map_or_else(Span::call_site, |tt| tt.span());
    let mut file = ast::File::default();
    if let Some(span) = too_deep(&tokens) {
        sink.error(
            span,
            format!("delimiters nested too deeply (more than {MAX_NESTING} levels)"),
        )
        .add_help("split the expression into `let` bindings");
        return file;
    }
    let _ = run(sink, tokens, end, "end of input", |sink, s| {
        while !s.is_empty() {
            let doc = docs(sink, s);
            if s.is_empty() {
                break;
            }
            if s.peek_ident("surface") {
                if let Ok(item) = surface(sink, s, doc) {
                    file.items.push(Item::Surface(item));
                }
            } else if s.peek_ident("fn") {
                if let Ok(item) = function(sink, s) {
                    file.items.push(Item::Fn(item));
                }
            } else {
                let (span, found) = s.found();
                let d = sink.error(span, format!("expected `surface` or `fn`, found {found}"));
                if let Some(TokenTree::Ident(i)) = s.peek() {
                    if let Some(best) = suggest(&i.to_string(), ["surface", "fn"]) {
                        d.add_help(format!("did you mean `{best}`?"));
                    }
                }
                s.next();
                s.skip_item();
            }
        }
        Ok(())
    });
    file
}

/// How deep `( [ {` may nest. The expression parser has its own, smaller limit; this one
/// protects `syn`, whose token buffer recurses into every group before parsing starts.
const MAX_NESTING: usize = 128;

/// The first group nested deeper than [`MAX_NESTING`], found without recursion.
fn too_deep(tokens: &TokenStream) -> Option<Span> {
    let mut stack = vec![tokens.clone().into_iter()];
    while let Some(top) = stack.last_mut() {
        match top.next() {
            Some(TokenTree::Group(g)) => {
                if stack.len() > MAX_NESTING {
                    return Some(g.span_open());
                }
                stack.push(g.stream().into_iter());
            }
            Some(_) => {}
            None => {
                stack.pop();
            }
        }
    }
    None
}

/// Collects the `///` lines (`#[doc = "…"]`) before an item or a statement; skips `//!`.
fn docs(sink: &mut Sink, s: &Stream<'_>) -> String {
    let mut lines = Vec::new();
    while s.peek_punct('#') {
        let hash = s.next();
        let hash_span = hash.as_ref().map_or(s.end, TokenTree::span);
        // `//!` documents the file, not the next item.
        let inner = s.peek_punct('!');
        if inner {
            s.next();
        }
        match s.next() {
            Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => {
                match doc_text(g.stream()) {
                    Some(text) if !inner => lines.push(text),
                    Some(_) => {}
                    None => {
                        sink.error(g.span(), "attributes are not supported here")
                            .add_help("only `///` doc comments may stand before an item");
                    }
                }
            }
            _ => {
                sink.error(hash_span, "expected a doc comment, found `#`");
            }
        }
    }
    lines
        .iter()
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The text of `doc = "…"`.
fn doc_text(tokens: TokenStream) -> Option<String> {
    let mut it = tokens.into_iter();
    match (it.next(), it.next(), it.next(), it.next()) {
        (
            Some(TokenTree::Ident(i)),
            Some(TokenTree::Punct(p)),
            Some(TokenTree::Literal(l)),
            None,
        ) if i == "doc" && p.as_char() == '=' => match syn::Lit::new(l) {
            syn::Lit::Str(s) => Some(s.value()),
            _ => None,
        },
        _ => None,
    }
}

/// A name after `what` (`surface`, `fn`, `let`, `param`).
fn name(sink: &mut Sink, s: &Stream<'_>, what: &str) -> PResult<Name> {
    match s.peek() {
        Some(TokenTree::Ident(i)) if i.to_string().starts_with("r#") => {
            s.next();
            sink.error(
                i.span(),
                format!("expected a name after `{what}`, found raw identifier `{i}`"),
            )
            .add_help("raw identifiers are not supported; choose a name that is not a keyword");
            Err(stream::Fail)
        }
        Some(TokenTree::Ident(i)) => {
            s.next();
            Ok(Name {
                text: i.to_string(),
                span: i.span(),
            })
        }
        _ => {
            let (span, found) = s.found();
            sink.error(
                span,
                format!("expected a name after `{what}`, found {found}"),
            );
            Err(stream::Fail)
        }
    }
}

/// Expects the punctuation `ch`.
fn punct(sink: &mut Sink, s: &Stream<'_>, ch: char) -> PResult<Span> {
    match s.peek() {
        Some(TokenTree::Punct(p)) if p.as_char() == ch => {
            s.next();
            Ok(p.span())
        }
        _ => {
            let (span, found) = s.found();
            sink.error(span, format!("expected `{ch}`, found {found}"));
            Err(stream::Fail)
        }
    }
}

/// `surface Name { statements }`, the keyword next.
fn surface(sink: &mut Sink, s: &Stream<'_>, doc: String) -> PResult<SurfaceDef> {
    let keyword = s.next().map_or(s.end, |tt| tt.span());
    let name = name(sink, s, "surface").inspect_err(|_| s.skip_item())?;
    let group = match s.peek() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
            s.next();
            g
        }
        _ => {
            let (span, found) = s.found();
            sink.error(
                span,
                format!("expected `{{` after `surface {}`, found {found}", name.text),
            );
            s.skip_item();
            return Err(stream::Fail);
        }
    };
    let stmts = nested(sink, &group, |sink, s| Ok(statements(sink, s)))?;
    Ok(SurfaceDef {
        source: body_source(&group),
        name,
        doc,
        stmts,
        keyword,
    })
}

/// The statements of a surface body, recovering after each broken one.
fn statements(sink: &mut Sink, s: &Stream<'_>) -> Vec<Stmt> {
    let mut stmts = Vec::new();
    while !s.is_empty() {
        let _ = docs(sink, s);
        if s.is_empty() {
            break;
        }
        if let Some(stmt) = statement(sink, s) {
            stmts.push(stmt);
        }
    }
    stmts
}

/// One statement; `None` if it is too broken to keep (the error is reported).
fn statement(sink: &mut Sink, s: &Stream<'_>) -> Option<Stmt> {
    let kw = match s.peek() {
        Some(TokenTree::Ident(i)) => i,
        _ => {
            let (span, found) = s.found();
            sink.error(
                span,
                format!("expected `param`, `let`, `grid` or `f`, found {found}"),
            );
            s.next();
            s.skip_statement();
            return None;
        }
    };
    let kw_text = kw.to_string();
    match kw_text.as_str() {
        "param" | "let" => {
            s.next();
            let name = match name(sink, s, &kw_text) {
                Ok(name) => name,
                Err(_) => {
                    s.skip_statement();
                    return None;
                }
            };
            let value = definition(sink, s);
            Some(if kw_text == "param" {
                Stmt::Param { name, value }
            } else {
                Stmt::Let { name, value }
            })
        }
        "grid" => {
            s.next();
            let name = match name(sink, s, "grid") {
                Ok(name) => name,
                Err(_) => {
                    s.skip_statement();
                    return None;
                }
            };
            grid_file(sink, s, name)
        }
        "f" => {
            s.next();
            let value = definition(sink, s);
            Some(Stmt::F {
                f: kw.span(),
                value,
            })
        }
        other => {
            let d = sink.error(
                kw.span(),
                format!("expected `param`, `let`, `grid` or `f`, found `{other}`"),
            );
            let is_eq = |tt: Option<TokenTree>| matches!(tt, Some(TokenTree::Punct(p)) if p.as_char() == '=');
            let best = suggest(other, ["param", "let"]);
            if is_eq(s.peek2()) {
                // `h = …;`: most likely a `let` without its keyword; kept as one, so that
                // the uses of `h` are not reported as unknown.
                d.add_help(format!("a binding is written `let {other} = …;`"));
                let name = Name {
                    text: other.to_owned(),
                    span: kw.span(),
                };
                s.next();
                let value = definition(sink, s);
                return Some(Stmt::Let { name, value });
            }
            if let Some(best) = best {
                // `lett g = …;`: a misspelt keyword; kept as the keyword it resembles.
                d.add_help(format!("did you mean `{best}`?"));
                s.next();
                if let Ok(name) = name(sink, s, &best) {
                    let value = definition(sink, s);
                    return Some(if best == "param" {
                        Stmt::Param { name, value }
                    } else {
                        Stmt::Let { name, value }
                    });
                }
                s.skip_statement();
                return None;
            }
            s.next();
            s.skip_statement();
            None
        }
    }
}

/// `= "file" ;` after `grid NAME`.
fn grid_file(sink: &mut Sink, s: &Stream<'_>, name: Name) -> Option<Stmt> {
    if punct(sink, s, '=').is_err() {
        s.skip_statement();
        return None;
    }
    let literal = match s.peek() {
        Some(TokenTree::Literal(l)) => match syn::Lit::new(l.clone()) {
            syn::Lit::Str(text) => Some((text.value(), l.span())),
            _ => None,
        },
        _ => None,
    };
    let Some((path, path_span)) = literal else {
        let (span, found) = s.found();
        sink.error(
            span,
            format!("expected the grid's file as a string, found {found}"),
        )
        .add_help(format!(
            "write `grid {} = \"site.tif\";` (a GeoTIFF or ESRI ASCII grid, relative to the .surf file)",
            name.text
        ));
        s.skip_statement();
        // Kept, so that the grid's calls are not reported as unknown functions.
        return Some(Stmt::Grid {
            name,
            path: String::new(),
            path_span: span,
        });
    };
    s.next();
    if path.is_empty() {
        sink.error(path_span, "the grid's file name is empty");
    }
    if s.peek_punct(';') {
        s.next();
    } else {
        let (span, found) = s.found();
        sink.error(span, format!("expected `;`, found {found}"));
        s.skip_statement();
    }
    Some(Stmt::Grid {
        name,
        path,
        path_span,
    })
}

/// `= expr ;` after the name of a statement. A broken expression becomes an error marker.
fn definition(sink: &mut Sink, s: &Stream<'_>) -> Expr {
    if punct(sink, s, '=').is_err() {
        let span = s.found().0;
        s.skip_statement();
        return expr::error_expr(span);
    }
    let value = match expr::expr(sink, s) {
        Ok(value) => value,
        Err(_) => {
            let span = s.found().0;
            s.skip_statement();
            return expr::error_expr(span);
        }
    };
    if s.peek_punct(';') {
        s.next();
        return value;
    }
    let (span, found) = s.found();
    if s.is_empty() || s.at_statement_start() {
        // A forgotten `;` at the end of a line: the statement itself is complete. Point at
        // where the `;` is missing, as rustc does.
        sink.error(value.last_span(), format!("expected `;`, found {found}"))
            .add_help("add `;` after this");
        value
    } else {
        let d = sink.error(span, format!("expected an operator or `;`, found {found}"));
        if matches!(
            s.peek(),
            Some(TokenTree::Ident(_) | TokenTree::Literal(_) | TokenTree::Group(_))
        ) {
            d.add_help("a product is written with `*`, like `2 * x`");
        }
        s.skip_statement();
        expr::error_expr(span)
    }
}

/// `fn name(a, b) = expr;`, the keyword next.
fn function(sink: &mut Sink, s: &Stream<'_>) -> PResult<FnDef> {
    s.next();
    let name = name(sink, s, "fn").inspect_err(|_| s.skip_item())?;
    let group = match s.peek() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis => {
            s.next();
            g
        }
        _ => {
            let (span, found) = s.found();
            sink.error(
                span,
                format!(
                    "expected `(` and the arguments of `fn {}`, found {found}",
                    name.text
                ),
            );
            s.skip_item();
            return Err(stream::Fail);
        }
    };
    let params = nested(sink, &group, |sink, s| {
        let mut params = Vec::new();
        while !s.is_empty() {
            params.push(self::name(
                sink,
                s,
                if params.is_empty() { "(" } else { "," },
            )?);
            if !s.is_empty() {
                punct(sink, s, ',')?;
            }
        }
        Ok(params)
    })
    .inspect_err(|_| s.skip_item())?;
    let body = definition(sink, s);
    Ok(FnDef { name, params, body })
}

/// The source text between the braces of a surface body, dedented, or the tokens printed
/// when the source text is not available.
fn body_source(group: &proc_macro2::Group) -> String {
    let text = match group.span().source_text() {
        Some(text) if text.len() >= 2 => text[1..text.len() - 1].to_owned(),
        _ => group.stream().to_string(),
    };
    dedent(&text)
}

/// Removes the indentation common to all non-blank lines, and blank lines at both ends.
fn dedent(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let indent = lines
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.len() - l.trim_start().len())
        .min()
        .unwrap_or(0);
    let body: Vec<&str> = lines
        .iter()
        .map(|l| {
            if l.len() >= indent && l.is_char_boundary(indent) {
                &l[indent..]
            } else {
                l.trim_start()
            }
        })
        .map(str::trim_end)
        .collect();
    body.join("\n").trim_matches('\n').to_owned()
}
