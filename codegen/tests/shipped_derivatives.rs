//! Derivatives of every shipped surface (`surfaces/*.surf`): the generated code compiled into
//! `tumbleweed-surfaces` (by `surfaces/build.rs`) and the interpreter, against each other, against
//! num-dual's second-order dual numbers over f's graph and against central finite
//! differences, at seeded random points; the Hessian's symmetry; f32 against f64.

use nalgebra::{SVector, Vector3};
use num_dual::{hessian, Dual2SVec64};
mod common;

use common::{eval_dual, Rng};
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_codegen::ir::SurfaceIr;
use tumbleweed_runtime::{Surface, SurfaceParams};

fn shipped() -> Vec<(String, SurfaceIr)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../surfaces");
    let out = common::shipped_surfaces(&dir);
    assert!(
        out.len() >= 7,
        "the shipped terrains: crater, wavefield, plane, incline, bowl, 2 more"
    );
    out
}

#[test]
fn every_shipped_surface_has_exact_derivatives() {
    for (file, ir) in shipped() {
        let s = InterpretedSurface::new(&ir);
        let params: Vec<f64> = (0..s.param_count()).map(|i| s.param_value(i)).collect();
        let mut rng = Rng(0xd1ff);
        let mut checked = 0;
        for _ in 0..300 {
            // The scenarios roam over about ±100 m; heights within a few metres.
            let p = Vector3::new(
                rng.uniform(-100.0, 140.0),
                rng.uniform(-100.0, 100.0),
                rng.uniform(-5.0, 5.0),
            );
            let e = s.eval(&p);
            let mut out: Vec<f64> = vec![e.f];
            out.extend(e.grad.iter());
            out.extend(e.hessian.iter());
            if out.iter().any(|v| !v.is_finite()) {
                // Outside the surface's domain (e.g. a sqrt of a negative): nothing to compare.
                continue;
            }
            checked += 1;
            let scale = out.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert_eq!(
                e.hessian,
                e.hessian.transpose(),
                "{file} {} at {p:?}",
                ir.name
            );
            assert_eq!(s.value(&p).to_bits(), e.f.to_bits(), "{file} value");

            // num-dual: exact too, another evaluation order; a few hundred ulps of the largest
            // output.
            let (f, g, h) = hessian(
                |v: SVector<Dual2SVec64<3>, 3>| {
                    eval_dual(&ir.graph, ir.f, [v[0], v[1], v[2]], &params)
                },
                &p,
            );
            assert!(
                (f - e.f).abs() <= 1e-13 * scale,
                "{file} f at {p:?}: {} vs {f}",
                e.f
            );
            assert!(
                (g - e.grad).amax() <= 1e-13 * scale,
                "{file} grad at {p:?}: {} vs {g}",
                e.grad
            );
            assert!(
                (h - e.hessian).amax() <= 1e-13 * scale,
                "{file} H at {p:?}: {} vs {h}",
                e.hessian
            );

            // Central differences (step 1e-5 relative): truncation ≈ 1e-10·f''', rounding
            // ≈ 1e-11·|f|, so 1e-6 of the largest output is safe and still catches any wrong
            // derivative.
            for j in 0..3 {
                let step = 1e-5 * p[j].abs().max(1.0);
                let (mut hi, mut lo) = (p, p);
                hi[j] += step;
                lo[j] -= step;
                let fd = (s.value(&hi) - s.value(&lo)) / (2.0 * step);
                assert!(
                    (fd - e.grad[j]).abs() <= 1e-6 * scale,
                    "{file} grad[{j}] at {p:?}"
                );
                let fd_h = (s.eval(&hi).grad - s.eval(&lo).grad) / (2.0 * step);
                for i in 0..3 {
                    assert!(
                        (fd_h[i] - e.hessian[(i, j)]).abs() <= 1e-6 * scale,
                        "{file} H[{i},{j}] at {p:?}: {} vs {}",
                        e.hessian[(i, j)],
                        fd_h[i]
                    );
                }
            }
        }
        assert!(
            checked >= 100,
            "{file}: only {checked} points in the domain"
        );
    }
}

/// f, ∇f and the full Hessian as one list.
fn outputs<T: nalgebra::RealField + Copy>(e: &tumbleweed_runtime::SurfaceEval<T>) -> Vec<T> {
    let mut v = vec![e.f];
    v.extend(e.grad.iter().copied());
    v.extend(e.hessian.iter().copied());
    v
}

/// The generated `S` (f64) and `S32` (f32) of the surface `ir` against the interpreter of the
/// same IR (1e-14 relative: the same operations in the same order), num-dual (a few hundred
/// ulps of the largest output) and f32 (f32 rounding, 1e-4 of the largest output).
fn check_generated<S, S32>(ir: &SurfaceIr)
where
    S: Surface<f64> + SurfaceParams + Default,
    S32: Surface<f32> + Default,
{
    let (s, s32) = (S::default(), S32::default());
    assert_eq!(s.surface_name(), ir.name);
    let interp = InterpretedSurface::new(ir);
    let params: Vec<f64> = (0..s.param_count()).map(|i| s.param_value(i)).collect();
    let mut rng = Rng(0x9e4);
    let prepared = s.prepare();
    let mut checked = 0;
    for _ in 0..300 {
        let p = Vector3::new(
            rng.uniform(-100.0, 140.0),
            rng.uniform(-100.0, 100.0),
            rng.uniform(-5.0, 5.0),
        );
        let e = s.eval(&p);
        let got = outputs(&e);
        if got.iter().any(|v| !v.is_finite()) {
            continue;
        }
        checked += 1;
        let scale = got.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert_eq!(e.hessian, e.hessian.transpose(), "{} at {p:?}", ir.name);
        assert_eq!(
            s.value(&p).to_bits(),
            e.f.to_bits(),
            "{} value at {p:?}",
            ir.name
        );
        // `eval_prepared` is `eval` with its parameter-only values computed once: bit for bit.
        let ep = outputs(&s.eval_prepared(&prepared, &p));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&ep), bits(&got), "{} eval_prepared at {p:?}", ir.name);
        for (k, (a, b)) in got.iter().zip(outputs(&interp.eval(&p))).enumerate() {
            assert!(
                (a - b).abs() <= 1e-14 * a.abs().max(b.abs()),
                "{} output {k} at {p:?}: generated {a} vs interpreter {b}",
                ir.name
            );
        }
        let (f, g, h) = hessian(
            |v: SVector<Dual2SVec64<3>, 3>| eval_dual(&ir.graph, ir.f, [v[0], v[1], v[2]], &params),
            &p,
        );
        let mut dual = vec![f];
        dual.extend(g.iter());
        dual.extend(h.iter());
        for (k, (a, b)) in got.iter().zip(&dual).enumerate() {
            assert!(
                (a - b).abs() <= 1e-13 * scale,
                "{} output {k} at {p:?}: generated {a} vs num-dual {b}",
                ir.name
            );
        }
        let e32 = outputs(&s32.eval(&p.cast::<f32>()));
        for (k, (a, b)) in e32.iter().zip(&got).enumerate() {
            assert!(
                (f64::from(*a) - b).abs() <= 1e-4 * scale,
                "{} f32 output {k} at {p:?}: {a} vs f64 {b}",
                ir.name
            );
        }
    }
    assert!(
        checked >= 100,
        "{}: only {checked} points in the domain",
        ir.name
    );
}

macro_rules! generated_surfaces {
    ($($ty:ident),* $(,)?) => {
        #[test]
        fn generated_code_of_every_shipped_surface() {
            let irs = shipped();
            let listed = [$(stringify!($ty)),*];
            let mut built: Vec<&str> =
                tumbleweed_surfaces::BUILTIN_SURFACES.iter().map(|s| s.type_name).collect();
            built.sort_unstable();
            let mut sorted = listed.to_vec();
            sorted.sort_unstable();
            assert_eq!(sorted, built, "list every built-in surface here");
            $(
                let ir = irs
                    .iter()
                    .map(|(_, ir)| ir)
                    .find(|ir| ir.name == stringify!($ty))
                    .expect("a shipped surface of that name");
                check_generated::<tumbleweed_surfaces::$ty<f64>, tumbleweed_surfaces::$ty<f32>>(ir);
            )*
        }
    };
}

generated_surfaces!(
    Bowl,
    Crater,
    CraterField,
    Dunes,
    Incline,
    Mesa,
    Plane,
    WaveField
);
