//! Sample surfaces built without the front end (from S-expressions), so that the back end's
//! emitted code can be snapshot, compiled and run on its own. Crater and wavefield are
//! SPEC.md section 7's; `Sampler` uses every function of the language.

use tumbleweed_codegen::graph::Graph;
use tumbleweed_codegen::ir::{ParamDef, SurfaceIr};
use tumbleweed_codegen::sexpr::parse;

fn surface(name: &str, doc: &str, params: &[(&str, f64)], source: &str, sexpr: &str) -> SurfaceIr {
    let mut graph = Graph::new();
    let f = parse(&mut graph, sexpr).unwrap_or_else(|e| panic!("sample {name}: {e}"));
    SurfaceIr {
        name: name.into(),
        doc: doc.into(),
        params: params
            .iter()
            .map(|&(n, d)| ParamDef {
                name: n.into(),
                default: d,
            })
            .collect(),
        grids: Vec::new(),
        source: source.into(),
        graph,
        f,
    }
}

/// `blend(s, centre, width) = 0.5 (1 + tanh((s − centre) / width))` as an S-expression.
fn blend(s: &str, centre: &str, width: &str) -> String {
    format!("(* 0.5 (+ 1 (tanh (/ (- {s} {centre}) {width}))))")
}

/// The sample surfaces, in snapshot order.
pub fn samples() -> Vec<SurfaceIr> {
    let g1 = "(/ (- 40 x) 3)";
    let g2 = "(/ (+ (sin (/ x 2)) (sin (* 2 y))) 4)";
    let h1 = blend("x", "40", "8");
    let h2 = blend("x", "80", "8");
    let wavefield = format!("(- (- z (* (- 1 {h1}) {g1})) (* (- {h1} {h2}) {g2}))");
    vec![
        surface(
            "Crater",
            "Martian crater (paper, section 4.1).",
            &[("depth", 1.5), ("radius", 30.0)],
            "f = z + exp(depth * (1 - (x / radius)^2 - (y / radius)^2));",
            "(+ z (exp (* p0 (- (- 1 (^ (/ x p1) 2)) (^ (/ y p1) 2)))))",
        ),
        surface(
            "WaveField",
            "Hill that runs into a wave field (paper, section 4.2).",
            &[],
            "let g1 = (40 - x) / 3;\nlet g2 = (sin(x / 2) + sin(2 * y)) / 4;\nlet h1 = blend(x, 40, 8);\nlet h2 = blend(x, 80, 8);\nf = z - (1 - h1) * g1 - (h1 - h2) * g2;",
            &wavefield,
        ),
        surface("Plane", "The plane z = 0.", &[], "f = z;", "z"),
        surface(
            "Sampler",
            "Every function of the language, for the back end's tests.",
            &[("a", 0.5), ("b", -2.0)],
            "f = z + a ln(2 + x^2) + sqrt(1 + y^2) + sin(x) cos(x) + tan(x / 5) + tanh(b x)\n    + atan(y) + asin(x / 10) + acos(y / 10) + sinh(x / 4) + cosh(x / 4)\n    + (2 + y^2)^1.5 + 1 / (1 + x^2)^2 + x^5 y / 100 + exp(-y^2) + (1 + x^2)^b;",
            "(+ (+ (+ (+ (+ (+ (+ z (* p0 (ln (+ 2 (^ x 2))))) (sqrt (+ 1 (^ y 2)))) \
             (+ (* (sin x) (cos x)) (tan (/ x 5)))) (+ (tanh (* p1 x)) (atan y))) \
             (+ (+ (asin (/ x 10)) (acos (/ y 10))) (+ (sinh (/ x 4)) (cosh (/ x 4))))) \
             (+ (^ (+ 2 (^ y 2)) 1.5) (/ 1 (^ (+ 1 (^ x 2)) 2)))) \
             (+ (+ (/ (* (^ x 5) y) 100) (exp (- (^ y 2)))) (^ (+ 1 (^ x 2)) p1)))",
        ),
    ]
}
