//! How a run ends: normally ([`Finish`], after each step [`Progress`]) or with a failure
//! ([`SimError`]) that carries the time and the state where it happened, and the wording of
//! their messages ([`ContactLoss`], [`Compact`] times).

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, Vector3};

use crate::dynamics::DynamicsError;
use crate::integrate::IntegrationError;
use crate::state::{State, STATE_LEN};

/// How a run ended normally.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Finish<T: RealField + Copy> {
    /// `t_end` was reached.
    ReachedEnd {
        /// The end time.
        t: T,
    },
    /// The rover came to rest (speed below the threshold since `t − hold`).
    AtRest {
        /// The time the hold elapsed.
        t: T,
    },
    /// The centre left the region.
    LeftRegion {
        /// When.
        t: T,
        /// Where the centre crossed the boundary.
        r_s: Vector3<T>,
    },
    /// The contact point left the surface's domain (the terrain model's grid).
    LeftTerrain {
        /// When.
        t: T,
        /// Where the contact point crossed the grid's edge.
        r_w: Vector3<T>,
    },
}

impl<T: RealField + Copy> Finish<T> {
    /// The time the run ended.
    pub fn t(&self) -> T {
        match *self {
            Finish::ReachedEnd { t }
            | Finish::AtRest { t }
            | Finish::LeftRegion { t, .. }
            | Finish::LeftTerrain { t, .. } => t,
        }
    }
}

/// What [`Simulation::step`](super::Simulation::step) did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Progress<T: RealField + Copy> {
    /// One accepted step, now at `t`.
    Stepped {
        /// The new time.
        t: T,
    },
    /// The run is over.
    Finished(Finish<T>),
}

/// How the normal force `N` ended the run ([`SimError::LostContact`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactLoss {
    /// `N` fell through zero during a step (the lost-contact event).
    FellToZero,
    /// `N ≤ 0` already at the start, or right after the motor torque jumped at a control
    /// instant: no step would see a crossing.
    NotPositive,
}

impl core::fmt::Display for ContactLoss {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ContactLoss::FellToZero => "the normal force fell to zero",
            ContactLoss::NotPositive => "the normal force is not positive (N ≤ 0)",
        })
    }
}

/// A time (or step) in a message: plain decimals from 10⁻⁴ to 10¹⁶, scientific notation
/// outside (so a step of 10⁻³⁰⁰ is not printed with three hundred zeros).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compact<T>(pub T);

impl<T: RealField + Copy> core::fmt::Display for Compact<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let value: Option<f64> = self.0.to_subset();
        match value {
            Some(v) if v != 0.0 && (v.abs() < 1e-4 || v.abs() >= 1e16) => write!(f, "{v:e}"),
            Some(v) => write!(f, "{v}"),
            None => write!(f, "{}", self.0),
        }
    }
}

/// Why a run failed. Every variant carries the time and the state where it happened.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SimError<T: RealField + Copy> {
    /// The normal force reached zero, or is not positive at the start or after a jump of
    /// the motor torque: the rover would leave the ground.
    #[error("lost contact at t = {}: {how} with the contact point at ({x}, {y}, {z})", Compact(*t))]
    LostContact {
        /// Time of the event.
        t: T,
        /// How the normal force got there.
        how: ContactLoss,
        /// Contact point x.
        x: T,
        /// Contact point y.
        y: T,
        /// Contact point z.
        z: T,
        /// The state at the event.
        state: State<T>,
    },
    /// The model failed: vanishing `∇f`, surface too curved, projection failure.
    #[error("at t = {}: {source}", Compact(*t))]
    Dynamics {
        /// Time.
        t: T,
        /// State.
        state: State<T>,
        /// What failed.
        #[source]
        source: DynamicsError<T>,
    },
    /// The step size underflowed.
    #[error("step size underflow at t = {} (h = {})", Compact(*t), Compact(*h))]
    StepSizeTooSmall {
        /// Time.
        t: T,
        /// The step size.
        h: T,
        /// State.
        state: State<T>,
    },
    /// A state or derivative became NaN or infinite.
    #[error("non-finite state or derivative at t = {}", Compact(*t))]
    NonFinite {
        /// Time of the last finite state.
        t: T,
        /// The last finite state.
        state: State<T>,
    },
    /// The step limit was reached.
    #[error("too many steps ({max_steps}) at t = {}", Compact(*t))]
    TooManySteps {
        /// Time.
        t: T,
        /// The limit.
        max_steps: usize,
        /// State.
        state: State<T>,
    },
    /// An option is out of range.
    #[error("invalid option `{field}`: {reason}")]
    InvalidInput {
        /// The option.
        field: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
}

impl<T: RealField + Copy> SimError<T> {
    /// Lost contact at `t` in `state`, with its contact point.
    pub fn lost_contact(t: T, how: ContactLoss, state: State<T>) -> Self {
        let r_w = state.r_w();
        SimError::LostContact {
            t,
            how,
            x: r_w.x,
            y: r_w.y,
            z: r_w.z,
            state,
        }
    }

    /// The time of the failure (0 for an invalid option).
    pub fn t(&self) -> T {
        match *self {
            SimError::LostContact { t, .. }
            | SimError::Dynamics { t, .. }
            | SimError::StepSizeTooSmall { t, .. }
            | SimError::NonFinite { t, .. }
            | SimError::TooManySteps { t, .. } => t,
            SimError::InvalidInput { .. } => T::zero(),
        }
    }

    /// The state where it failed (`None` for an invalid option).
    pub fn state(&self) -> Option<State<T>> {
        match *self {
            SimError::LostContact { state, .. }
            | SimError::Dynamics { state, .. }
            | SimError::StepSizeTooSmall { state, .. }
            | SimError::NonFinite { state, .. }
            | SimError::TooManySteps { state, .. } => Some(state),
            SimError::InvalidInput { .. } => None,
        }
    }

    pub(super) fn from_integration(e: IntegrationError<T, DynamicsError<T>, STATE_LEN>) -> Self {
        match e {
            IntegrationError::StepSizeTooSmall { t, h, y } => SimError::StepSizeTooSmall {
                t,
                h,
                state: State(y),
            },
            IntegrationError::NonFinite { t, y, .. } => SimError::NonFinite { t, state: State(y) },
            IntegrationError::TooManySteps { t, max_steps, y } => SimError::TooManySteps {
                t,
                max_steps,
                state: State(y),
            },
            IntegrationError::System { t, y, source } => SimError::Dynamics {
                t,
                state: State(y),
                source,
            },
            IntegrationError::InvalidInput { field, reason } => {
                SimError::InvalidInput { field, reason }
            }
        }
    }
}
