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
//! The power limit's kinks are the subject of `control_power_limit` (`tests/control.rs`).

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
fn run<C: Controller<f64>>(controller: C, method: Method<f64>, max_step: f64, t_end: f64) -> End {
    let dynamics = common::dynamics(Crater, common::paper_rover(), true);
    let y0 = common::crater_initial().build(&Crater, 1.0).unwrap();
    let mut options = SimulationOptions::new(1.0, 1.0, t_end);
    options.method = method;
    options.max_step = Some(max_step);
    options.projection_tolerance = 1e-12;
    options.lost_contact = false;
    let control = ControlLoop::new(controller, Limits::none(), Rate::Continuous);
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
    let ends = [h, h / 2.0, h / 4.0].map(|h| run(speed_pi(), Method::Rk4 { step: h }, h, t_end));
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
    let ends = [h, h / 2.0, h / 4.0].map(|h| run(speed_pi(), Method::Dopri5, h, t_end));
    println!("DP5 ends: {ends:?}");
    for (name, ratio) in NAMES.iter().zip(ratios(&ends)) {
        println!("DP5: halving h divides the {name} difference by {ratio:.1}");
        // Order 5: 32 (order 4 would give 16, first order 2).
        assert!(ratio > 24.0, "{name}: ratio {ratio}");
    }
}
