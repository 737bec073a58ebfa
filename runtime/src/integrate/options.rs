//! Options and statistics of the adaptive integrator.

use nalgebra::{RealField, SVector};

use super::controller::ControllerOptions;
use super::system::Aux;

/// The Runge–Kutta method [`Dopri5`](super::Dopri5) steps with. Everything else — events,
/// dense output, sampling, projection, `max_steps`, [`resume`](super::Dopri5::resume) — is
/// the same for both, so a fixed-step run honours every stop rule an adaptive one does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method<T> {
    /// The adaptive Dormand–Prince 5(4) pair (the tolerances and the controller apply).
    Dopri5,
    /// The classic RK4 ([`super::tableau::rk4`]) on the grid `t0 + n·step`: every step is
    /// `step` long except one shortened to land on `t_end` or on a time given to
    /// [`resume`](super::Dopri5::resume) (a remainder under `step/1000` joins the step before
    /// it). Four evaluations per step, the fourth `f(t + h, y₁)`, which is also the next
    /// step's first stage; the dense output is the cubic Hermite interpolant through
    /// `y₀, y₁, f₀, f₁` (`O(h⁴)`, the order of the method). No error control: the
    /// tolerances are not used.
    Rk4 {
        /// The step (s, > 0).
        step: T,
    },
}

/// Options of [`Dopri5`](super::Dopri5). Build with [`Options::new`] (scalar tolerances) and
/// change fields or use the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options<T, const N: usize> {
    /// Relative tolerance per component (> 0).
    pub rtol: SVector<T, N>,
    /// Absolute tolerance per component (≥ 0). A step is accepted when
    /// `sqrt(1/N Σ (err_i / (atol_i + rtol_i max(|y_i|, |y₁_i|)))²) ≤ 1`, the sum over the
    /// `N` states and the system's auxiliary states
    /// ([`OdeSystem::AUX`](super::OdeSystem::AUX), with [`aux_rtol`](Self::aux_rtol) and
    /// [`aux_atol`](Self::aux_atol)).
    pub atol: SVector<T, N>,
    /// Relative tolerance of each auxiliary state (> 0; only the first `AUX` are used).
    pub aux_rtol: Aux<T>,
    /// Absolute tolerance of each auxiliary state (≥ 0).
    pub aux_atol: Aux<T>,
    /// The first step size; `None` selects it with Hairer's algorithm (one extra evaluation).
    pub h_init: Option<T>,
    /// Largest step size; `None` means `|t_end − t0|`.
    pub h_max: Option<T>,
    /// Smallest step size (≥ 0) below which integration fails with `StepSizeTooSmall`; the
    /// last step, shortened to land on `t_end`, is exempt. With 0 only the round-off limit
    /// `0.1 |h| ≤ ε |t|` applies.
    pub h_min: T,
    /// Largest number of step attempts (accepted + rejected), counted over the integrator's
    /// whole life (`restart` and `resume` do not reset it). Default 100 000.
    pub max_steps: usize,
    /// Relative tolerance on event times (see the `events` module); clamped below at `8ε`.
    pub event_rtol: T,
    /// The step-size controller's constants.
    pub controller: ControllerOptions<T>,
    /// Adaptive Dormand–Prince (the default) or fixed-step RK4.
    pub method: Method<T>,
}

impl<T: RealField + Copy, const N: usize> Options<T, N> {
    /// Scalar tolerances, Hairer's controller, automatic first step, at most 100 000 steps.
    pub fn new(rtol: T, atol: T) -> Self {
        Self {
            rtol: SVector::repeat(rtol),
            atol: SVector::repeat(atol),
            aux_rtol: Aux::repeat(rtol),
            aux_atol: Aux::repeat(atol),
            h_init: None,
            h_max: None,
            h_min: T::zero(),
            max_steps: 100_000,
            event_rtol: nalgebra::convert(1e-12),
            controller: ControllerOptions::default(),
            method: Method::Dopri5,
        }
    }

    /// Fixed-step RK4 with step `step` instead of the adaptive pair ([`Method::Rk4`]).
    pub fn with_rk4(mut self, step: T) -> Self {
        self.method = Method::Rk4 { step };
        self
    }

    /// Per-component absolute tolerances.
    pub fn with_atol(mut self, atol: SVector<T, N>) -> Self {
        self.atol = atol;
        self
    }

    /// Per-component relative tolerances.
    pub fn with_rtol(mut self, rtol: SVector<T, N>) -> Self {
        self.rtol = rtol;
        self
    }

    /// A fixed first step size instead of the automatic one.
    pub fn with_h_init(mut self, h: T) -> Self {
        self.h_init = Some(h);
        self
    }

    /// A largest step size.
    pub fn with_h_max(mut self, h: T) -> Self {
        self.h_max = Some(h);
        self
    }

    /// A smallest step size.
    pub fn with_h_min(mut self, h: T) -> Self {
        self.h_min = h;
        self
    }

    /// A limit on the number of step attempts.
    pub fn with_max_steps(mut self, n: usize) -> Self {
        self.max_steps = n;
        self
    }

    /// Checks every field; returns the offending field's name and what is wrong.
    pub fn validate(&self) -> Result<(), (&'static str, &'static str)> {
        let zero = T::zero();
        if !self.rtol.iter().all(|&r| r > zero && r.is_finite()) {
            return Err(("rtol", "every component must be finite and > 0"));
        }
        if !self.atol.iter().all(|&a| a >= zero && a.is_finite()) {
            return Err(("atol", "every component must be finite and >= 0"));
        }
        if !self.aux_rtol.iter().all(|&r| r > zero && r.is_finite()) {
            return Err(("aux_rtol", "every component must be finite and > 0"));
        }
        if !self.aux_atol.iter().all(|&a| a >= zero && a.is_finite()) {
            return Err(("aux_atol", "every component must be finite and >= 0"));
        }
        if let Some(h) = self.h_init {
            if !(h > zero && h.is_finite()) {
                return Err(("h_init", "must be finite and > 0"));
            }
        }
        if let Some(h) = self.h_max {
            if h <= zero || super::dopri5::is_nan(h) {
                return Err(("h_max", "must be > 0"));
            }
        }
        if !(self.h_min >= zero && self.h_min.is_finite()) {
            return Err(("h_min", "must be finite and >= 0"));
        }
        if self.max_steps == 0 {
            return Err(("max_steps", "must be > 0"));
        }
        if let Method::Rk4 { step } = self.method {
            if !(step > zero && step.is_finite()) {
                return Err(("step", "must be finite and > 0"));
            }
        }
        if !(self.event_rtol >= zero && self.event_rtol < T::one()) {
            return Err(("event_rtol", "must be in [0, 1)"));
        }
        self.controller.validate()
    }
}

impl<T: RealField + Copy, const N: usize> Default for Options<T, N> {
    /// `rtol = atol = 1e-6`, the tolerances of SPEC section 7.
    fn default() -> Self {
        Self::new(nalgebra::convert(1e-6), nalgebra::convert(1e-6))
    }
}

/// Work counters of an integration, for benchmarks and for snapshot tests that catch
/// unintended changes of the controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Stats {
    /// Right-hand-side evaluations, all included: the initial one, the one of the first-step
    /// selection, six per step attempt, and the FSAL refreshes after `after_step` changed the
    /// state or after a terminal event. (Hairer's `dopri5.f` always adds 2 for the start.)
    pub n_eval: usize,
    /// Step attempts, accepted and rejected (Hairer's `NSTEP`).
    pub n_steps: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected steps, including any before the first accepted one (`dopri5.f` does not count
    /// those).
    pub n_rejected: usize,
    /// Evaluations spent re-computing `f` at a state changed by `after_step`, or at the state
    /// of a terminal event (part of `n_eval`).
    pub n_refresh: usize,
    /// Event-function evaluations.
    pub n_event_eval: usize,
}
