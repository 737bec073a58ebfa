//! The interface between a model and the integrators: a right-hand side `ẏ = f(t, y)`, a
//! hook that may project the state back onto its constraint manifold after each step, and
//! optional auxiliary states ([`OdeSystem::AUX`]) integrated beside `y`.

use nalgebra::{RealField, SVector};

/// The most auxiliary states a system may have ([`OdeSystem::AUX`]).
pub const MAX_AUX: usize = 2;

/// A system's auxiliary states `z` (or their rates); only the first [`OdeSystem::AUX`]
/// entries are used, the others stay 0.
pub type Aux<T> = SVector<T, MAX_AUX>;

/// An ODE `ẏ = f(t, y)` in `N` states, for the integrators of this module.
///
/// `rhs` takes `&mut self` so that a system may keep scratch data or counters; it must still be
/// a function of `(t, y)` alone, because the integrators evaluate it at trial points that are
/// thrown away when a step is rejected.
pub trait OdeSystem<T: RealField + Copy, const N: usize> {
    /// The system's own failure (e.g. a vanishing `∇f` in the rover); the integrators wrap it in
    /// [`IntegrationError::System`](super::IntegrationError::System) with the time and state.
    type Error;

    /// How many auxiliary states `z` (at most [`MAX_AUX`]) the system has: states of its own
    /// (a controller's integral) with `ż = g(t, y, z)` that [`Dopri5`](super::Dopri5) advances
    /// with `y` through the same stages, so they reach the method's order, and interpolates
    /// with the same dense output. They are part of the error norm (with their own
    /// tolerances, [`Options::aux_rtol`](super::Options::aux_rtol) and
    /// [`aux_atol`](super::Options::aux_atol)), not of the projection or the events. Before each evaluation the integrator passes `z` there to
    /// [`set_aux`](Self::set_aux) and afterwards reads `ż` from [`aux_rate`](Self::aux_rate).
    /// 0 (the default) compiles every auxiliary operation away.
    const AUX: usize = 0;

    /// The auxiliary states at the next evaluation of [`rhs`](Self::rhs) or
    /// [`rhs_last_stage`](Self::rhs_last_stage).
    #[inline]
    fn set_aux(&mut self, z: &Aux<T>) {
        let _ = z;
    }

    /// `ż` at the last evaluation (entries past [`AUX`](Self::AUX) are ignored).
    #[inline]
    fn aux_rate(&self) -> Aux<T> {
        Aux::zeros()
    }

    /// The auxiliary states at the start (and after a [`restart`](super::Dopri5::restart)
    /// that is given none).
    #[inline]
    fn aux_start(&self) -> Aux<T> {
        Aux::zeros()
    }

    /// Writes `f(t, y)` into `dydt`. Every component of `dydt` must be written.
    fn rhs(&mut self, t: T, y: &SVector<T, N>, dydt: &mut SVector<T, N>)
        -> Result<(), Self::Error>;

    /// `f(t, y)` at a state the integration continues from: the last stage of a
    /// Dormand–Prince step, at the candidate step end (the first stage of the next step if
    /// the step is accepted, FSAL), and the current state after a restart, a projection by
    /// [`after_step`](Self::after_step) or a refresh. The default calls [`rhs`](Self::rhs);
    /// a system may also keep terms of this evaluation for `after_step`, the event functions
    /// and its own end-of-step observers, which see this `(t, y)` next.
    #[inline]
    fn rhs_last_stage(
        &mut self,
        t: T,
        y: &SVector<T, N>,
        dydt: &mut SVector<T, N>,
    ) -> Result<(), Self::Error> {
        self.rhs(t, y, dydt)
    }

    /// Called once after every accepted step with the new state, which it may change in place
    /// (normalise quaternions, project a contact point back onto the surface).
    ///
    /// If `y` is changed, the integrator re-evaluates `f(t, y)` at the changed state before the
    /// next step instead of reusing the last stage (FSAL), and counts that evaluation in
    /// `n_eval` and `n_refresh`. A system that wants to avoid that cost leaves `y` bit-for-bit
    /// unchanged when its constraint residuals are already small enough.
    fn after_step(&mut self, t: T, y: &mut SVector<T, N>) -> Result<(), Self::Error> {
        let _ = (t, y);
        Ok(())
    }

    /// [`after_step`](Self::after_step), also saying whether it left `y` alone: `Ok(true)`
    /// promises that `y` is bit for bit what it was (the integrator then does not compare
    /// it with its copy), `Ok(false)` promises nothing. The default calls `after_step` and
    /// promises nothing; a system that knows overrides this one, and `after_step` calls it.
    #[inline]
    fn after_step_kept(&mut self, t: T, y: &mut SVector<T, N>) -> Result<bool, Self::Error> {
        self.after_step(t, y)?;
        Ok(false)
    }
}

impl<T, S, const N: usize> OdeSystem<T, N> for &mut S
where
    T: RealField + Copy,
    S: OdeSystem<T, N> + ?Sized,
{
    type Error = S::Error;
    const AUX: usize = S::AUX;

    #[inline]
    fn set_aux(&mut self, z: &Aux<T>) {
        (**self).set_aux(z);
    }

    #[inline]
    fn aux_rate(&self) -> Aux<T> {
        (**self).aux_rate()
    }

    #[inline]
    fn aux_start(&self) -> Aux<T> {
        (**self).aux_start()
    }

    #[inline]
    fn rhs(
        &mut self,
        t: T,
        y: &SVector<T, N>,
        dydt: &mut SVector<T, N>,
    ) -> Result<(), Self::Error> {
        (**self).rhs(t, y, dydt)
    }

    #[inline]
    fn rhs_last_stage(
        &mut self,
        t: T,
        y: &SVector<T, N>,
        dydt: &mut SVector<T, N>,
    ) -> Result<(), Self::Error> {
        (**self).rhs_last_stage(t, y, dydt)
    }

    #[inline]
    fn after_step(&mut self, t: T, y: &mut SVector<T, N>) -> Result<(), Self::Error> {
        (**self).after_step(t, y)
    }

    #[inline]
    fn after_step_kept(&mut self, t: T, y: &mut SVector<T, N>) -> Result<bool, Self::Error> {
        (**self).after_step_kept(t, y)
    }
}

/// A system given by a closure `|t, y, dydt| { … }` that cannot fail and has no `after_step`.
#[derive(Clone, Copy, Debug)]
pub struct FnSystem<F>(pub F);

impl<T, F, const N: usize> OdeSystem<T, N> for FnSystem<F>
where
    T: RealField + Copy,
    F: FnMut(T, &SVector<T, N>, &mut SVector<T, N>),
{
    type Error = core::convert::Infallible;

    #[inline]
    fn rhs(
        &mut self,
        t: T,
        y: &SVector<T, N>,
        dydt: &mut SVector<T, N>,
    ) -> Result<(), Self::Error> {
        (self.0)(t, y, dydt);
        Ok(())
    }
}
