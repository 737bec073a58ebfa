//! The motor controller's part of a run ([`Simulation::with_control`]): after each step the
//! controller's work and memory are committed, and at a control instant the new held torque is
//! set and the integrator refreshed and resumed towards the next instant.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, SVector};

use super::{ContactLoss, Finish, Progress, SimError, Simulation};
use crate::control::{gauss_nodes, Controller, Rate};
use crate::integrate::{Sampler, StopReason};
use crate::kinematics::lit;
use crate::state::{State, STATE_LEN};
use crate::surface::Surface;

impl<T: RealField + Copy, S: Surface<T>, C: Controller<T>> Simulation<T, S, C> {
    /// The controller's part of a step: the motor work over it, the commit of a continuous
    /// controller, and at a control instant short of the end the new held torque, after which
    /// the step is reported as [`StopReason::Stepped`].
    pub(super) fn control_step(
        &mut self,
        reason: StopReason<T, STATE_LEN>,
    ) -> Result<StopReason<T, STATE_LEN>, SimError<T>> {
        let (t, y) = match reason {
            StopReason::Event(_) => return Ok(reason),
            StopReason::Stepped { t } | StopReason::ReachedEnd { t } => (t, *self.solver.y()),
            StopReason::TerminalEvent(hit) => (hit.t, hit.y),
        };
        let Some(t0) = self
            .solver
            .system()
            .control
            .as_ref()
            .and_then(|c| c.last_time())
        else {
            return Ok(reason);
        };
        let fail = |source| SimError::Dynamics {
            t,
            state: State(y),
            source,
        };
        // The memory there (after a terminal event the integrator moved it to the event).
        let z = *self.solver.aux();
        // The step's interpolant, evaluated before the loop borrows the system (continuous
        // control integrates its work over the step with it; three nodes).
        let mut inside = [None; 3];
        if let Some(control) = self.solver.system().control() {
            if control.rate() == Rate::Continuous {
                for (slot, tn) in inside.iter_mut().zip(gauss_nodes(t0, t)) {
                    let zn = if C::STATES > 0 {
                        self.solver.interpolate_aux(tn).unwrap_or(z)
                    } else {
                        z
                    };
                    *slot = self.solver.interpolate(tn).map(|yn| (tn, yn, zn));
                }
            }
        }
        let system = self.solver.system_mut();
        let control = system
            .control
            .as_mut()
            .expect("the control loop was found above");
        control
            .after_step(&system.dynamics, t, &y, &z, |tn| {
                inside
                    .iter()
                    .flatten()
                    .find(|(ti, _, _)| *ti == tn)
                    .map(|(_, yn, zn)| (*yn, *zn))
            })
            .map_err(fail)?;
        let at_instant = matches!(reason, StopReason::ReachedEnd { .. }) && t < self.t_end;
        if !at_instant {
            return Ok(reason);
        }
        control.sample(&mut system.dynamics, t, &y).map_err(fail)?;
        let next = control.next_instant().unwrap_or(self.t_end);
        // An instant within a millionth of a period of the end is the end.
        let next = if next >= self.t_end - (next - t) * lit(1e-6) {
            self.t_end
        } else {
            next
        };
        self.solver.refresh().map_err(SimError::from_integration)?;
        // The new torque changes the accelerations and so the normal force: a jump through
        // zero at the instant is lost contact there (no step would see the crossing).
        if self.solver.events().lost_contact
            && !(self.solver.system().normal_force(&y).map_err(fail)? > T::zero())
        {
            return Err(SimError::lost_contact(
                t,
                ContactLoss::NotPositive,
                State(y),
            ));
        }
        self.solver
            .resume(next)
            .map_err(SimError::from_integration)?;
        Ok(StopReason::Stepped { t })
    }

    /// [`run`](Self::run) step by step, so that every step passes the control loop (and a
    /// run over at the start still gives its sample there).
    pub(super) fn run_controlled(
        &mut self,
        dt: T,
        mut on_sample: impl FnMut(T, &State<T>),
    ) -> Result<Finish<T>, SimError<T>> {
        let mut sampler = Sampler::new(self.t(), dt)
            .filter(|_| dt > T::zero())
            .ok_or(SimError::InvalidInput {
                field: "dt",
                reason: "must be finite and > 0",
            })?;
        let mut emit = |t: T, y: &SVector<T, STATE_LEN>| on_sample(t, &State(*y));
        sampler.emit(None, self.t(), self.solver.y(), false, &mut emit);
        loop {
            let progress = self.step()?;
            let (t, finish) = match progress {
                Progress::Stepped { t } => (t, None),
                Progress::Finished(f) => (self.solver.t(), Some(f)),
            };
            let y = *self.solver.y();
            let dense = self.solver.dense_output().copied();
            sampler.emit(dense.as_ref(), t, &y, finish.is_some(), &mut emit);
            if let Some(f) = finish {
                return Ok(f);
            }
        }
    }
}
