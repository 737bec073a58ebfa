//! The model behind the C functions, generic over the precision: the paper's dynamics on a
//! shipped terrain, stepped by fixed-step RK4 with the hinge torque held between steps and the
//! constraints projected back after each step.

use tumbleweed_runtime::integrate::Rk4;
use tumbleweed_runtime::nalgebra::{self, RealField, SVector, Vector2, Vector3, Vector4};
use tumbleweed_runtime::simulation::RoverSystem;
use tumbleweed_runtime::{Components, Dynamics, Environment, InitialState, Rover, STATE_LEN};

use crate::terrain::Terrain;
use crate::{invalid, Failure, TwDiagnostics, TwInitial, TwRover, TwStatus};

/// The model in precision `T`.
#[derive(Debug)]
pub struct Model<T: RealField + Copy> {
    rk4: Rk4<T, RoverSystem<T, Terrain<T>>, STATE_LEN>,
}

impl<T: RealField + Copy> Model<T> {
    /// Builds the model (the rust side of `tw_model_new`, also used by the tests).
    pub fn new(
        terrain: &str,
        rover: &TwRover,
        initial: &TwInitial,
        step: T,
    ) -> Result<Self, Failure> {
        let surface = Terrain::<T>::named(terrain).ok_or_else(|| {
            Failure(
                TwStatus::UnknownTerrain,
                format!(
                    "unknown terrain `{terrain}` (shipped: {})",
                    Terrain::<T>::NAMES.join(", ")
                ),
            )
        })?;
        let c = |v: f64| nalgebra::convert::<f64, T>(v);
        let components = Components {
            m_is: c(rover.m_inflated_sphere),
            m_cr: c(rover.m_central_rod),
            m_sa: c(rover.m_annulus),
            m_pr: c(rover.m_pendulum_rod),
            m_pa: c(rover.m_payload),
            l_pr: c(rover.l_pendulum_rod),
            l_cr: c(rover.l_central_rod),
            w_pr: c(rover.w_pendulum_rod),
            w_cr: c(rover.w_central_rod),
            w_sa: c(rover.w_annulus),
            h_p: c(rover.h_payload),
            r: c(rover.radius),
            b_r: c(rover.b_r),
            b_s: c(rover.b_s),
            b_p: c(rover.b_p),
        };
        let rover_t = Rover::from_components(&components)
            .map_err(|e| invalid(format!("rover.{}: {}", e.field, e.reason)))?;
        let env = Environment {
            g: c(rover.g),
            wind: Vector3::new(c(rover.wind[0]), c(rover.wind[1]), c(rover.wind[2])),
            air_density: c(rover.air_density),
            drag_coefficient: c(rover.drag_coefficient),
            frontal_area: c(rover.frontal_area),
        };
        let dynamics = Dynamics::new(surface, rover_t, env)
            .map_err(|e| invalid(format!("rover.{}: {}", e.field, e.reason)))?;
        let init = InitialState {
            x: c(initial.x),
            y: c(initial.y),
            z_guess: T::zero(),
            q_si: Vector4::new(
                c(initial.q_si[0]),
                c(initial.q_si[1]),
                c(initial.q_si[2]),
                c(initial.q_si[3]),
            ),
            q_ps: Vector2::new(
                c((initial.theta / 2.0).sin()),
                c((initial.theta / 2.0).cos()),
            ),
            omega_s: Vector3::new(
                c(initial.omega_s[0]),
                c(initial.omega_s[1]),
                c(initial.omega_s[2]),
            ),
            theta_dot: c(initial.theta_dot),
        };
        let y0 = init
            .build(&surface, components.r)
            .map_err(|e| invalid(format!("initial: {e}")))?;
        if !(step > T::zero() && step.is_finite()) {
            return Err(invalid("step: must be finite and > 0"));
        }
        let system = RoverSystem::new(dynamics, true, projection_tolerance::<T>());
        let rk4 = Rk4::new(system, T::zero(), y0.0, step)
            .map_err(|e| invalid(format!("initial: {e}")))?;
        Ok(Model { rk4 })
    }

    /// Sets the hinge motor's torque (N·m), held until set again.
    pub fn set_torque(&mut self, torque: T) -> Result<(), Failure> {
        if !torque.is_finite() {
            return Err(invalid("torque: must be finite"));
        }
        self.rk4
            .system_mut()
            .dynamics_mut()
            .set_motor_torque(torque);
        Ok(())
    }

    /// `n` RK4 steps; on failure the model keeps the state before the failing step.
    ///
    /// Nothing is saved per step: [`Rk4::step`] writes the time and state only once the
    /// whole step succeeded, so a failing step leaves them as they were (what else it touches
    /// is the system's cache of the last stage, keyed by its state, and its residual
    /// statistics, which the C interface does not report).
    pub fn step(&mut self, n: u32) -> Result<(), Failure> {
        for _ in 0..n {
            self.rk4
                .step()
                .map_err(|e| Failure(TwStatus::Numerical, with_causes(&e)))?;
        }
        Ok(())
    }

    /// The time (s).
    pub fn time(&self) -> T {
        self.rk4.t()
    }

    /// The 16 numbers of the state (SPEC.md section 1).
    pub fn state(&self) -> &SVector<T, STATE_LEN> {
        self.rk4.y()
    }

    /// Diagnostics at the current state.
    pub fn diagnostics(&self) -> Result<TwDiagnostics, Failure> {
        let dynamics = self.rk4.system().dynamics();
        let d = dynamics
            .diagnostics(self.rk4.y())
            .map_err(|e| Failure(TwStatus::Numerical, e.to_string()))?;
        let f = |v: T| nalgebra::try_convert::<T, f64>(v).unwrap_or(f64::NAN);
        Ok(TwDiagnostics {
            t: f(self.rk4.t()),
            energy: f(d.energy),
            power_generator: f(d.power_generator),
            power_motor: f(d.power_motor),
            power_wind: f(d.power_wind),
            normal_force: f(d.normal_force),
            speed: f(d.speed),
            swing_angle: f(d.swing_angle),
            residual_quaternion: f(d.residuals.quaternion),
            residual_surface: f(d.residuals.surface),
            residual_offset: f(d.residuals.offset),
        })
    }
}

/// `error`'s message followed by those of its causes, `": "`-separated (the integrator's
/// "the system failed at t" says what failed only through its source).
fn with_causes(error: &dyn std::error::Error) -> String {
    let mut message = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        message.push_str(": ");
        message.push_str(&c.to_string());
        cause = c.source();
    }
    message
}

/// The projection threshold after each step: well above the precision's rounding, far
/// below what a fixed step resolves (1e-10 in double, 1e-5 in single).
fn projection_tolerance<T: RealField + Copy>() -> T {
    if core::mem::size_of::<T>() == 4 {
        nalgebra::convert(1e-5)
    } else {
        nalgebra::convert(1e-10)
    }
}
