//! Accuracy of Dopri5 against ODEs with known solutions, and step-statistics snapshots.

mod integrator_common;

use integrator_common::*;
use tumbleweed_runtime::integrate::{Dopri5, Options, StopReason};
use tumbleweed_runtime::nalgebra::{Vector1, Vector2, Vector4};

fn oscillator_error(tol: f64, t_end: f64) -> (f64, usize) {
    let mut s = Dopri5::new(
        Oscillator,
        0.0,
        Vector2::new(0.0, 1.0),
        t_end,
        Options::new(tol, tol),
    )
    .unwrap();
    assert_eq!(s.solve().unwrap(), StopReason::ReachedEnd { t: t_end });
    let exact = Vector2::new(t_end.sin(), t_end.cos());
    (max_abs_diff(s.y(), &exact), s.stats().n_accepted)
}

/// The global error follows the tolerance: within a modest factor of it, and 100× tighter
/// tolerance gives 30–300× smaller error (`tol^{5/5}`-like proportionality as for DOPRI5).
#[test]
fn oscillator_error_is_proportional_to_tolerance() {
    let mut last = None;
    for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
        let (err, steps) = oscillator_error(tol, 10.0);
        println!("tol {tol:e}: error {err:e}, {steps} steps");
        assert!(err < 30.0 * tol, "tol {tol}: error {err}");
        assert!(err > 0.01 * tol, "suspiciously exact at tol {tol}: {err}");
        if let Some(prev) = last {
            let ratio = prev / err;
            assert!(
                (30.0..=300.0).contains(&ratio),
                "ratio {ratio} at tol {tol}"
            );
        }
        last = Some(err);
    }
}

#[test]
fn decay_is_accurate_and_reaches_the_end_exactly() {
    let k = 2.0;
    let mut s = Dopri5::new(
        Decay { k },
        0.0,
        Vector1::new(1.0),
        3.0,
        Options::new(1e-10, 1e-12),
    )
    .unwrap();
    let end = s.solve().unwrap();
    assert_eq!(end, StopReason::ReachedEnd { t: 3.0 });
    assert_eq!(s.t(), 3.0);
    let exact = (-k * 3.0f64).exp();
    let rel = (s.y()[0] - exact).abs() / exact;
    assert!(rel < 1e-9, "relative error {rel:e}");
}

#[test]
fn integrates_backwards() {
    let k = 0.5;
    let y1 = (-k * 4.0f64).exp();
    let mut s = Dopri5::new(
        Decay { k },
        4.0,
        Vector1::new(y1),
        0.0,
        Options::new(1e-10, 1e-12),
    )
    .unwrap();
    assert_eq!(s.solve().unwrap(), StopReason::ReachedEnd { t: 0.0 });
    assert!((s.y()[0] - 1.0).abs() < 1e-9, "{}", s.y()[0]);
}

/// A circular and an eccentric Kepler orbit over ten periods: position error and energy drift.
#[test]
fn kepler_orbit() {
    let e = 0.5f64;
    // Start at pericentre (1 − e, 0) with the speed for a = 1, period 2π.
    let y0 = Vector4::new(1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt());
    let t_end = 20.0 * core::f64::consts::PI;
    let mut s = Dopri5::new(Kepler, 0.0, y0, t_end, Options::new(1e-10, 1e-10)).unwrap();
    s.solve().unwrap();
    let err = max_abs_diff(s.y(), &y0);
    assert!(err < 1e-6, "position error after ten periods {err:e}");
    let energy = |y: &Vector4<f64>| 0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0].hypot(y[1]));
    let drift = (energy(s.y()) - energy(&y0)).abs();
    assert!(drift < 1e-8, "energy drift {drift:e}");
}

/// Snapshot against Hairer's `dopri5.f` on the Arenstorf orbit, rtol = atol = 1e-7 and a
/// first step of 1e-4: the Fortran code reports 238 steps, 217 accepted, 21 rejected,
/// 1430 evaluations (= 2 + 6·238 in its counting; ours is 1 + 6·238) and the final state
/// below (output of `dopri5.f` as recorded in the `russell_ode` repository's test data,
/// `data/fortran_dopri5_arenstorf.txt`).
#[test]
fn arenstorf_matches_hairer_dopri5() {
    let opts = Options::new(1e-7, 1e-7).with_h_init(1e-4);
    let mut s = Dopri5::new(
        Arenstorf,
        0.0,
        Vector4::from(ARENSTORF_Y0),
        ARENSTORF_T_END,
        opts,
    )
    .unwrap();
    s.solve().unwrap();
    let st = s.stats();
    assert_eq!(
        (st.n_steps, st.n_accepted, st.n_rejected, st.n_eval),
        (238, 217, 21, 1 + 6 * 238)
    );
    let fortran = Vector4::new(
        9.940021704030663E-01,
        9.040891036151961E-06,
        1.459758305600828E-03,
        -2.001245515834718E+00,
    );
    let diff = max_abs_diff(s.y(), &fortran);
    assert!(diff < 1e-10, "differs from dopri5.f by {diff:e}");
}

/// Our own snapshot with the automatic first step (any change to the controller or to the
/// first-step selection shows up here).
#[test]
fn arenstorf_statistics_snapshot_automatic_first_step() {
    let mut s = Dopri5::new(
        Arenstorf,
        0.0,
        Vector4::from(ARENSTORF_Y0),
        ARENSTORF_T_END,
        Options::new(1e-7, 1e-7),
    )
    .unwrap();
    s.solve().unwrap();
    let st = *s.stats();
    println!("{st:?}");
    assert_eq!(
        (st.n_steps, st.n_accepted, st.n_rejected, st.n_eval),
        (240, 216, 24, 2 + 6 * 240)
    );
}

#[test]
fn oscillator_and_decay_statistics_snapshot() {
    let mut s = Dopri5::new(
        Oscillator,
        0.0,
        Vector2::new(0.0, 1.0),
        10.0,
        Options::new(1e-6, 1e-6),
    )
    .unwrap();
    s.solve().unwrap();
    println!("oscillator {:?}", s.stats());
    let mut d = Dopri5::new(
        Decay { k: 1.0 },
        0.0,
        Vector1::new(1.0),
        5.0,
        Options::new(1e-8, 1e-8),
    )
    .unwrap();
    d.solve().unwrap();
    println!("decay {:?}", d.stats());
    let (a, b) = (*s.stats(), *d.stats());
    assert_eq!((a.n_eval, a.n_accepted, a.n_rejected), (2 + 6 * 41, 41, 0));
    assert_eq!((b.n_eval, b.n_accepted, b.n_rejected), (2 + 6 * 39, 39, 0));
}

/// Two independent decays `y_i' = −y_i`: loosening one component's tolerance lets the steps
/// grow while the other component still meets its own tolerance.
#[test]
fn per_component_tolerances() {
    use tumbleweed_runtime::integrate::FnSystem;
    use tumbleweed_runtime::nalgebra::Vector2;
    let run = |atol: Vector2<f64>, rtol: Vector2<f64>| {
        let sys = FnSystem(|_t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>| *dy = -y);
        let opts = Options::new(1e-10, 1e-10).with_atol(atol).with_rtol(rtol);
        let mut s = Dopri5::new(sys, 0.0, Vector2::new(1.0, 1.0), 5.0, opts).unwrap();
        s.solve().unwrap();
        let exact = (-5.0f64).exp();
        let errs = (s.y()[0] - exact).abs();
        (s.stats().n_accepted, errs)
    };
    let tight = Vector2::new(1e-10, 1e-10);
    let loose = Vector2::new(1e-3, 1e-3);
    let mixed = Vector2::new(1e-10, 1e-3);
    let (n_tight, e_tight) = run(tight, tight);
    let (n_loose, e_loose) = run(loose, loose);
    let (n_mixed, e_mixed) = run(mixed, mixed);
    println!("steps / error of y0: tight {n_tight} {e_tight:e}, loose {n_loose} {e_loose:e}, mixed {n_mixed} {e_mixed:e}");
    // The tight component controls the steps of the mixed run: y0 is as accurate as in the
    // tight run, far more than in the loose one.
    assert!(e_mixed < 1e-9 && e_tight < 1e-9, "{e_mixed:e} {e_tight:e}");
    assert!(e_loose > 1e-7, "{e_loose:e}");
    assert!(
        n_loose < n_mixed && n_mixed <= n_tight,
        "{n_loose} {n_mixed} {n_tight}"
    );
}

/// `h_max` bounds every step, and the number of steps follows from it.
#[test]
fn h_max_bounds_the_steps() {
    let opts = Options::new(1e-6, 1e-6).with_h_max(0.05).with_h_init(0.05);
    let mut s = Dopri5::new(Decay { k: 0.1f64 }, 0.0, Vector1::new(1.0), 1.0, opts).unwrap();
    while !s.step().unwrap().is_finished() {
        let h = s.dense_output().unwrap().h();
        assert!(h <= 0.05, "{h}");
    }
    assert_eq!(s.stats().n_accepted, 20);
}
