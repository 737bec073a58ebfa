//! The hinge motor driven by controllers through [`Simulation::with_control`]: the motor's
//! work closes the energy balance, sampled control holds its torque between instants that the
//! integrator stops at, the shipped controllers do their jobs on the paper's rover, and a
//! controller that returns NaN stops the run cleanly.

mod common;

use common::{Crater, Incline};
use tumbleweed_runtime::control::{
    Constant, ControlLoop, Controller, Limits, Measurement, Rate, Schedule, Shipped, SpeedPi,
    DEFAULT_KI, DEFAULT_KP, DEFAULT_KW,
};
use tumbleweed_runtime::integrate::Method;
use tumbleweed_runtime::{
    DynamicsError, InitialState, Progress, SimError, Simulation, SimulationOptions, Surface,
};

fn plane() -> Incline {
    Incline { tan_phi: 0.0 }
}

/// Runs `controller` from rest at the origin of `surface` for `t_end`, returning
/// `(t, forward speed, torque)` at each accepted step, or the message of how the run failed.
fn drive<S: Surface<f64> + Copy, C: Controller<f64>>(
    surface: S,
    controller: C,
    limits: Limits<f64>,
    rate: f64,
    t_end: f64,
) -> Result<Vec<(f64, f64, f64)>, String> {
    let dynamics = common::dynamics(surface, common::paper_rover(), true);
    let y0 = InitialState::at_rest(0.0, 0.0)
        .build(&surface, 1.0)
        .unwrap();
    let options = SimulationOptions::new(1e-8, 1e-8, t_end);
    let control = ControlLoop::new(controller, limits, Rate::from_hz(rate).unwrap());
    let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
    let mut out = Vec::new();
    loop {
        let p = sim.step().map_err(|e| e.to_string())?;
        let s = sim.state();
        let m = tumbleweed_runtime::control::measure(sim.dynamics(), sim.t(), &s.0).unwrap();
        out.push((sim.t(), m.forward_speed, sim.control().unwrap().torque()));
        if let Progress::Finished(_) = p {
            return Ok(out);
        }
    }
}

/// The step response of the speed controller with gains `(k_p, k_i, k_w)` on the plane from
/// rest to 2 m/s, `|τ_m| ≤ 60 N·m`, over 40 s.
struct StepResponse {
    /// First time at 90 % of the target (s).
    t90: f64,
    /// Largest speed (m/s).
    peak: f64,
    /// Last time outside ±2 % of the target (s).
    settled: f64,
    /// Largest |v − 2| after 20 s (m/s).
    late: f64,
    /// Largest |τ_m| (N·m).
    max_torque: f64,
}

fn step_response(kp: f64, ki: f64, kw: f64) -> Result<StepResponse, String> {
    let c = SpeedPi::new(2.0, kp, ki, 60.0)
        .unwrap()
        .with_swing_damping(kw)
        .unwrap();
    let run = drive(
        plane(),
        Shipped::Speed(c),
        Limits::new(60.0, f64::INFINITY).unwrap(),
        0.0,
        40.0,
    )?;
    Ok(StepResponse {
        t90: run.iter().find(|r| r.1 > 1.8).map_or(f64::NAN, |r| r.0),
        peak: run.iter().map(|r| r.1).fold(f64::MIN, f64::max),
        settled: run
            .iter()
            .rev()
            .find(|r| (r.1 - 2.0).abs() > 0.04)
            .map_or(0.0, |r| r.0),
        late: run
            .iter()
            .filter(|r| r.0 > 20.0)
            .map(|r| (r.1 - 2.0).abs())
            .fold(0.0, f64::max),
        max_torque: run.iter().map(|r| r.2.abs()).fold(0.0, f64::max),
    })
}

/// The default gains do what [`DEFAULT_KP`]'s documentation says they were chosen for, and
/// the swing damping is what keeps the pendulum's mode from ringing.
#[test]
fn default_speed_gains_meet_their_documented_step_response() {
    let d = step_response(DEFAULT_KP, DEFAULT_KI, DEFAULT_KW).expect("the defaults run");
    println!(
        "defaults: t90 {:.2} s, peak {:.3} m/s, settled (2 %) {:.2} s, late {:.2e} m/s, max |τ| {:.1} N·m",
        d.t90, d.peak, d.settled, d.late, d.max_torque
    );
    assert!(d.t90 <= 3.0, "90 % after {} s", d.t90);
    assert!(d.peak <= 2.0 * 1.08, "overshoot to {}", d.peak);
    assert!(d.settled <= 13.0, "within 2 % only after {} s", d.settled);
    assert!(d.late < 0.04, "late error {}", d.late);
    assert!(d.max_torque <= 45.0, "peak torque {}", d.max_torque);
    // Without swing damping the same gains excite the pendulum's swing mode until the run
    // fails; with half the damping it still settles.
    let undamped = step_response(DEFAULT_KP, DEFAULT_KI, 0.0);
    println!(
        "k_w = 0: {:?}",
        undamped.as_ref().map(|r| r.late).map_err(|e| e.to_string())
    );
    assert!(
        undamped.is_err() || undamped.as_ref().is_ok_and(|r| r.late > 0.1),
        "without swing damping the default gains should not settle"
    );
    let half = step_response(DEFAULT_KP, DEFAULT_KI, DEFAULT_KW / 2.0).expect("k_w / 2 runs");
    assert!(half.late < 0.04, "k_w / 2: late error {}", half.late);
}

/// The crater run of the paper's rover under a torque schedule through `pts`, sampled at
/// `rate` Hz: `(t, held torque)` at the start and at every step end, and the rejected steps.
fn scheduled_crater_run(
    options: &SimulationOptions<f64>,
    pts: &[(f64, f64)],
    rate: f64,
) -> (Vec<(f64, f64)>, usize) {
    let dynamics = common::dynamics(Crater, common::paper_rover(), true);
    let y0 = common::crater_initial().build(&Crater, 1.0).unwrap();
    let control = ControlLoop::new(
        Shipped::Schedule(Schedule::new(pts).unwrap()),
        Limits::none(),
        Rate::from_hz(rate).unwrap(),
    );
    let mut sim = Simulation::with_control(dynamics, y0, options, control).unwrap();
    let mut ends = vec![(0.0, sim.control().unwrap().torque())];
    loop {
        let done = matches!(sim.step().unwrap(), Progress::Finished(_));
        ends.push((sim.t(), sim.control().unwrap().torque()));
        if done {
            return (ends, sim.stats().n_rejected);
        }
    }
}

fn default_speed(target: f64, max_torque: f64) -> SpeedPi<f64> {
    SpeedPi::new(target, DEFAULT_KP, DEFAULT_KI, max_torque)
        .unwrap()
        .with_swing_damping(DEFAULT_KW)
        .unwrap()
}

/// A constant controller is the same model as the torque set on the dynamics: bit for bit.
#[test]
fn constant_controller_equals_a_set_torque() {
    let surface = Crater;
    let y0 = common::crater_initial().build(&surface, 1.0).unwrap();
    let options = SimulationOptions::new(1e-8, 1e-8, 10.0);
    let mut set = common::dynamics(surface, common::paper_rover(), true);
    set.set_motor_torque(-12.5);
    let mut a = Simulation::new(set, y0, &options).unwrap();
    a.run_to_end().unwrap();
    let control = ControlLoop::new(Constant { torque: -12.5 }, Limits::none(), Rate::Continuous);
    let passive = common::dynamics(surface, common::paper_rover(), true);
    let mut b = Simulation::with_control(passive, y0, &options, control).unwrap();
    b.run_to_end().unwrap();
    assert_eq!(a.state(), b.state());
    assert_eq!(a.stats().n_accepted, b.stats().n_accepted);
    let work: f64 = b.control().unwrap().work();
    assert!(work.abs() > 10.0, "{work}");
}

/// With damping and air off, `E(t) − E(0)` is the motor's work: at every step, to the
/// integrator's tolerance, continuous and sampled, driving and braking.
#[test]
fn motor_work_is_the_energy_gained_without_losses() {
    for rate in [0.0, 20.0, 7.0] {
        let surface = Crater;
        let dynamics = common::dynamics(surface, common::undamped_rover(), false);
        let y0 = common::crater_initial().build(&surface, 1.0).unwrap();
        let e0 = dynamics.energy(&y0.0).unwrap();
        let mut options = SimulationOptions::new(1e-10, 1e-10, 30.0);
        options.lost_contact = false;
        // Towards 3 m/s from 7 m/s: brakes first, then holds the speed against the slopes.
        let control = ControlLoop::new(
            Shipped::Speed(default_speed(3.0, 60.0)),
            Limits::new(60.0, 150.0).unwrap(),
            Rate::from_hz(rate).unwrap(),
        );
        let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
        let (mut worst, mut largest): (f64, f64) = (0.0, 0.0);
        loop {
            let done = matches!(sim.step().unwrap(), Progress::Finished(_));
            let e = sim.dynamics().energy(&sim.state().0).unwrap();
            let w = sim.control().unwrap().work();
            worst = worst.max((e - e0 - w).abs());
            largest = largest.max(w.abs());
            if done {
                break;
            }
        }
        println!("rate {rate} Hz: |motor work| up to {largest:.1} J, max |E − E0 − W| = {worst:.2e} J (E0 = {e0:.1} J)");
        assert!(largest > 0.2 * e0, "the motor must matter: {largest}");
        assert!(worst < 1e-7 * e0, "balance off by {worst:e}");
    }
}

/// Sampled control: the integrator stops at every instant k / rate, and the torque is
/// constant in between.
#[test]
fn sampled_control_stops_at_every_instant_and_holds() {
    let rate = 8.0;
    let options = SimulationOptions::new(1e-6, 1e-6, 20.0);
    let pts = [(0.0, 0.0), (5.0, -30.0), (12.0, 20.0), (20.0, 0.0)];
    let (steps, _) = scheduled_crater_run(&options, &pts, rate);
    for k in 0..=160 {
        let t_k = k as f64 / rate;
        assert!(
            steps.iter().any(|&(t, _)| t == t_k),
            "no step ends on the instant {t_k}"
        );
    }
    // The torque held after each step is the schedule at the last instant, and changes only
    // at instants.
    for w in steps[..steps.len() - 1].windows(2) {
        let ((_, tau0), (t1, tau1)) = (w[0], w[1]);
        let k = (t1 * rate).round();
        if (t1 * rate - k).abs() > 1e-12 {
            assert_eq!(tau0, tau1, "torque changed between instants at {t1}");
        }
        let held = Schedule::new(&pts)
            .unwrap()
            .at((t1 * rate + 1e-9).floor() / rate);
        assert!((tau1 - held).abs() < 1e-12, "at {t1}: {tau1} vs {held}");
    }
    // More steps than instants: the integrator still takes its own steps too.
    assert!(steps.len() > 160);
}

/// The speed controller with its default gains takes the paper's rover from rest to 2 m/s on
/// the plane and holds it there, continuous and at 50 Hz.
#[test]
fn speed_controller_holds_two_metres_per_second_on_the_plane() {
    for rate in [0.0, 50.0] {
        let run = drive(
            plane(),
            Shipped::Speed(default_speed(2.0, 60.0)),
            Limits::new(60.0, 300.0).unwrap(),
            rate,
            40.0,
        )
        .expect("the speed controller runs");
        let t90 = run.iter().find(|r| r.1 > 1.8).map_or(f64::NAN, |r| r.0);
        let late = run
            .iter()
            .filter(|r| r.0 > 20.0)
            .map(|r| (r.1 - 2.0).abs())
            .fold(0.0, f64::max);
        println!("rate {rate} Hz: 90 % at {t90:.2} s, |v − 2| ≤ {late:.2e} m/s after 20 s");
        assert!(t90 < 5.0, "{t90}");
        assert!(late < 0.01, "{late}");
    }
}

/// The brake holds the rover at rest on a 0.1 rad incline when its limit exceeds the holding
/// torque `m g r sin φ ≈ 25.5 N·m`, and cannot below it.
#[test]
fn brake_holds_on_a_slope_within_its_limit() {
    let slope = Incline {
        tan_phi: 0.1_f64.tan(),
    };
    for (max_torque, holds) in [(40.0, true), (15.0, false)] {
        let brake = Shipped::Brake(default_speed(0.0, max_torque));
        let run = drive(
            slope,
            brake,
            Limits::new(max_torque, f64::INFINITY).unwrap(),
            0.0,
            40.0,
        )
        .expect("the brake runs");
        let late = run
            .iter()
            .filter(|r| r.0 > 30.0)
            .map(|r| r.1.abs())
            .fold(0.0, f64::max);
        let tau = run.last().unwrap().2;
        println!(
            "max_torque {max_torque}: speed after 30 s up to {late:.2e} m/s, torque {tau:.2} N·m"
        );
        if holds {
            assert!(late < 1e-3, "{late}");
            let hold = 26.0 * 9.81 * 0.1_f64.sin();
            assert!((tau.abs() - hold).abs() < 0.5, "{tau} vs {hold}");
        } else {
            assert!(late > 1.0, "{late}");
        }
    }
}

/// A controller that returns NaN from t = 1.5 s stops the run there with the reason.
#[test]
fn nan_demand_stops_the_run_at_that_time() {
    #[derive(Clone, Copy, Debug)]
    struct Broken;
    impl Controller<f64> for Broken {
        fn demand(&self, m: &Measurement<f64>) -> f64 {
            if m.t >= 1.5 {
                f64::NAN
            } else {
                -5.0
            }
        }
    }
    for (rate, earliest, latest) in [(10.0, 1.5, 1.5), (0.0, 1.5, 1.8)] {
        let surface = Crater;
        let dynamics = common::dynamics(surface, common::paper_rover(), true);
        let y0 = common::crater_initial().build(&surface, 1.0).unwrap();
        let options = SimulationOptions::new(1e-6, 1e-6, 10.0);
        let control = ControlLoop::new(Broken, Limits::none(), Rate::from_hz(rate).unwrap());
        let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
        match sim.run(0.1, |_, _| {}) {
            Err(SimError::Dynamics {
                t,
                source: DynamicsError::TorqueNotFinite,
                ..
            }) => assert!(
                (earliest..=latest).contains(&t),
                "rate {rate}: stopped at {t}"
            ),
            other => panic!("rate {rate}: {other:?}"),
        }
        assert!(sim.t() < 1.5 + 1e-12 && sim.state().0.iter().all(|v| v.is_finite()));
    }
}

/// The lean metrics of a driven run ([`Simulation::step_observed`]): their motor work equals
/// the control loop's own (exact per step when sampled, Gauss–Legendre when continuous) and
/// closes `E + dissipated − wind work − motor work = E0` with damping on, to the integrator's
/// tolerance, continuous and sampled.
#[test]
fn metrics_account_for_the_motor_work() {
    for rate in [0.0, 20.0, 7.0] {
        let surface = Crater;
        let dynamics = common::dynamics(surface, common::paper_rover(), true);
        let y0 = common::crater_initial().build(&surface, 1.0).unwrap();
        let mut options = SimulationOptions::new(1e-10, 1e-10, 30.0);
        options.lost_contact = false;
        let control = ControlLoop::new(
            Shipped::Speed(default_speed(3.0, 60.0)),
            Limits::new(60.0, 150.0).unwrap(),
            Rate::from_hz(rate).unwrap(),
        );
        let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
        let mut metrics = sim.metrics().unwrap();
        sim.run_observed(&mut metrics).unwrap();
        let report = metrics.report();
        let i = report.integrals;
        let loop_work = sim.control().unwrap().work();
        println!(
            "rate {rate} Hz: motor work {:.6} J (loop {loop_work:.6} J), spent {:.3} J, balance residual {:.2e} J (E0 = {:.1} J, dissipated {:.1} J)",
            i.motor_work, i.motor_spent, report.energy_balance_residual, report.initial_energy, i.dissipated
        );
        assert!(
            i.motor_work.abs() > 50.0,
            "the motor must matter: {}",
            i.motor_work
        );
        assert!(i.motor_spent >= i.motor_work.max(0.0) - 1e-9);
        assert!(
            (i.motor_work - loop_work).abs() < 1e-7 * report.initial_energy.abs(),
            "metrics {} vs loop {loop_work}",
            i.motor_work
        );
        assert!(
            report.energy_balance_residual < 1e-7 * report.initial_energy.abs(),
            "{}",
            report.energy_balance_residual
        );
    }
}

/// The fixed-step RK4 ([`Method::Rk4`]) with a controller: a run of `controller` on the
/// crater, damping and wind on, with step `h`, fed to the metrics.
fn rk4_run<C: Controller<f64>>(
    controller: C,
    limits: Limits<f64>,
    rate: f64,
    h: f64,
    t_end: f64,
) -> (
    Simulation<f64, Crater, C>,
    tumbleweed_runtime::metrics::Report<f64>,
) {
    let surface = Crater;
    let dynamics = common::dynamics(surface, common::paper_rover(), true);
    let y0 = common::crater_initial().build(&surface, 1.0).unwrap();
    let mut options = SimulationOptions::new(1e-6, 1e-6, t_end);
    options.method = Method::Rk4 { step: h };
    options.lost_contact = false;
    let control = ControlLoop::new(controller, limits, Rate::from_hz(rate).unwrap());
    let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
    let mut metrics = sim.metrics().unwrap();
    sim.run_observed(&mut metrics).unwrap();
    (sim, metrics.report())
}

/// RK4 with sampled control stops at every control instant `k / rate` (a step cut short
/// there when the instant is off its grid) and otherwise keeps its grid `n h`; no step is
/// longer than `h`, and the torque changes only at instants.
#[test]
fn rk4_stops_at_every_control_instant_and_keeps_its_grid() {
    let (h, rate, t_end): (f64, f64, f64) = (0.01, 7.0, 10.0);
    let mut options = SimulationOptions::new(1e-6, 1e-6, t_end);
    options.method = Method::Rk4 { step: h };
    let pts = [(0.0, 0.0), (3.0, -30.0), (7.0, 20.0), (10.0, 0.0)];
    let (ends, rejected) = scheduled_crater_run(&options, &pts, rate);
    let near = |t: f64, grid: f64| ((t / grid).round() * grid - t).abs() < 1e-9 * grid;
    let instants = (t_end * rate).floor() as usize;
    for k in 1..=instants {
        let t_k = k as f64 / rate;
        assert!(
            ends.iter().any(|&(t, _)| (t - t_k).abs() < 1e-12),
            "no step ends on the instant {t_k}"
        );
    }
    for w in ends.windows(2) {
        let ((t0, tau0), (t1, tau1)) = (w[0], w[1]);
        assert!(t1 - t0 <= h * (1.0 + 1e-9), "a step of {} s", t1 - t0);
        assert!(
            near(t1, h) || near(t1, 1.0 / rate) || t1 == t_end,
            "the step end {t1} is neither on the grid nor an instant"
        );
        if !near(t1, 1.0 / rate) {
            assert_eq!(tau0, tau1, "torque changed between instants at {t1}");
        }
    }
    // Every grid step, plus one for each instant off the grid (which cuts a step in two).
    let grid_steps = (t_end / h).round() as usize;
    let off_grid = (1..=instants)
        .filter(|&k| !near(k as f64 / rate, h))
        .count();
    assert_eq!(
        off_grid, 60,
        "k / 7 s is on the 10 ms grid for k = 7, 14, …, 70 only"
    );
    assert_eq!(ends.len() - 1, grid_steps + off_grid);
    assert_eq!(rejected, 0);
}

/// With damping and wind on and the speed controller driving, RK4's metrics close
/// `E + dissipated − wind work − motor work = E0` to the method's accuracy: the residual
/// falls with the fourth power of the step (halving `h` divides it by about 16; at least 12
/// is required), sampled at a rate on the step grid (20 Hz) and one off it (7 Hz), and
/// continuous. The metrics' motor work (quadrature of `τ θ̇` over the dense output) and the
/// loop's (`Σ τ_k Δθ` sampled, Gauss–Legendre continuous) converge to each other alike.
///
/// Continuous with the power limit acting, the limited torque has kinks inside steps and
/// the order drops (halving 10 ms gave 3.2); `tests/control_order.rs` measures and asserts
/// the order that gives.
#[test]
fn rk4_closes_the_energy_balance_with_the_motor_to_its_order() {
    let limited = Limits::new(60.0, 150.0).unwrap();
    let torque_only = Limits::new(60.0, f64::INFINITY).unwrap();
    for (rate, limits) in [(20.0, limited), (7.0, limited), (0.0, torque_only)] {
        let (mut residuals, mut gaps) = (Vec::new(), Vec::new());
        let mut e0 = 0.0;
        for h in [0.01, 0.005] {
            let controller = Shipped::Speed(default_speed(3.0, 60.0));
            let (sim, report) = rk4_run(controller, limits, rate, h, 20.0);
            let i = report.integrals;
            let loop_work = sim.control().unwrap().work();
            let gap = (i.motor_work - loop_work).abs();
            e0 = report.initial_energy;
            println!(
                "rk4 h = {h}, rate {rate} Hz: motor work {:.4} J (loop: {gap:.2e} J apart), dissipated {:.1} J, balance residual {:.3e} J (E0 = {e0:.1} J), {} steps",
                i.motor_work, i.dissipated, report.energy_balance_residual,
                sim.stats().n_accepted
            );
            assert!(i.motor_work.abs() > 50.0, "the motor must matter");
            residuals.push(report.energy_balance_residual);
            gaps.push(gap);
        }
        let (ratio, gap_ratio) = (residuals[0] / residuals[1], gaps[0] / gaps[1]);
        println!("rate {rate} Hz: halving h divides the residual by {ratio:.1}, the gap by {gap_ratio:.1}");
        assert!(ratio > 12.0, "rate {rate}: residuals {residuals:?}");
        // (Continuous, both are quadratures over the same interpolant: apart by rounding.)
        assert!(
            gap_ratio > 8.0 || gaps[1] < 1e-12 * e0,
            "rate {rate}: work gaps {gaps:?}"
        );
        assert!(residuals[0] < 1e-6 * e0, "rate {rate}: {residuals:?}");
    }
}

/// A controller that returns NaN from t = 1.5 s stops an RK4 run there: exactly at the
/// instant when sampled, within one step when continuous; the state kept is finite.
#[test]
fn rk4_nan_demand_stops_the_run_at_that_time() {
    #[derive(Clone, Copy, Debug)]
    struct Broken;
    impl Controller<f64> for Broken {
        fn demand(&self, m: &Measurement<f64>) -> f64 {
            if m.t >= 1.5 {
                f64::NAN
            } else {
                -5.0
            }
        }
    }
    let h = 0.01;
    for (rate, latest) in [(10.0, 1.5), (0.0, 1.5 + h)] {
        let surface = Crater;
        let dynamics = common::dynamics(surface, common::paper_rover(), true);
        let y0 = common::crater_initial().build(&surface, 1.0).unwrap();
        let mut options = SimulationOptions::new(1e-6, 1e-6, 10.0);
        options.method = Method::Rk4 { step: h };
        let control = ControlLoop::new(Broken, Limits::none(), Rate::from_hz(rate).unwrap());
        let mut sim = Simulation::with_control(dynamics, y0, &options, control).unwrap();
        match sim.run(0.1, |_, _| {}) {
            Err(SimError::Dynamics {
                t,
                source: DynamicsError::TorqueNotFinite,
                ..
            }) => assert!(
                (1.5 - h..=latest + 1e-12).contains(&t),
                "rate {rate}: stopped at {t}"
            ),
            other => panic!("rate {rate}: {other:?}"),
        }
        assert!(sim.t() <= 1.5 + 1e-12 && sim.t() > 1.4);
        assert!(sim.state().0.iter().all(|v| v.is_finite()));
    }
}
