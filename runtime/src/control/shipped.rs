//! The shipped controllers: a constant torque, a piecewise-linear schedule, a PI speed
//! controller and a brake (the same PI towards zero speed), and [`Shipped`], one type for any
//! of them.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x >= 0)` is meant to reject NaN too

use nalgebra::RealField;

use super::{Controller, Measurement};
use crate::integrate::Aux;
use crate::rover::ParamError;

/// `τ_m = torque`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant<T> {
    /// The torque (N·m).
    pub torque: T,
}

impl<T: RealField + Copy> Controller<T> for Constant<T> {
    fn demand(&self, _m: &Measurement<T>) -> T {
        self.torque
    }
}

/// A torque piecewise linear in time through `(t_i, τ_i)`, constant before the first point
/// and after the last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule<'a, T> {
    points: &'a [(T, T)],
}

impl<'a, T: RealField + Copy> Schedule<'a, T> {
    /// At least one point, all finite, times strictly increasing.
    pub fn new(points: &'a [(T, T)]) -> Result<Self, ParamError> {
        let bad = |reason| {
            Err(ParamError {
                field: "schedule",
                reason,
            })
        };
        if points.is_empty() {
            return bad("needs at least one [time, torque] point");
        }
        if points
            .iter()
            .any(|(t, tau)| !t.is_finite() || !tau.is_finite())
        {
            return bad("times and torques must be finite");
        }
        if points.windows(2).any(|w| !(w[1].0 > w[0].0)) {
            return bad("times must be strictly increasing");
        }
        Ok(Schedule { points })
    }

    /// The torque at `t`.
    pub fn at(&self, t: T) -> T {
        let p = self.points;
        let (first, last) = (p[0], p[p.len() - 1]);
        if !(t > first.0) {
            return first.1;
        }
        if t >= last.0 {
            return last.1;
        }
        // The segment [t_i, t_{i+1}) holding t (binary search: schedules may be long).
        let i = p.partition_point(|&(ti, _)| ti <= t) - 1;
        let ((t0, v0), (t1, v1)) = (p[i], p[i + 1]);
        v0 + (v1 - v0) * ((t - t0) / (t1 - t0))
    }
}

impl<T: RealField + Copy> Controller<T> for Schedule<'_, T> {
    fn demand(&self, m: &Measurement<T>) -> T {
        self.at(m.t)
    }
}

/// Default gains of [`SpeedPi`] for the paper's rover (Table 2), from step responses on the
/// plane from rest to 2 m/s with `|τ_m| ≤ 60 N·m`, checked by `runtime/tests/control.rs`,
/// `default_speed_gains_meet_their_documented_step_response`: 90 % of the target after
/// 2.8 s, 6 % overshoot, within 2 % after 12 s, peak torque 39 N·m. Without swing damping
/// (`k_w = 0`) the same gains excite the pendulum's swing mode (≈ 0.7 Hz, damped only by the
/// generator) until the rover loses contact after 15 s; softer gains that reached the target
/// within 10 s left it ringing at ±0.05 m/s for tens of seconds.
pub const DEFAULT_KP: f64 = 20.0;
/// Default integral gain (N·m per m), see [`DEFAULT_KP`].
pub const DEFAULT_KI: f64 = 5.0;
/// Default swing damping (N·m·s/rad), see [`DEFAULT_KP`].
pub const DEFAULT_KW: f64 = 20.0;

/// PI control of the centre's forward speed ([`Measurement::forward_speed`]):
/// `e = target − v`, `τ_m = −(k_p e + k_i I + k_w ω_p·e2)`, `I = ∫ e dt`, with an optional
/// damping term on the pendulum's swing rate ([`Measurement::swing_rate`]).
///
/// The minus sign: rolling forward with the pendulum hanging, a negative hinge torque swings
/// the pendulum forward and drives, a positive one brakes ([`crate::dynamics`]). The integral
/// is clamped to `±max_torque / k_i` (anti-windup: the integral term alone never asks for
/// more than the motor gives).
///
/// - Continuous, `I` is the controller's one memory state `z₀` with `İ = e`, integrated with
///   the rover by the integrator (so to its order); at the clamp `İ = 0` while `e` pushes
///   outwards (a kink in `İ`, which a step straddling it resolves only to first order).
/// - Sampled, the loop commits at each instant: `I += e Δt` (a backward-Euler integral),
///   clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedPi<T> {
    target: T,
    kp: T,
    ki: T,
    kw: T,
    integral_limit: T,
    integral: T,
    t_last: Option<T>,
}

impl<T: RealField + Copy> SpeedPi<T> {
    /// `target` (m/s) with gains `kp` (N·m per m/s) and `ki` (N·m per m), the integral bounded
    /// for `max_torque`.
    pub fn new(target: T, kp: T, ki: T, max_torque: T) -> Result<Self, ParamError> {
        if !target.is_finite() {
            return Err(ParamError {
                field: "target_speed",
                reason: "must be finite",
            });
        }
        for (field, v) in [("kp", kp), ("ki", ki)] {
            if !(v >= T::zero() && v.is_finite()) {
                return Err(ParamError {
                    field,
                    reason: "must be finite and >= 0",
                });
            }
        }
        let integral_limit = if ki > T::zero() {
            max_torque / ki
        } else {
            T::zero()
        };
        Ok(SpeedPi {
            target,
            kp,
            ki,
            kw: T::zero(),
            integral_limit,
            integral: T::zero(),
            t_last: None,
        })
    }

    /// With swing damping `τ_m += −k_w ω_p·e2` (N·m·s/rad), `k_w ≥ 0`.
    pub fn with_swing_damping(mut self, kw: T) -> Result<Self, ParamError> {
        if !(kw >= T::zero() && kw.is_finite()) {
            return Err(ParamError {
                field: "kw",
                reason: "must be finite and >= 0",
            });
        }
        self.kw = kw;
        Ok(self)
    }

    /// The target speed (m/s).
    pub fn target(&self) -> T {
        self.target
    }

    /// The integral `I` after the last commit (m).
    pub fn integral(&self) -> T {
        self.integral
    }

    /// `(e, I + e (t − t_last))`, the integral clamped.
    fn error_and_integral(&self, m: &Measurement<T>) -> (T, T) {
        let e = self.target - m.forward_speed;
        let dt = self.t_last.map_or(T::zero(), |t0| m.t - t0);
        let i = (self.integral + e * dt).clamp(-self.integral_limit, self.integral_limit);
        (e, i)
    }
}

impl<T: RealField + Copy> SpeedPi<T> {
    /// `τ_m = −(k_p e + k_i I + k_w ω_p·e2)`.
    fn law(&self, m: &Measurement<T>, e: T, i: T) -> T {
        -(self.kp * e + self.ki * i + self.kw * m.swing_rate)
    }
}

impl<T: RealField + Copy> Controller<T> for SpeedPi<T> {
    const STATES: usize = 1;
    fn demand(&self, m: &Measurement<T>) -> T {
        let (e, i) = self.error_and_integral(m);
        self.law(m, e, i)
    }
    fn demand_continuous(&self, m: &Measurement<T>, z: &Aux<T>) -> T {
        let e = self.target - m.forward_speed;
        let i = z[0].clamp(-self.integral_limit, self.integral_limit);
        self.law(m, e, i)
    }
    fn memory_rate(&self, m: &Measurement<T>, z: &Aux<T>) -> Aux<T> {
        let e = self.target - m.forward_speed;
        let held = (z[0] >= self.integral_limit && e > T::zero())
            || (z[0] <= -self.integral_limit && e < T::zero());
        let mut rate = Aux::zeros();
        rate[0] = if held { T::zero() } else { e };
        rate
    }
    fn commit(&mut self, m: &Measurement<T>) {
        self.integral = self.error_and_integral(m).1;
        self.t_last = Some(m.t);
    }
}

/// Any shipped controller (what a scenario's `[control]` table selects).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shipped<'a, T> {
    /// `kind = "constant"`.
    Constant(Constant<T>),
    /// `kind = "schedule"`.
    Schedule(Schedule<'a, T>),
    /// `kind = "speed"`.
    Speed(SpeedPi<T>),
    /// `kind = "brake"`: [`SpeedPi`] towards zero speed, holding the rover where it comes to
    /// rest if the torque limit allows (its integral supplies the holding torque).
    Brake(SpeedPi<T>),
}

impl<T: RealField + Copy> Controller<T> for Shipped<'_, T> {
    /// The PI integral of `Speed` and `Brake` (unused, and constant, for the others).
    const STATES: usize = 1;
    fn demand(&self, m: &Measurement<T>) -> T {
        match self {
            Shipped::Constant(c) => c.demand(m),
            Shipped::Schedule(c) => c.demand(m),
            Shipped::Speed(c) | Shipped::Brake(c) => c.demand(m),
        }
    }
    fn demand_continuous(&self, m: &Measurement<T>, z: &Aux<T>) -> T {
        match self {
            Shipped::Speed(c) | Shipped::Brake(c) => c.demand_continuous(m, z),
            _ => self.demand(m),
        }
    }
    fn memory_rate(&self, m: &Measurement<T>, z: &Aux<T>) -> Aux<T> {
        match self {
            Shipped::Speed(c) | Shipped::Brake(c) => c.memory_rate(m, z),
            _ => Aux::zeros(),
        }
    }
    fn commit(&mut self, m: &Measurement<T>) {
        match self {
            Shipped::Constant(_) | Shipped::Schedule(_) => {}
            Shipped::Speed(c) | Shipped::Brake(c) => c.commit(m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::State;
    use nalgebra::{SVector, Vector3};

    fn at(t: f64, v: f64) -> Measurement<f64> {
        Measurement {
            t,
            state: State(SVector::zeros()),
            velocity: Vector3::x() * v,
            forward_speed: v,
            theta_dot: 0.0,
            swing_rate: 0.0,
        }
    }

    #[test]
    fn schedule_interpolates_and_validates() {
        let pts = [(0.0, 1.0), (2.0, 5.0), (3.0, -1.0)];
        let s = Schedule::new(&pts).unwrap();
        assert_eq!(s.at(-1.0), 1.0);
        assert_eq!(s.at(1.0), 3.0);
        assert_eq!(s.at(2.0), 5.0);
        assert_eq!(s.at(2.5), 2.0);
        assert_eq!(s.at(9.0), -1.0);
        assert!(Schedule::new(&[(0.0, 1.0), (0.0, 2.0)]).is_err());
        assert!(Schedule::new(&[(1.0, 1.0), (0.5, 2.0)]).is_err());
        assert!(Schedule::<f64>::new(&[]).is_err());
        assert!(Schedule::new(&[(0.0, f64::NAN)]).is_err());
    }

    #[test]
    fn speed_pi_drives_when_slow_and_bounds_its_integral() {
        let mut c = SpeedPi::new(2.0, 10.0, 5.0, 20.0).unwrap();
        // Slow: a negative (driving) torque, −k_p e at first.
        assert_eq!(c.demand(&at(0.0, 0.0)), -20.0);
        c.commit(&at(0.0, 0.0));
        // One second later still at rest: I = 2, τ = −(20 + 10).
        assert_eq!(c.demand(&at(1.0, 0.0)), -30.0);
        c.commit(&at(1.0, 0.0));
        assert_eq!(c.integral(), 2.0);
        // Long at rest: the integral stops at max_torque / k_i = 4.
        c.commit(&at(100.0, 0.0));
        assert_eq!(c.integral(), 4.0);
        // Too fast: braking.
        assert!(c.demand(&at(100.0, 9.0)) > 0.0);
        assert_eq!(SpeedPi::new(1.0, -1.0, 0.0, 1.0).unwrap_err().field, "kp");
        assert_eq!(
            SpeedPi::new(1.0, 1.0, f64::NAN, 1.0).unwrap_err().field,
            "ki"
        );
    }
}
