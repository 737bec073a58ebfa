//! Driving the hinge motor: a [`Controller`] turns the measured state and time into a torque
//! demand, [`Limits`] bound it, and a [`ControlLoop`] applies it to the model either
//! continuously or at a fixed rate with zero-order hold.
//!
//! - **Continuous** (`rate = 0`): the demand is evaluated at every right-hand side, so the
//!   torque is a function `τ(t, y, z)` the integrator resolves like the rest of the model.
//!   Controller memory `z` (a PI integral, [`Controller::STATES`]) is an ODE state,
//!   `ż = g(t, y, z)` ([`Controller::memory_rate`]), integrated with the rover's state through
//!   the same stages as the integrator's auxiliary states ([`OdeSystem::AUX`](crate::integrate::OdeSystem::AUX)), so a
//!   continuous controller converges at the method's order (4 with RK4, 5 with
//!   Dormand–Prince; `runtime/tests/control_order.rs`).
//! - **Sampled** (`rate > 0`, period `1/rate`): at each control instant `t_k = k/rate` the
//!   demand is evaluated once and held until `t_{k+1}`, as on a real rover's controller. The
//!   integrator stops at every instant ([`crate::Simulation`] drives it from instant to
//!   instant without restarting it), so no step straddles a jump of the torque. This holds
//!   for both methods: fixed-step RK4 cuts the step that would straddle an instant short
//!   there and then continues on its grid `n·step`.
//!
//! In both modes the torque acts as SPEC's hinge pair (`+τ_m e2` on the pendulum, `−τ_m e2`
//! on the sphere, [`crate::dynamics`]) beside the generator's damping `b_p θ̇`, which still
//! acts. The motor's work `∫ τ_m θ̇ dt` is accumulated by the loop: exactly `τ_k Δθ` per step
//! when sampled (the torque is constant over each step, `θ` is integrated by the
//! integrator), by Gauss–Legendre quadrature over each step's dense output (of `y` and `z`)
//! when continuous.
//!
//! A demand that is not finite (NaN, ±∞) stops the run at that time with
//! [`DynamicsError::TorqueNotFinite`]. Everything here is `no_std` and allocation-free.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x >= 0)` is meant to reject NaN too

mod shipped;

pub use shipped::{Constant, Schedule, Shipped, SpeedPi, DEFAULT_KI, DEFAULT_KP, DEFAULT_KW};

use nalgebra::{RealField, SVector, Vector3};

use crate::dynamics::{Dynamics, DynamicsError};
use crate::integrate::Aux;
use crate::kinematics::dcm;
use crate::rover::ParamError;
use crate::state::{State, STATE_LEN};
use crate::surface::Surface;

/// What a controller measures: the time, the whole state and the quantities a rover's sensors
/// give directly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<T: RealField + Copy> {
    /// Time (s).
    pub t: T,
    /// The state.
    pub state: State<T>,
    /// Velocity of the centre `ṙ_s = r (C_siᵀ ω_s) × n` (F_i).
    pub velocity: Vector3<T>,
    /// Signed speed of the centre along the rolling direction `d = (C_siᵀ e2) × n` of the
    /// hinge axis: positive when the sphere rolls forward about `+s2` (`ω_s2 > 0` on a plane);
    /// 0 if the hinge axis is along the normal.
    pub forward_speed: T,
    /// Hinge rate `θ̇`.
    pub theta_dot: T,
    /// The pendulum's inertial rate about the hinge axis, `ω_p·e2 = ω_s2 + θ̇` (a gyro on
    /// the pendulum): the rate of its swing.
    pub swing_rate: T,
}

/// Measures `y` at `t` on `dynamics`' surface (one surface evaluation).
pub fn measure<T: RealField + Copy, S: Surface<T>>(
    dynamics: &Dynamics<T, S>,
    t: T,
    y: &SVector<T, STATE_LEN>,
) -> Result<Measurement<T>, DynamicsError<T>> {
    let s = State(*y);
    let r_w = s.r_w();
    let grad = dynamics.surface().eval(&r_w).grad;
    let gn = grad.norm();
    if !(gn > T::zero()) || !gn.is_finite() {
        return Err(DynamicsError::bad_gradient(gn, &r_w));
    }
    let n = grad / gn;
    let c_si = dcm(&s.q_si());
    let r = dynamics.rover().params().r;
    let velocity = c_si.tr_mul(&s.omega_s()).cross(&n) * r;
    let d = c_si.row(1).transpose().cross(&n);
    let dn = d.norm();
    let forward_speed = if dn > T::zero() {
        velocity.dot(&d) / dn
    } else {
        T::zero()
    };
    Ok(Measurement {
        t,
        state: s,
        velocity,
        forward_speed,
        theta_dot: s.theta_dot(),
        swing_rate: s.omega_s().y + s.theta_dot(),
    })
}

/// A torque law for the hinge motor.
///
/// - **Sampled**: [`demand`](Controller::demand) at each control instant, with the memory
///   the controller keeps itself, advanced by [`commit`](Controller::commit) right after the
///   demand that is held.
/// - **Continuous**: [`demand_continuous`](Controller::demand_continuous) at every stage of
///   every step (rejected ones included), with memory `z`: [`STATES`](Controller::STATES)
///   numbers with `ż =` [`memory_rate`](Controller::memory_rate), which the integrator
///   advances with the rover's state. Neither may change the controller; `commit` is not
///   called.
pub trait Controller<T: RealField + Copy> {
    /// How many memory states `z` the controller has in continuous mode (at most
    /// [`MAX_AUX`](crate::integrate::MAX_AUX)); 0 by default.
    const STATES: usize = 0;
    /// The torque demand `τ_m` (N·m) at `m.t`, before [`Limits`] (sampled mode, and
    /// continuous mode by default).
    fn demand(&self, m: &Measurement<T>) -> T;
    /// The continuous demand at `m` with memory `z` (its first [`STATES`](Self::STATES)
    /// entries). The default is [`demand`](Self::demand).
    fn demand_continuous(&self, m: &Measurement<T>, z: &Aux<T>) -> T {
        let _ = z;
        self.demand(m)
    }
    /// `ż` at `m` with memory `z` (continuous mode). The default keeps none.
    fn memory_rate(&self, m: &Measurement<T>, z: &Aux<T>) -> Aux<T> {
        let _ = (m, z);
        Aux::zeros()
    }
    /// Advances the controller's own memory to `m.t` (sampled mode). The default keeps none.
    fn commit(&mut self, m: &Measurement<T>) {
        let _ = m;
    }
}

/// A controller that is never asked (the type of a passive rover's absent controller).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoController;

impl<T: RealField + Copy> Controller<T> for NoController {
    fn demand(&self, _m: &Measurement<T>) -> T {
        T::zero()
    }
}

/// The motor's limits: `|τ_m| ≤ max_torque` and `|τ_m θ̇| ≤ max_power` (either may be
/// infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<T> {
    /// Largest torque magnitude (N·m).
    pub max_torque: T,
    /// Largest power magnitude, driving or braking (W).
    pub max_power: T,
}

impl<T: RealField + Copy> Limits<T> {
    /// Checks both limits are ≥ 0 (infinity allowed, NaN not).
    pub fn new(max_torque: T, max_power: T) -> Result<Self, ParamError> {
        if !(max_torque >= T::zero()) {
            return Err(ParamError {
                field: "max_torque",
                reason: "must be >= 0",
            });
        }
        if !(max_power >= T::zero()) {
            return Err(ParamError {
                field: "max_power",
                reason: "must be >= 0",
            });
        }
        Ok(Limits {
            max_torque,
            max_power,
        })
    }

    /// No limits.
    pub fn none() -> Self {
        let inf = T::max_value().unwrap_or_else(|| crate::kinematics::lit(f64::MAX));
        Limits {
            max_torque: inf,
            max_power: inf,
        }
    }

    /// `demand` clamped to `±max_torque`, then scaled down to `max_power / |θ̇|` if its power
    /// would exceed `max_power`. A NaN demand stays NaN.
    #[inline]
    pub fn apply(&self, demand: T, theta_dot: T) -> T {
        let mut tau = demand;
        if tau > self.max_torque {
            tau = self.max_torque;
        } else if tau < -self.max_torque {
            tau = -self.max_torque;
        }
        let w = theta_dot.abs();
        if tau.abs() * w > self.max_power {
            let bound = self.max_power / w;
            tau = if tau > T::zero() { bound } else { -bound };
        }
        tau
    }
}

/// When the controller acts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rate<T> {
    /// At every right-hand side.
    Continuous,
    /// Every `period` seconds from `t = 0`, held in between.
    Sampled {
        /// `1 / rate` (s), > 0.
        period: T,
    },
}

impl<T: RealField + Copy> Rate<T> {
    /// `rate` in Hz, 0 for continuous; must be finite and ≥ 0.
    pub fn from_hz(rate: T) -> Result<Self, ParamError> {
        if !(rate >= T::zero()) || !rate.is_finite() {
            return Err(ParamError {
                field: "rate",
                reason: "must be finite and >= 0 (0 = continuous)",
            });
        }
        Ok(if rate == T::zero() {
            Rate::Continuous
        } else {
            Rate::Sampled {
                period: T::one() / rate,
            }
        })
    }
}

/// A controller with its limits and rate, applied to a model, with the motor's work.
#[derive(Clone, Copy, Debug)]
pub struct ControlLoop<T: RealField + Copy, C> {
    controller: C,
    limits: Limits<T>,
    rate: Rate<T>,
    /// Index of the next control instant (sampled).
    next: u64,
    /// The torque applied now (held, sampled) or at the last accepted point (continuous).
    torque: T,
    /// The torque over the last accepted step (sampled): what acted in `(t_old, t]`.
    step_torque: T,
    /// `∫ τ_m θ̇ dt` so far (J).
    work: T,
    /// The last accepted point `(t, θ, power)`, for the work of the next step.
    last: Option<(T, T, T)>,
}

impl<T: RealField + Copy, C: Controller<T>> ControlLoop<T, C> {
    /// `controller` within `limits` at `rate`.
    pub fn new(controller: C, limits: Limits<T>, rate: Rate<T>) -> Self {
        ControlLoop {
            controller,
            limits,
            rate,
            next: 0,
            torque: T::zero(),
            step_torque: T::zero(),
            work: T::zero(),
            last: None,
        }
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }
    /// The limits.
    pub fn limits(&self) -> &Limits<T> {
        &self.limits
    }
    /// The rate.
    pub fn rate(&self) -> Rate<T> {
        self.rate
    }
    /// The motor's work `∫ τ_m θ̇ dt` up to the last accepted step (J).
    pub fn work(&self) -> T {
        self.work
    }
    /// The torque applied at the last accepted point (continuous) or held now (sampled).
    pub fn torque(&self) -> T {
        self.torque
    }
    /// The time of the last accepted point (the start of the step in progress).
    pub fn last_time(&self) -> Option<T> {
        self.last.map(|(t, _, _)| t)
    }

    /// The limited demand at `m` with the memory `z` (continuous; sampled, the controller's
    /// own memory is used and `z` ignored), or [`DynamicsError::TorqueNotFinite`].
    #[inline]
    pub fn limited(&self, m: &Measurement<T>, z: &Aux<T>) -> Result<T, DynamicsError<T>> {
        let demand = match self.rate {
            Rate::Continuous => self.controller.demand_continuous(m, z),
            Rate::Sampled { .. } => self.controller.demand(m),
        };
        let tau = self.limits.apply(demand, m.theta_dot);
        if tau.is_finite() {
            Ok(tau)
        } else {
            Err(DynamicsError::TorqueNotFinite)
        }
    }

    /// The next control instant (sampled), `None` when continuous.
    pub fn next_instant(&self) -> Option<T> {
        match self.rate {
            Rate::Continuous => None,
            Rate::Sampled { period } => {
                Some(period * nalgebra::convert::<f64, T>(self.next as f64))
            }
        }
    }

    /// The torque that acted at `(t, y)` inside the last accepted step: the held one
    /// (sampled), or the law evaluated with the memory `z` there (continuous).
    pub fn torque_at<S: Surface<T>>(
        &self,
        dynamics: &Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        z: &Aux<T>,
    ) -> Result<T, DynamicsError<T>> {
        match self.rate {
            Rate::Sampled { .. } => Ok(self.step_torque),
            Rate::Continuous => self.limited(&measure(dynamics, t, y)?, z),
        }
    }

    /// Before a right-hand side at `(t, y)` with memory `z`: in continuous mode, sets the
    /// model's torque to the limited demand there and returns `ż`; sampled, returns 0.
    #[inline]
    pub fn before_rhs<S: Surface<T>>(
        &self,
        dynamics: &mut Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        z: &Aux<T>,
    ) -> Result<Aux<T>, DynamicsError<T>> {
        if let Rate::Continuous = self.rate {
            let m = measure(dynamics, t, y)?;
            let tau = self.limited(&m, z)?;
            dynamics.set_motor_torque(tau);
            if C::STATES > 0 {
                return Ok(self.controller.memory_rate(&m, z));
            }
        }
        Ok(Aux::zeros())
    }

    /// At the start `(t0, y0)`: samples the first instant (sampled) or the starting torque
    /// (continuous), and sets the model's torque.
    pub fn start<S: Surface<T>>(
        &mut self,
        dynamics: &mut Dynamics<T, S>,
        t0: T,
        y0: &SVector<T, STATE_LEN>,
    ) -> Result<(), DynamicsError<T>> {
        let m = measure(dynamics, t0, y0)?;
        // The memory starts at 0 ([`OdeSystem::aux_start`](crate::integrate::OdeSystem::aux_start)).
        let tau = self.limited(&m, &Aux::zeros())?;
        self.torque = tau;
        self.step_torque = tau;
        dynamics.set_motor_torque(tau);
        if let Rate::Sampled { period } = self.rate {
            self.controller.commit(&m);
            // The first instant after t0.
            let k = (t0 / period).floor();
            self.next = nalgebra::try_convert::<T, f64>(k).map_or(0, |k| k as u64 + 1);
        }
        self.last = Some((t0, hinge_angle(y0), tau * m.theta_dot));
        Ok(())
    }

    /// After an accepted step ending at `(t, y)` (projected) with memory `z`: adds the step's
    /// motor work. `interpolate(t)` gives the state and the memory inside the step (the
    /// integrator's dense output): continuous, the work is the 3-point Gauss–Legendre rule
    /// over it (order 6, above the interpolant's 4, so its error is the integrator's).
    pub fn after_step<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        z: &Aux<T>,
        mut interpolate: impl FnMut(T) -> Option<(SVector<T, STATE_LEN>, Aux<T>)>,
    ) -> Result<(), DynamicsError<T>> {
        let theta = hinge_angle(y);
        let (t0, theta0, _) = self.last.unwrap_or((t, theta, T::zero()));
        match self.rate {
            Rate::Sampled { .. } => {
                self.step_torque = self.torque;
                self.work += self.torque * wrap(theta - theta0);
                self.last = Some((t, theta, self.torque * y[15]));
            }
            Rate::Continuous => {
                let h = t - t0;
                let weights: [T; 3] = [
                    nalgebra::convert(5.0 / 18.0),
                    nalgebra::convert(8.0 / 18.0),
                    nalgebra::convert(5.0 / 18.0),
                ];
                let nodes = gauss_nodes(t0, t).into_iter().zip(weights);
                let mut work = T::zero();
                for (tn, wn) in nodes {
                    let Some((yn, zn)) = interpolate(tn) else {
                        continue;
                    };
                    let mn = measure(dynamics, tn, &yn)?;
                    work += wn * self.limited(&mn, &zn)? * mn.theta_dot;
                }
                self.work += work * h;
                let m = measure(dynamics, t, y)?;
                let tau = self.limited(&m, z)?;
                self.torque = tau;
                self.step_torque = tau;
                self.last = Some((t, theta, tau * m.theta_dot));
            }
        }
        Ok(())
    }

    /// At a control instant `(t, y)` (sampled): evaluates, commits and holds the new torque,
    /// sets it on the model, and moves to the next instant.
    pub fn sample<S: Surface<T>>(
        &mut self,
        dynamics: &mut Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
    ) -> Result<(), DynamicsError<T>> {
        let m = measure(dynamics, t, y)?;
        let tau = self.limited(&m, &Aux::zeros())?;
        self.controller.commit(&m);
        self.torque = tau;
        dynamics.set_motor_torque(tau);
        self.next += 1;
        if let Some((t_last, theta, _)) = self.last {
            self.last = Some((t_last, theta, tau * m.theta_dot));
        }
        Ok(())
    }
}

/// The nodes of the 3-point Gauss–Legendre rule on `[t0, t1]` (weights 5/18, 8/18, 5/18).
pub fn gauss_nodes<T: RealField + Copy>(t0: T, t1: T) -> [T; 3] {
    let half: T = nalgebra::convert(0.5);
    let mid = (t0 + t1) * half;
    // √(3/5), written out: `f64::sqrt` is not in `core`.
    let offset = (t1 - t0) * half * nalgebra::convert::<f64, T>(0.774_596_669_241_483_4);
    [mid - offset, mid, mid + offset]
}

/// Hinge angle `θ = 2 atan2(ε2, η)` of a state.
fn hinge_angle<T: RealField + Copy>(y: &SVector<T, STATE_LEN>) -> T {
    (T::one() + T::one()) * y[10].atan2(y[11])
}

/// A difference of hinge angles wrapped into (−2π, 2π]: `θ = 2 atan2(ε2, η)` is defined
/// modulo 4π and jumps by 4π as `q̂_ps` passes `η = 0`; one step never turns the hinge by 2π.
fn wrap<T: RealField + Copy>(x: T) -> T {
    let two_pi = T::two_pi();
    let four_pi = two_pi + two_pi;
    let mut v = x;
    while v > two_pi {
        v -= four_pi;
    }
    while v <= -two_pi {
        v += four_pi;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_clamp_torque_then_power() {
        let l = Limits::new(10.0, 30.0).unwrap();
        assert_eq!(l.apply(5.0, 1.0), 5.0);
        assert_eq!(l.apply(25.0, 1.0), 10.0);
        assert_eq!(l.apply(-25.0, 0.0), -10.0);
        // 10 N·m at 6 rad/s is 60 W: halved to 30 W.
        assert_eq!(l.apply(-25.0, 6.0), -5.0);
        assert!(l.apply(f64::NAN, 1.0).is_nan());
        assert_eq!(Limits::new(-1.0, 1.0).unwrap_err().field, "max_torque");
        assert_eq!(Limits::new(1.0, f64::NAN).unwrap_err().field, "max_power");
        assert_eq!(Limits::<f64>::none().apply(1e9, 1e3), 1e9);
    }

    #[test]
    fn rates() {
        assert_eq!(Rate::from_hz(0.0).unwrap(), Rate::Continuous);
        assert_eq!(Rate::from_hz(4.0).unwrap(), Rate::Sampled { period: 0.25 });
        assert_eq!(Rate::<f64>::from_hz(-1.0).unwrap_err().field, "rate");
        assert_eq!(
            Rate::<f64>::from_hz(f64::INFINITY).unwrap_err().field,
            "rate"
        );
    }

    #[test]
    fn wrap_takes_the_short_way() {
        let pi: f64 = core::f64::consts::PI;
        assert!((wrap(0.3_f64) - 0.3).abs() < 1e-15);
        assert!((wrap(4.0 * pi - 0.1_f64) + 0.1).abs() < 1e-12);
        assert!((wrap(-4.0 * pi + 0.1) - 0.1).abs() < 1e-12);
        assert!((wrap(1.5 * pi) - 1.5 * pi).abs() < 1e-12);
    }
}
