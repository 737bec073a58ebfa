//! Running a rover: the rover as an [`OdeSystem`](crate::integrate::OdeSystem) (right-hand side of Eq. 28 and projection
//! after every accepted step), the stop rules ([`stops`]: lost contact, at rest, left the
//! region, left the terrain — watched as events and checked at the start), and
//! [`Simulation`], which drives the integrator — adaptive Dormand–Prince or fixed-step RK4
//! ([`Method`]), through one path, so both honour every stop rule, `max_steps` and the end
//! time exactly — and turns its outcomes into the rover's terms.
//!
//! A hinge-motor controller ([`crate::control`]) joins through
//! [`Simulation::with_control`]: continuous, it sets the torque before every right-hand
//! side; sampled, the integrator's end time is moved from control instant to control instant
//! ([`Dopri5::resume`]), and at each the new torque is set and the first stage re-evaluated
//! ([`Dopri5::refresh`]) without restarting the integrator.
//!
//! Nothing allocates after [`Simulation::new`].
//!
//! The parts: `system` (the rover as an [`OdeSystem`](crate::integrate::OdeSystem) and its
//! step-end cache), [`stops`] (the stop rules), `control` (a controller's part of a step),
//! `outcome` (what a run returns); this file drives them.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, SVector};

use crate::control::{ControlLoop, Controller, NoController, Rate};
use crate::diagnostics::Residuals;
use crate::dynamics::{Dynamics, DynamicsError};
use crate::integrate::{Aux, DenseStep, Dopri5, Method, Options, Stats, StopReason};
use crate::metrics::{EndTerms, Held, Metrics};
use crate::state::{State, STATE_LEN};
use crate::surface::Surface;

mod control;
mod outcome;
pub mod stops;
mod system;
pub use outcome::{Compact, ContactLoss, Finish, Progress, SimError};
pub use stops::{Region, RestCriterion, RoverEvents, EVENT_COUNT};
pub use system::RoverSystem;

/// How a run is integrated and when it stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationOptions<T: RealField + Copy> {
    /// Adaptive Dormand–Prince (the default) or fixed-step RK4; every other option applies
    /// to both (RK4 ignores the tolerances and `max_step`).
    pub method: Method<T>,
    /// Relative tolerance of Dormand–Prince (every component).
    pub rtol: T,
    /// Absolute tolerance (every component).
    pub atol: T,
    /// End time (s), from `t = 0`.
    pub t_end: T,
    /// Largest step (s); `None`: unlimited.
    pub max_step: Option<T>,
    /// Largest number of step attempts (either method).
    pub max_steps: usize,
    /// Project onto the constraints after accepted steps (SPEC 5); on by default.
    pub projection: bool,
    /// Project only when a residual exceeds this (default `atol`): below it the state is
    /// left bit-for-bit unchanged and the integrator keeps its FSAL stage. A residual below
    /// the absolute tolerance is below what the run was asked to resolve. (Crater, 60 s at
    /// 1e-6: 10 projections in 614 steps; the centre ends 7.4e-5 m from a 1e-11 reference,
    /// against 3.7e-4 m without projection and 8.7e-5 m projecting at `atol / 10`.)
    pub projection_tolerance: T,
    /// Stop when the rover has come to rest.
    pub rest: Option<RestCriterion<T>>,
    /// Stop when the centre leaves this box.
    pub region: Option<Region<T>>,
    /// Stop with [`SimError::LostContact`] when the normal force reaches zero (costs one more
    /// right-hand side per step); on by default.
    pub lost_contact: bool,
}

impl<T: RealField + Copy> SimulationOptions<T> {
    /// `rtol`, `atol`, `t_end`; projection and the lost-contact check on, no rest or region
    /// criterion, at most 10⁶ step attempts.
    pub fn new(rtol: T, atol: T, t_end: T) -> Self {
        SimulationOptions {
            method: Method::Dopri5,
            rtol,
            atol,
            t_end,
            max_step: None,
            max_steps: 1_000_000,
            projection: true,
            projection_tolerance: atol,
            rest: None,
            region: None,
            lost_contact: true,
        }
    }
}

/// A run of a rover on a surface: Dormand–Prince 5(4) or RK4 ([`SimulationOptions::method`])
/// with the built-in stop rules ([`stops`]).
#[derive(Clone, Debug)]
pub struct Simulation<T: RealField + Copy, S: Surface<T>, C: Controller<T> = NoController> {
    solver: Dopri5<T, RoverSystem<T, S, C>, STATE_LEN, RoverEvents<T>, EVENT_COUNT>,
    /// The run's end time (the integrator's own end time is the next control instant when
    /// a sampled controller drives the motor).
    t_end: T,
    /// A stop rule that already held at the start: the run is over there, and every step
    /// returns this.
    over_at_start: Option<Result<Finish<T>, SimError<T>>>,
}

impl<T: RealField + Copy, S: Surface<T>> Simulation<T, S> {
    /// Starts at `t = 0` from `initial` (evaluates the right-hand side there).
    pub fn new(
        dynamics: Dynamics<T, S>,
        initial: State<T>,
        options: &SimulationOptions<T>,
    ) -> Result<Self, SimError<T>> {
        Simulation::build(dynamics, initial, options, None)
    }
}

impl<T: RealField + Copy, S: Surface<T>, C: Controller<T>> Simulation<T, S, C> {
    /// As [`Simulation::new`], with the hinge motor driven by `control` from `t = 0` (which
    /// sets the starting torque).
    pub fn with_control(
        dynamics: Dynamics<T, S>,
        initial: State<T>,
        options: &SimulationOptions<T>,
        control: ControlLoop<T, C>,
    ) -> Result<Self, SimError<T>> {
        Simulation::build(dynamics, initial, options, Some(control))
    }

    fn build(
        mut dynamics: Dynamics<T, S>,
        initial: State<T>,
        options: &SimulationOptions<T>,
        mut control: Option<ControlLoop<T, C>>,
    ) -> Result<Self, SimError<T>> {
        let mut opts = Options::new(options.rtol, options.atol).with_max_steps(options.max_steps);
        opts.method = options.method;
        if let Some(h) = options.max_step {
            opts = opts.with_h_max(h);
        }
        if !(options.projection_tolerance > T::zero()) {
            return Err(SimError::InvalidInput {
                field: "projection_tolerance",
                reason: "must be > 0",
            });
        }
        if let Some(rest) = options.rest {
            if !(rest.speed > T::zero() && rest.hold >= T::zero()) {
                return Err(SimError::InvalidInput {
                    field: "rest",
                    reason: "speed must be > 0 and hold >= 0",
                });
            }
        }
        let mut solver_end = options.t_end;
        if let Some(control) = &mut control {
            control
                .start(&mut dynamics, T::zero(), &initial.0)
                .map_err(|source| SimError::Dynamics {
                    t: T::zero(),
                    state: initial,
                    source,
                })?;
            if let Some(next) = control.next_instant() {
                solver_end = solver_end.min(next);
            }
        }
        let mut events = RoverEvents::new(
            options.lost_contact,
            options.rest,
            options.region,
            dynamics.surface().domain(),
        );
        let over_at_start = match events.at_start(&dynamics, T::zero(), &initial.0) {
            Ok(None) => None,
            Ok(Some(finish)) => Some(Ok(finish)),
            Err(e) => Some(Err(e)),
        };
        let system = RoverSystem::with_control(
            dynamics,
            options.projection,
            options.projection_tolerance,
            control,
        );
        // A run over at the start takes no step: the integrator ends where it begins.
        if over_at_start.is_some() {
            solver_end = T::zero();
        }
        let solver = Dopri5::with_events(system, events, T::zero(), initial.0, solver_end, opts)
            .map_err(SimError::from_integration)?;
        Ok(Simulation {
            solver,
            t_end: options.t_end,
            over_at_start,
        })
    }

    /// Takes one accepted step (never allocates). With a sampled controller, a step that
    /// ends on a control instant sets the new torque there.
    pub fn step(&mut self) -> Result<Progress<T>, SimError<T>> {
        if let Some(over) = self.over_at_start {
            return over.map(Progress::Finished);
        }
        loop {
            // A plain step without a controller is answered from the result in place (the
            // result has room for an event's state: moving it costs more than the answer).
            let result = self.solver.step();
            if let Ok(StopReason::Stepped { t }) = &result {
                if self.solver.system().control.is_none() {
                    return Ok(Progress::Stepped { t: *t });
                }
            }
            let reason = result.map_err(SimError::from_integration)?;
            // Without a controller there is nothing to do (and no 160-byte reason to move).
            let reason = if self.solver.system().control.is_some() {
                self.control_step(reason)?
            } else {
                reason
            };
            match self.interpret(reason)? {
                Some(p) => return Ok(p),
                None => continue,
            }
        }
    }

    /// The lean metrics ([`crate::metrics`]) started at the current state; feed them with
    /// [`step_observed`](Self::step_observed).
    pub fn metrics(&self) -> Result<Metrics<T>, SimError<T>> {
        let (t, y) = (self.solver.t(), *self.solver.y());
        let terms = self
            .solver
            .system()
            .terms_at(&y)
            .map_err(|source| SimError::Dynamics {
                t,
                state: State(y),
                source,
            })?;
        Ok(Metrics::new(self.dynamics(), t, &y, &terms))
    }

    /// As [`step`](Self::step), feeding `metrics` with the accepted step (also with the part
    /// of it up to a terminal event, lost contact included), before a controller changes the
    /// held torque. The steps are the same as without; nothing allocates.
    pub fn step_observed(&mut self, metrics: &mut Metrics<T>) -> Result<Progress<T>, SimError<T>> {
        if let Some(over) = self.over_at_start {
            return over.map(Progress::Finished);
        }
        loop {
            if let Some(p) = self.attempt_observed(metrics)? {
                return Ok(p);
            }
        }
    }

    /// Runs to the end feeding `metrics` ([`step_observed`](Self::step_observed)), in one
    /// loop (no per-step result to hand back).
    pub fn run_observed(&mut self, metrics: &mut Metrics<T>) -> Result<Finish<T>, SimError<T>> {
        if let Some(over) = self.over_at_start {
            return over;
        }
        loop {
            if let Some(Progress::Finished(f)) = self.attempt_observed(metrics)? {
                return Ok(f);
            }
        }
    }

    /// One step attempt of [`step_observed`](Self::step_observed): the progress if it
    /// accepted a step, `None` after an event that does not stop.
    #[inline(always)]
    fn attempt_observed(
        &mut self,
        metrics: &mut Metrics<T>,
    ) -> Result<Option<Progress<T>>, SimError<T>> {
        let result = self.solver.step();
        // As in `step`: a plain step without a controller is answered in place.
        if let Ok(StopReason::Stepped { t }) = &result {
            let t = *t;
            if self.solver.system().control.is_none() {
                self.observe(metrics, t)?;
                return Ok(Some(Progress::Stepped { t }));
            }
        }
        let reason = result.map_err(SimError::from_integration)?;
        let t = match &reason {
            StopReason::Event(_) => None,
            StopReason::Stepped { t } | StopReason::ReachedEnd { t } => Some(*t),
            StopReason::TerminalEvent(hit) => Some(hit.t),
        };
        if let Some(t) = t {
            self.observe(metrics, t)?;
        }
        // Without a controller there is nothing to do (and no 160-byte reason to move).
        let reason = if self.solver.system().control.is_some() {
            self.control_step(reason)?
        } else {
            reason
        };
        self.interpret(reason)
    }

    #[inline(always)]
    fn observe(&mut self, metrics: &mut Metrics<T>, t: T) -> Result<(), SimError<T>> {
        // The controller's memory over the step (continuous control with memory only).
        let dense_z = if C::STATES > 0 {
            self.solver.dense_output();
            self.solver.dense_aux().copied()
        } else {
            None
        };
        let y = self.solver.y();
        // The step's stages in place: the metrics build its interpolant only on the few
        // steps that need it (`metrics::Interpolant`).
        let Some(dense) = self.solver.last_step() else {
            return Ok(());
        };
        let system = self.solver.system();
        let fresh;
        let terms: EndTerms<'_, T> = match system.cached_terms(y) {
            Some(k) => k.into(),
            None => {
                fresh = system
                    .dynamics()
                    .terms(y)
                    .map_err(|source| SimError::Dynamics {
                        t,
                        state: State(*y),
                        source,
                    })?;
                (&fresh).into()
            }
        };
        let dynamics = system.dynamics();
        match system.control() {
            None => {
                let held = Held(dynamics.motor_torque());
                metrics.accept_end(dynamics, &dense, t, y, terms, &held)
            }
            // Observed before `control_step`: the torque held now is the step's.
            Some(c) => match c.rate() {
                Rate::Sampled { .. } => {
                    metrics.accept_end(dynamics, &dense, t, y, terms, &Held(c.torque()))
                }
                // Before the commit: the law with the memory the step's stages used.
                Rate::Continuous => {
                    let law = |tn: T, yn: &SVector<T, STATE_LEN>| {
                        let zn = dense_z.map_or_else(Aux::zeros, |d| d.eval(tn));
                        crate::control::measure(dynamics, tn, yn)
                            .and_then(|m| c.limited(&m, &zn))
                            .unwrap_or_else(|_| T::zero() / T::zero())
                    };
                    metrics.accept_end(dynamics, &dense, t, y, terms, &law)
                }
            },
        }
        Ok(())
    }

    /// The quadrature states at `t` inside the last accepted step (for output samples; after
    /// [`step_observed`](Self::step_observed) returned), with the motor torque that acted
    /// there ([`motor_torque_at`](Self::motor_torque_at)).
    pub fn integrals_at(
        &self,
        metrics: &Metrics<T>,
        dense: &DenseStep<T, STATE_LEN>,
        t: T,
    ) -> crate::metrics::Integrals<T> {
        match self.control() {
            None => metrics.integrals_at(self.dynamics(), dense, t),
            Some(_) => {
                let law = |tn: T, yn: &SVector<T, STATE_LEN>| {
                    self.motor_torque_at(tn, &State(*yn))
                        .unwrap_or_else(|_| T::zero() / T::zero())
                };
                metrics.integrals_at_driven(self.dynamics(), dense, t, &law)
            }
        }
    }

    /// Runs to the end, calling `on_sample(t, state)` every `dt` seconds from the current
    /// time (through the dense output; the steps are not changed), and at the end.
    pub fn run(
        &mut self,
        dt: T,
        mut on_sample: impl FnMut(T, &State<T>),
    ) -> Result<Finish<T>, SimError<T>> {
        if self.solver.system().control.is_some() || self.over_at_start.is_some() {
            return self.run_controlled(dt, on_sample);
        }
        let reason = self
            .solver
            .solve_sampled(dt, |t, y| on_sample(t, &State(*y)))
            .map_err(SimError::from_integration)?;
        match self.interpret(reason)? {
            Some(Progress::Finished(f)) => Ok(f),
            // `solve_sampled` only returns when the run is over.
            _ => Ok(Finish::ReachedEnd { t: self.solver.t() }),
        }
    }

    /// Runs to the end without sampling.
    pub fn run_to_end(&mut self) -> Result<Finish<T>, SimError<T>> {
        // Without a controller and a start that is not already over, a plain step needs no
        // interpreting: only the reason that ends the run (or an event) goes through `step`'s
        // path. The same steps either way.
        if self.over_at_start.is_none() && self.solver.system().control.is_none() {
            loop {
                // Looked at in place: the result (with room for an event's state) is only
                // moved when it is not a plain step.
                let result = self.solver.step();
                if let Ok(StopReason::Stepped { .. }) = &result {
                    continue;
                }
                let reason = result.map_err(SimError::from_integration)?;
                if let Some(Progress::Finished(f)) = self.interpret(reason)? {
                    return Ok(f);
                }
            }
        }
        loop {
            if let Progress::Finished(f) = self.step()? {
                return Ok(f);
            }
        }
    }

    fn interpret(
        &mut self,
        reason: StopReason<T, STATE_LEN>,
    ) -> Result<Option<Progress<T>>, SimError<T>> {
        Ok(match reason {
            StopReason::Stepped { t } => Some(Progress::Stepped { t }),
            StopReason::ReachedEnd { t } => Some(Progress::Finished(Finish::ReachedEnd { t })),
            StopReason::Event(_) => None,
            StopReason::TerminalEvent(hit) => {
                Some(Progress::Finished(RoverEvents::<T>::finish(&hit)?))
            }
        })
    }

    /// Current time.
    pub fn t(&self) -> T {
        self.solver.t()
    }
    /// Current state.
    pub fn state(&self) -> State<T> {
        State(*self.solver.y())
    }
    /// The model.
    pub fn dynamics(&self) -> &Dynamics<T, S> {
        self.solver.system().dynamics()
    }
    /// The motor's control loop (its torque and work), if any.
    pub fn control(&self) -> Option<&ControlLoop<T, C>> {
        self.solver.system().control()
    }
    /// The motor torque that acted at `(t, y)` inside the last accepted step (0 without a
    /// controller).
    pub fn motor_torque_at(&self, t: T, y: &State<T>) -> Result<T, DynamicsError<T>> {
        match self.control() {
            Some(c) => c.torque_at(self.dynamics(), t, &y.0, &self.memory_at(t)),
            None => Ok(self.dynamics().motor_torque()),
        }
    }
    /// The controller's memory (a continuous PI's integral, [`Controller::STATES`]) now.
    pub fn control_memory(&self) -> &Aux<T> {
        self.solver.aux()
    }
    /// The controller's memory at `t`: now, or inside the last accepted step from its dense
    /// output once built (else the memory now).
    fn memory_at(&self, t: T) -> Aux<T> {
        match self.solver.dense_aux() {
            Some(d) if C::STATES > 0 && t != self.solver.t() && d.contains(t) => d.eval(t),
            _ => *self.solver.aux(),
        }
    }
    /// Integrator statistics (evaluations, accepted and rejected steps).
    pub fn stats(&self) -> &Stats {
        self.solver.stats()
    }
    /// Largest constraint residuals seen after accepted steps, before projection.
    pub fn max_residuals(&self) -> Residuals<T> {
        self.solver.system().max_residuals()
    }
    /// Number of accepted steps that were followed by a projection.
    pub fn projections(&self) -> usize {
        self.solver.system().projections()
    }
    /// The state at `t` inside the last accepted step (dense output).
    pub fn interpolate(&mut self, t: T) -> Option<State<T>> {
        self.solver.interpolate(t).map(State)
    }
    /// The interpolant of the last accepted step (`None` before the first).
    pub fn dense_output(&mut self) -> Option<DenseStep<T, STATE_LEN>> {
        self.solver.dense_output().copied()
    }
}
