//! Built alone (`cargo build -p tumbleweed-no-std-check`), this proves that the runtime
//! compiles without `std` — the dynamics, the integrator and the diagnostics monomorphized for
//! `f32` with `libm`, as on a flight computer — and that the terrain compiler's generated code
//! does too (the shipped surfaces, from the snapshot the codegen tests keep up to date).
#![no_std]

/// The code `tumbleweed-codegen` generates for `surfaces/*.surf`.
#[allow(
    clippy::excessive_precision,
    clippy::approx_constant,
    clippy::unreadable_literal,
    clippy::match_single_binding,
    reason = "generated code; the lints are the wrapper's to allow, as in the program's src/surfaces.rs"
)]
pub mod shipped {
    include!("../../../codegen/tests/generated/shipped.rs");
}

use nalgebra::{Matrix3, Vector3};
use tumbleweed_runtime::{
    Components, Dynamics, Environment, InitialState, Rover, Simulation, SimulationOptions, Surface,
    SurfaceEval,
};

/// A plane inclined by `slope` (tan of the angle) towards +x: `f = z + slope x`.
#[derive(Debug, Clone, Copy)]
pub struct Incline {
    pub slope: f32,
}

impl Surface<f32> for Incline {
    fn eval(&self, p: &Vector3<f32>) -> SurfaceEval<f32> {
        SurfaceEval {
            f: p.z + self.slope * p.x,
            grad: Vector3::new(self.slope, 0.0, 1.0),
            hessian: Matrix3::zeros(),
        }
    }
    fn value(&self, p: &Vector3<f32>) -> f32 {
        p.z + self.slope * p.x
    }
}

/// Rolls the paper's rover from rest down the incline for `duration` seconds and returns the
/// distance its centre travelled along x, or `None` if anything failed.
pub fn roll_down(slope: f32, duration: f32) -> Option<f32> {
    roll_on(Incline { slope }, duration)
}

/// The paper's crater run, in f32 on the generated `Crater<f32>`: the distance the centre
/// travelled along x in `duration` seconds.
pub fn crater(duration: f32) -> Option<f32> {
    let surface = shipped::Crater::<f32>::default();
    roll_from(surface, -40.0, 40.0, 7.0, duration)
}

fn roll_on<S: Surface<f32>>(surface: S, duration: f32) -> Option<f32> {
    roll_from(surface, 0.0, 0.0, 0.0, duration)
}

fn roll_from<S: Surface<f32>>(surface: S, x: f32, y: f32, spin: f32, duration: f32) -> Option<f32> {
    let rover = Rover::from_components(&Components::<f32>::paper()).ok()?;
    let environment = Environment::paper(1.0);
    let initial = InitialState::at_rest(x, y)
        .with_omega_s(Vector3::new(0.0, spin, 0.0))
        .build(&surface, 1.0)
        .ok()?;
    let dynamics = Dynamics::new(surface, rover, environment).ok()?;
    let options = SimulationOptions::new(1e-4, 1e-4, duration);
    let mut sim = Simulation::new(dynamics, initial, &options).ok()?;
    sim.run_to_end().ok()?;
    let energy = sim.dynamics().diagnostics(&sim.state().0).ok()?.energy;
    energy
        .is_finite()
        .then(|| sim.state().r_s().x - initial.r_s().x)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_rover_rolls_down_the_incline_in_f32() {
        // Undamped it would cover ½ a t² with a = g sin φ / (1 + J_s,22/(m r²)) ≈ 1.4 m/s²
        // (φ = atan 0.2): 2.8 m in 2 s; damping and drag only slow it.
        let x = super::roll_down(0.2, 2.0).expect("the run succeeds");
        assert!(x > 1.0 && x < 2.9, "{x}");
    }

    #[test]
    fn the_generated_crater_runs_in_f32() {
        // Rolling at 7 rad/s about s2 with r = 1 m, the centre starts at 7 m/s along +x.
        let x = super::crater(1.0).expect("the run succeeds");
        assert!(x > 5.0 && x < 7.5, "{x}");
    }
}
