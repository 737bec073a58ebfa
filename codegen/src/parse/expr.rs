//! Expressions, by precedence climbing over the token stream (not `syn::Expr`: in Rust `^`
//! is XOR and binds looser than `*`, so `a*x^2` would mean `(a*x)^2`). From loosest to
//! tightest:
//!
//! ```text
//! expr     = term (("+" | "-") term)*          left-associative
//! term     = unary (("*" | "/") unary)*        left-associative
//! unary    = "-" unary | power
//! power    = atom ("^" exponent)?              right-associative: 2^3^2 = 2^9
//! exponent = "-" exponent | power              so x^-2 = x^(-2), -x^2 = -(x^2)
//! atom     = number | name | name "(" args ")" | "(" expr ")"
//! ```

use proc_macro2::{Delimiter, Literal, Span, TokenTree};

use super::stream::{nested, Fail, PResult, Stream};
use crate::ast::{BinOp, Expr, Name};
use crate::diagnostic::{NoteExt, Sink};

/// How deep parentheses, unary minus and exponents may nest; deeper input is rejected
/// rather than risking the stack.
const MAX_DEPTH: usize = 64;
/// How tall an expression tree may be (`1+1+…+1` is a tall tree without any nesting).
const MAX_HEIGHT: usize = 256;

/// The marker of a broken expression (see [`Expr::Error`]).
pub(crate) fn error_expr(span: Span) -> Expr {
    Expr::Error(span)
}

/// An expression, up to the first token that cannot continue it.
pub(crate) fn expr(sink: &mut Sink, s: &Stream<'_>) -> PResult<Expr> {
    sum(sink, s, 0).map(|(e, _)| e)
}

/// An expression and its height.
type Tall = (Expr, usize);

fn binary(sink: &mut Sink, op: BinOp, op_span: Span, lhs: Tall, rhs: Tall) -> PResult<Tall> {
    let height = lhs.1.max(rhs.1) + 1;
    if height > MAX_HEIGHT {
        sink.error(
            op_span,
            format!("expression too large (more than {MAX_HEIGHT} operators deep)"),
        )
        .add_help("split it into `let` bindings");
        return Err(Fail);
    }
    Ok((
        Expr::Binary {
            op,
            op_span,
            lhs: Box::new(lhs.0),
            rhs: Box::new(rhs.0),
        },
        height,
    ))
}

fn check_depth(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<()> {
    if depth > MAX_DEPTH {
        let (span, _) = s.found();
        sink.error(
            span,
            format!("expression nested too deeply (more than {MAX_DEPTH} levels)"),
        )
        .add_help("split it into `let` bindings");
        return Err(Fail);
    }
    Ok(())
}

/// The next token if it is one of the punctuations `ops`, consumed.
fn take_op(s: &Stream<'_>, ops: &[(char, BinOp)]) -> Option<(BinOp, Span)> {
    if let Some(TokenTree::Punct(p)) = s.peek() {
        if let Some(&(_, op)) = ops.iter().find(|(c, _)| *c == p.as_char()) {
            s.next();
            return Some((op, p.span()));
        }
    }
    None
}

fn sum(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<Tall> {
    let mut lhs = product(sink, s, depth)?;
    while let Some((op, span)) = take_op(s, &[('+', BinOp::Add), ('-', BinOp::Sub)]) {
        let rhs = product(sink, s, depth)?;
        lhs = binary(sink, op, span, lhs, rhs)?;
    }
    Ok(lhs)
}

fn product(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<Tall> {
    let mut lhs = unary(sink, s, depth)?;
    while let Some((op, span)) = take_op(s, &[('*', BinOp::Mul), ('/', BinOp::Div)]) {
        if op == BinOp::Mul && s.peek_punct('*') {
            sink.error(span, "`**` is not an operator")
                .add_help("powers are written with `^`, like `x^2`");
            return Err(Fail);
        }
        let rhs = unary(sink, s, depth)?;
        lhs = binary(sink, op, span, lhs, rhs)?;
    }
    Ok(lhs)
}

fn unary(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<Tall> {
    check_depth(sink, s, depth)?;
    if let Some(TokenTree::Punct(p)) = s.peek() {
        if p.as_char() == '-' {
            s.next();
            let (operand, h) = unary(sink, s, depth + 1)?;
            return Ok((
                Expr::Neg {
                    op: p.span(),
                    operand: Box::new(operand),
                },
                h + 1,
            ));
        }
    }
    power(sink, s, depth)
}

fn power(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<Tall> {
    let base = atom(sink, s, depth)?;
    match take_op(s, &[('^', BinOp::Pow)]) {
        Some((op, span)) => {
            // The exponent is a unary: `x^-2` is `x^(-2)`, and `2^3^2` is `2^(3^2)` through
            // `unary → power` (right-associative).
            let exponent = unary(sink, s, depth + 1)?;
            binary(sink, op, span, base, exponent)
        }
        None => Ok(base),
    }
}

fn atom(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<Tall> {
    match s.peek() {
        Some(TokenTree::Literal(lit)) => {
            s.next();
            number(sink, &lit).map(|e| (e, 1))
        }
        Some(TokenTree::Ident(ident)) if ident.to_string().starts_with("r#") => {
            sink.error(ident.span(), format!("unknown name `{ident}`"))
                .add_help("raw identifiers are not supported");
            Err(Fail)
        }
        Some(TokenTree::Ident(ident)) => {
            s.next();
            let name = Name {
                text: ident.to_string(),
                span: ident.span(),
            };
            match s.peek() {
                Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis => {
                    s.next();
                    let args = nested(sink, &g, |sink, s| arguments(sink, s, depth + 1))?;
                    let h = args.iter().map(|a| a.1).max().unwrap_or(0) + 1;
                    Ok((
                        Expr::Call {
                            name,
                            args: args.into_iter().map(|a| a.0).collect(),
                            parens: g.span(),
                            close: g.span_close(),
                        },
                        h,
                    ))
                }
                _ => Ok((Expr::Name(name), 1)),
            }
        }
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis => {
            s.next();
            check_depth(sink, s, depth + 1)?;
            let (inner, h) = nested(sink, &g, |sink, s| {
                if s.is_empty() {
                    sink.error(g.span(), "expected an expression inside `( )`");
                    return Err(Fail);
                }
                let inner = sum(sink, s, depth + 1)?;
                expect_end(sink, s, "`)`")?;
                Ok(inner)
            })?;
            Ok((
                Expr::Paren {
                    inner: Box::new(inner),
                    span: g.span(),
                    close: g.span_close(),
                },
                h,
            ))
        }
        _ => {
            let (span, found) = s.found();
            let d = sink.error(span, format!("expected an expression, found {found}"));
            match s.peek() {
                Some(TokenTree::Group(g)) if g.delimiter() != Delimiter::Parenthesis => {
                    d.add_help("group with parentheses `( )`");
                }
                Some(TokenTree::Punct(p)) if p.as_char() == '.' => {
                    d.add_help("numbers start with a digit, like `0.5`");
                }
                Some(TokenTree::Punct(p)) if p.as_char() == '+' => {
                    d.add_help("there is no unary `+`; leave it out");
                }
                _ => {}
            }
            Err(Fail)
        }
    }
}

/// The comma-separated arguments of a call (a trailing comma is allowed).
fn arguments(sink: &mut Sink, s: &Stream<'_>, depth: usize) -> PResult<Vec<Tall>> {
    check_depth(sink, s, depth)?;
    let mut args = Vec::new();
    while !s.is_empty() {
        args.push(sum(sink, s, depth)?);
        if s.peek_punct(',') {
            s.next();
        } else if !s.is_empty() {
            let (span, found) = s.found();
            let d = sink.error(span, format!("expected `,` or `)`, found {found}"));
            if matches!(
                s.peek(),
                Some(TokenTree::Ident(_) | TokenTree::Literal(_) | TokenTree::Group(_))
            ) {
                d.add_help("a product is written with `*`, like `2 * x`");
            }
            return Err(Fail);
        }
    }
    Ok(args)
}

/// Reports tokens left where the stream should end (`what` is its closing delimiter).
fn expect_end(sink: &mut Sink, s: &Stream<'_>, what: &str) -> PResult<()> {
    if s.is_empty() {
        return Ok(());
    }
    let (span, found) = s.found();
    let d = sink.error(
        span,
        format!("expected an operator or {what}, found {found}"),
    );
    if matches!(
        s.peek(),
        Some(TokenTree::Ident(_) | TokenTree::Literal(_) | TokenTree::Group(_))
    ) {
        d.add_help("a product is written with `*`, like `2 * x`");
    }
    Err(Fail)
}

/// A number literal: decimal digits with an optional fraction and exponent, no suffix.
fn number(sink: &mut Sink, lit: &Literal) -> PResult<Expr> {
    let text = lit.to_string();
    let span = lit.span();
    let plain = text.replace('_', "");
    let is_decimal = plain.starts_with(|c: char| c.is_ascii_digit())
        && plain
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
        && !plain.starts_with("0x");
    let value = if is_decimal {
        plain.parse::<f64>().ok()
    } else {
        None
    };
    let Some(value) = value else {
        let d = sink.error(span, format!("invalid number `{text}`"));
        let digits: String = text.chars().take_while(char::is_ascii_digit).collect();
        let rest = &text[digits.len()..];
        if text.starts_with('"') || text.starts_with('\'') {
            d.message = format!(
                "expected an expression, found {}",
                super::stream::describe(&TokenTree::Literal(lit.clone()))
            );
        } else if !digits.is_empty()
            && rest.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && !(digits == "0" && rest.starts_with(['x', 'o', 'b']))
        {
            d.add_help(format!(
                "a product is written with `*`, like `{digits} * {rest}`"
            ));
        } else {
            d.add_help("numbers are decimal, like `1`, `1.5` or `2e-3`");
        }
        return Err(Fail);
    };
    if !value.is_finite() {
        sink.error(span, format!("number `{text}` is too large for an f64"));
        return Err(Fail);
    }
    let integer = if plain.chars().all(|c| c.is_ascii_digit()) {
        plain.parse::<i32>().ok()
    } else {
        None
    };
    Ok(Expr::Num {
        value,
        integer,
        span,
    })
}
