//! Property tests over random expressions: simplification preserves the value, printing and
//! parsing give back the same graph, and differentiation agrees with num-dual.

mod common;

use common::*;
use proptest::prelude::*;
use tumbleweed_codegen::diff::derivatives;
use tumbleweed_codegen::eval::evaluate;
use tumbleweed_codegen::graph::Graph;
use tumbleweed_codegen::sexpr::{parse, to_sexpr};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// The simplified graph's value is within the reference's rounding-error bound (times 64:
    /// the simplified expression reassociates the same operations, each adding a few ulps of
    /// the same magnitudes) of the unsimplified tree's value, wherever every intermediate value
    /// of the reference is finite (the simplifier's documented assumption).
    #[test]
    fn simplification_preserves_value(e in expr(), (p, params) in point()) {
        let mut g = Graph::new();
        let id = build(&mut g, &e);
        let simplified = evaluate(&g, p, &params)[id.index()];
        let mut raw = Graph::new();
        let raw_id = build_raw(&mut raw, &e);
        let raw_value = evaluate(&raw, p, &params)[raw_id.index()];
        if let Some((reference, err)) = eval_bound(&e, &p, &params) {
            prop_assert_eq!(raw_value.to_bits(), reference.to_bits(), "raw graph = tree");
            prop_assert!(
                close(simplified, reference, 64.0, err, 1e-300),
                "{} -> {}: {} vs {} (bound {})",
                to_sexpr(&raw, raw_id), to_sexpr(&g, id), simplified, reference, err
            );
        }
    }

    /// Printing a simplified graph and parsing it into a fresh graph gives the same graph:
    /// the same printed form and the same number of nodes in the root's cone.
    #[test]
    fn print_then_parse_is_identity(e in expr()) {
        let mut g = Graph::new();
        let id = build(&mut g, &e);
        let text = to_sexpr(&g, id);
        let mut g2 = Graph::new();
        let id2 = parse(&mut g2, &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(to_sexpr(&g2, id2), text);
        prop_assert_eq!(g2.cone(&[id2]).len(), g.cone(&[id]).len());
    }

    /// Symbolic f, ∇f and H (reference-evaluated) equal num-dual's on the unsimplified graph.
    #[test]
    fn derivatives_agree_with_num_dual(e in expr(), (p, params) in point()) {
        let mut raw = Graph::new();
        let raw_id = build_raw(&mut raw, &e);
        let (f, grad, h) = dual_eval(&raw, raw_id, p, &params);
        let all = [f, grad[0], grad[1], grad[2], h[0][0], h[0][1], h[0][2], h[1][1], h[1][2], h[2][2]];
        // Only where the expression is well conditioned: finite everywhere, first-order
        // error bound small.
        if eval_bound(&e, &p, &params).is_none() || all.iter().any(|v| !v.is_finite()) {
            return Ok(());
        }
        let mut g = Graph::new();
        let id = build(&mut g, &e);
        let d = derivatives(&mut g, id);
        let values = evaluate(&g, p, &params);
        let scale = all.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (k, (&out, &expected)) in d.outputs().iter().zip(&all).enumerate() {
            let got = values[out.index()];
            prop_assert!(
                close(got, expected, 1e-9, scale, 0.0),
                "output {} of {}: {} vs {}", k, to_sexpr(&g, id), got, expected
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The interpreter's f, ∇f and H equal num-dual's second-order dual numbers evaluated over
    /// the unsimplified expression, where it is well conditioned.
    #[test]
    fn interpreter_equals_num_dual(e in expr(), (p, params) in point()) {
        use tumbleweed_codegen::interp::InterpretedSurface;
        use tumbleweed_codegen::ir::{ParamDef, SurfaceIr};
        use tumbleweed_runtime::{Surface, SurfaceParams};

        let mut raw = Graph::new();
        let raw_id = build_raw(&mut raw, &e);
        let (f, grad, h) = dual_eval(&raw, raw_id, p, &params);
        let expected = [f, grad[0], grad[1], grad[2], h[0][0], h[0][1], h[0][2], h[1][1], h[1][2], h[2][2]];
        if eval_bound(&e, &p, &params).is_none() || expected.iter().any(|v| !v.is_finite()) {
            return Ok(());
        }
        let mut graph = Graph::new();
        let f_id = build(&mut graph, &e);
        let ir = SurfaceIr {
            name: "Random".into(),
            doc: String::new(),
            params: (0..PARAMS).map(|i| ParamDef { name: format!("p{i}"), default: 0.0 }).collect(),
            grids: Vec::new(),
            source: to_sexpr(&graph, f_id),
            graph,
            f: f_id,
        };
        let mut s = InterpretedSurface::new(&ir);
        for (i, &v) in params.iter().enumerate() {
            s.set_param_value(i, v);
        }
        let r = s.eval(&nalgebra::Vector3::from(p));
        let hh = r.hessian;
        let got = [r.f, r.grad.x, r.grad.y, r.grad.z, hh[(0, 0)], hh[(0, 1)], hh[(0, 2)], hh[(1, 1)], hh[(1, 2)], hh[(2, 2)]];
        let scale = expected.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (k, (&a, &b)) in got.iter().zip(&expected).enumerate() {
            prop_assert!(close(a, b, 1e-9, scale, 0.0), "output {} of {}: {} vs {}", k, ir.source, a, b);
        }
        prop_assert_eq!(s.value(&nalgebra::Vector3::from(p)).to_bits(), r.f.to_bits());
    }
}
