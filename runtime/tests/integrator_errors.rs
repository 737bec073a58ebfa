//! Failures return the right error variant with the time and state where they happened.

mod integrator_common;

use core::convert::Infallible;
use integrator_common::*;
use tumbleweed_runtime::integrate::{Dopri5, FnSystem, IntegrationError, OdeSystem, Options, Rk4};
use tumbleweed_runtime::nalgebra::{Vector1, Vector2};

/// `y' = y²` from `y(0) = 1` blows up at `t = 1`: the step size collapses just before it.
#[test]
fn blow_up_is_a_step_size_underflow_near_the_singularity() {
    let mut s = Dopri5::new(
        BlowUp,
        0.0,
        Vector1::new(1.0),
        2.0,
        Options::new(1e-8, 1e-8),
    )
    .unwrap();
    let err = s.solve().unwrap_err();
    let IntegrationError::StepSizeTooSmall { t, h, y } = err else {
        panic!("{err:?}")
    };
    println!("t = {t}, h = {h:e}, y = {}", y[0]);
    // The numerical solution's own singularity is within its global error of t = 1 (it
    // lands at 1 + 1.1e-9 here: 1/y carries an absolute error of order tol).
    assert!((t - 1.0).abs() < 1e-6, "t = {t}");
    assert!(y[0] > 1e10, "y = {}", y[0]);
    assert!(h.abs() <= 10.0 * f64::EPSILON * t);
    assert_eq!(err.time(), Some(&t));
}

#[test]
fn h_min_stops_earlier() {
    let opts = Options::new(1e-8, 1e-8).with_h_min(1e-4);
    let mut s = Dopri5::new(BlowUp, 0.0, Vector1::new(1.0), 2.0, opts).unwrap();
    match s.solve() {
        Err(IntegrationError::StepSizeTooSmall { t, h, .. }) => {
            assert!(h.abs() < 1e-4 && t < 1.0 && t > 0.99, "t = {t}, h = {h}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn too_many_steps() {
    let opts = Options::new(1e-8, 1e-8).with_max_steps(10);
    let mut s = Dopri5::new(Oscillator, 0.0f64, Vector2::new(0.0, 1.0), 100.0, opts).unwrap();
    match s.solve() {
        Err(IntegrationError::TooManySteps { t, max_steps, y }) => {
            assert_eq!(max_steps, 10);
            assert_eq!(s.stats().n_steps, 10);
            assert_eq!(t, s.t());
            assert_eq!(&y, s.y());
            assert!(t > 0.0 && t < 100.0);
        }
        other => panic!("{other:?}"),
    }
}

/// `y' = sqrt(0.5 − t)` is NaN past `t = 0.5`: the step reaching past it fails with the last
/// good state, which lies before 0.5.
#[test]
fn nan_derivative_is_non_finite() {
    let sys = FnSystem(|t: f64, _y: &Vector1<f64>, dy: &mut Vector1<f64>| dy[0] = (0.5 - t).sqrt());
    let mut s = Dopri5::new(sys, 0.0, Vector1::new(0.0), 1.0, Options::new(1e-6, 1e-6)).unwrap();
    match s.solve() {
        Err(IntegrationError::NonFinite { t, h, y }) => {
            assert!(t <= 0.5 && t + h > 0.5, "t = {t}, h = {h}");
            assert!(y[0].is_finite());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_finite_initial_state_is_rejected() {
    let r = Dopri5::new(
        Oscillator,
        0.0f64,
        Vector2::new(f64::NAN, 1.0),
        1.0,
        Options::default(),
    );
    assert!(matches!(
        r,
        Err(IntegrationError::NonFinite { t: 0.0, h: 0.0, .. })
    ));
    let r = Rk4::new(Oscillator, 0.0f64, Vector2::new(f64::INFINITY, 1.0), 0.1);
    assert!(matches!(r, Err(IntegrationError::NonFinite { t: 0.0, .. })));
}

/// A system that fails past `t = 1` and whose projection breaks the state at `t ≥ 2`.
#[derive(Debug)]
struct Fragile {
    fail_at: f64,
    poison_at: f64,
}

#[derive(Debug, PartialEq)]
struct Broken(f64);

impl OdeSystem<f64, 1> for Fragile {
    type Error = Broken;
    fn rhs(&mut self, t: f64, _y: &Vector1<f64>, dy: &mut Vector1<f64>) -> Result<(), Broken> {
        if t > self.fail_at {
            return Err(Broken(t));
        }
        dy[0] = 1.0;
        Ok(())
    }
    fn after_step(&mut self, t: f64, y: &mut Vector1<f64>) -> Result<(), Broken> {
        if t >= self.poison_at {
            y[0] = f64::NAN;
        }
        Ok(())
    }
}

#[test]
fn system_error_carries_time_and_state() {
    let sys = Fragile {
        fail_at: 1.0,
        poison_at: f64::INFINITY,
    };
    let mut s = Dopri5::new(sys, 0.0, Vector1::new(0.0), 3.0, Options::default()).unwrap();
    match s.solve() {
        Err(IntegrationError::System { t, y, source }) => {
            assert!(t > 1.0);
            assert_eq!(source, Broken(t));
            // y' = 1 from 0: the trial state is (nearly) t.
            assert!((y[0] - t).abs() < 1e-9, "{} vs {t}", y[0]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_finite_projection_is_reported_with_h_zero() {
    let sys = Fragile {
        fail_at: f64::INFINITY,
        poison_at: 2.0,
    };
    let mut s = Dopri5::new(sys, 0.0, Vector1::new(0.0), 3.0, Options::default()).unwrap();
    match s.solve() {
        Err(IntegrationError::NonFinite { t, h, y }) => {
            assert!(t >= 2.0 && h == 0.0 && y[0].is_nan());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn invalid_options_name_the_field() {
    let field =
        |o: Options<f64, 2>| match Dopri5::new(Oscillator, 0.0, Vector2::new(0.0, 1.0), 1.0, o) {
            Err(IntegrationError::InvalidInput { field, .. }) => field,
            other => panic!("{other:?}"),
        };
    assert_eq!(field(Options::new(0.0, 1e-6)), "rtol");
    assert_eq!(field(Options::new(1e-6, -1.0)), "atol");
    assert_eq!(field(Options::new(1e-6, f64::NAN)), "atol");
    assert_eq!(field(Options::default().with_h_init(-1.0)), "h_init");
    assert_eq!(field(Options::default().with_h_max(0.0)), "h_max");
    assert_eq!(field(Options::default().with_max_steps(0)), "max_steps");
    let mut o = Options::default();
    o.controller.beta = 0.5;
    assert_eq!(field(o), "controller.beta");

    let r = Dopri5::new(
        Oscillator,
        f64::NAN,
        Vector2::new(0.0, 1.0),
        1.0,
        Options::default(),
    );
    assert!(matches!(
        r,
        Err(IntegrationError::InvalidInput { field: "t0", .. })
    ));
    let r = Dopri5::new(
        Oscillator,
        0.0,
        Vector2::new(0.0, 1.0),
        f64::NAN,
        Options::default(),
    );
    assert!(matches!(
        r,
        Err(IntegrationError::InvalidInput { field: "t_end", .. })
    ));
    let mut s = Dopri5::new(
        Oscillator,
        0.0,
        Vector2::new(0.0, 1.0),
        1.0,
        Options::default(),
    )
    .unwrap();
    assert!(matches!(
        s.solve_sampled(-0.1, |_, _| {}),
        Err(IntegrationError::InvalidInput { field: "dt", .. })
    ));
    assert!(matches!(
        s.resume(-1.0),
        Err(IntegrationError::InvalidInput { field: "t_end", .. })
    ));
    assert!(matches!(
        Rk4::new(Oscillator, 0.0, Vector2::new(0.0, 1.0), 0.0),
        Err(IntegrationError::InvalidInput { field: "h", .. })
    ));
}

/// Errors are `std::error::Error`s with readable messages.
#[test]
fn errors_display() {
    let e: IntegrationError<f64, Infallible, 1> = IntegrationError::StepSizeTooSmall {
        t: 0.5,
        h: 1e-17,
        y: Vector1::new(2.0),
    };
    assert_eq!(
        e.to_string(),
        "step size underflow at t = 0.5: h = 0.00000000000000001"
    );
    let boxed: Box<dyn std::error::Error> = Box::new(e);
    assert!(boxed.source().is_none());
}

/// `t_end == t0` is a finished integration, not an error.
#[test]
fn empty_interval() {
    let mut s = Dopri5::new(
        Oscillator,
        1.0f64,
        Vector2::new(0.0, 1.0),
        1.0,
        Options::default(),
    )
    .unwrap();
    assert_eq!(
        s.step().unwrap(),
        tumbleweed_runtime::integrate::StopReason::ReachedEnd { t: 1.0 }
    );
    assert_eq!(s.stats().n_eval, 1);
}
