//! A grid inside a `surface!`: the generated type owns its spline (loaded at construction by
//! `load`), and agrees with the interpreter of the same text, for f64 and f32.

use std::sync::Arc;

use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, SharedCoefficients, SharedSpline};
use tumbleweed_runtime::{Surface, SurfaceParams};

tumbleweed_macros::surface! {
    /// Real ground with an analytic mound on it.
    surface Site {
        grid dem = "site.tif";
        param relief = 0.5;
        param x0 = 10;
        let mound = 0.3 * exp(-((x - 20)^2 + (y - 6)^2) / 16);
        f = z - relief * dem(x - x0, 2 * y) - mound;
    }
}

const SITE: &str = r#"
surface Site {
    grid dem = "site.tif";
    param relief = 0.5;
    param x0 = 10;
    let mound = 0.3 * exp(-((x - 20)^2 + (y - 6)^2) / 16);
    f = z - relief * dem(x - x0, 2 * y) - mound;
}
"#;

fn heights() -> (usize, usize, Vec<f64>) {
    let (nx, ny) = (14, 11);
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| {
            let (x, y) = ((k % nx) as f64 * 3.0, (k / nx) as f64 * 2.0);
            2.0 * (0.11 * x).sin() * (0.17 * y).cos() + 0.01 * x * y
        })
        .collect();
    fit_in_place(&mut c, nx, ny);
    (nx, ny, c)
}

fn spline() -> SharedSpline {
    let (nx, ny, c) = heights();
    BicubicSpline::new(nx, ny, 3.0, 2.0, SharedCoefficients(Arc::new(c))).expect("valid grid")
}

#[test]
fn compiled_and_interpreted_agree() {
    let mut files = Vec::new();
    let compiled = Site::<f64, SharedCoefficients>::load(|name, file| {
        files.push((name.to_owned(), file.to_owned()));
        Ok::<_, ()>(spline())
    })
    .expect("loads");
    assert_eq!(files, [("dem".to_owned(), "site.tif".to_owned())]);
    assert_eq!(
        Site::<f64, SharedCoefficients>::GRID_FILES,
        &[("dem", "site.tif")]
    );
    let ir = &tumbleweed_codegen::compile(SITE, "site.surf")
        .unwrap()
        .surfaces[0];
    let interpreted =
        tumbleweed_codegen::interp::InterpretedSurface::with_grids(ir, vec![spline()]);
    for k in 0..300 {
        let t = f64::from(k);
        let p = Vector3::new(
            10.2 + (t * 0.618_034).fract() * 38.5,
            0.05 + (t * 0.414_214).fract() * 9.9,
            (t * 0.3).sin(),
        );
        let (a, b) = (compiled.eval(&p), interpreted.eval(&p));
        assert!((a.f - b.f).abs() <= 1e-14 * (1.0 + b.f.abs()), "{p:?}");
        assert!(
            (a.grad - b.grad).norm() <= 1e-13 * (1.0 + b.grad.norm()),
            "{p:?}"
        );
        assert!(
            (a.hessian - b.hessian).norm() <= 1e-13 * (1.0 + b.hessian.norm()),
            "{p:?}"
        );
        assert!((compiled.value(&p) - interpreted.value(&p)).abs() <= 1e-14 * (1.0 + b.f.abs()));
    }
    assert_eq!(compiled.domain(), interpreted.domain());
    let d = compiled.domain().expect("domain");
    assert_eq!(
        (d.x_min, d.x_max, d.y_min, d.y_max),
        (10.0, 49.0, 0.0, 10.0)
    );
    assert_eq!(compiled.param_name(1), "x0");
}

/// A loader's error is the constructor's error.
#[test]
fn a_failing_loader_fails_construction() {
    let r = Site::<f64, SharedCoefficients>::load(|_, file| Err(format!("cannot read {file}")));
    assert_eq!(r.err().as_deref(), Some("cannot read site.tif"));
}

/// f32 with coefficients borrowed from a slice (what an embedded build does).
#[test]
fn f32_with_borrowed_coefficients() {
    let (nx, ny, c) = heights();
    let c32: Vec<f32> = c.iter().map(|&v| v as f32).collect();
    let s32 = Site::<f32, &[f32]>::new(BicubicSpline::new(nx, ny, 3.0, 2.0, &c32[..]).unwrap());
    let s64 = Site::<f64, SharedCoefficients>::new(spline());
    let (a, b) = (
        s32.eval(&Vector3::new(21.3f32, 4.4, 0.2)),
        s64.eval(&Vector3::new(21.3, 4.4, 0.2)),
    );
    assert!((f64::from(a.f) - b.f).abs() < 1e-4, "{} vs {}", a.f, b.f);
    assert!((f64::from(a.grad.x) - b.grad.x).abs() < 1e-4);
}

/// Derivatives through a grid inside an expression against num-dual: the compiled type's
/// `eval` (the spline's own derivatives and the chain rule, emitted as Rust) and the
/// interpreter's `eval` of the same text, both against `num_dual::hessian` through the
/// compiled type's `value` instantiated with second-order dual numbers (`T =
/// Dual2SVec64<3>`, its grid's coefficients dual constants), which differentiates every
/// operation — the grid's basis polynomials included — on its own.
#[test]
fn derivatives_through_the_grid_match_num_dual() {
    use num_dual::{hessian, Dual2SVec64};
    use tumbleweed_runtime::nalgebra::SVector;
    type D = Dual2SVec64<3>;
    let (nx, ny, c) = heights();
    let cd: Vec<D> = c.iter().map(|&v| D::from_re(v)).collect();
    let dual = Site::<D, Vec<D>>::new(
        BicubicSpline::new(nx, ny, D::from_re(3.0), D::from_re(2.0), cd).unwrap(),
    );
    let compiled = Site::<f64, SharedCoefficients>::new(spline());
    let ir = &tumbleweed_codegen::compile(SITE, "site.surf")
        .unwrap()
        .surfaces[0];
    let interpreted =
        tumbleweed_codegen::interp::InterpretedSurface::with_grids(ir, vec![spline()]);
    for k in 0..400 {
        let t = f64::from(k);
        // The grid covers x ∈ [10, 49], y ∈ [0, 10]: every kind of cell of the 14 × 11 grid.
        let p = Vector3::new(
            10.0 + (t * 0.618_034).fract() * 39.0,
            (t * 0.414_214).fract() * 10.0,
            (t * 0.3).sin(),
        );
        let (v, g, h) = hessian(|q: SVector<D, 3>| dual.value(&q), &p);
        for (what, e) in [
            ("compiled", compiled.eval(&p)),
            ("interpreted", interpreted.eval(&p)),
        ] {
            let scale = 1.0 + v.abs() + g.norm() + h.norm();
            let diff = (e.f - v).abs() + (e.grad - g).norm() + (e.hessian - h).norm();
            assert!(
                diff <= 1e-12 * scale,
                "{what} at {p:?}: {e:?}\nnum-dual f {v}, grad {g}, H {h}"
            );
        }
    }
}
