//! The parser's precedence table and literals, printed fully parenthesised:
//! `^` binds tighter than unary minus, which binds tighter than `* /`, then `+ -`; `^` is
//! right-associative.

use tumbleweed_codegen::ast::{Expr, Item, Stmt};
use tumbleweed_codegen::parse_only;

/// The expression `src` as the parser reads it, as an s-expression.
fn parsed(src: &str) -> String {
    value(src).to_sexpr()
}

fn value(src: &str) -> Expr {
    let text = format!("surface S {{ f = {src}; }}");
    let file =
        parse_only(&text, "test.surf").unwrap_or_else(|e| panic!("{src}: {}", e.render(&text)));
    match &file.items[..] {
        [Item::Surface(s)] => match &s.stmts[..] {
            [Stmt::F { value, .. }] => value.clone(),
            other => panic!("{src}: statements {other:?}"),
        },
        other => panic!("{src}: items {other:?}"),
    }
}

#[test]
fn power_binds_tighter_than_unary_minus() {
    assert_eq!(parsed("-x^2"), "(neg (^ x 2))");
    assert_eq!(parsed("-2^2"), "(neg (^ 2 2))");
    assert_eq!(parsed("--x"), "(neg (neg x))");
}

#[test]
fn power_is_right_associative() {
    assert_eq!(parsed("2^3^2"), "(^ 2 (^ 3 2))");
    assert_eq!(parsed("(2^3)^2"), "(^ (^ 2 3) 2)");
}

#[test]
fn power_binds_tighter_than_products() {
    // In Rust `a*x^2` would be `(a*x) XOR 2`: the reason the parser has its own table.
    assert_eq!(parsed("a*x^2"), "(* a (^ x 2))");
    assert_eq!(parsed("a/x^2"), "(/ a (^ x 2))");
    assert_eq!(parsed("a + x^2"), "(+ a (^ x 2))");
}

#[test]
fn negative_exponents() {
    assert_eq!(parsed("x^-2"), "(^ x (neg 2))");
    assert_eq!(parsed("2^-x^2"), "(^ 2 (neg (^ x 2)))");
    assert_eq!(parsed("x^--1"), "(^ x (neg (neg 1)))");
}

#[test]
fn products_and_sums_are_left_associative() {
    assert_eq!(parsed("a - b - c"), "(- (- a b) c)");
    assert_eq!(parsed("a / b * c"), "(* (/ a b) c)");
    assert_eq!(parsed("a / b / c"), "(/ (/ a b) c)");
    assert_eq!(parsed("a + b * c"), "(+ a (* b c))");
    assert_eq!(parsed("-a * b"), "(* (neg a) b)");
    assert_eq!(parsed("a * -b"), "(* a (neg b))");
    assert_eq!(parsed("a - -b"), "(- a (neg b))");
}

#[test]
fn calls_and_parentheses() {
    assert_eq!(parsed("exp(-x^2 / 2)"), "(exp (/ (neg (^ x 2)) 2))");
    assert_eq!(parsed("(a + b)^2"), "(^ (+ a b) 2)");
    assert_eq!(parsed("blend(x, 40, 8,)"), "(blend x 40 8)");
    assert_eq!(
        parsed("z + exp(depth * (1 - (x / radius)^2 - (y / radius)^2))"),
        "(+ z (exp (* depth (- (- 1 (^ (/ x radius) 2)) (^ (/ y radius) 2)))))"
    );
}

#[test]
fn numbers() {
    let num = |src: &str| match value(src) {
        Expr::Num { value, integer, .. } => (value, integer),
        other => panic!("{src}: {other:?}"),
    };
    assert_eq!(num("30"), (30.0, Some(30)));
    assert_eq!(num("1.5"), (1.5, None));
    assert_eq!(num("2e-3"), (2e-3, None));
    assert_eq!(num("2E3"), (2000.0, None));
    assert_eq!(num("1_000"), (1000.0, Some(1000)));
    assert_eq!(num("2.0"), (2.0, None));
    // Too large for an i32 exponent: still a number, but not an integer exponent.
    assert_eq!(num("3000000000"), (3e9, None));
}

#[test]
fn doc_comments_and_source_are_kept() {
    let text = "//! A file of one surface.\n\n/// Martian crater\n/// (paper, 4.1).\nsurface Crater {\n    param depth = 1.5;\n    f = z + depth;\n}\n";
    let file = parse_only(text, "t.surf").expect("parses");
    let Item::Surface(s) = &file.items[0] else {
        panic!("not a surface")
    };
    assert_eq!(s.name.text, "Crater");
    assert_eq!(s.doc, "Martian crater\n(paper, 4.1).");
    assert_eq!(s.source, "param depth = 1.5;\nf = z + depth;");
}

#[test]
fn spans_give_line_and_column() {
    let text = "surface S {\n    f = z + radus;\n}\n";
    let err = tumbleweed_codegen::compile(text, "t.surf").expect_err("unknown name");
    let d = &err.0[0];
    assert_eq!((d.line, d.column, d.width), (2, 13, 5));
    let shown = err.to_string();
    assert!(shown.contains(" --> t.surf:2:13"), "{shown}");
    assert!(shown.contains("2 |     f = z + radus;"), "{shown}");
    assert!(shown.contains("  |             ^^^^^"), "{shown}");
}
