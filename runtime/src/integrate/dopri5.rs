//! The adaptive Dormand–Prince 5(4) integrator with dense output and events.
//!
//! This file holds the integrator's state and its interface; the parts of a step are in
//! `adaptive` (stages, error norm, step-size decision, projection), `fixed` (the RK4
//! alternative), `hinit` (the first step), `scan` (events) and `eval` (one counted
//! evaluation and the vector tests on its results).

use nalgebra::{RealField, SVector};

use super::controller::PiController;
use super::dense::{DenseStep, StepStages};
use super::error::IntegrationError;
use super::events::{Crossing, EventHit, EventSet, NoEvents};
use super::options::{Method, Options, Stats};
use super::sampling::Sampler;
use super::system::{Aux, OdeSystem, MAX_AUX};
use super::tableau::Coefficients;

mod adaptive;
mod eval;
mod fixed;
mod hinit;
mod scan;

pub(crate) use eval::{eval, is_finite, is_nan, same, At};

/// A value aligned to 16 bytes: the state vectors and stages of a step, so that the
/// vectorised sums over them take their pairs of components straight from memory as operands
/// (SSE2's arithmetic with a memory operand needs 16-byte alignment; `f64` alone has 8, which
/// costs a separate unaligned load per pair and per stage).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub(crate) struct A16<X>(pub X);

/// The error type of an integrator over system `S`.
pub type ErrorFor<T, S, const N: usize> = IntegrationError<T, <S as OdeSystem<T, N>>::Error, N>;

/// Why [`Dopri5::step`] returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason<T, const N: usize> {
    /// A step was accepted; the integrator is at `t` (its state is [`Dopri5::y`]).
    Stepped {
        /// The new time.
        t: T,
    },
    /// A non-terminal event inside the last accepted step (reported before that step's
    /// `Stepped`/`ReachedEnd`); integration continues with the next call.
    Event(EventHit<T, N>),
    /// A terminal event: the integrator stopped at the event (`Dopri5::t() == hit.t`).
    TerminalEvent(EventHit<T, N>),
    /// The integrator reached `t_end` exactly.
    ReachedEnd {
        /// `t_end`.
        t: T,
    },
}

impl<T, const N: usize> StopReason<T, N> {
    /// Whether integration is over (`TerminalEvent` or `ReachedEnd`).
    pub fn is_finished(&self) -> bool {
        matches!(self, Self::TerminalEvent(_) | Self::ReachedEnd { .. })
    }
}

/// Where `f(t, y)` at the current state is held: in `f` (after a restart, a projection, a
/// refresh or an RK4 step), in the last accepted step's FSAL stage `k₇` (after a
/// Dormand–Prince step: the step keeps it there instead of copying it out), or in `k₁` once
/// a step has started from it (a retried step does not copy it again).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Fsal {
    F,
    K0,
    K6,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase<T, const N: usize> {
    /// The next call takes a step.
    Stepping,
    /// The events located in the last step are being reported.
    Reporting { at_end: bool },
    /// Integration is over; every call returns this reason again.
    Finished(StopReason<T, N>),
}

/// Dormand–Prince 5(4) on system `S` (`N` states) watching the event set `E` (`M` functions).
///
/// Nothing is allocated after construction: the stages, the dense output and the event values
/// all live in this struct. See the [module documentation](super) for the method.
#[derive(Clone, Debug)]
pub struct Dopri5<T, S, const N: usize, E = NoEvents, const M: usize = 0> {
    system: S,
    events: E,
    options: Options<T, N>,
    coef: Coefficients<T>,
    controller: PiController<T>,
    stats: Stats,
    /// Current time and (projected) state, and `f(t, y)` for the next step's first stage —
    /// in `f`, or still in the stage it was computed as ([`Fsal`]: no copy per step).
    t: T,
    y: A16<SVector<T, N>>,
    f: A16<SVector<T, N>>,
    fsal: Fsal,
    t_end: T,
    /// +1 or −1: the direction of integration.
    dir: T,
    /// The origin of [`Method::Rk4`]'s step grid (the time of the last `restart`).
    t_grid: T,
    /// The next step size to try (signed).
    h: T,
    h_max: T,
    rejected: bool,
    /// The last accepted step: start, size, start state, end state before `after_step`,
    /// stages, and its interpolant once computed.
    t_old: T,
    h_last: T,
    y_old: A16<SVector<T, N>>,
    y_raw: A16<SVector<T, N>>,
    k: A16<[SVector<T, N>; 7]>,
    dense: DenseStep<T, N>,
    /// Whether `dense` is the last accepted step's (built in place on first use).
    dense_built: bool,
    /// The auxiliary states ([`OdeSystem::AUX`]; untouched when the system has none): now,
    /// their rate now, at the last step's start and end, its stages and its interpolant.
    z: Aux<T>,
    fz: Aux<T>,
    z_old: Aux<T>,
    z_raw: Aux<T>,
    kz: [Aux<T>; 7],
    dense_z: DenseStep<T, MAX_AUX>,
    /// Event values at `(t, y)`, at the end of the last step before projection, and the
    /// crossings located in the last step and not yet reported.
    g: [T; M],
    g_end: [T; M],
    roots: [Option<(T, Crossing)>; M],
    events_in_step: bool,
    /// Whether `after_step` changed the last step's end state (`y ≠ y_raw`).
    projected: bool,
    phase: Phase<T, N>,
}

impl<T, S, const N: usize> Dopri5<T, S, N, NoEvents, 0>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
{
    /// An integrator from `(t0, y0)` to `t_end` (which may be below `t0`, or infinite) without
    /// events. Evaluates `f(t0, y0)` and, unless `options.h_init` is set, once more to choose
    /// the first step.
    pub fn new(
        system: S,
        t0: T,
        y0: SVector<T, N>,
        t_end: T,
        options: Options<T, N>,
    ) -> Result<Self, ErrorFor<T, S, N>> {
        Dopri5::with_events(system, NoEvents, t0, y0, t_end, options)
    }
}

impl<T, S, E, const N: usize, const M: usize> Dopri5<T, S, N, E, M>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
    E: EventSet<T, S, N, M>,
{
    /// As [`Dopri5::new`], watching the event functions of `events` (evaluated once at `t0`).
    pub fn with_events(
        system: S,
        events: E,
        t0: T,
        y0: SVector<T, N>,
        t_end: T,
        options: Options<T, N>,
    ) -> Result<Self, ErrorFor<T, S, N>> {
        options
            .validate()
            .map_err(|(field, reason)| IntegrationError::InvalidInput { field, reason })?;
        if N == 0 {
            return Err(IntegrationError::InvalidInput {
                field: "N",
                reason: "the system needs at least one state",
            });
        }
        if S::AUX > MAX_AUX {
            return Err(IntegrationError::InvalidInput {
                field: "AUX",
                reason: "the system has more auxiliary states than MAX_AUX",
            });
        }
        let zero = T::zero();
        let z = system.aux_start();
        let mut solver = Self {
            system,
            events,
            options,
            coef: Coefficients::new(),
            controller: PiController::new(options.controller),
            stats: Stats::default(),
            t: t0,
            y: A16(y0),
            f: A16(SVector::zeros()),
            fsal: Fsal::F,
            t_end,
            dir: T::one(),
            t_grid: t0,
            h: zero,
            h_max: zero,
            rejected: false,
            t_old: t0,
            h_last: zero,
            y_old: A16(y0),
            y_raw: A16(y0),
            k: A16([SVector::zeros(); 7]),
            dense: DenseStep::placeholder(),
            dense_built: false,
            z,
            fz: Aux::zeros(),
            z_old: z,
            z_raw: z,
            kz: [Aux::zeros(); 7],
            dense_z: DenseStep::placeholder(),
            g: [zero; M],
            g_end: [zero; M],
            roots: [None; M],
            events_in_step: false,
            projected: false,
            phase: Phase::Stepping,
        };
        solver.restart(t0, y0)?;
        Ok(solver)
    }

    /// Re-initialises the integration at `(t, y)` towards the same `t_end`, as if newly
    /// constructed (new first step, controller memory cleared) but keeping the statistics.
    /// Use it after changing the state discontinuously or the system through
    /// [`system_mut`](Self::system_mut).
    pub fn restart(&mut self, t: T, y: SVector<T, N>) -> Result<(), ErrorFor<T, S, N>> {
        if !t.is_finite() {
            return Err(IntegrationError::InvalidInput {
                field: "t0",
                reason: "must be finite",
            });
        }
        if is_nan(self.t_end) {
            return Err(IntegrationError::InvalidInput {
                field: "t_end",
                reason: "must not be NaN",
            });
        }
        if !is_finite(&y) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.t = t;
        self.y.0 = y;
        self.t_grid = t;
        self.dir = if self.t_end >= t { T::one() } else { -T::one() };
        self.h_max = self.options.h_max.unwrap_or((self.t_end - t).abs());
        self.controller = PiController::new(self.options.controller);
        self.rejected = false;
        self.dense_built = false;
        self.h_last = T::zero();
        self.roots = [None; M];
        self.events_in_step = false;
        self.projected = false;
        let mut f = SVector::zeros();
        let z = self.z;
        eval(
            At::Endpoint,
            &mut self.system,
            &mut self.stats,
            t,
            &y,
            &mut f,
            Some((&z, &mut self.fz)),
        )?;
        if !is_finite(&f) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.f.0 = f;
        self.fsal = Fsal::F;
        self.refresh_g()?;
        if self.t_end == t {
            self.h = T::zero();
            self.phase = Phase::Finished(StopReason::ReachedEnd { t });
            return Ok(());
        }
        self.h = match (self.options.method, self.options.h_init) {
            (Method::Rk4 { step }, _) => self.dir * step,
            (Method::Dopri5, Some(h)) => self.dir * h.min(self.h_max),
            (Method::Dopri5, None) => self.initial_step()?,
        };
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// Moves `t_end` further (in the direction of integration) and continues after the
    /// integration finished, also after a terminal event (which is not found again).
    pub fn resume(&mut self, t_end: T) -> Result<(), ErrorFor<T, S, N>> {
        if is_nan(t_end) || self.dir * (t_end - self.t) < T::zero() {
            return Err(IntegrationError::InvalidInput {
                field: "t_end",
                reason: "must not lie behind the current time",
            });
        }
        self.t_end = t_end;
        if self.options.h_max.is_none() {
            self.h_max = self.h_max.max((t_end - self.t).abs());
        }
        self.phase = if t_end == self.t {
            Phase::Finished(StopReason::ReachedEnd { t: t_end })
        } else {
            if self.h == T::zero() {
                self.h = match self.options.method {
                    Method::Rk4 { step } => self.dir * step,
                    Method::Dopri5 => self.initial_step()?,
                };
            }
            Phase::Stepping
        };
        Ok(())
    }

    /// Re-evaluates `f` (the next step's first stage) and the event functions at the current
    /// state after the system changed there — a held input switched at a control instant —
    /// keeping the step size and the step-size controller's memory (unlike
    /// [`restart`](Self::restart)). One evaluation, counted in [`Stats::n_refresh`].
    pub fn refresh(&mut self) -> Result<(), ErrorFor<T, S, N>> {
        let y = self.y.0;
        self.set_state(y)?;
        self.refresh_g()
    }

    /// Advances to the next point of interest: the end of one accepted step, or an event in
    /// it. Never allocates. After `ReachedEnd` or `TerminalEvent` it returns that again.
    pub fn step(&mut self) -> Result<StopReason<T, N>, ErrorFor<T, S, N>> {
        match self.phase {
            Phase::Finished(reason) => Ok(reason),
            Phase::Reporting { at_end } => self.report_next(at_end),
            Phase::Stepping => {
                let at_end = match self.options.method {
                    Method::Dopri5 => self.advance()?,
                    Method::Rk4 { step } => self.advance_rk4(step)?,
                };
                // The event functions at the step's end are taken on the unprojected state
                // (module `events`), so before the projection: the system's terms of the last
                // stage are still those of that state.
                let crossed = M > 0 && self.find_roots()?;
                self.project()?;
                self.phase = Phase::Reporting { at_end };
                // Without a crossing there is nothing to report: the step ends here.
                if crossed {
                    self.report_next(at_end)
                } else {
                    self.end_step(at_end)
                }
            }
        }
    }

    /// Steps until `t_end` or a terminal event, and returns which.
    pub fn solve(&mut self) -> Result<StopReason<T, N>, ErrorFor<T, S, N>> {
        loop {
            let reason = self.step()?;
            if reason.is_finished() {
                return Ok(reason);
            }
        }
    }

    /// As [`solve`](Self::solve), calling `on_sample(t, y)` at `t = t0 + k dt` (`k = 0, 1, …`,
    /// `t0` the current time, `dt > 0` in the direction of integration) through `t_end` or the
    /// terminal event. Samples come from the dense output and do not change the steps.
    pub fn solve_sampled(
        &mut self,
        dt: T,
        mut on_sample: impl FnMut(T, &SVector<T, N>),
    ) -> Result<StopReason<T, N>, ErrorFor<T, S, N>> {
        let invalid = IntegrationError::InvalidInput {
            field: "dt",
            reason: "must be finite and > 0",
        };
        if dt <= T::zero() || is_nan(dt) {
            return Err(invalid);
        }
        let mut sampler = Sampler::new(self.t, self.dir * dt).ok_or(invalid)?;
        sampler.emit(None, self.t, &self.y.0, false, &mut on_sample);
        loop {
            let reason = self.step()?;
            let t = match reason {
                StopReason::Event(_) => continue,
                StopReason::Stepped { t } | StopReason::ReachedEnd { t } => t,
                StopReason::TerminalEvent(hit) => hit.t,
            };
            let finished = reason.is_finished();
            let dense = self.dense_output().copied();
            sampler.emit(dense.as_ref(), t, &self.y.0, finished, &mut on_sample);
            if finished {
                return Ok(reason);
            }
        }
    }

    /// The current time.
    pub fn t(&self) -> T {
        self.t
    }

    /// The current state (after `after_step`).
    pub fn y(&self) -> &SVector<T, N> {
        &self.y.0
    }

    /// `f(t, y)` at the current state.
    pub fn derivative(&self) -> &SVector<T, N> {
        self.f_now()
    }

    /// `f(t, y)` at the current state, wherever it is held ([`Fsal`]).
    #[inline]
    pub(crate) fn f_now(&self) -> &SVector<T, N> {
        match self.fsal {
            Fsal::F => &self.f.0,
            Fsal::K0 => &self.k.0[0],
            Fsal::K6 => &self.k.0[6],
        }
    }

    /// The end of the integration interval.
    pub fn t_end(&self) -> T {
        self.t_end
    }

    /// The signed step size the next step will try.
    pub fn next_step_size(&self) -> T {
        self.h
    }

    /// Work counters.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The options in use.
    pub fn options(&self) -> &Options<T, N> {
        &self.options
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The system, mutably; call [`restart`](Self::restart) if the change alters `f`.
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.system
    }

    /// The event set.
    pub fn events(&self) -> &E {
        &self.events
    }

    /// The event set, mutably.
    pub fn events_mut(&mut self) -> &mut E {
        &mut self.events
    }

    /// Takes the system and the event set back.
    pub fn into_parts(self) -> (S, E) {
        (self.system, self.events)
    }

    /// The interpolant of the last accepted step (computed on first use in each step), or
    /// `None` before the first step. After a terminal event it still spans the whole step.
    pub fn dense_output(&mut self) -> Option<&DenseStep<T, N>> {
        if self.h_last == T::zero() {
            return None;
        }
        if !self.dense_built {
            // RK4's stages carry no continuous extension: with `d = 0` the interpolant is the
            // cubic Hermite one through the step's ends and their derivatives `k₁`, `k₇`.
            let d = match self.options.method {
                Method::Dopri5 => self.coef.d,
                Method::Rk4 { .. } => [T::zero(); 7],
            };
            self.dense.rebuild(
                self.t_old,
                self.h_last,
                &self.y_old.0,
                &self.y_raw.0,
                &self.k.0,
                &d,
            );
            if S::AUX > 0 {
                self.dense_z.rebuild(
                    self.t_old,
                    self.h_last,
                    &self.z_old,
                    &self.z_raw,
                    &self.kz,
                    &d,
                );
            }
            self.dense_built = true;
        }
        Some(&self.dense)
    }

    /// The stages of the last accepted step, read in place (`None` before the first): what
    /// [`dense_output`](Self::dense_output) builds its interpolant from, for an observer that
    /// evaluates it at two symmetric fractions of every step and needs the whole interpolant
    /// only now and then ([`StepStages`]). After a terminal event it still spans the whole
    /// step.
    pub fn last_step(&self) -> Option<StepStages<'_, T, N>> {
        if self.h_last == T::zero() {
            return None;
        }
        // As `dense_output`: RK4's interpolant is the cubic Hermite one (`d = 0`).
        let d = match self.options.method {
            Method::Dopri5 => self.coef.d,
            Method::Rk4 { .. } => [T::zero(); 7],
        };
        Some(StepStages::new(
            self.t_old,
            self.h_last,
            &self.y_old.0,
            &self.y_raw.0,
            &self.k.0,
            d,
        ))
    }

    /// [`dense_output`](Self::dense_output) with the system (for an observer of the step
    /// that reads both, without copying the interpolant).
    pub fn dense_output_with_system(&mut self) -> Option<(&DenseStep<T, N>, &S)> {
        self.dense_output()?;
        Some((&self.dense, &self.system))
    }

    /// The state at `t` inside the last accepted step, from the dense output.
    pub fn interpolate(&mut self, t: T) -> Option<SVector<T, N>> {
        let dense = self.dense_output()?;
        dense.contains(t).then(|| dense.eval(t))
    }

    /// The auxiliary states now ([`OdeSystem::AUX`]).
    pub fn aux(&self) -> &Aux<T> {
        &self.z
    }

    /// The interpolant of the auxiliary states over the last accepted step, once
    /// [`dense_output`](Self::dense_output) built it for this step (`None` before, and when
    /// the system has none).
    pub fn dense_aux(&self) -> Option<&DenseStep<T, MAX_AUX>> {
        (S::AUX > 0 && self.dense_built).then_some(&self.dense_z)
    }

    /// The auxiliary states at `t` inside the last accepted step, from their dense output.
    pub fn interpolate_aux(&mut self, t: T) -> Option<Aux<T>> {
        self.dense_output()?;
        let dense = self.dense_aux()?;
        dense.contains(t).then(|| dense.eval(t))
    }
}
