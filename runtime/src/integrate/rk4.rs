//! The classic fixed-step Runge–Kutta method of order 4, for real-time use: a step costs
//! exactly four evaluations and a bounded, predictable time.
//!
//! ```text
//!   k₁ = f(t, y),  k₂ = f(t + h/2, y + h/2 k₁),  k₃ = f(t + h/2, y + h/2 k₂),
//!   k₄ = f(t + h, y + h k₃),    y₁ = y + h/6 (k₁ + 2k₂ + 2k₃ + k₄)
//! ```
//!
//! The same [`OdeSystem`] trait as the adaptive integrator; `after_step` is called after every
//! step. There is no error control: the global error is `O(h⁴)`.

use nalgebra::{RealField, SVector};

use super::dopri5::{eval, is_finite, is_nan, At, ErrorFor};
use super::error::IntegrationError;
use super::options::Stats;
use super::system::OdeSystem;
use super::tableau::rk4 as tab;

/// A fixed-step RK4 integrator. Time after `n` steps is `t0 + n h` (not accumulated).
#[derive(Clone, Debug)]
pub struct Rk4<T, S, const N: usize> {
    system: S,
    t0: T,
    n: u64,
    t: T,
    y: SVector<T, N>,
    h: T,
    stats: Stats,
}

impl<T, S, const N: usize> Rk4<T, S, N>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
{
    /// An integrator from `(t0, y0)` with step `h` (negative integrates backwards).
    /// A system with auxiliary states ([`OdeSystem::AUX`]) is refused: they need
    /// [`Dopri5`](super::Dopri5) (with [`Method::Rk4`](super::Method::Rk4) for fixed steps).
    pub fn new(system: S, t0: T, y0: SVector<T, N>, h: T) -> Result<Self, ErrorFor<T, S, N>> {
        if S::AUX > 0 {
            return Err(IntegrationError::InvalidInput {
                field: "system",
                reason: "has auxiliary states, which Rk4 does not integrate (use Dopri5 with Method::Rk4)",
            });
        }
        if !(h != T::zero() && h.is_finite()) {
            return Err(IntegrationError::InvalidInput {
                field: "h",
                reason: "must be finite and non-zero",
            });
        }
        if !t0.is_finite() {
            return Err(IntegrationError::InvalidInput {
                field: "t0",
                reason: "must be finite",
            });
        }
        if !is_finite(&y0) {
            return Err(IntegrationError::NonFinite {
                t: t0,
                h: T::zero(),
                y: y0,
            });
        }
        Ok(Self {
            system,
            t0,
            n: 0,
            t: t0,
            y: y0,
            h,
            stats: Stats::default(),
        })
    }

    /// One step of size `h`; returns the new time.
    pub fn step(&mut self) -> Result<T, ErrorFor<T, S, N>> {
        let t = self.t0 + self.h * nalgebra::convert::<f64, T>((self.n + 1) as f64);
        self.step_to(t)?;
        self.n += 1;
        Ok(self.t)
    }

    /// Steps of size `h` up to `t_end`, the last one shortened to land on it exactly, calling
    /// `on_step(t, y)` after each. Afterwards the step count restarts from `t_end`.
    pub fn integrate_to(
        &mut self,
        t_end: T,
        mut on_step: impl FnMut(T, &SVector<T, N>),
    ) -> Result<(), ErrorFor<T, S, N>> {
        if is_nan(t_end) || (t_end - self.t) * self.h.signum() < T::zero() {
            return Err(IntegrationError::InvalidInput {
                field: "t_end",
                reason: "must lie ahead in the direction of h",
            });
        }
        // A remainder shorter than 1e-3 h is merged into the last step.
        let merge: T = nalgebra::convert(1e-3);
        let sign = self.h.signum();
        while (t_end - self.t) * sign > T::zero() {
            let next = self.t0 + self.h * nalgebra::convert::<f64, T>((self.n + 1) as f64);
            if (t_end - next) * sign > merge * self.h.abs() {
                self.step()?;
            } else {
                self.step_to(t_end)?;
            }
            on_step(self.t, &self.y);
        }
        self.t0 = t_end;
        self.n = 0;
        Ok(())
    }

    /// One step from the current time to `t_new`.
    fn step_to(&mut self, t_new: T) -> Result<(), ErrorFor<T, S, N>> {
        let (t, y) = (self.t, self.y);
        let h = t_new - t;
        let half: T = nalgebra::convert(tab::C[1]);
        let th = t + h * half;
        let sys = &mut self.system;
        let st = &mut self.stats;
        let mut k1 = SVector::zeros();
        let mut k2 = SVector::zeros();
        let mut k3 = SVector::zeros();
        let mut k4 = SVector::zeros();
        let nonfinite = IntegrationError::NonFinite { t, h, y };
        // k1 is at the current state, which the integration continues from.
        eval(At::Endpoint, sys, st, t, &y, &mut k1, None)?;
        let y2 = y + k1 * (h * half);
        if !is_finite(&y2) {
            return Err(nonfinite);
        }
        eval(At::Trial, sys, st, th, &y2, &mut k2, None)?;
        let y3 = y + k2 * (h * half);
        if !is_finite(&y3) {
            return Err(nonfinite);
        }
        eval(At::Trial, sys, st, th, &y3, &mut k3, None)?;
        let y4 = y + k3 * h;
        if !is_finite(&y4) {
            return Err(nonfinite);
        }
        eval(At::Trial, sys, st, t_new, &y4, &mut k4, None)?;
        let b0: T = nalgebra::convert(tab::B[0]);
        let b1: T = nalgebra::convert(tab::B[1]);
        let mut y1 = y + (k1 * b0 + k2 * b1 + k3 * b1 + k4 * b0) * h;
        if !is_finite(&y1) {
            return Err(nonfinite);
        }
        self.system
            .after_step(t_new, &mut y1)
            .map_err(|source| IntegrationError::System {
                t: t_new,
                y: y1,
                source,
            })?;
        if !is_finite(&y1) {
            return Err(IntegrationError::NonFinite {
                t: t_new,
                h: T::zero(),
                y: y1,
            });
        }
        self.stats.n_steps += 1;
        self.stats.n_accepted += 1;
        self.t = t_new;
        self.y = y1;
        Ok(())
    }

    /// The current time.
    pub fn t(&self) -> T {
        self.t
    }

    /// The current state.
    pub fn y(&self) -> &SVector<T, N> {
        &self.y
    }

    /// The step size.
    pub fn h(&self) -> T {
        self.h
    }

    /// Evaluations and steps (`n_rejected` stays 0).
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The system, mutably.
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.system
    }

    /// Replaces the state at the current time (e.g. after a discrete change).
    pub fn set_state(&mut self, y: SVector<T, N>) -> Result<(), ErrorFor<T, S, N>> {
        if !is_finite(&y) {
            return Err(IntegrationError::NonFinite {
                t: self.t,
                h: T::zero(),
                y,
            });
        }
        self.y = y;
        Ok(())
    }

    /// Takes the system back.
    pub fn into_system(self) -> S {
        self.system
    }
}
