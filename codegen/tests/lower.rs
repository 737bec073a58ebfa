//! Lowering gives the graph the language means: values of compiled `f`s against the same
//! formulas written in Rust (via the back end's reference evaluator), at a few points.

use tumbleweed_codegen::compile;
use tumbleweed_codegen::eval::evaluate;
use tumbleweed_codegen::graph::{Func, Node};
use tumbleweed_codegen::ir::SurfaceIr;

fn surface(src: &str) -> SurfaceIr {
    let mut c = compile(src, "t.surf").unwrap_or_else(|e| panic!("{}", e.render(src)));
    assert_eq!(c.surfaces.len(), 1);
    c.surfaces.remove(0)
}

fn f_at(s: &SurfaceIr, p: [f64; 3], params: &[f64]) -> f64 {
    evaluate(&s.graph, p, params)[s.f.index()]
}

/// Relative agreement to a few ulps: the graph may reassociate the formula's operations.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1.0)
}

const POINTS: [[f64; 3]; 4] = [
    [0.3, -1.2, 0.7],
    [-40.0, 40.0, 1.0],
    [12.5, 3.0, -2.0],
    [81.0, -0.5, 0.25],
];

#[test]
fn precedence_reaches_the_graph() {
    for (expr, rust) in [
        ("-x^2", (|x: f64, _y: f64| -(x * x)) as fn(f64, f64) -> f64),
        ("2^3^2 + x", |x, _| 512.0 + x),
        ("3*x^2", |x, _| 3.0 * x * x),
        ("x^-2", |x, _| 1.0 / (x * x)),
        ("e^x", |x, _| x.exp()),
        ("pi * y", |_, y| std::f64::consts::PI * y),
        ("x - y - 1", |x, y| x - y - 1.0),
        ("x / y / 2", |x, y| x / y / 2.0),
        ("(x^2 + y^2)^0.5", |x, y| (x * x + y * y).sqrt()),
    ] {
        let s = surface(&format!("surface S {{ f = z + {expr}; }}"));
        for p in POINTS {
            let want = p[2] + rust(p[0], p[1]);
            let got = f_at(&s, p, &[]);
            assert!(close(got, want), "{expr} at {p:?}: {got} != {want}");
        }
    }
}

#[test]
fn crater_with_params() {
    let s = surface(
        "/// Crater.\nsurface Crater {\n param depth = 1.5;\n param radius = 30;\n \
         f = z + exp(depth * (1 - (x / radius)^2 - (y / radius)^2));\n}",
    );
    assert_eq!(s.name, "Crater");
    assert_eq!(s.doc, "Crater.");
    assert_eq!(
        s.params
            .iter()
            .map(|p| (p.name.as_str(), p.default))
            .collect::<Vec<_>>(),
        [("depth", 1.5), ("radius", 30.0)]
    );
    for params in [[1.5, 30.0], [0.5, 12.0]] {
        for p in POINTS {
            let (d, r) = (params[0], params[1]);
            let want = p[2] + (d * (1.0 - (p[0] / r).powi(2) - (p[1] / r).powi(2))).exp();
            assert!(close(f_at(&s, p, &params), want));
        }
    }
    // Params are nodes of their own (changeable at run time), never folded into constants.
    assert!(s.graph.nodes().contains(&Node::Param(0)));
    assert!(s.graph.nodes().contains(&Node::Param(1)));
}

#[test]
fn wavefield_fns_inlined_lets_in_any_order() {
    let s = surface(
        "fn blend(s, centre, width) = 0.5 * (1 + tanh((s - centre) / width));\n\
         surface WaveField {\n\
           f = z - (1 - h1) * g1 - (h1 - h2) * g2;\n\
           let h2 = blend(x, 80, 8);\n\
           let h1 = blend(x, 40, 8);\n\
           let g2 = (sin(x / 2) + sin(2 * y)) / 4;\n\
           let g1 = (40 - x) / 3;\n\
         }",
    );
    for p in POINTS {
        let (x, y, z) = (p[0], p[1], p[2]);
        let blend = |s: f64, c: f64, w: f64| 0.5 * (1.0 + ((s - c) / w).tanh());
        let (h1, h2) = (blend(x, 40.0, 8.0), blend(x, 80.0, 8.0));
        let g1 = (40.0 - x) / 3.0;
        let g2 = ((x / 2.0).sin() + (2.0 * y).sin()) / 4.0;
        let want = z - (1.0 - h1) * g1 - (h1 - h2) * g2;
        let got = f_at(&s, p, &[]);
        assert!(close(got, want), "{p:?}: {got} != {want}");
    }
    // The fn is inlined: tanh is called on two different arguments, no more.
    let tanh_calls = s
        .graph
        .nodes()
        .iter()
        .filter(|n| matches!(n, Node::Call(Func::Tanh, _)))
        .count();
    assert_eq!(tanh_calls, 2);
}

#[test]
fn integer_exponents_are_powi_others_powf() {
    let s = surface("surface S { param a = 1.5; f = z + y^a + x^(1/3) - x^7; }");
    let nodes = s.graph.nodes();
    assert!(
        nodes.iter().any(|n| matches!(n, Node::Powf(..))),
        "{nodes:?}"
    );
    assert!(!nodes.iter().any(|n| matches!(n, Node::Call(Func::Exp, _))));
    let s = surface("surface S { f = z + x^7; }");
    assert!(
        s.graph.nodes().iter().all(|n| !matches!(n, Node::Powf(..))),
        "{:?}",
        s.graph.nodes()
    );
    let s = surface("surface S { f = z + e^(x * y); }");
    assert!(s
        .graph
        .nodes()
        .iter()
        .any(|n| matches!(n, Node::Call(Func::Exp, _))));
}

#[test]
fn param_defaults_are_constant_expressions() {
    let s = surface(
        "surface Incline { param slope = -pi / 18; param a = -2; f = z + x * tan(slope) + a * y; }",
    );
    assert_eq!(s.params[0].default, -std::f64::consts::PI / 18.0);
    assert_eq!(s.params[1].default, -2.0);
}

#[test]
fn several_surfaces_share_fns() {
    let src =
        "fn bump(u) = exp(-u^2);\nsurface A { f = z - bump(x); }\nsurface B { f = z - bump(y); }";
    let c = compile(src, "t.surf").expect("compiles");
    assert_eq!(
        c.surfaces
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>(),
        ["A", "B"]
    );
    assert!(c.warnings.is_empty());
}
