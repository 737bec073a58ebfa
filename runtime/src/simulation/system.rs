//! The rover as an [`OdeSystem`]: the right-hand side of Eq. 28 (with the motor's controller,
//! if any, setting the torque first), the cache of the last stage's [`ContactTerms`] that the
//! end-of-step checks read, and the projection after every accepted step (SPEC 5).

use nalgebra::{RealField, SVector};

use crate::control::{ControlLoop, Controller, NoController};
use crate::diagnostics::Residuals;
use crate::dynamics::{ContactTerms, Dynamics, DynamicsError, Terms};
use crate::integrate::{same, Aux, OdeSystem, A16};
use crate::kinematics::lit;
use crate::projection::{project_from, residuals_from};
use crate::state::STATE_LEN;
use crate::surface::Surface;

/// The rover as an ODE system: Eq. 28 and, after each accepted step, the projection of
/// [`crate::projection`]; records the largest residuals seen before projection.
#[derive(Clone, Copy, Debug)]
pub struct RoverSystem<T: RealField + Copy, S, C = NoController> {
    pub(super) dynamics: Dynamics<T, S>,
    /// The motor's controller, if any.
    pub(super) control: Option<ControlLoop<T, C>>,
    /// The controller's memory at the next evaluation and its rate at the last
    /// ([`OdeSystem::AUX`]: the integrator advances it).
    aux: Aux<T>,
    aux_rate: Aux<T>,
    projection: bool,
    projection_tolerance: T,
    max_residuals: Residuals<T>,
    projections: usize,
    /// The state of the last stage of the last step (or of the integrator's last refresh)
    /// and its [`ContactTerms`], once there was one (`cached`): the end-of-step checks
    /// (residuals, the lost-contact event, the metrics) see that state next, so the normal
    /// force, the residuals and the metrics' terms cost no second right-hand side or surface
    /// evaluation. Plain fields rather than an `Option` of the pair, so that the last stage
    /// writes its terms straight into them; the state 16-byte aligned, so that the
    /// comparisons with it take it from memory as operands.
    cached: bool,
    cache_y: A16<SVector<T, STATE_LEN>>,
    cache_terms: ContactTerms<T>,
}

impl<T: RealField + Copy, S: Surface<T>> RoverSystem<T, S> {
    /// `dynamics` with projection on when `projection` (above `tolerance`).
    pub fn new(dynamics: Dynamics<T, S>, projection: bool, tolerance: T) -> Self {
        RoverSystem::with_control(dynamics, projection, tolerance, None)
    }
}

impl<T: RealField + Copy, S: Surface<T>, C: Controller<T>> RoverSystem<T, S, C> {
    /// As [`RoverSystem::new`], with the motor driven by `control` (continuous control sets
    /// the torque before every right-hand side; sampled control is the caller's to sample,
    /// see [`Simulation::with_control`](super::Simulation::with_control)).
    pub fn with_control(
        dynamics: Dynamics<T, S>,
        projection: bool,
        tolerance: T,
        control: Option<ControlLoop<T, C>>,
    ) -> Self {
        RoverSystem {
            dynamics,
            control,
            aux: Aux::zeros(),
            aux_rate: Aux::zeros(),
            projection,
            projection_tolerance: tolerance,
            max_residuals: Residuals {
                quaternion: T::zero(),
                surface: T::zero(),
                offset: T::zero(),
            },
            projections: 0,
            cached: false,
            cache_y: A16(SVector::zeros()),
            cache_terms: ContactTerms::zeros(),
        }
    }

    /// The terms of the last endpoint evaluation, if it was at `y`.
    #[inline]
    fn cache_at(&self, y: &SVector<T, STATE_LEN>) -> Option<&ContactTerms<T>> {
        (self.cached && same(&self.cache_y.0, y)).then_some(&self.cache_terms)
    }

    /// The normal force at `y`, from the last right-hand side if it was evaluated at `y`.
    #[inline]
    pub fn normal_force(&self, y: &SVector<T, STATE_LEN>) -> Result<T, DynamicsError<T>> {
        match self.cache_at(y) {
            Some(k) => Ok(self.dynamics.normal_force_of(k)),
            None => self.dynamics.normal_force(y),
        }
    }
    /// The full terms of the right-hand side at `y` (for the metrics at a step end): from
    /// the last evaluation when it was at `y` (the FSAL stage of the step, or the refresh
    /// after a projection), else one evaluation of the terms. The same numbers either way.
    pub fn terms_at(&self, y: &SVector<T, STATE_LEN>) -> Result<Terms<T>, DynamicsError<T>> {
        match self.cache_at(y) {
            Some(k) => Ok(self.dynamics.terms_of_contact(y, k)),
            None => self.dynamics.terms(y),
        }
    }
    /// The terms the last evaluation kept, if it was at `y` (the FSAL stage of the step, or
    /// the refresh after a projection).
    pub fn cached_terms(&self, y: &SVector<T, STATE_LEN>) -> Option<&ContactTerms<T>> {
        self.cache_at(y)
    }
    /// The model.
    pub fn dynamics(&self) -> &Dynamics<T, S> {
        &self.dynamics
    }
    /// The model, mutably (e.g. to set a held motor torque, [`Dynamics::set_motor_torque`]).
    pub fn dynamics_mut(&mut self) -> &mut Dynamics<T, S> {
        &mut self.dynamics
    }
    /// The motor's control loop, if any.
    pub fn control(&self) -> Option<&ControlLoop<T, C>> {
        self.control.as_ref()
    }
    /// The largest constraint residuals after any accepted step (before its projection).
    pub fn max_residuals(&self) -> Residuals<T> {
        self.max_residuals
    }
    /// How many accepted steps were followed by a projection.
    pub fn projections(&self) -> usize {
        self.projections
    }
}

impl<T: RealField + Copy, S: Surface<T>, C: Controller<T>> OdeSystem<T, STATE_LEN>
    for RoverSystem<T, S, C>
{
    type Error = DynamicsError<T>;
    /// The controller's memory states (a continuous PI's integral).
    const AUX: usize = C::STATES;

    #[inline]
    fn set_aux(&mut self, z: &Aux<T>) {
        self.aux = *z;
    }

    #[inline]
    fn aux_rate(&self) -> Aux<T> {
        self.aux_rate
    }

    #[inline]
    fn rhs(
        &mut self,
        t: T,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<(), Self::Error> {
        if let Some(control) = &self.control {
            self.aux_rate = control.before_rhs(&mut self.dynamics, t, y, &self.aux)?;
        }
        // A trial stage: the curvature is checked at the step's last stage.
        self.dynamics.rhs_trial(y, dydt)
    }

    #[inline]
    fn rhs_last_stage(
        &mut self,
        t: T,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<(), Self::Error> {
        if let Some(control) = &self.control {
            self.aux_rate = control.before_rhs(&mut self.dynamics, t, y, &self.aux)?;
        }
        self.dynamics
            .rhs_contact_into(y, dydt, &mut self.cache_terms)?;
        self.cache_y.0 = *y;
        self.cached = true;
        Ok(())
    }

    #[inline]
    fn after_step(&mut self, t: T, y: &mut SVector<T, STATE_LEN>) -> Result<(), Self::Error> {
        self.after_step_kept(t, y).map(|_| ())
    }

    /// Records the residuals of `y` (from the last stage's terms when they are `y`'s) and
    /// projects when one exceeds the tolerance; `Ok(true)` when it did not (`y` untouched).
    /// Inline: once per step, and the projection itself is out of line.
    #[inline]
    fn after_step_kept(
        &mut self,
        _t: T,
        y: &mut SVector<T, STATE_LEN>,
    ) -> Result<bool, Self::Error> {
        let r = self.dynamics.rover().params().r;
        let tol = if self.projection {
            self.projection_tolerance
        } else {
            // Only measure: an infinite tolerance never projects.
            T::max_value().unwrap_or_else(|| lit(f64::MAX))
        };
        let res = match self.cache_at(y) {
            Some(k) => residuals_from(y, r, k.f, &k.n),
            None => crate::diagnostics::residuals(self.dynamics.surface(), r, y),
        };
        // `Residuals::max` with plain comparisons: the kept maxima are never NaN, and a NaN
        // residual is not taken, as `max` does not take it.
        let m = &mut self.max_residuals;
        if res.quaternion > m.quaternion {
            m.quaternion = res.quaternion;
        }
        if res.surface > m.surface {
            m.surface = res.surface;
        }
        if res.offset > m.offset {
            m.offset = res.offset;
        }
        let projected = project_from(self.dynamics.surface(), r, y, tol, &res)?;
        if projected {
            self.projections += 1;
        }
        Ok(!projected)
    }
}
