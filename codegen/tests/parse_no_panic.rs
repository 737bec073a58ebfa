//! No input may panic the compiler: arbitrary text, and token soups made of the language's
//! own pieces (which get much further into the parser and the checks than random bytes).

use proptest::prelude::*;
use tumbleweed_codegen::compile;

/// Pieces of the language, valid and invalid, to glue together at random.
fn piece() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "surface",
        "S",
        "T",
        "fn",
        "g",
        "(",
        ")",
        "{",
        "}",
        "[",
        "]",
        ",",
        ";",
        "=",
        "==",
        "param",
        "let",
        "f",
        "x",
        "y",
        "z",
        "pi",
        "e",
        "a",
        "b",
        "+",
        "-",
        "*",
        "/",
        "^",
        "**",
        "0",
        "1",
        "2",
        "1.5",
        "2e-3",
        "0x1",
        "1e999",
        "3000000000",
        "exp",
        "ln",
        "sqrt",
        "sin",
        "abs",
        "max",
        "blend",
        "///doc\n",
        "//c\n",
        "/*",
        "*/",
        "\"",
        "'",
        "#",
        "!",
        "−",
        "²",
        "π",
        "\n",
        " ",
        "type",
        "_",
    ])
}

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(piece(), 0..60).prop_map(|p| p.join(" "))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_text_does_not_panic(src in ".{0,200}") {
        let _ = compile(&src, "fuzz.surf");
    }

    /// The macro's path: tokens, and the outline of the stand-ins.
    #[test]
    fn token_soup_does_not_panic_in_the_macro_path(src in soup()) {
        if let Ok(tokens) = src.parse::<proc_macro2::TokenStream>() {
            let _ = tumbleweed_codegen::compile_tokens(tokens.clone(), "fuzz.rs");
            let _ = tumbleweed_codegen::outline_tokens(tokens);
        }
    }

    #[test]
    fn token_soup_does_not_panic(src in soup()) {
        match compile(&src, "fuzz.surf") {
            // Every failure carries at least one error, rendered without panicking.
            Err(e) => {
                prop_assert!(e.error_count() > 0);
                let _ = e.render(&src);
            }
            Ok(c) => prop_assert!(c.warnings.iter().all(|w| w.severity == tumbleweed_codegen::Severity::Warning)),
        }
    }

    /// A valid surface with one piece spliced in somewhere: near-misses of real files.
    #[test]
    fn near_misses_do_not_panic(at in 0usize..120, p in piece(), q in piece()) {
        let good = "surface Crater { param depth = 1.5; param radius = 30; \
                    f = z + exp(depth * (1 - (x / radius)^2 - (y / radius)^2)); }\n\
                    fn blend(s, c, w) = 0.5 * (1 + tanh((s - c) / w));";
        let mut cut = at.min(good.len());
        while !good.is_char_boundary(cut) { cut -= 1; }
        let src = format!("{}{p} {q}{}", &good[..cut], &good[cut..]);
        let _ = compile(&src, "fuzz.surf");
    }
}

/// Deep nesting of every kind is an error, not a stack overflow.
#[test]
fn deep_nesting_is_rejected() {
    for src in [
        format!(
            "surface S {{ f = z + {}x{}; }}",
            "(".repeat(5000),
            ")".repeat(5000)
        ),
        format!("surface S {{ f = z + {}x; }}", "-".repeat(5000)),
        format!("surface S {{ f = z + x{}; }}", "^2".repeat(5000)),
        format!("surface S {{ f = z + x{}; }}", " + 1".repeat(5000)),
        format!(
            "surface S {{ f = z + {}x{}; }}",
            "exp(".repeat(5000),
            ")".repeat(5000)
        ),
    ] {
        assert!(compile(&src, "deep.surf").is_err());
    }
}

/// A long chain of lets and of fns compiles (lets are ordered without recursion) or is
/// rejected with an error (fn chains have a limit), but never overflows the stack.
#[test]
fn long_chains() {
    let mut src = String::from("surface S {\n let l0 = x;\n");
    for i in 1..3000 {
        src.push_str(&format!(" let l{i} = l{} + 1;\n", i - 1));
    }
    src.push_str(" f = z + l2999;\n}\n");
    let compiled = compile(&src, "lets.surf").expect("a long chain of lets compiles");
    assert_eq!(compiled.surfaces.len(), 1);

    let mut src = String::from("fn g0(u) = u;\n");
    for i in 1..200 {
        src.push_str(&format!("fn g{i}(u) = g{}(u) + 1;\n", i - 1));
    }
    src.push_str("surface S { f = z + g199(x); }\n");
    let err = compile(&src, "fns.surf").expect_err("too long a fn chain");
    assert!(err.to_string().contains("nested `fn` calls"), "{err}");

    // The longest allowed chain, each body as tall as allowed: inlining is iterative, so
    // this lowers in a test thread's 2 MiB stack even without optimisations.
    let mut src = String::from("fn g0(u) = u;\n");
    for i in 1..32 {
        src.push_str(&format!(
            "fn g{i}(u) = g{}(u){};\n",
            i - 1,
            " + 1".repeat(250)
        ));
    }
    src.push_str("surface S { f = z + g31(x); }\n");
    let compiled = compile(&src, "tall.surf").expect("the longest allowed chain compiles");
    assert_eq!(compiled.surfaces.len(), 1);
}
