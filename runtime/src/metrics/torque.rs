//! The motor torque that acts inside a step the metrics are fed ([`MotorTorque`]).

use nalgebra::{RealField, SVector};

use crate::state::STATE_LEN;

/// The motor torque `τ_m(t, y)` that acts inside the step the metrics are fed: a held torque
/// ([`Held`], the model's own [`Dynamics::motor_torque`](crate::Dynamics::motor_torque) for a
/// passive or hand-driven run), or a control law (any `Fn(t, &y) -> τ_m`,
/// [`crate::Simulation`] passes its controller's).
pub trait MotorTorque<T: RealField + Copy> {
    /// The torque at `(t, y)` inside the step.
    fn at(&self, t: T, y: &SVector<T, STATE_LEN>) -> T;
    /// The torque just after the step's start if it was held over the step (it may have
    /// jumped there, at a control instant); `None` for a law continuous in time, whose value
    /// at the last step end stands.
    fn held(&self) -> Option<T>;
}

/// A torque held constant over the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held<T>(pub T);

impl<T: RealField + Copy> MotorTorque<T> for Held<T> {
    fn at(&self, _t: T, _y: &SVector<T, STATE_LEN>) -> T {
        self.0
    }
    fn held(&self) -> Option<T> {
        Some(self.0)
    }
}

impl<T: RealField + Copy, F: Fn(T, &SVector<T, STATE_LEN>) -> T> MotorTorque<T> for F {
    fn at(&self, t: T, y: &SVector<T, STATE_LEN>) -> T {
        self(t, y)
    }
    fn held(&self) -> Option<T> {
        None
    }
}
