//! Grids inside terrain expressions (`grid dem = "site.tif";` … `dem(x - 10, 2 * y)`):
//! through the parser, the differentiation (the spline's own derivatives, the chain rule for
//! the rest), the interpreter, the reference evaluator and the emitted Rust.

use std::sync::Arc;

use nalgebra::Vector3;
use tumbleweed_codegen::diff::derivatives;
use tumbleweed_codegen::emit::{emit_to_string, EmitOptions};
use tumbleweed_codegen::eval::evaluate_with_grids;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_codegen::sexpr;
use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, SharedCoefficients, SharedSpline};
use tumbleweed_runtime::{Surface, SurfaceParams};

/// A 14 × 11 grid at 3 m × 2 m spacing of a smooth, non-separable relief.
fn spline() -> SharedSpline {
    let (nx, ny) = (14, 11);
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| {
            let (x, y) = ((k % nx) as f64 * 3.0, (k / nx) as f64 * 2.0);
            2.0 * (0.11 * x).sin() * (0.17 * y).cos() + 0.01 * x * y
        })
        .collect();
    fit_in_place(&mut c, nx, ny);
    BicubicSpline::new(nx, ny, 3.0, 2.0, SharedCoefficients(Arc::new(c))).expect("valid grid")
}

const SITE: &str = r#"
/// Real ground with an analytic mound on it.
surface Site {
    grid dem = "site.tif";
    param relief = 0.5;
    param x0 = 10;
    let mound = 0.3 * exp(-((x - 20)^2 + (y - 6)^2) / 16);
    f = z - relief * dem(x - x0, 2 * y) - mound;
}
"#;

fn site() -> tumbleweed_codegen::ir::SurfaceIr {
    let compiled = tumbleweed_codegen::compile(SITE, "site.surf").expect("compiles");
    assert!(compiled.warnings.is_empty(), "{:?}", compiled.warnings);
    compiled.surfaces.into_iter().next().expect("one surface")
}

/// f, ∇f, H by hand: the spline's values and the chain rule `u = x − x0`, `v = 2y`.
fn by_hand(h: &SharedSpline, p: Vector3<f64>, relief: f64, x0: f64) -> [f64; 10] {
    let e = h.eval(p.x - x0, 2.0 * p.y);
    let (dx, dy) = (p.x - 20.0, p.y - 6.0);
    let m = 0.3 * (-(dx * dx + dy * dy) / 16.0).exp();
    let (mx, my) = (-m * dx / 8.0, -m * dy / 8.0);
    let mxx = -m / 8.0 - mx * dx / 8.0;
    let myy = -m / 8.0 - my * dy / 8.0;
    let mxy = -mx * dy / 8.0;
    [
        p.z - relief * e.h - m,
        -relief * e.hx - mx,
        -relief * 2.0 * e.hy - my,
        1.0,
        -relief * e.hxx - mxx,
        -relief * 2.0 * e.hxy - mxy,
        0.0,
        -relief * 4.0 * e.hyy - myy,
        0.0,
        0.0,
    ]
}

fn points() -> Vec<Vector3<f64>> {
    // Inside the domain: x − 10 ∈ [0, 39], 2y ∈ [0, 20].
    (0..200)
        .map(|k| {
            let t = k as f64;
            Vector3::new(
                10.2 + (t * 0.618_034).fract() * 38.5,
                0.05 + (t * 0.414_214).fract() * 9.9,
                (t * 0.3).sin(),
            )
        })
        .collect()
}

#[test]
fn interpreted_grid_terms_follow_the_chain_rule() {
    let ir = site();
    assert_eq!(ir.grids.len(), 1);
    assert_eq!(
        (ir.grids[0].name.as_str(), ir.grids[0].path.as_str()),
        ("dem", "site.tif")
    );
    let h = spline();
    let s = InterpretedSurface::with_grids(&ir, vec![h.clone()]);
    for p in points() {
        let e = s.eval(&p);
        let want = by_hand(&h, p, 0.5, 10.0);
        let got = [
            e.f,
            e.grad.x,
            e.grad.y,
            e.grad.z,
            e.hessian[(0, 0)],
            e.hessian[(0, 1)],
            e.hessian[(0, 2)],
            e.hessian[(1, 1)],
            e.hessian[(1, 2)],
            e.hessian[(2, 2)],
        ];
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
                "output {k} at {p:?}: {g} vs {w}"
            );
        }
        assert_eq!(s.value(&p), e.f);
        assert_eq!(e.hessian[(1, 0)], e.hessian[(0, 1)]);
    }
}

/// ∇f and H against central differences of `value` and of ∇f.
#[test]
fn grid_derivatives_match_finite_differences() {
    let h = spline();
    let s = InterpretedSurface::with_grids(&site(), vec![h]);
    let step = 1e-5;
    for p in points().into_iter().step_by(7) {
        let e = s.eval(&p);
        for i in 0..3 {
            let mut d = Vector3::zeros();
            d[i] = step;
            let fd = (s.value(&(p + d)) - s.value(&(p - d))) / (2.0 * step);
            assert!(
                (fd - e.grad[i]).abs() < 1e-8,
                "∂f/∂{i} at {p:?}: {fd} vs {}",
                e.grad[i]
            );
            let fd_row = (s.eval(&(p + d)).grad - s.eval(&(p - d)).grad) / (2.0 * step);
            for j in 0..3 {
                assert!(
                    (fd_row[j] - e.hessian[(i, j)]).abs() < 1e-6,
                    "H[{i}{j}] at {p:?}: {} vs {}",
                    fd_row[j],
                    e.hessian[(i, j)]
                );
            }
        }
    }
}

/// The domain is where the grid is: `x − x0 ∈ [0, 39]`, `2y ∈ [0, 20]`, and it follows `x0`.
#[test]
fn the_domain_is_the_box_the_grid_covers() {
    let mut s = InterpretedSurface::with_grids(&site(), vec![spline()]);
    let d = s.domain().expect("a grid surface has a domain");
    assert_eq!(
        (d.x_min, d.x_max, d.y_min, d.y_max),
        (10.0, 49.0, 0.0, 10.0)
    );
    let i = s.param_index("x0").expect("x0 is a param");
    s.set_param_value(i, -5.0);
    let d = s.domain().expect("domain");
    assert_eq!((d.x_min, d.x_max), (-5.0, 34.0));
    // A surface without grids has none.
    let plain = tumbleweed_codegen::compile("surface P { f = z - x; }", "p.surf").unwrap();
    assert!(InterpretedSurface::new(&plain.surfaces[0])
        .domain()
        .is_none());
}

/// A surface whose grids were not given evaluates to NaN, never to a number.
#[test]
fn a_missing_grid_is_nan() {
    let s = InterpretedSurface::new(&site());
    let e = s.eval(&Vector3::new(20.0, 3.0, 0.0));
    assert!(e.f.is_nan() && e.grad.x.is_nan());
}

/// The reference evaluator, the S-expression round trip and the differentiation agree with
/// the interpreter; a third derivative through a grid is NaN.
#[test]
fn graph_level_agreement() {
    let ir = site();
    let h = spline();
    let mut g = ir.graph.clone();
    let d = derivatives(&mut g, ir.f);
    let s = InterpretedSurface::with_grids(&ir, vec![h.clone()]);
    let grids = [h];
    for p in points().into_iter().step_by(11) {
        let v = evaluate_with_grids(&g, [p.x, p.y, p.z], &[0.5, 10.0], &grids);
        let e = s.eval(&p);
        assert!((v[d.grad[0].index()] - e.grad.x).abs() < 1e-12);
        assert!((v[d.hessian[3].index()] - e.hessian[(1, 1)]).abs() < 1e-11);
    }
    let text = sexpr::to_sexpr(&g, d.grad[0]);
    assert!(text.contains("grid0_x"), "{text}");
    let mut g2 = tumbleweed_codegen::graph::Graph::new();
    let id = sexpr::parse(&mut g2, &text).expect("round trip");
    assert_eq!(sexpr::to_sexpr(&g2, id), text);
    let third = sexpr::parse(&mut g2, "(d x (grid0_xx x y))").expect("parses");
    let v = evaluate_with_grids(&g2, [1.0, 1.0, 0.0], &[], &grids);
    assert!(v[third.index()].is_nan());
}

/// The interpreter knows a height field as the emitter does: the grid expression `Site` is one
/// (`Surface::HEIGHT_FIELD` on its height-field form), a surface with z in its Hessian is not.
#[test]
fn interpreted_height_fields_are_known() {
    let site = InterpretedSurface::with_grids(&site(), vec![spline()]);
    let hf = site
        .into_height_field()
        .expect("z − relief·dem(…) − mound is a height field");
    const { assert!(<tumbleweed_codegen::interp::InterpretedHeightField as Surface<f64>>::HEIGHT_FIELD) };
    let p = Vector3::new(21.0, 4.5, 0.3);
    assert_eq!(hf.eval(&p), hf.surface().eval(&p));
    let bowl = tumbleweed_codegen::compile("surface Bowl { f = x^2 + y^2 + z^2 - 1; }", "b.surf")
        .expect("compiles");
    let bowl = InterpretedSurface::new(&bowl.surfaces[0]);
    assert!(bowl.into_height_field().is_err(), "z² is not z − h(x, y)");
}

/// The emitted Rust parses, holds the grid as a field, calls the spline once per call, and
/// says the surface is a height field.
#[test]
fn the_emitted_code_owns_its_grid() {
    let text = emit_to_string(&[site()], &EmitOptions::default());
    assert!(syn::parse_file(&text).is_ok());
    assert!(text.contains("pub struct Site<T, C>"), "{text}");
    assert!(
        text.contains("pub dem: ::tumbleweed_runtime::terrain::BicubicSpline<T, C>"),
        "{text}"
    );
    assert!(text.contains("pub fn load<E>"), "{text}");
    assert_eq!(text.matches("self.dem.eval(").count(), 1, "{text}");
    assert_eq!(text.matches("self.dem.value(").count(), 1, "{text}");
    assert!(text.contains("fn domain("), "{text}");
    // f = z − relief·dem(…) − mound: a height field (∂f/∂z = 1, no z in H), so the dynamics
    // takes its 2 × 2 path (`Surface::HEIGHT_FIELD`).
    assert!(text.contains("const HEIGHT_FIELD: bool = true;"), "{text}");
}
