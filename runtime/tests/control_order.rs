//! A continuous controller with memory converges at the integrator's order: the speed PI's
//! integral is an ODE state integrated with the rover through the same stages
//! ([`Controller::STATES`], the integrator's auxiliary states), not advanced once per step.
//!
//! Each case runs the crater with damping and wind on and the speed controller braking the
//! rover from 7 m/s towards 3 m/s (continuous, no limit reached) at steps `h`, `h/2`, `h/4`,
//! and compares the successive differences of the end state, the controller's integral and
//! the motor work: for a method of order p they shrink by `2^p` per halving. An integral
//! advanced once per step (first order) gives about 2 and fails every assertion here.
//!
//! With the torque and power limits acting, the limited torque has kinks (a jump of its
//! derivative where a limit engages or lets go) inside steps, and a step straddling one is
//! resolved to low order only: [`limits_give_the_order_they_give`] measures and asserts the
//! order that gives, for fixed steps and for Dormand–Prince's own step control.

mod common;

use common::Crater;
use tumbleweed_runtime::control::{
    ControlLoop, Controller, Limits, Rate, Shipped, SpeedPi, DEFAULT_KI, DEFAULT_KP, DEFAULT_KW,
};
use tumbleweed_runtime::integrate::Method;
use tumbleweed_runtime::{Simulation, SimulationOptions};

/// What a run ends with: the centre, the controller's integral and the motor work.
#[derive(Clone, Copy, Debug)]
struct End {
    r_s: [f64; 3],
    integral: f64,
    work: f64,
}

impl End {
    /// The largest difference to `other`, each quantity relative to its own scale.
    fn distance(&self, other: &End) -> [f64; 3] {
        let dr = (0..3)
            .map(|i| (self.r_s[i] - other.r_s[i]).abs())
            .fold(0.0, f64::max);
        [
            dr,
            (self.integral - other.integral).abs(),
            (self.work - other.work).abs(),
        ]
    }
}

fn speed_pi() -> Shipped<'static, f64> {
    Shipped::Speed(
        SpeedPi::new(3.0, DEFAULT_KP, DEFAULT_KI, f64::INFINITY)
            .unwrap()
            .with_swing_damping(DEFAULT_KW)
            .unwrap(),
    )
}

/// The crater run for `t_end` under `method` (Dormand–Prince with steps of `max_step` when
/// its tolerance is loose enough that every step is `max_step`).
fn run<C: Controller<f64>>(
    controller: C,
    limits: Limits<f64>,
    method: Method<f64>,
    max_step: f64,
    t_end: f64,
) -> End {
    let dynamics = common::dynamics(Crater, common::paper_rover(), true);
    let y0 = common::crater_initial().build(&Crater, 1.0).unwrap();
    let mut options = SimulationOptions::new(1.0, 1.0, t_end);
    options.method = method;
    options.max_step = Some(max_step);
    options.projection_tolerance = 1e-12;
    options.lost_contact = false;
    let control = ControlLoop::new(controller, limits, Rate::Continuous);
    let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
    sim.run_to_end().unwrap();
    assert_eq!(sim.stats().n_rejected, 0, "fixed steps");
    let r = sim.state().r_s();
    End {
        r_s: [r.x, r.y, r.z],
        integral: sim.control_memory()[0],
        work: sim.control().unwrap().work(),
    }
}

/// The ratios of successive differences of `ends` (at h, h/2, h/4), per quantity.
fn ratios(ends: &[End; 3]) -> [f64; 3] {
    let d1 = ends[0].distance(&ends[1]);
    let d2 = ends[1].distance(&ends[2]);
    [d1[0] / d2[0], d1[1] / d2[1], d1[2] / d2[2]]
}

const NAMES: [&str; 3] = ["centre", "integral", "motor work"];

#[test]
fn continuous_speed_control_converges_at_rk4_order() {
    let t_end = 10.0;
    let h = 0.02;
    let ends = [h, h / 2.0, h / 4.0].map(|h| {
        run(
            speed_pi(),
            Limits::none(),
            Method::Rk4 { step: h },
            h,
            t_end,
        )
    });
    println!("RK4 ends: {ends:?}");
    assert!(
        ends[2].work.abs() > 50.0 && ends[2].integral.abs() > 1.0,
        "the controller must act: {:?}",
        ends[2]
    );
    for (name, ratio) in NAMES.iter().zip(ratios(&ends)) {
        println!("RK4: halving h divides the {name} difference by {ratio:.1}");
        // Order 4: 16 (first order would give 2).
        assert!(ratio > 12.0, "{name}: ratio {ratio}");
    }
}

#[test]
fn continuous_speed_control_converges_at_dormand_prince_order() {
    let t_end = 10.0;
    let h = 0.04;
    let ends =
        [h, h / 2.0, h / 4.0].map(|h| run(speed_pi(), Limits::none(), Method::Dopri5, h, t_end));
    println!("DP5 ends: {ends:?}");
    for (name, ratio) in NAMES.iter().zip(ratios(&ends)) {
        println!("DP5: halving h divides the {name} difference by {ratio:.1}");
        // Order 5: 32 (order 4 would give 16, first order 2).
        assert!(ratio > 24.0, "{name}: ratio {ratio}");
    }
}

/// The limits of the braking run below (the demand starts at 80 N·m): the torque limit,
/// and the power limit with it.
fn torque_limit() -> Limits<f64> {
    Limits::new(60.0, f64::INFINITY).unwrap()
}
fn limits() -> Limits<f64> {
    Limits::new(60.0, 150.0).unwrap()
}

/// The errors of RK4 at h = 20, 10, 5 and 2.5 ms against a reference at h / 32 on the
/// braking run with `limits`, printed; returns how much each quantity's error fell over the
/// three halvings.
fn rk4_gains(limits: Limits<f64>, label: &str) -> [f64; 3] {
    let (t_end, h) = (10.0, 0.02);
    let rk4 = |hk: f64| run(speed_pi(), limits, Method::Rk4 { step: hk }, hk, t_end);
    let reference = rk4(h / 32.0);
    let errors: Vec<[f64; 3]> = (0..4)
        .map(|k| rk4(h / f64::from(1 << k)).distance(&reference))
        .collect();
    for (k, e) in errors.iter().enumerate() {
        println!(
            "RK4, {label}, h = {} ms: errors {e:?} (centre m, integral m, work J)",
            1e3 * h / f64::from(1 << k)
        );
    }
    let gains = [0, 1, 2].map(|q| errors[0][q] / errors[3][q]);
    for (name, gain) in NAMES.iter().zip(gains) {
        println!("RK4, {label}: the {name} error falls {gain:.0}x over three halvings");
    }
    gains
}

/// The limited torque has kinks inside steps (engaging or letting go of a limit is a jump
/// in the torque's derivative); a step straddling one has a local error of low order whose
/// size depends on where in the step the kink falls, so fixed steps converge irregularly.
/// Measured on this braking run (crater, 10 s, continuous speed PI, RK4 at h = 20 → 2.5 ms
/// against h / 32):
///
/// - the torque limit alone (60 N·m): the errors fall 200–3800× over the three halvings
///   (order 2.5–4; 4096× would be order 4). Asserted: > 100×.
/// - with the power limit (150 W) too: they fall only 9–15× (≈ first order, and not
///   monotone: 10 ms is no better than 20 ms). The power limit `τ = ±P / |θ̇|` engages and
///   lets go at every swing of the pendulum. Asserted: > 4× (it converges), not more — this
///   is the order one gets; Dormand–Prince's step control (below) is the remedy.
///
/// Dormand–Prince with its own step control (the default) stays honest about its tolerance
/// with both limits: its error estimate sees the kinks and shortens the steps there, so the
/// end state's error against a tight reference falls with the tolerance. Measured: centre
/// 1.7e-4 m, 1.5e-7 m, 5.9e-9 m and motor work 7.6e-2, 4.6e-5, 4.3e-6 J at 1e-6, 1e-8,
/// 1e-10. Asserted: at least 5× smaller per factor 100 of tolerance.
#[test]
fn limits_give_the_order_they_give() {
    let t_end = 10.0;
    for (name, gain) in NAMES.iter().zip(rk4_gains(torque_limit(), "torque limit")) {
        assert!(gain > 100.0, "torque limit, {name}: {gain}");
    }
    for (name, gain) in NAMES
        .iter()
        .zip(rk4_gains(limits(), "torque and power limits"))
    {
        assert!(gain > 4.0, "power limit, {name}: {gain}");
    }
    // Adaptive Dormand–Prince: the end state against a reference at 1e-12.
    let adaptive = |tol: f64| {
        let dynamics = common::dynamics(Crater, common::paper_rover(), true);
        let y0 = common::crater_initial().build(&Crater, 1.0).unwrap();
        let mut options = SimulationOptions::new(tol, tol, t_end);
        options.lost_contact = false;
        let control = ControlLoop::new(speed_pi(), limits(), Rate::Continuous);
        let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
        sim.run_to_end().unwrap();
        let r = sim.state().r_s();
        (
            End {
                r_s: [r.x, r.y, r.z],
                integral: sim.control_memory()[0],
                work: sim.control().unwrap().work(),
            },
            sim.stats().n_accepted,
            sim.stats().n_rejected,
        )
    };
    let (reference, _, _) = adaptive(1e-12);
    let mut errors = Vec::new();
    for tol in [1e-6, 1e-8, 1e-10] {
        let (end, accepted, rejected) = adaptive(tol);
        let d = end.distance(&reference);
        println!(
            "DP5 adaptive with the power limit, tol {tol:e}: errors {d:?} ({accepted} steps, {rejected} rejected)"
        );
        errors.push(d);
    }
    for w in errors.windows(2) {
        for (q, (a, b)) in NAMES.iter().zip(w[0].iter().zip(w[1].iter())) {
            assert!(a / b > 5.0, "{q}: errors {a:e} -> {b:e}");
        }
    }
}
