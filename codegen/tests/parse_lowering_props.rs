//! Property test: random well-formed expressions, written as text, compile, and the lowered
//! graph has the value the text means — computed here by an independent evaluator over the
//! parser's syntax tree, with the language's precedence and its `powi`/`powf`/`e^u` rules.

use proptest::prelude::*;
use tumbleweed_codegen::ast::{BinOp, Expr, Item, Stmt};
use tumbleweed_codegen::eval::evaluate;
use tumbleweed_codegen::{compile, parse_only};

/// Random expression text over x, y, z, small numbers and well-conditioned functions.
/// Parentheses are added at random, so precedence and associativity are exercised.
fn expr_text() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("x".to_owned()),
        Just("y".to_owned()),
        Just("z".to_owned()),
        Just("pi".to_owned()),
        Just("e".to_owned()),
        (1u32..5).prop_map(|n| n.to_string()),
        (1u32..40).prop_map(|n| format!("{}.{}", n / 10, n % 10)),
    ];
    leaf.prop_recursive(5, 40, 3, |inner| {
        prop_oneof![
            (
                inner.clone(),
                prop::sample::select(vec!["+", "-", "*"]),
                inner.clone()
            )
                .prop_map(|(a, op, b)| format!("{a} {op} {b}")),
            // Division by something bounded away from zero.
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("{a} / (2 + sin({b}))")),
            (inner.clone(), 0u32..4).prop_map(|(a, n)| format!("({a})^{n}")),
            (inner.clone(), 1u32..3).prop_map(|(a, n)| format!("(2 + sin({a}))^-{n}")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("(1 + ({a})^2)^0.5")),
            inner.clone().prop_map(|a| format!("e^(sin({a}))")),
            (
                prop::sample::select(vec!["sin", "cos", "tanh", "atan"]),
                inner.clone()
            )
                .prop_map(|(f, a)| format!("{f}({a})")),
            inner.clone().prop_map(|a| format!("ln(2 + cos({a}))")),
            inner.clone().prop_map(|a| format!("sqrt(1 + ({a})^2)")),
            inner.clone().prop_map(|a| format!("exp(-({a})^2)")),
            inner.prop_map(|a| format!("({a})")),
        ]
    })
}

/// The value of `e` at `p` and the largest magnitude of any subexpression (for the
/// tolerance), or `None` where something is not finite.
fn eval_ast(e: &Expr, p: [f64; 3], max: &mut f64) -> Option<f64> {
    let v = match e {
        Expr::Num { value, .. } => *value,
        Expr::Name(n) => match n.text.as_str() {
            "x" => p[0],
            "y" => p[1],
            "z" => p[2],
            "pi" => std::f64::consts::PI,
            "e" => std::f64::consts::E,
            other => panic!("unexpected name {other}"),
        },
        Expr::Neg { operand, .. } => -eval_ast(operand, p, max)?,
        Expr::Paren { inner, .. } => eval_ast(inner, p, max)?,
        Expr::Binary { op, lhs, rhs, .. } => {
            let exponent = integer_exponent(rhs);
            let a = eval_ast(lhs, p, max)?;
            let b = eval_ast(rhs, p, max)?;
            match op {
                BinOp::Add => a + b,
                BinOp::Sub => a - b,
                BinOp::Mul => a * b,
                BinOp::Div => a / b,
                BinOp::Pow => match exponent {
                    Some(n) => a.powi(n),
                    None => a.powf(b),
                },
            }
        }
        Expr::Call { name, args, .. } => {
            let a = eval_ast(&args[0], p, max)?;
            match name.text.as_str() {
                "sin" => a.sin(),
                "cos" => a.cos(),
                "tanh" => a.tanh(),
                "atan" => a.atan(),
                "ln" => a.ln(),
                "sqrt" => a.sqrt(),
                "exp" => a.exp(),
                other => panic!("unexpected function {other}"),
            }
        }
        Expr::Error(_) => return None,
    };
    *max = max.max(v.abs());
    v.is_finite().then_some(v)
}

/// `n` for an integer literal exponent, possibly negated or parenthesised.
fn integer_exponent(e: &Expr) -> Option<i32> {
    match e {
        Expr::Num { integer, .. } => *integer,
        Expr::Neg { operand, .. } => integer_exponent(operand).map(|n| -n),
        Expr::Paren { inner, .. } => integer_exponent(inner),
        _ => None,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn lowering_means_what_the_text_says(
        text in expr_text(),
        p in prop::array::uniform3(-2.0f64..2.0),
    ) {
        let src = format!("surface S {{ f = z + {text}; }}");
        let compiled = match compile(&src, "prop.surf") {
            Ok(c) => c,
            // `z + -z` simplifies to a constant: rightly an error (f depends on nothing).
            Err(e) if e.0.len() == 1 && e.0[0].message.contains("does not depend on x, y or z") => {
                return Ok(());
            }
            Err(e) => panic!("{}", e.render(&src)),
        };
        let ir = &compiled.surfaces[0];
        let got = evaluate(&ir.graph, p, &[])[ir.f.index()];

        let file = parse_only(&src, "prop.surf").expect("it compiled, so it parses");
        let Item::Surface(s) = &file.items[0] else { panic!("a surface") };
        let Stmt::F { value, .. } = &s.stmts[0] else { panic!("f") };
        let mut max = 0.0;
        if let Some(want) = eval_ast(value, p, &mut max) {
            // The simplifier may reassociate and fold; each step adds a few ulps of the
            // largest intermediate magnitude, amplified at most by the well-conditioned
            // functions used here.
            let tol = 1e-12 * max.max(1.0);
            prop_assert!((got - want).abs() <= tol, "{text} at {p:?}: graph {got}, text {want}");
        }
    }
}
