//! The interpreter's `eval` and `value` do not allocate: a counting global allocator sees no
//! allocation across many calls (the register file lives on the stack). Only the test's own
//! thread is counted: the harness's threads (output capture, timers) may allocate meanwhile,
//! and did on a loaded machine.

use tumbleweed_testkit::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[path = "common/samples.rs"]
mod samples;

use nalgebra::Vector3;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_runtime::Surface;

#[test]
fn eval_and_value_do_not_allocate() {
    let surfaces: Vec<InterpretedSurface> = samples::samples()
        .iter()
        .map(InterpretedSurface::new)
        .collect();
    let p = Vector3::new(1.3, -0.7, 0.2); // inside every sample's domain
    let probe = allocations(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert_eq!(
        probe, 1,
        "the counting allocator is installed and sees this thread"
    );
    let mut sum = 0.0;
    let n = allocations(|| {
        for s in &surfaces {
            for _ in 0..100 {
                let e = s.eval(&p);
                sum += e.f + e.grad.x + e.hessian[(0, 0)] + s.value(&p);
            }
        }
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "allocations during eval/value");
}

/// With a grid term too: the spline's six outputs land in the tape's registers.
#[test]
fn grid_terms_do_not_allocate() {
    use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, SharedCoefficients};
    let (nx, ny) = (30, 20);
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| ((k % nx) as f64 * 0.3).sin() + (k / nx) as f64 * 0.05)
        .collect();
    fit_in_place(&mut c, nx, ny);
    let spline =
        BicubicSpline::new(nx, ny, 1.0, 1.0, SharedCoefficients(std::sync::Arc::new(c))).unwrap();
    let src =
        "surface G { grid dem = \"g.tif\"; param s = 0.5; f = z - s * dem(x - 1, y) - exp(-x^2); }";
    let ir = &tumbleweed_codegen::compile(src, "g.surf").unwrap().surfaces[0];
    let s = InterpretedSurface::with_grids(ir, vec![spline]);
    let mut sum = 0.0;
    let n = allocations(|| {
        for k in 0..1000 {
            let p = Vector3::new(1.5 + f64::from(k % 25), 0.3 + f64::from(k % 18), 0.1);
            let e = s.eval(&p);
            sum += e.f + e.grad.x + e.hessian[(0, 1)] + s.value(&p);
        }
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "allocations during eval/value with a grid");
}
