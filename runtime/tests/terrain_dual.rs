//! The spline's derivatives against num-dual: `HeightField::eval` (the spline's own first and
//! second derivatives, scaled by the spacing and the relief) against `num_dual::hessian`
//! through `HeightField::value` evaluated in second-order dual numbers (which differentiates
//! the basis polynomials themselves — the uniform closed form, the end cells' tables and
//! Cox–de Boor's recursion on small grids), at points in every kind of cell.

use num_dual::{hessian, Dual2SVec64};
use tumbleweed_runtime::nalgebra::{SVector, Vector3};
use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, HeightField};
use tumbleweed_runtime::Surface;

type D = Dual2SVec64<3>;

/// A rough non-separable relief on an `nx × ny` grid at spacings `dx`, `dy`: the f64 model
/// and the same coefficients as dual-number constants.
fn models(
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    relief: f64,
) -> (HeightField<f64, Vec<f64>>, HeightField<D, Vec<D>>) {
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| {
            let (i, j) = ((k % nx) as f64, (k / nx) as f64);
            (0.7 * i).sin() * (0.45 * j).cos() * 3.0 + ((k * 7919) % 101) as f64 / 50.0
        })
        .collect();
    fit_in_place(&mut c, nx, ny);
    let cd: Vec<D> = c.iter().map(|&v| D::from_re(v)).collect();
    let f = HeightField::new(BicubicSpline::new(nx, ny, dx, dy, c).unwrap(), relief);
    let d = HeightField::new(
        BicubicSpline::new(nx, ny, D::from_re(dx), D::from_re(dy), cd).unwrap(),
        D::from_re(relief),
    );
    (f, d)
}

fn check(nx: usize, ny: usize, dx: f64, dy: f64, relief: f64) {
    let (f, d) = models(nx, ny, dx, dy, relief);
    let (xm, ym) = f.spline().extent();
    let mut worst = 0.0f64;
    // Points in every cell (both ends, the uniform middle), and the nodes themselves.
    let mut points = Vec::new();
    for k in 0..600 {
        let t = f64::from(k);
        points.push(Vector3::new(
            (t * 0.618_034).fract() * xm,
            (t * 0.414_214).fract() * ym,
            (t * 0.3).sin(),
        ));
    }
    for i in 0..nx {
        for j in (0..ny).step_by(3) {
            points.push(Vector3::new(i as f64 * dx, j as f64 * dy, 0.5));
        }
    }
    for p in points {
        let e = f.eval(&p);
        let (v, g, h) = hessian(|q: SVector<D, 3>| d.value(&q), &p);
        let scale = 1.0 + e.f.abs() + e.grad.norm() + e.hessian.norm();
        let diff = (e.f - v).abs() + (e.grad - g).norm() + (e.hessian - h).norm();
        worst = worst.max(diff / scale);
        assert!(
            diff <= 1e-12 * scale,
            "{nx}×{ny} at {p:?}: eval {e:?}\nnum-dual f {v}, grad {g}, H {h}"
        );
    }
    eprintln!("{nx}×{ny}: worst relative difference from num-dual {worst:.1e}");
}

/// Grids of 11 nodes and more (the per-cell tables) and fewer (Cox–de Boor), square and
/// rectangular spacings, a vertical scale.
#[test]
fn spline_derivatives_match_num_dual() {
    check(24, 17, 3.0, 2.0, 1.0);
    check(11, 12, 0.5, 1.5, 2.5);
    check(7, 5, 2.0, 2.0, 0.8);
    check(4, 9, 1.0, 3.0, 1.0);
}
