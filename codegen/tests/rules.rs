//! One-line tests of the simplification rules and of the derivative of every node and function:
//! each input is parsed through the simplifying builder and printed back.

use tumbleweed_codegen::sexpr::normalize;

fn check(cases: &[(&str, &str)]) {
    let mut failures = Vec::new();
    for &(input, expected) in cases {
        match normalize(input) {
            Ok(got) if got == expected => {}
            Ok(got) => failures.push(format!("{input}: expected {expected}, got {got}")),
            Err(e) => failures.push(format!("{input}: {e}")),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn constant_folding() {
    check(&[
        ("(+ 2 3)", "5"),
        ("(- 2 3)", "-1"),
        ("(* 2 3)", "6"),
        ("(/ 3 2)", "1.5"),
        ("(- 2)", "-2"),
        ("(^ 2 10)", "1024"),
        ("(^ 4 0.5)", "2"),
        ("(exp 0)", "1"),
        ("(cos 0)", "1"),
        // Non-finite results stay in the graph, where the front end reports them.
        ("(/ 1 0)", "(/ 1 0)"),
        ("(ln 0)", "(ln 0)"),
        ("(sqrt -1)", "(sqrt -1)"),
        ("(^ 0 -1)", "(^ 0 -1)"),
    ]);
}

#[test]
fn neutral_and_absorbing_elements() {
    check(&[
        ("(+ x 0)", "x"),
        ("(+ 0 x)", "x"),
        ("(- x 0)", "x"),
        ("(- 0 x)", "(- x)"),
        ("(* x 1)", "x"),
        ("(* 1 x)", "x"),
        ("(* x -1)", "(- x)"),
        // Documented choice: x·0 → 0 (exact wherever x is finite).
        ("(* (exp x) 0)", "0"),
        ("(/ x 1)", "x"),
        ("(/ x -1)", "(- x)"),
        ("(/ x 4)", "(* 0.25 x)"),
        ("(/ x 0.5)", "(* 2 x)"),
        ("(/ x p0)", "(* (/ 1 p0) x)"),
        ("(/ (sin y) (* 2 p1))", "(* (sin y) (/ 0.5 p1))"),
        ("(/ 3 p0)", "(/ 3 p0)"),
        ("(/ x y)", "(/ x y)"),
    ]);
}

#[test]
fn cancellation_only_where_safe() {
    check(&[
        ("(- x x)", "0"),
        ("(- (sin x) (sin x))", "0"),
        ("(+ x x)", "(* 2 x)"),
        ("(+ (* 2 x) (* 3 x))", "(* 5 x)"),
        ("(- (* 2 x) x)", "x"),
        ("(- x (* 3 x))", "(* -2 x)"),
        ("(+ x (* -1 x))", "0"),
        // x / x → 1 only where x ≠ 0 is proved.
        ("(/ x x)", "(/ x x)"),
        ("(/ (exp x) (exp x))", "1"),
        ("(/ (cosh y) (cosh y))", "1"),
        ("(/ (+ 1 (^ x 2)) (+ 1 (^ x 2)))", "1"),
        (
            "(/ (+ -1 (^ x 2)) (+ -1 (^ x 2)))",
            "(/ (+ -1 (^ x 2)) (+ -1 (^ x 2)))",
        ),
        ("(/ 0 x)", "(/ 0 x)"),
        ("(/ 0 (exp x))", "0"),
        ("(/ (^ x 3) (^ x 2))", "(/ (^ x 3) (^ x 2))"),
        ("(/ (^ (exp x) 3) (exp x))", "(^ (exp x) 2)"),
    ]);
}

#[test]
fn signs() {
    check(&[
        ("(- (- x))", "x"),
        ("(- (- x y))", "(- y x)"),
        ("(- (* 3 x))", "(* -3 x)"),
        ("(+ x (- y))", "(- x y)"),
        ("(+ (- y) x)", "(- x y)"),
        ("(- x (- y))", "(+ x y)"),
        ("(- (- x) y)", "(- (+ x y))"),
        ("(* (- x) y)", "(- (* x y))"),
        ("(* (- x) (- y))", "(* x y)"),
        ("(/ (- x) y)", "(- (/ x y))"),
        ("(/ x (- y))", "(- (/ x y))"),
        ("(sin (- x))", "(- (sin x))"),
        ("(cos (- x))", "(cos x)"),
        ("(cosh (- x))", "(cosh x)"),
        ("(tanh (- x))", "(- (tanh x))"),
        ("(^ (- x) 2)", "(^ x 2)"),
        ("(^ (- x) 3)", "(- (^ x 3))"),
        ("(- x 3)", "(+ -3 x)"),
    ]);
}

#[test]
fn powers() {
    check(&[
        ("(^ x 1)", "x"),
        ("(^ x 0)", "1"),
        ("(^ (^ x 2) 3)", "(^ x 6)"),
        ("(^ (^ x -1) 2)", "(^ x -2)"),
        ("(* x x)", "(^ x 2)"),
        ("(* x (^ x 2))", "(^ x 3)"),
        ("(* (^ x 2) (^ x 3))", "(^ x 5)"),
        // x^-1 · x = 1 needs x ≠ 0.
        ("(* (^ x -1) x)", "(* x (^ x -1))"),
        ("(^ x 2.0)", "(^ x 2)"),
        ("(^ x 0.5)", "(sqrt x)"),
        ("(^ x 1.5)", "(^ x 1.5)"),
        ("(^ x y)", "(^ x y)"),
        ("(ln (exp x))", "x"),
    ]);
}

#[test]
fn collected_constants() {
    check(&[
        ("(* 2 (* 3 x))", "(* 6 x)"),
        ("(* (* x 2) 3)", "(* 6 x)"),
        ("(* (* 2 x) (* 3 y))", "(* 6 (* x y))"),
        ("(* (* 2 x) y)", "(* 2 (* x y))"),
        ("(+ 1 (+ 2 x))", "(+ 3 x)"),
        ("(- 1 (+ 2 x))", "(- -1 x)"),
        ("(+ 1 (- 2 x))", "(- 3 x)"),
        ("(* 2 (/ 3 x))", "(/ 6 x)"),
        ("(/ 6 (* 3 x))", "(/ 2 x)"),
        ("(/ (* 6 x) y)", "(* 6 (/ x y))"),
    ]);
}

#[test]
fn commutative_operands_share_one_node() {
    let mut g = tumbleweed_codegen::graph::Graph::new();
    let a = tumbleweed_codegen::sexpr::parse(&mut g, "(+ (sin x) (* y z))").unwrap();
    let b = tumbleweed_codegen::sexpr::parse(&mut g, "(+ (* z y) (sin x))").unwrap();
    assert_eq!(a, b);
    let c = tumbleweed_codegen::sexpr::parse(&mut g, "(* (* z y) (sin x))").unwrap();
    let d = tumbleweed_codegen::sexpr::parse(&mut g, "(* (sin x) (* y z))").unwrap();
    assert_eq!(c, d);
}

#[test]
fn derivatives_of_nodes() {
    check(&[
        ("(d x 3)", "0"),
        ("(d x p0)", "0"),
        ("(d x x)", "1"),
        ("(d x y)", "0"),
        ("(d x (+ x y))", "1"),
        ("(d x (- y x))", "-1"),
        ("(d x (- x))", "-1"),
        ("(d x (* x y))", "y"),
        ("(d x (* p0 x))", "p0"),
        ("(d x (/ 1 x))", "(/ (/ -1 x) x)"),
        ("(d x (/ y x))", "(- (/ (/ y x) x))"),
        ("(d x (/ x y))", "(/ 1 y)"),
        ("(d x (^ x 2))", "(* 2 x)"),
        ("(d x (^ x 3))", "(* 3 (^ x 2))"),
        ("(d x (^ x -1))", "(- (^ x -2))"),
        ("(d x (^ x 1.5))", "(* 1.5 (sqrt x))"),
        ("(d x (^ 2 x))", "(* 0.6931471805599453 (^ 2 x))"),
        ("(d x (^ x y))", "(* y (^ x (+ -1 y)))"),
        ("(d x (^ x x))", "(* (^ x x) (+ (/ x x) (ln x)))"),
    ]);
}

#[test]
fn derivatives_of_functions() {
    check(&[
        ("(d x (exp x))", "(exp x)"),
        ("(d x (exp (* 2 x)))", "(* 2 (exp (* 2 x)))"),
        ("(d x (ln x))", "(/ 1 x)"),
        ("(d x (sqrt x))", "(/ 0.5 (sqrt x))"),
        ("(d x (sin x))", "(cos x)"),
        ("(d x (cos x))", "(- (sin x))"),
        ("(d x (tan x))", "(+ 1 (^ (tan x) 2))"),
        ("(d x (tanh x))", "(- 1 (^ (tanh x) 2))"),
        ("(d x (sinh x))", "(cosh x)"),
        ("(d x (cosh x))", "(sinh x)"),
        ("(d x (atan x))", "(/ 1 (+ 1 (^ x 2)))"),
        ("(d x (asin x))", "(/ 1 (sqrt (- 1 (^ x 2))))"),
        ("(d x (acos x))", "(/ -1 (sqrt (- 1 (^ x 2))))"),
        (
            "(d x (d x (tanh x)))",
            "(* -2 (* (tanh x) (- 1 (^ (tanh x) 2))))",
        ),
        ("(d y (sin (* 2 y)))", "(* 2 (cos (* 2 y)))"),
    ]);
}
