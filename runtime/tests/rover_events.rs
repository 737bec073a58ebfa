//! The simulation's built-in stops: lost contact (an error with time and place), at rest,
//! leaving a region, and a surface too curved for the sphere met during a run.

mod common;

use common::{Crater, WaveField};
use tumbleweed_runtime::nalgebra::{Matrix3, Vector3};
use tumbleweed_runtime::{
    ContactLoss, DynamicsError, Finish, InitialState, Region, RestCriterion, SimError, Simulation,
    SimulationOptions, Surface, SurfaceEval,
};

/// Undamped and without air, the rover reaches the wave field at about 15 m/s and the rigid
/// contact would need a negative normal force over a crest: the run stops there.
#[test]
fn lost_contact_stops_with_time_and_place() {
    let dynamics = common::dynamics(WaveField, common::undamped_rover::<f64>(), false);
    let y0 = common::wavefield_initial().build(&WaveField, 1.0).unwrap();
    let mut sim = Simulation::new(dynamics, y0, &SimulationOptions::new(1e-8, 1e-8, 60.0)).unwrap();
    let err = sim.run_to_end().unwrap_err();
    let SimError::LostContact {
        t,
        how,
        x,
        y,
        z,
        state,
    } = err
    else {
        panic!("expected lost contact, got {err}");
    };
    println!("{err}");
    assert_eq!(how, ContactLoss::FellToZero, "found by the event");
    assert!(t > 5.0 && t < 10.0, "t = {t}");
    assert!(x > 40.0, "in the wave field: x = {x}");
    assert_eq!((x, y, z), (state.r_w().x, state.r_w().y, state.r_w().z));
    // The event is located on N = 0: at the reported state N vanishes to root-finding
    // accuracy, compared with the rover's weight of 255 N.
    let n = sim.dynamics().normal_force(&state.0).unwrap();
    assert!(n.abs() < 1e-6 * 255.0, "N = {n}");
    assert!(err.to_string().starts_with("lost contact at t = "));
}

#[test]
fn leaving_the_region_stops_on_its_boundary() {
    let dynamics = common::dynamics(WaveField, common::paper_rover::<f64>(), true);
    let y0 = common::wavefield_initial().build(&WaveField, 1.0).unwrap();
    let mut options = SimulationOptions::new(1e-8, 1e-8, 60.0);
    options.region = Some(Region {
        x_min: -10.0,
        x_max: 30.0,
        y_min: -10.0,
        y_max: 10.0,
    });
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let Finish::LeftRegion { t, r_s } = sim.run_to_end().unwrap() else {
        panic!("expected to leave the region");
    };
    assert!(t > 1.0 && t < 7.0, "t = {t}");
    assert!((r_s.x - 30.0).abs() < 1e-8, "r_s = {r_s}");
    assert_eq!(sim.t(), t);
}

/// On the crater the speed peaks halve about every 10 s; with a threshold of 0.05 m/s held
/// for 2 s the rover is declared at rest well after 60 s, and the speed really stayed below
/// the threshold during the hold.
#[test]
fn at_rest_after_the_hold_time() {
    let dynamics = common::dynamics(Crater, common::paper_rover::<f64>(), true);
    let y0 = common::crater_initial().build(&Crater, 1.0).unwrap();
    let mut options = SimulationOptions::new(1e-8, 1e-8, 1000.0);
    let rest = RestCriterion {
        speed: 0.05,
        hold: 2.0,
    };
    options.rest = Some(rest);
    let mut speeds = Vec::new();
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let d = *sim.dynamics();
    let finish = sim
        .run(0.01, |t, s| {
            speeds.push((t, d.diagnostics(&s.0).unwrap().speed))
        })
        .unwrap();
    let Finish::AtRest { t } = finish else {
        panic!("expected rest, got {finish:?}");
    };
    println!("at rest at t = {t:.3} s");
    assert!(t > 60.0, "t = {t}");
    let during: Vec<f64> = speeds
        .iter()
        .filter(|(ts, _)| *ts > t - rest.hold + 1e-9 && *ts <= t)
        .map(|p| p.1)
        .collect();
    assert!(during.len() >= 190);
    assert!(during.iter().all(|&v| v <= rest.speed), "{during:?}");
    // Just before the hold began the speed was above the threshold.
    let before = speeds
        .iter()
        .rev()
        .find(|(ts, _)| *ts < t - rest.hold - 1e-9)
        .unwrap();
    assert!(before.1 > rest.speed * 0.9, "{before:?}");
}

/// A trough `z = ½ k(x) y²` with `k = 0.5 + 0.1 x`: rolling along its bottom the sphere
/// meets curvature radius `r` at `x = 5`; the run stops just before with the clear error.
#[derive(Clone, Copy, Debug)]
struct NarrowingTrough;

impl Surface<f64> for NarrowingTrough {
    fn eval(&self, p: &Vector3<f64>) -> SurfaceEval<f64> {
        let k = 0.5 + 0.1 * p.x;
        let kd = 0.1;
        SurfaceEval {
            f: p.z - 0.5 * k * p.y * p.y,
            grad: Vector3::new(-0.5 * kd * p.y * p.y, -k * p.y, 1.0),
            hessian: Matrix3::new(0.0, -kd * p.y, 0.0, -kd * p.y, -k, 0.0, 0.0, 0.0, 0.0),
        }
    }
    fn value(&self, p: &Vector3<f64>) -> f64 {
        p.z - 0.5 * (0.5 + 0.1 * p.x) * p.y * p.y
    }
}

#[test]
fn too_curved_surface_stops_the_run() {
    let dynamics = common::dynamics(NarrowingTrough, common::paper_rover::<f64>(), false);
    let y0 = InitialState::at_rest(0.0, 0.0)
        .with_omega_s(Vector3::new(0.0, 3.0, 0.0))
        .build(&NarrowingTrough, 1.0)
        .unwrap();
    let mut sim = Simulation::new(dynamics, y0, &SimulationOptions::new(1e-8, 1e-8, 10.0)).unwrap();
    let err = sim.run_to_end().unwrap_err();
    println!("{err}");
    let SimError::Dynamics {
        t,
        state,
        source: DynamicsError::TooCurved { x, margin, .. },
    } = err
    else {
        panic!("expected too curved, got {err}");
    };
    assert!(t > 0.5, "t = {t}");
    // 1 + r κ_min = 1 − k(x) r at the bottom: below 1e-3 means x > 4.99. The error comes
    // from a trial stage of the step that crosses it (its time and state are reported), which
    // may reach a little beyond; the last accepted state is still before it.
    assert!(x > 4.99 && x < 5.1, "x = {x}");
    assert!(margin < 1e-3);
    assert_eq!(state.r_w().x, x);
    let accepted = sim.state().r_w().x;
    assert!(
        accepted > 4.5 && accepted < 4.99,
        "last accepted x = {accepted}"
    );
    assert!(err
        .to_string()
        .contains("surface too curved for radius r = 1 at ("));
}
