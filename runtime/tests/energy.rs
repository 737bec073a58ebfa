//! SPEC section 8, energy: without damping and air, `E` is constant to integrator tolerance
//! over 60 s on both surfaces; with them, `E(t) + ∫ dissipation − ∫ f_w·ṙ_s` is; with the
//! hinge motor driven as well, `E(t) + ∫ dissipation − ∫ f_w·ṙ_s − ∫ τ_m θ̇` is.
//!
//! The balance integrates `dE/dt = −b_r‖ṙ_s‖² − b_s (n_s·ω_s)² − b_p θ̇² + f_w·ṙ_s + τ_m θ̇`
//! as a 17th state of the same Dormand–Prince run, so the quadrature has the integrator's own
//! error control and order rather than that of a sampled sum; the motor work `∫ τ_m θ̇` alone
//! is the 18th.

mod common;

use common::{Crater, WaveField};
use tumbleweed_runtime::integrate::{Dopri5, OdeSystem, Options};
use tumbleweed_runtime::nalgebra::SVector;
use tumbleweed_runtime::projection::project;
use tumbleweed_runtime::{
    Dynamics, DynamicsError, InitialState, Rover, Simulation, SimulationOptions, Surface,
};

fn undamped_run<S: Surface<f64> + Copy>(surface: S, initial: InitialState<f64>) -> (f64, f64) {
    let rover = common::undamped_rover::<f64>();
    let dynamics = common::dynamics(surface, rover, false);
    let y0 = initial.build(&surface, 1.0).unwrap();
    let e0 = dynamics.energy(&y0.0).unwrap();
    // Undamped, the rover reaches the wave field at about 15 m/s and the normal force of the
    // rigid contact goes negative over the first crests (t ≈ 6.8 s): physically it would take
    // off. The equations stay a valid ODE with a bilateral contact, and energy conservation
    // is a property of that ODE, so the lost-contact stop is off here.
    let mut options = SimulationOptions::new(1e-10, 1e-10, 60.0);
    options.lost_contact = false;
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut worst: f64 = 0.0;
    loop {
        let done = matches!(
            sim.step().unwrap(),
            tumbleweed_runtime::Progress::Finished(_)
        );
        let e = sim.dynamics().energy(&sim.state().0).unwrap();
        worst = worst.max((e - e0).abs());
        if done {
            break;
        }
    }
    println!(
        "E0 = {e0:.6} J, max |E − E0| = {worst:.3e} J ({:.3e} relative), {:?}, residuals {:?}",
        worst / e0.abs(),
        sim.stats(),
        sim.max_residuals()
    );
    (worst, e0)
}

#[test]
fn energy_is_conserved_on_the_crater() {
    let (drift, e0) = undamped_run(Crater, common::crater_initial());
    assert!(drift < 1e-7 * e0.abs(), "drift {drift:e} of {e0}");
}

#[test]
fn energy_is_conserved_on_the_wavefield() {
    let (drift, e0) = undamped_run(WaveField, common::wavefield_initial());
    assert!(drift < 1e-7 * e0.abs(), "drift {drift:e} of {e0}");
}

/// The rover's 16 states, `W(t) = ∫ dE/dt` (the 17th) and the motor work `∫ τ_m θ̇` (the
/// 18th), with the motor torque `torque(t)`.
struct Balance<S> {
    dynamics: Dynamics<f64, S>,
    torque: fn(f64) -> f64,
}

impl<S: Surface<f64>> OdeSystem<f64, 18> for Balance<S> {
    type Error = DynamicsError<f64>;
    fn rhs(
        &mut self,
        t: f64,
        y: &SVector<f64, 18>,
        dydt: &mut SVector<f64, 18>,
    ) -> Result<(), Self::Error> {
        let ys: SVector<f64, 16> = y.fixed_rows::<16>(0).into_owned();
        let mut d = SVector::<f64, 16>::zeros();
        self.dynamics.set_motor_torque((self.torque)(t));
        self.dynamics.rhs(&ys, &mut d)?;
        dydt.fixed_rows_mut::<16>(0).copy_from(&d);
        let diag = self.dynamics.diagnostics(&ys)?;
        dydt[16] = diag.energy_rate;
        dydt[17] = diag.power_motor;
        Ok(())
    }
    fn after_step(&mut self, _t: f64, y: &mut SVector<f64, 18>) -> Result<(), Self::Error> {
        let mut ys: SVector<f64, 16> = y.fixed_rows::<16>(0).into_owned();
        project(self.dynamics.surface(), 1.0, &mut ys, 1e-11)?;
        y.fixed_rows_mut::<16>(0).copy_from(&ys);
        Ok(())
    }
}

/// `(max |E − W − E0|, max |E − E0|, E0, motor work at the end)` over 60 s.
fn damped_balance<S: Surface<f64> + Copy>(
    surface: S,
    initial: InitialState<f64>,
    torque: fn(f64) -> f64,
) -> (f64, f64, f64, f64) {
    let rover: Rover<f64> = common::paper_rover();
    let dynamics = common::dynamics(surface, rover, true);
    let y0 = initial.build(&surface, 1.0).unwrap();
    let e0 = dynamics.energy(&y0.0).unwrap();
    let mut y = SVector::<f64, 18>::zeros();
    y.fixed_rows_mut::<16>(0).copy_from(&y0.0);
    let mut solver = Dopri5::new(
        Balance { dynamics, torque },
        0.0,
        y,
        60.0,
        Options::new(1e-10, 1e-10),
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    let mut lost: f64 = 0.0;
    loop {
        let done = solver.step().unwrap().is_finished();
        let yy = *solver.y();
        let ys: SVector<f64, 16> = yy.fixed_rows::<16>(0).into_owned();
        // E does not depend on τ_m; the torque set last is the step's final stage's anyway.
        let e = solver.system().dynamics.energy(&ys).unwrap();
        // E(t) − W(t) = E(0).
        worst = worst.max((e - yy[16] - e0).abs());
        lost = lost.max((e - e0).abs());
        if done {
            break;
        }
    }
    let motor_work = solver.y()[17];
    println!(
        "E0 = {e0:.6} J, energy exchanged up to {lost:.3} J, motor work {motor_work:.3} J, max |E − W − E0| = {worst:.3e} J, {:?}",
        solver.stats()
    );
    (worst, lost, e0, motor_work)
}

fn passive(_t: f64) -> f64 {
    0.0
}

/// A torque that drives and brakes in turn, up to a quarter of the pendulum's largest
/// gravity torque.
fn rocking(t: f64) -> f64 {
    25.0 * (0.4 * t).sin() - 10.0
}

#[test]
fn energy_balance_with_damping_and_wind_on_the_crater() {
    let (worst, lost, e0, _) = damped_balance(Crater, common::crater_initial(), passive);
    assert!(lost > 0.1 * e0.abs(), "damping must matter here: {lost}");
    assert!(worst < 1e-7 * e0.abs(), "balance off by {worst:e} of {e0}");
}

#[test]
fn energy_balance_with_the_motor_driven_on_the_crater() {
    let (worst, lost, e0, motor) = damped_balance(Crater, common::crater_initial(), rocking);
    assert!(lost > 0.1 * e0.abs(), "damping must matter here: {lost}");
    assert!(
        motor.abs() > 0.1 * e0.abs(),
        "the motor must matter here: {motor}"
    );
    assert!(worst < 1e-7 * e0.abs(), "balance off by {worst:e} of {e0}");
}

#[test]
fn energy_balance_with_the_motor_driven_on_the_wavefield() {
    let (worst, lost, e0, motor) = damped_balance(WaveField, common::wavefield_initial(), rocking);
    assert!(lost > 0.1 * e0.abs(), "damping must matter here: {lost}");
    assert!(
        motor.abs() > 0.1 * e0.abs(),
        "the motor must matter here: {motor}"
    );
    assert!(worst < 1e-7 * e0.abs(), "balance off by {worst:e} of {e0}");
}

#[test]
fn energy_balance_with_damping_and_wind_on_the_wavefield() {
    let (worst, lost, e0, _) = damped_balance(WaveField, common::wavefield_initial(), passive);
    assert!(lost > 0.1 * e0.abs(), "damping must matter here: {lost}");
    assert!(worst < 1e-7 * e0.abs(), "balance off by {worst:e} of {e0}");
}
