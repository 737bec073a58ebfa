//! The integrators' errors. Every failure during integration carries the time and the state at
//! which it happened, so that a caller can report where a run went wrong.

use nalgebra::SVector;

/// A failed integration. `E` is the system's own error type ([`OdeSystem::Error`]).
///
/// [`OdeSystem::Error`]: super::OdeSystem::Error
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError<T, E, const N: usize> {
    /// The step size the controller asks for is below the smallest allowed step: below
    /// `Options::h_min`, or so small that `t + h` rounds to `t` (`0.1 |h| ≤ ε |t|`, Hairer's
    /// test). Typical of a solution that blows up or of a singularity of the model.
    #[error("step size underflow at t = {t}: h = {h}")]
    StepSizeTooSmall {
        /// Time of the last accepted state.
        t: T,
        /// The rejected step size (signed).
        h: T,
        /// The last accepted state.
        y: SVector<T, N>,
    },
    /// A stage derivative, a trial state or a projected state is NaN or infinite.
    ///
    /// `t` and `y` are the last finite accepted state; `h` is the step that produced the
    /// non-finite value (zero when it came from the initial state or from `after_step`).
    #[error("non-finite state or derivative in the step from t = {t} (h = {h})")]
    NonFinite {
        /// Time of the last finite state.
        t: T,
        /// The step being attempted, or zero.
        h: T,
        /// The last finite state (or the offending state when `h` is zero).
        y: SVector<T, N>,
    },
    /// `Options::max_steps` step attempts (accepted and rejected) were taken.
    #[error("too many steps: {max_steps} attempts before reaching the end, at t = {t}")]
    TooManySteps {
        /// Time of the last accepted state.
        t: T,
        /// The limit that was hit.
        max_steps: usize,
        /// The last accepted state.
        y: SVector<T, N>,
    },
    /// The system's right-hand side, `after_step` hook or an event function failed.
    #[error("the system failed at t = {t}")]
    System {
        /// The time at which the system was evaluated.
        t: T,
        /// The state at which the system was evaluated.
        y: SVector<T, N>,
        /// The system's error.
        #[source]
        source: E,
    },
    /// An option or an argument is out of range (a non-positive tolerance, a NaN time, …).
    #[error("invalid {field}: {reason}")]
    InvalidInput {
        /// The option or argument.
        field: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
}

impl<T, E, const N: usize> IntegrationError<T, E, N> {
    /// The time at which the integration failed, if the error happened during integration.
    pub fn time(&self) -> Option<&T> {
        match self {
            Self::StepSizeTooSmall { t, .. }
            | Self::NonFinite { t, .. }
            | Self::TooManySteps { t, .. }
            | Self::System { t, .. } => Some(t),
            Self::InvalidInput { .. } => None,
        }
    }

    /// The state at which the integration failed, if the error happened during integration.
    pub fn state(&self) -> Option<&SVector<T, N>> {
        match self {
            Self::StepSizeTooSmall { y, .. }
            | Self::NonFinite { y, .. }
            | Self::TooManySteps { y, .. }
            | Self::System { y, .. } => Some(y),
            Self::InvalidInput { .. } => None,
        }
    }
}
