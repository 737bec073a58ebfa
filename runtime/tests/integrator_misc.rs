//! The projection hook and honest evaluation counts, f32, and the fixed-step RK4.

mod integrator_common;

use core::convert::Infallible;
use integrator_common::*;
use tumbleweed_runtime::integrate::{
    Direction, Dopri5, EventSet, EventSpec, OdeSystem, Options, Rk4, StopReason,
};
use tumbleweed_runtime::nalgebra::{Vector1, Vector2};

/// Rotation on the unit circle, `y' = (−y₁, y₀)`, whose `after_step` optionally projects
/// back onto `‖y‖ = 1` and counts its calls.
#[derive(Debug, Default)]
struct Circle {
    project: bool,
    calls: usize,
}

impl OdeSystem<f64, 2> for Circle {
    type Error = Infallible;
    fn rhs(&mut self, _t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) -> Result<(), Infallible> {
        dy[0] = -y[1];
        dy[1] = y[0];
        Ok(())
    }
    fn after_step(&mut self, _t: f64, y: &mut Vector2<f64>) -> Result<(), Infallible> {
        self.calls += 1;
        if self.project {
            *y /= y.norm();
        }
        Ok(())
    }
}

/// A changed state costs one extra evaluation per step, counted; an unchanged one none.
#[test]
fn projection_refreshes_the_fsal_derivative_and_counts_it() {
    for project in [false, true] {
        let sys = Circle { project, calls: 0 };
        let mut s = Dopri5::new(
            sys,
            0.0,
            Vector2::new(1.0, 0.0),
            20.0,
            Options::new(1e-6, 1e-6),
        )
        .unwrap();
        let mut worst_norm = 0.0f64;
        while !s.step().unwrap().is_finished() {
            worst_norm = worst_norm.max((s.y().norm() - 1.0).abs());
            // The derivative used by the next step belongs to the current (projected) state.
            assert_eq!(*s.derivative(), Vector2::new(-s.y()[1], s.y()[0]));
        }
        let st = *s.stats();
        assert_eq!(s.system().calls, st.n_accepted);
        if project {
            assert!(worst_norm <= 2.0 * f64::EPSILON, "{worst_norm:e}");
            // Normalising changes the last bits in (nearly) every step.
            assert!(st.n_refresh + 2 >= st.n_accepted, "{st:?}");
        } else {
            assert_eq!(st.n_refresh, 0);
            assert!(
                worst_norm > 1e-8,
                "the unprojected run drifts: {worst_norm:e}"
            );
        }
        assert_eq!(st.n_eval, 2 + 6 * st.n_steps + st.n_refresh);
        println!("project {project}: {st:?}, worst |‖y‖ − 1| = {worst_norm:e}");
    }
}

#[test]
fn f32_oscillator_and_event() {
    #[derive(Debug)]
    struct Zero;
    impl EventSet<f32, Oscillator, 2, 1> for Zero {
        fn spec(&self, _: usize) -> EventSpec {
            EventSpec::terminal(Direction::Falling)
        }
        fn value(
            &mut self,
            _: &Oscillator,
            _: usize,
            _: f32,
            y: &Vector2<f32>,
        ) -> Result<f32, Infallible> {
            Ok(y[0])
        }
    }
    let mut s = Dopri5::new(
        Oscillator,
        0.0f32,
        Vector2::new(0.0, 1.0),
        10.0,
        Options::new(1e-4, 1e-4),
    )
    .unwrap();
    s.solve().unwrap();
    let err = max_abs_diff(s.y(), &Vector2::new(10f32.sin(), 10f32.cos()));
    println!("f32 error at t = 10: {err:e}, {:?}", s.stats());
    assert!(err < 1e-3, "{err}");

    let mut s = Dopri5::with_events(
        Oscillator,
        Zero,
        0.0f32,
        Vector2::new(0.0, 1.0),
        10.0,
        Options::new(1e-6, 1e-6),
    )
    .unwrap();
    let StopReason::TerminalEvent(hit) = s.solve().unwrap() else {
        panic!("no event")
    };
    // f32 resolves π to ~2e-7; the root finder stops at 8 ε relative.
    assert!((hit.t - core::f32::consts::PI).abs() < 1e-5, "{}", hit.t);
}

/// RK4's global error is O(h⁴): halving h divides it by ≈ 16.
#[test]
fn rk4_has_order_four() {
    let error = |h: f64| {
        let mut r = Rk4::new(Oscillator, 0.0f64, Vector2::new(0.0, 1.0), h).unwrap();
        r.integrate_to(2.0, |_, _| {}).unwrap();
        assert_eq!(r.t(), 2.0);
        max_abs_diff(r.y(), &Vector2::new(2f64.sin(), 2f64.cos()))
    };
    let (e1, e2, e3) = (error(0.1), error(0.05), error(0.025));
    let (r1, r2) = (e1 / e2, e2 / e3);
    println!("RK4 errors {e1:e} {e2:e} {e3:e}, ratios {r1} {r2}");
    assert!(
        (15.0..17.0).contains(&r1) && (15.0..17.0).contains(&r2),
        "{r1} {r2}"
    );
}

#[test]
fn rk4_steps_calls_the_hook_and_lands_on_t_end() {
    let sys = Circle {
        project: true,
        calls: 0,
    };
    let mut r = Rk4::new(sys, 0.0, Vector2::new(1.0, 0.0), 0.1).unwrap();
    let mut times = Vec::new();
    r.integrate_to(1.05, |t, _| times.push(t)).unwrap();
    // Ten steps of 0.1 and a last one of 0.05.
    assert_eq!(times.len(), 11);
    assert_eq!(times[9], 1.0);
    assert_eq!(*times.last().unwrap(), 1.05);
    assert_eq!(r.system().calls, 11);
    assert_eq!(r.stats().n_eval, 44);
    assert!((r.y().norm() - 1.0).abs() <= 2.0 * f64::EPSILON);
    // step() continues from t_end on the same grid spacing.
    assert!((r.step().unwrap() - 1.15).abs() < 1e-15);
}

/// RK4 in f32 on the decay problem.
#[test]
fn rk4_f32() {
    let mut r = Rk4::new(Decay { k: 1.0f32 }, 0.0, Vector1::new(1.0), 0.01).unwrap();
    for _ in 0..100 {
        r.step().unwrap();
    }
    assert!((r.t() - 1.0).abs() < 1e-6);
    assert!((r.y()[0] - (-1.0f32).exp()).abs() < 1e-6, "{}", r.y()[0]);
}

/// A negative step integrates backwards and `integrate_to` lands on the earlier end.
#[test]
fn rk4_backwards() {
    let k = 0.7f64;
    let mut r = Rk4::new(Decay { k }, 2.0, Vector1::new((-k * 2.0).exp()), -0.01).unwrap();
    r.integrate_to(0.0, |_, _| {}).unwrap();
    assert_eq!(r.t(), 0.0);
    assert!((r.y()[0] - 1.0).abs() < 1e-10, "{}", r.y()[0]);
    assert_eq!(r.stats().n_steps, 200);
    assert!(
        r.integrate_to(1.0, |_, _| {}).is_err(),
        "t_end behind the direction of h"
    );
}

/// `Method::Rk4` inside the event-capable integrator takes the same steps as `Rk4` (the
/// same states, bit for bit, on the grid `n·h`), ends exactly at `t_end` with a shortened
/// last step, costs four evaluations a step, and stops at a terminal event located on its
/// cubic Hermite interpolant.
#[test]
fn the_rk4_method_steps_like_rk4_and_sees_events() {
    let h = 0.1;
    let mut reference = Rk4::new(Oscillator, 0.0f64, Vector2::new(0.0, 1.0), h).unwrap();
    let options = Options::new(1e-6, 1e-6).with_rk4(h);
    let mut s = Dopri5::new(Oscillator, 0.0, Vector2::new(0.0, 1.0), 1.05, options).unwrap();
    let mut times = Vec::new();
    loop {
        let reason = s.step().unwrap();
        times.push(s.t());
        if reason.is_finished() {
            assert_eq!(reason, StopReason::ReachedEnd { t: 1.05 });
            break;
        }
        reference.step().unwrap();
        assert_eq!(s.t(), reference.t());
        assert_eq!(s.y(), reference.y());
    }
    assert_eq!(times.len(), 11);
    assert_eq!(*times.last().unwrap(), 1.05);
    assert_eq!(s.stats().n_eval, 1 + 4 * 11);
    assert_eq!(s.stats().n_rejected, 0);
    // A remainder under h/1000 joins the last step instead of becoming a step of its own.
    let mut s = Dopri5::new(Oscillator, 0.0, Vector2::new(0.0, 1.0), 1.00005, options).unwrap();
    assert_eq!(s.solve().unwrap(), StopReason::ReachedEnd { t: 1.00005 });
    assert_eq!(s.stats().n_accepted, 10);

    // y₀ = sin t falls through zero at π.
    struct CrossZero;
    impl EventSet<f64, Oscillator, 2, 1> for CrossZero {
        fn spec(&self, _: usize) -> EventSpec {
            EventSpec::terminal(Direction::Falling)
        }
        fn value(
            &mut self,
            _: &Oscillator,
            _: usize,
            _: f64,
            y: &Vector2<f64>,
        ) -> Result<f64, Infallible> {
            Ok(y[0])
        }
    }
    let mut s = Dopri5::with_events(
        Oscillator,
        CrossZero,
        0.0,
        Vector2::new(0.0, 1.0),
        10.0,
        Options::new(1e-6, 1e-6).with_rk4(0.01),
    )
    .unwrap();
    let StopReason::TerminalEvent(hit) = s.solve().unwrap() else {
        panic!("no event")
    };
    assert!((hit.t - core::f64::consts::PI).abs() < 1e-8, "{}", hit.t);
    // The step limit holds for the fixed step too.
    let tiny = Options::new(1e-6, 1e-6).with_rk4(1e-300).with_max_steps(50);
    let mut s = Dopri5::new(Oscillator, 0.0, Vector2::new(0.0, 1.0), 1.0, tiny).unwrap();
    assert!(matches!(
        s.solve(),
        Err(tumbleweed_runtime::integrate::IntegrationError::TooManySteps { max_steps: 50, .. })
    ));
}

/// `y' = 0` with one auxiliary state `z' = ω cos ωt` (`z = sin ωt`): `y` alone would let the
/// step grow to the whole interval, so only `z` in the error norm keeps the steps short.
#[derive(Debug, Default)]
struct QuietWithAux {
    z: f64,
    t: f64,
}

impl QuietWithAux {
    const OMEGA: f64 = 10.0;
}

impl OdeSystem<f64, 1> for QuietWithAux {
    type Error = Infallible;
    const AUX: usize = 1;
    fn set_aux(&mut self, z: &tumbleweed_runtime::integrate::Aux<f64>) {
        self.z = z[0];
    }
    fn aux_rate(&self) -> tumbleweed_runtime::integrate::Aux<f64> {
        Vector2::new(Self::OMEGA * (Self::OMEGA * self.t).cos(), 0.0)
    }
    fn rhs(&mut self, t: f64, _y: &Vector1<f64>, dy: &mut Vector1<f64>) -> Result<(), Infallible> {
        self.t = t;
        dy[0] = 0.0;
        Ok(())
    }
}

/// The auxiliary states are part of the error norm: `z` comes out to the tolerance's order.
#[test]
fn auxiliary_states_are_error_controlled() {
    let (t_end, tol) = (10.0, 1e-8);
    let mut s = Dopri5::new(
        QuietWithAux::default(),
        0.0,
        Vector1::new(1.0),
        t_end,
        Options::new(tol, tol),
    )
    .unwrap();
    s.solve().unwrap();
    let err = (s.aux()[0] - (QuietWithAux::OMEGA * t_end).sin()).abs();
    assert!(err < 100.0 * tol, "z error {err:.2e}");
    assert!(s.stats().n_accepted > 50, "{:?}", s.stats());
    assert_eq!(s.y()[0], 1.0);
}
