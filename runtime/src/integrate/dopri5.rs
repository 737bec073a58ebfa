//! The adaptive Dormand–Prince 5(4) integrator with dense output and events.

use nalgebra::{RealField, SVector};

use super::controller::PiController;
use super::dense::DenseStep;
use super::error::IntegrationError;
use super::events::{Crossing, EventHit, EventSet, NoEvents};
use super::options::{Method, Options, Stats};
use super::sampling::Sampler;
use super::system::{Aux, OdeSystem, MAX_AUX};
use super::tableau::Coefficients;

mod fixed;
mod hinit;
mod scan;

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
    /// Current time and (projected) state, and `f(t, y)` for the next step's first stage.
    t: T,
    y: SVector<T, N>,
    f: SVector<T, N>,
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
    y_old: SVector<T, N>,
    y_raw: SVector<T, N>,
    k: [SVector<T, N>; 7],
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
            y: y0,
            f: SVector::zeros(),
            t_end,
            dir: T::one(),
            t_grid: t0,
            h: zero,
            h_max: zero,
            rejected: false,
            t_old: t0,
            h_last: zero,
            y_old: y0,
            y_raw: y0,
            k: [SVector::zeros(); 7],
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
        self.y = y;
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
        eval_aux(
            At::Endpoint,
            &mut self.system,
            &mut self.stats,
            t,
            &y,
            &mut f,
            &z,
            &mut self.fz,
        )?;
        if !is_finite(&f) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.f = f;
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
        let y = self.y;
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
                self.project()?;
                if M > 0 {
                    self.find_roots()?;
                }
                self.phase = Phase::Reporting { at_end };
                self.report_next(at_end)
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
        sampler.emit(None, self.t, &self.y, false, &mut on_sample);
        loop {
            let reason = self.step()?;
            let t = match reason {
                StopReason::Event(_) => continue,
                StopReason::Stepped { t } | StopReason::ReachedEnd { t } => t,
                StopReason::TerminalEvent(hit) => hit.t,
            };
            let finished = reason.is_finished();
            let dense = self.dense_output().copied();
            sampler.emit(dense.as_ref(), t, &self.y, finished, &mut on_sample);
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
        &self.y
    }

    /// `f(t, y)` at the current state.
    pub fn derivative(&self) -> &SVector<T, N> {
        &self.f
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
                &self.y_old,
                &self.y_raw,
                &self.k,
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

    /// Takes one accepted step (retrying rejected ones); returns whether it reached `t_end`.
    fn advance(&mut self) -> Result<bool, ErrorFor<T, S, N>> {
        let eps = T::default_epsilon();
        let tenth: T = nalgebra::convert(0.1);
        let stretch: T = nalgebra::convert(1.01);
        loop {
            if self.stats.n_steps >= self.options.max_steps {
                return Err(IntegrationError::TooManySteps {
                    t: self.t,
                    max_steps: self.options.max_steps,
                    y: self.y,
                });
            }
            let mut h = self.h;
            if tenth * h.abs() <= self.t.abs() * eps || h == T::zero() {
                return Err(IntegrationError::StepSizeTooSmall {
                    t: self.t,
                    h,
                    y: self.y,
                });
            }
            let mut last = false;
            if self.dir * (self.t + stretch * h - self.t_end) > T::zero() {
                h = self.t_end - self.t;
                last = true;
            }
            if !last && h.abs() < self.options.h_min {
                return Err(IntegrationError::StepSizeTooSmall {
                    t: self.t,
                    h,
                    y: self.y,
                });
            }
            self.stats.n_steps += 1;
            let t_new = if last { self.t_end } else { self.t + h };
            let y_new = self.stages(h, t_new)?;
            let err = self.error_norm(h, &y_new);
            if err <= T::one() {
                let mut h_new = self.controller.accept(h, err);
                if h_new.abs() > self.h_max {
                    h_new = self.dir * self.h_max;
                }
                if self.rejected {
                    h_new = self.dir * h_new.abs().min(h.abs());
                }
                self.rejected = false;
                self.t_old = self.t;
                self.h_last = h;
                self.y_old = self.y;
                self.y_raw = y_new;
                self.f = self.k[6];
                if S::AUX > 0 {
                    // The last stage's auxiliary states (row 7 of `a` is `b`).
                    let z_new = trial_state::<T, MAX_AUX, 6>(&self.z, h, &self.coef.a[6], &self.kz);
                    self.z_old = self.z;
                    self.z_raw = z_new;
                    self.z = z_new;
                    self.fz = self.kz[6];
                }
                self.t = t_new;
                self.y = y_new;
                self.dense_built = false;
                self.stats.n_accepted += 1;
                self.h = h_new;
                return Ok(last);
            }
            // A NaN norm (only possible with a zero tolerance scale) shrinks the step most.
            self.h = if is_nan(err) {
                h * self.options.controller.fac_min
            } else {
                self.controller.reject(h, err)
            };
            self.rejected = true;
            self.stats.n_rejected += 1;
        }
    }

    /// The six new stages of a step of size `h` from `(t, y)` (and of the auxiliary states
    /// from `z`); returns the 5th-order `y₁`.
    fn stages(&mut self, h: T, t_new: T) -> Result<SVector<T, N>, ErrorFor<T, S, N>> {
        let t = self.t;
        self.k[0] = self.f;
        if S::AUX > 0 {
            self.kz[0] = self.fz;
        }
        // Stage s (0-based) uses the first s stages; the count is a constant in each call so
        // that the sums unroll and vectorise over the components.
        macro_rules! stage {
            ($s:literal) => {
                stage!($s, At::Trial)
            };
            ($s:literal, $at:expr) => {{
                // A trial state built from finite stages can only overflow, which the next
                // derivative then shows; the 5th-order result is checked on its own below.
                let yt = trial_state::<T, N, $s>(&self.y, h, &self.coef.a[$s], &self.k);
                let zt = if S::AUX > 0 {
                    trial_state::<T, MAX_AUX, $s>(&self.z, h, &self.coef.a[$s], &self.kz)
                } else {
                    Aux::zeros()
                };
                let ts = if $s >= 5 {
                    t_new
                } else {
                    t + self.coef.c[$s] * h
                };
                eval_aux(
                    $at,
                    &mut self.system,
                    &mut self.stats,
                    ts,
                    &yt,
                    &mut self.k[$s],
                    &zt,
                    &mut self.kz[$s],
                )?;
                if !is_finite(&self.k[$s]) {
                    return Err(IntegrationError::NonFinite { t, h, y: self.y });
                }
                yt
            }};
        }
        stage!(1);
        stage!(2);
        stage!(3);
        stage!(4);
        stage!(5);
        // Row 7 of `a` is `b`, so the last trial state is the 5th-order solution.
        let y_new = stage!(6, At::Endpoint);
        if !is_finite(&y_new) {
            return Err(IntegrationError::NonFinite { t, h, y: self.y });
        }
        Ok(y_new)
    }

    /// `sqrt(1/N Σ (h Σ e_j k_j,i / sk_i)²)`, `sk_i = atol_i + rtol_i max(|y_i|, |y₁_i|)`.
    ///
    /// The quotients are formed component-wise first (independent, so they vectorise), then
    /// summed in index order. `y` and `y₁` are finite here, so a plain comparison is the
    /// maximum (`max`'s NaN handling would cost five instructions a component); written
    /// `a > b ? a : b`, it is the processor's `max` instruction (for `a = b` both are the
    /// same number: absolute values have no `−0`).
    fn error_norm(&self, h: T, y_new: &SVector<T, N>) -> T {
        let e = &self.coef.e;
        let k = &self.k;
        let mut q = [T::zero(); N];
        for i in 0..N {
            let est = h
                * (e[0] * k[0][i]
                    + e[2] * k[2][i]
                    + e[3] * k[3][i]
                    + e[4] * k[4][i]
                    + e[5] * k[5][i]
                    + e[6] * k[6][i]);
            let (a, b) = (self.y[i].abs(), y_new[i].abs());
            let sk = self.options.atol[i] + self.options.rtol[i] * if a > b { a } else { b };
            q[i] = est / sk;
        }
        let mut sum = T::zero();
        for qi in q {
            sum += qi * qi;
        }
        (sum / nalgebra::convert(N as f64)).sqrt()
    }

    /// Passes the new state through `after_step` and refreshes `f` if it changed.
    fn project(&mut self) -> Result<(), ErrorFor<T, S, N>> {
        let t = self.t;
        let mut y = self.y_raw;
        self.system
            .after_step(t, &mut y)
            .map_err(|source| IntegrationError::System {
                t,
                y: self.y_raw,
                source,
            })?;
        self.projected = !same(&y, &self.y_raw);
        if self.projected {
            self.set_state(y)?;
        }
        Ok(())
    }

    /// Makes `y` the current state at the current time and evaluates `f` there.
    pub(super) fn set_state(&mut self, y: SVector<T, N>) -> Result<(), ErrorFor<T, S, N>> {
        let t = self.t;
        if !is_finite(&y) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.y = y;
        let mut f = SVector::zeros();
        let z = self.z;
        eval_aux(
            At::Endpoint,
            &mut self.system,
            &mut self.stats,
            t,
            &y,
            &mut f,
            &z,
            &mut self.fz,
        )?;
        self.stats.n_refresh += 1;
        if !is_finite(&f) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.f = f;
        Ok(())
    }
}

/// `y + h Σ_{j<S} a_j k_j`, summed in the order of `dopri5.f`.
#[inline(always)]
fn trial_state<T: RealField + Copy, const N: usize, const S: usize>(
    y: &SVector<T, N>,
    h: T,
    a: &[T; 6],
    k: &[SVector<T, N>; 7],
) -> SVector<T, N> {
    let mut out = *y;
    for i in 0..N {
        let mut acc = a[0] * k[0][i];
        for j in 1..S {
            acc += a[j] * k[j][i];
        }
        out[i] = y[i] + h * acc;
    }
    out
}

/// `x` is NaN (`RealField` has no `is_nan`).
#[inline]
#[allow(clippy::eq_op)] // reason: NaN is the only value that differs from itself
pub(crate) fn is_nan<T: PartialEq>(x: T) -> bool {
    x != x
}

/// Whether every component is finite: `Σ (v_i − v_i)` is `0` exactly when every `v_i` is
/// finite (`∞ − ∞` and `NaN − NaN` are NaN, which the sum keeps, in any order). Branch-free
/// and in floating-point arithmetic; the sum runs in two lanes (even and odd components,
/// joined at the end), which is one two-wide subtraction and addition per pair of
/// components (an early-exit `iter().all` took a sixth of a step's instructions; the
/// one-lane sum about 40 per call, its shuffles included).
#[inline]
#[allow(clippy::eq_op)] // reason: `v − v` is 0 for a finite `v` and NaN otherwise
pub(crate) fn is_finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    let (mut even, mut odd) = (T::zero(), T::zero());
    for i in 0..N / 2 {
        even += v[2 * i] - v[2 * i];
        odd += v[2 * i + 1] - v[2 * i + 1];
    }
    if N % 2 == 1 {
        even += v[N - 1] - v[N - 1];
    }
    even + odd == T::zero()
}

/// `a == b` component by component, without early exit: the comparisons are combined with
/// `&`, which vectorises (the answer is nearly always "equal", so an early exit would only
/// add a branch per component).
#[inline]
pub(crate) fn same<T: RealField + Copy, const N: usize>(
    a: &SVector<T, N>,
    b: &SVector<T, N>,
) -> bool {
    let mut same = true;
    for i in 0..N {
        same &= a[i] == b[i];
    }
    same
}

/// Which right-hand side of the system an evaluation calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum At {
    /// A trial state (the inner stages, the first-step estimate, RK4's stages):
    /// [`OdeSystem::rhs`].
    Trial,
    /// A state the integration continues from if it is accepted: the last (FSAL) stage of a
    /// step, and the current state after a restart, a projection or a refresh:
    /// [`OdeSystem::rhs_last_stage`], whose terms the system may keep for its checks there.
    Endpoint,
}

/// One counted right-hand-side evaluation at `(t, y)` (`at` picks the system's method), with
/// the system's error wrapped.
#[inline]
pub(crate) fn eval<T, S, const N: usize>(
    at: At,
    system: &mut S,
    stats: &mut Stats,
    t: T,
    y: &SVector<T, N>,
    out: &mut SVector<T, N>,
) -> Result<(), ErrorFor<T, S, N>>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
{
    stats.n_eval += 1;
    match at {
        At::Trial => system.rhs(t, y, out),
        At::Endpoint => system.rhs_last_stage(t, y, out),
    }
    .map_err(|source| IntegrationError::System { t, y: *y, source })
}

/// [`eval`] with the auxiliary states: `z` goes to the system before, `ż` comes into `dz`
/// after; a non-finite `ż` makes `out` non-finite, which every caller checks. Exactly
/// [`eval`] when the system has none.
#[inline(always)]
pub(crate) fn eval_aux<T, S, const N: usize>(
    at: At,
    system: &mut S,
    stats: &mut Stats,
    t: T,
    y: &SVector<T, N>,
    out: &mut SVector<T, N>,
    z: &Aux<T>,
    dz: &mut Aux<T>,
) -> Result<(), ErrorFor<T, S, N>>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
{
    if S::AUX > 0 {
        system.set_aux(z);
    }
    eval(at, system, stats, t, y, out)?;
    if S::AUX > 0 {
        *dz = system.aux_rate();
        if !is_finite(dz) {
            out[0] = T::zero() / T::zero();
        }
    }
    Ok(())
}
