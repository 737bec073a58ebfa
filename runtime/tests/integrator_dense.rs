//! Dense output: accuracy between the steps, its order, and sampling at a fixed interval
//! that leaves the steps unchanged.

mod integrator_common;

use integrator_common::*;
use tumbleweed_runtime::integrate::{Dopri5, Options, Sampler, StopReason};
use tumbleweed_runtime::nalgebra::{Vector1, Vector2};

/// Between the steps the interpolant is as accurate as the steps themselves, to within a
/// small factor: at rtol = atol = 1e-8 the error at the step ends over [0, 10] is a few 1e-8
/// (see `integrator_accuracy`), and the 4th-order interpolant adds at most the same order.
#[test]
fn dense_output_is_accurate_between_steps() {
    for tol in [1e-6, 1e-8, 1e-10] {
        let mut s = Dopri5::new(
            Oscillator,
            0.0f64,
            Vector2::new(0.0, 1.0),
            10.0,
            Options::new(tol, tol),
        )
        .unwrap();
        let mut worst = 0.0f64;
        let mut worst_at_ends = 0.0f64;
        let mut n = 0;
        s.solve_sampled(0.001, |t, y| {
            let exact = Vector2::new(t.sin(), t.cos());
            worst = worst.max(max_abs_diff(y, &exact));
            n += 1;
        })
        .unwrap();
        assert_eq!(n, 10_001);
        // The step-end errors of the same run, for comparison.
        let mut s = Dopri5::new(
            Oscillator,
            0.0f64,
            Vector2::new(0.0, 1.0),
            10.0,
            Options::new(tol, tol),
        )
        .unwrap();
        while !s.step().unwrap().is_finished() {
            let t = s.t();
            worst_at_ends = worst_at_ends.max(max_abs_diff(s.y(), &Vector2::new(t.sin(), t.cos())));
        }
        println!("tol {tol:e}: dense {worst:e}, step ends {worst_at_ends:e}");
        assert!(
            worst < 3.0 * worst_at_ends.max(tol),
            "tol {tol}: {worst:e} vs {worst_at_ends:e}"
        );
        assert!(worst < 30.0 * tol);
    }
}

/// The interpolant's local error is O(h⁵): halving the step divides the mid-step error by ~32.
#[test]
fn dense_output_has_local_order_five() {
    let mid_error = |h: f64| {
        // Loose tolerances accept the single step as given.
        let opts = Options::new(1.0, 1.0).with_h_init(h).with_h_max(h);
        let mut s = Dopri5::new(Oscillator, 0.0f64, Vector2::new(0.0, 1.0), h, opts).unwrap();
        assert_eq!(s.step().unwrap(), StopReason::ReachedEnd { t: h });
        assert_eq!(s.stats().n_accepted, 1);
        let t = 0.37 * h;
        let y = s.interpolate(t).unwrap();
        max_abs_diff(&y, &Vector2::new(t.sin(), t.cos()))
    };
    let (e1, e2, e3) = (mid_error(0.4), mid_error(0.2), mid_error(0.1));
    let (r1, r2) = (e1 / e2, e2 / e3);
    println!("errors {e1:e} {e2:e} {e3:e}, ratios {r1} {r2}");
    assert!(
        (26.0..40.0).contains(&r1) && (26.0..40.0).contains(&r2),
        "{r1} {r2}"
    );
}

/// The interpolant reproduces the step's ends exactly and is continuous across steps.
#[test]
fn dense_output_matches_the_steps() {
    let mut s = Dopri5::new(
        Decay { k: 1.3f64 },
        0.0,
        Vector1::new(2.0),
        3.0,
        Options::new(1e-6, 1e-9),
    )
    .unwrap();
    let mut prev_end: Option<(f64, f64)> = None;
    let mut y_before = *s.y();
    while !s.step().unwrap().is_finished() {
        let d = *s.dense_output().unwrap();
        assert_eq!(d.eval(d.t_start()), y_before);
        assert!((d.eval(d.t_end())[0] - s.y()[0]).abs() <= 4.0 * f64::EPSILON * s.y()[0].abs());
        if let Some((t, y)) = prev_end {
            assert_eq!(t, d.t_start());
            assert!((d.eval(t)[0] - y).abs() <= f64::EPSILON * 4.0);
        }
        prev_end = Some((d.t_end(), s.y()[0]));
        assert!(
            s.interpolate(d.t_end() + 1e-3).is_none(),
            "outside the step"
        );
        y_before = *s.y();
    }
}

/// Sampling does not change the steps: the statistics equal those of an unsampled run, and
/// the sample times are `k dt` exactly, ending on `t_end`.
#[test]
fn sampling_leaves_the_steps_alone() {
    let opts = Options::new(1e-7, 1e-7);
    let mut plain =
        Dopri5::new(Arenstorf, 0.0, ARENSTORF_Y0.into(), ARENSTORF_T_END, opts).unwrap();
    plain.solve().unwrap();
    let mut sampled =
        Dopri5::new(Arenstorf, 0.0, ARENSTORF_Y0.into(), ARENSTORF_T_END, opts).unwrap();
    let mut times = Vec::new();
    sampled.solve_sampled(0.01, |t, _| times.push(t)).unwrap();
    assert_eq!(plain.stats(), sampled.stats());
    assert_eq!(plain.y(), sampled.y());
    let n = (ARENSTORF_T_END / 0.01).floor() as usize + 1;
    assert_eq!(times.len(), n);
    for (k, &t) in times.iter().enumerate() {
        assert_eq!(t, k as f64 * 0.01);
    }
}

/// With `t_end = k dt` in exact arithmetic but not in floating point, the last sample is
/// still emitted, at `t_end`.
#[test]
fn last_sample_lands_on_t_end() {
    let t_end = 0.3; // 3 · 0.1 = 0.30000000000000004 > 0.3
    let mut s = Dopri5::new(
        Decay { k: 1.0f64 },
        0.0,
        Vector1::new(1.0),
        t_end,
        Options::default(),
    )
    .unwrap();
    let mut times = Vec::new();
    s.solve_sampled(0.1, |t, _| times.push(t)).unwrap();
    assert_eq!(times, vec![0.0, 0.1, 0.2, t_end]);
}

/// Backward integration samples backwards; the step API can drive a `Sampler` by hand.
#[test]
fn sampler_by_hand_backwards() {
    let mut s = Dopri5::new(
        Decay { k: 1.0f64 },
        1.0,
        Vector1::new(1.0),
        0.0,
        Options::new(1e-9, 1e-9),
    )
    .unwrap();
    let mut sampler = Sampler::new(1.0, -0.25).unwrap();
    let mut got = Vec::new();
    let mut record = |t: f64, y: &Vector1<f64>| got.push((t, y[0]));
    sampler.emit(None, s.t(), &s.y().clone(), false, &mut record);
    loop {
        let r = s.step().unwrap();
        let y = *s.y();
        let dense = s.dense_output().copied();
        sampler.emit(dense.as_ref(), s.t(), &y, r.is_finished(), &mut record);
        if r.is_finished() {
            break;
        }
    }
    let times: Vec<f64> = got.iter().map(|g| g.0).collect();
    assert_eq!(times, vec![1.0, 0.75, 0.5, 0.25, 0.0]);
    for (t, y) in got {
        assert!((y - (1.0 - t).exp()).abs() < 1e-8, "{t}: {y}");
    }
    assert!(Sampler::new(0.0, 0.0).is_none());
}
