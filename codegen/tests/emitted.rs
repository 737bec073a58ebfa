//! The emitted Rust of the sample surfaces (the snapshot `generated/samples.rs`, kept up to
//! date by `tests/snapshot.rs`) compiled into this test and run against num-dual, central
//! finite differences and the interpreter, for f64 and f32.

mod common;

use common::Rng;

#[path = "common/samples.rs"]
mod samples;

/// The generated code needs no lint allowance (checked by `cargo clippy --all-targets`); a
/// wrapper module like this one is where any would go.
mod generated {
    include!("generated/samples.rs");
}

use nalgebra::{Matrix3, Vector3};
use tumbleweed_codegen::emit::op_counts;
use tumbleweed_runtime::{Surface, SurfaceEval, SurfaceParams};

use samples::samples;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_codegen::ir::SurfaceIr;

fn sample(name: &str) -> SurfaceIr {
    samples()
        .into_iter()
        .find(|s| s.name == name)
        .expect("a sample of that name")
}

/// The box random points are drawn from, per surface.
fn domain(name: &str) -> [(f64, f64); 3] {
    match name {
        "Crater" => [(-60.0, 60.0), (-60.0, 60.0), (-3.0, 3.0)],
        "WaveField" => [(-20.0, 140.0), (-10.0, 10.0), (-3.0, 3.0)],
        _ => [(-3.0, 3.0), (-3.0, 3.0), (-3.0, 3.0)],
    }
}

fn all(e: &SurfaceEval<f64>) -> [f64; 13] {
    let h = &e.hessian;
    [
        e.f,
        e.grad.x,
        e.grad.y,
        e.grad.z,
        h[(0, 0)],
        h[(0, 1)],
        h[(0, 2)],
        h[(1, 0)],
        h[(1, 1)],
        h[(1, 2)],
        h[(2, 0)],
        h[(2, 1)],
        h[(2, 2)],
    ]
}

/// Runs every check of one generated surface against its sample IR.
fn check_surface<S: Surface<f64> + SurfaceParams>(generated: &S, ir: &SurfaceIr) {
    let interp = InterpretedSurface::new(ir);
    let params: Vec<f64> = (0..generated.param_count())
        .map(|i| generated.param_value(i))
        .collect();
    let mut rng = Rng(0x5eed ^ ir.name.len() as u64);
    let dom = domain(&ir.name);
    let prepared = generated.prepare();
    for _ in 0..200 {
        let p = Vector3::from_fn(|i, _| rng.uniform(dom[i].0, dom[i].1));
        let e = generated.eval(&p);
        let got = all(&e);
        let scale = got.iter().fold(1.0f64, |m, v| m.max(v.abs()));

        // The Hessian is filled from its 6 distinct entries: symmetric exactly.
        assert_eq!(e.hessian, e.hessian.transpose(), "{} at {p:?}", ir.name);
        // `value` is f's own code: the same operations, the same result.
        assert_eq!(
            generated.value(&p).to_bits(),
            e.f.to_bits(),
            "{} value",
            ir.name
        );
        // `eval_prepared` is `eval` with its parameter-only values computed once: the same
        // operations on the same numbers.
        let ep = all(&generated.eval_prepared(&prepared, &p));
        assert_eq!(
            ep.map(f64::to_bits),
            got.map(f64::to_bits),
            "{} eval_prepared",
            ir.name
        );

        // The interpreter computes the same operations in the same order.
        let i = all(&interp.eval(&p));
        for (k, (a, b)) in got.iter().zip(&i).enumerate() {
            assert!(
                (a - b).abs() <= 1e-14 * a.abs().max(b.abs()),
                "{} output {k} at {p:?}: generated {a} vs interpreter {b}",
                ir.name
            );
        }
        assert_eq!(interp.value(&p).to_bits(), interp.eval(&p).f.to_bits());

        // num-dual's exact derivatives of f, another evaluation order: agreement to a few
        // hundred ulps of the largest output (the kernels have ~100 operations).
        let (f, g, h) = common::dual_eval(&ir.graph, ir.f, [p.x, p.y, p.z], &params);
        let dual = [
            f, g[0], g[1], g[2], h[0][0], h[0][1], h[0][2], h[1][0], h[1][1], h[1][2], h[2][0],
            h[2][1], h[2][2],
        ];
        for (k, (a, b)) in got.iter().zip(&dual).enumerate() {
            assert!(
                (a - b).abs() <= 1e-13 * scale,
                "{} output {k} at {p:?}: generated {a} vs num-dual {b}",
                ir.name
            );
        }

        // Central differences: gradient from f, Hessian from the gradient. Step h relative
        // to the point; truncation O(h² f''') ≈ 1e-10·scale, rounding O(ε f / h) ≈ 1e-11·scale.
        for j in 0..3 {
            let step = 1e-5 * p[j].abs().max(1.0);
            let mut hi = p;
            hi[j] += step;
            let mut lo = p;
            lo[j] -= step;
            let fd = (generated.value(&hi) - generated.value(&lo)) / (2.0 * step);
            assert!(
                (fd - e.grad[j]).abs() <= 1e-7 * scale,
                "{} grad[{j}] at {p:?}: {} vs finite difference {fd}",
                ir.name,
                e.grad[j]
            );
            let (gh, gl) = (generated.eval(&hi).grad, generated.eval(&lo).grad);
            for i in 0..3 {
                let fd = (gh[i] - gl[i]) / (2.0 * step);
                assert!(
                    (fd - e.hessian[(i, j)]).abs() <= 1e-7 * scale,
                    "{} H[{i},{j}] at {p:?}: {} vs finite difference {fd}",
                    ir.name,
                    e.hessian[(i, j)]
                );
            }
        }
    }
}

/// The f32 instance against the f64 one: f32 rounding (ε = 1.2e-7) over ~100 operations,
/// relative to the largest output.
fn check_f32<S32: Surface<f32>, S64: Surface<f64>>(s32: &S32, s64: &S64, name: &str) {
    let mut rng = Rng(7);
    let dom = domain(name);
    for _ in 0..100 {
        let p = Vector3::from_fn(|i, _| rng.uniform(dom[i].0, dom[i].1));
        let e64 = all(&s64.eval(&p));
        let e32 = s32.eval(&p.cast::<f32>());
        let scale = e64.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let h = &e32.hessian;
        let got = [
            e32.f,
            e32.grad.x,
            e32.grad.y,
            e32.grad.z,
            h[(0, 0)],
            h[(0, 1)],
            h[(0, 2)],
            h[(1, 0)],
            h[(1, 1)],
            h[(1, 2)],
            h[(2, 0)],
            h[(2, 1)],
            h[(2, 2)],
        ];
        for (k, (a, b)) in got.iter().zip(&e64).enumerate() {
            assert!(
                (f64::from(*a) - b).abs() <= 1e-4 * scale,
                "{name} f32 output {k} at {p:?}: {a} vs f64 {b}"
            );
        }
    }
}

#[test]
fn crater() {
    let s = generated::Crater::<f64>::default();
    check_surface(&s, &sample("Crater"));
    check_f32(&generated::Crater::<f32>::default(), &s, "Crater");
}

#[test]
fn wavefield() {
    let s = generated::WaveField::<f64>::default();
    check_surface(&s, &sample("WaveField"));
    check_f32(&generated::WaveField::<f32>::default(), &s, "WaveField");
}

#[test]
fn plane() {
    let s = generated::Plane::<f64>::default();
    check_surface(&s, &sample("Plane"));
    let e = s.eval(&Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(
        (e.f, e.grad, e.hessian),
        (3.0, Vector3::z(), Matrix3::zeros())
    );
}

#[test]
fn sampler_uses_every_function() {
    let s = generated::Sampler::<f64>::default();
    check_surface(&s, &sample("Sampler"));
    check_f32(&generated::Sampler::<f32>::default(), &s, "Sampler");
}

/// tanh through exp_m1 stays finite and saturates for any argument, in f64 and f32.
#[test]
fn tanh_never_overflows() {
    let s64 = generated::WaveField::<f64>::default();
    let s32 = generated::WaveField::<f32>::default();
    for x in [-1e6, -1e4, -500.0, 40.0, 80.0, 1e3, 1e5, 1e300] {
        let e = s64.eval(&Vector3::new(x, 0.3, 0.0));
        assert!(
            all(&e).iter().all(|v| v.is_finite()),
            "f64 at x = {x}: {e:?}"
        );
        if x > f64::from(f32::MAX) {
            continue; // x itself is not an f32
        }
        let e = s32.eval(&Vector3::new(x as f32, 0.3, 0.0));
        assert!(
            e.f.is_finite() && e.grad.iter().all(|v| v.is_finite()),
            "f32 at x = {x}"
        );
    }
}

#[test]
fn parameters() {
    let mut s = generated::Crater::<f64>::default();
    assert_eq!(s.surface_name(), "Crater");
    assert_eq!(s.param_count(), 2);
    assert_eq!((s.param_name(0), s.param_name(1)), ("depth", "radius"));
    assert_eq!((s.param_value(0), s.param_value(1)), (1.5, 30.0));
    assert_eq!(s.param_index("radius"), Some(1));
    let mut interp = InterpretedSurface::new(&sample("Crater"));
    let p = Vector3::new(3.0, -4.0, 0.5);
    let before = s.eval(&p).f;
    s.set_param_value(0, 2.5);
    interp.set_param_value(0, 2.5);
    assert_eq!(s.depth, 2.5);
    assert_eq!(interp.param_value(0), 2.5);
    let after = s.eval(&p);
    assert!(after.f != before);
    // Prepared again after the change, `eval_prepared` follows it.
    assert_eq!(
        all(&s.eval_prepared(&s.prepare(), &p)).map(f64::to_bits),
        all(&after).map(f64::to_bits)
    );
    // f = z + exp(depth (1 - (x² + y²)/r²)) at the new depth.
    let expected = 0.5 + (2.5 * (1.0 - 25.0 / 900.0f64)).exp();
    assert!((after.f - expected).abs() < 1e-14 * expected);
    assert_eq!(all(&after), all(&interp.eval(&p)));
}

#[test]
fn operation_counts_are_reported() {
    for ir in samples() {
        let c = op_counts(&ir);
        assert!(c.value.total() <= c.eval.total(), "{}", ir.name);
    }
    let w = op_counts(&sample("WaveField"));
    // Two tanh through one exp each, two sin_cos, nothing else transcendental.
    assert_eq!(w.eval.calls.get("exp"), Some(&2));
    assert_eq!(w.eval.calls.get("sin_cos"), Some(&2));
    assert_eq!(w.eval.transcendental(), 4);
    assert_eq!(op_counts(&sample("Crater")).eval.transcendental(), 1);
}
