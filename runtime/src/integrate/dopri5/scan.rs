//! The event side of a step: evaluating the event functions, locating crossings on the dense
//! output and reporting them in time order.

use nalgebra::{RealField, SVector};

use super::{Dopri5, ErrorFor, Phase, StopReason};
use crate::integrate::dense::DenseStep;
use crate::integrate::error::IntegrationError;
use crate::integrate::events::{crossing, locate, EventAction, EventHit, EventSet};
use crate::integrate::options::Stats;
use crate::integrate::system::OdeSystem;

impl<T, S, E, const N: usize, const M: usize> Dopri5<T, S, N, E, M>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
    E: EventSet<T, S, N, M>,
{
    /// Evaluates every event function at the current `(t, y)`.
    pub(super) fn refresh_g(&mut self) -> Result<(), ErrorFor<T, S, N>> {
        for i in 0..M {
            self.g[i] = event_value(
                &mut self.events,
                &self.system,
                &mut self.stats,
                i,
                self.t,
                &self.y.0,
            )?;
        }
        Ok(())
    }

    /// Evaluates the event functions at the end of the last step and locates every crossing;
    /// returns whether there was one. The interpolant is built only when some function
    /// changed sign in the step.
    pub(super) fn find_roots(&mut self) -> Result<bool, ErrorFor<T, S, N>> {
        if self.h_last == T::zero() {
            return Ok(false);
        }
        let mut any = false;
        // A function that is not watched is a constant: its value at the step's start holds
        // at its end. The watched ones are evaluated over that copy.
        self.g_end = self.g;
        self.roots = [None; M];
        for i in 0..M {
            if !self.events.watched(i) {
                continue;
            }
            self.g_end[i] = event_value(
                &mut self.events,
                &self.system,
                &mut self.stats,
                i,
                self.t,
                &self.y_raw.0,
            )?;
            any |= crossing(self.events.spec(i).direction, self.g[i], self.g_end[i]).is_some();
        }
        if any {
            let dense = self
                .dense_output()
                .copied()
                .expect("a step was taken, so it has an interpolant");
            for i in 0..M {
                self.locate_from(i, self.t_old, self.g[i], &dense)?;
            }
        }
        Ok(any)
    }

    /// Locates the crossing of event `i` between `t_from` (value `g_from`) and the step end
    /// (value `g_end[i]`), if there is one, into `roots[i]`.
    fn locate_from(
        &mut self,
        i: usize,
        t_from: T,
        g_from: T,
        dense: &DenseStep<T, N>,
    ) -> Result<(), ErrorFor<T, S, N>> {
        let t1 = dense.t_end();
        let g1 = self.g_end[i];
        self.roots[i] = None;
        let Some(cr) = crossing(self.events.spec(i).direction, g_from, g1) else {
            return Ok(());
        };
        let scale = self.t_old.abs().max(t1.abs()).max(self.h_last.abs());
        let rtol = self
            .options
            .event_rtol
            .max(T::default_epsilon() * nalgebra::convert(8.0));
        let (events, system, stats) = (&mut self.events, &self.system, &mut self.stats);
        let root = locate(t_from, g_from, t1, g1, rtol * scale, |tc| {
            event_value(events, system, stats, i, tc, &dense.eval(tc))
        })?;
        self.roots[i] = Some((root, cr));
        Ok(())
    }

    /// Reports the earliest unreported event of the last step, or finishes the step.
    ///
    /// After a non-terminal event, the event functions without a pending crossing (the one
    /// just reported included) are re-examined over the rest of the step, because
    /// [`EventSet::on_event`] may have changed them.
    pub(super) fn report_next(
        &mut self,
        at_end: bool,
    ) -> Result<StopReason<T, N>, ErrorFor<T, S, N>> {
        // The earliest pending crossing; the lower index wins a tie.
        let mut best: Option<(usize, T)> = None;
        for (i, root) in self.roots.iter().enumerate() {
            if let Some((ti, _)) = *root {
                if best.is_none_or(|(_, tb)| self.dir * (ti - tb) < T::zero()) {
                    best = Some((i, ti));
                }
            }
        }
        let found = best.and_then(|(i, _)| self.roots[i].take().map(|r| (i, r)));
        if let Some((index, (t, crossing))) = found {
            self.events_in_step = true;
            let dense = self
                .dense_output()
                .copied()
                .expect("an event was located, so the step has an interpolant");
            let y = dense.eval(t);
            let action = self.events.spec(index).action;
            let hit = EventHit {
                index,
                t,
                y,
                crossing,
                action,
            };
            self.events.on_event(&hit);
            if action == EventAction::Continue {
                for j in 0..M {
                    if self.roots[j].is_none() {
                        let events = &mut self.events;
                        let g_t = event_value(events, &self.system, &mut self.stats, j, t, &y)?;
                        self.g_end[j] = event_value(
                            &mut self.events,
                            &self.system,
                            &mut self.stats,
                            j,
                            dense.t_end(),
                            &self.y_raw.0,
                        )?;
                        self.locate_from(j, t, g_t, &dense)?;
                    }
                }
                return Ok(StopReason::Event(hit));
            }
            // Stop at the event: it becomes the current state, projected like a step end.
            if S::AUX > 0 {
                if let Some(z) = self.interpolate_aux(t) {
                    self.z = z;
                }
            }
            self.t = t;
            let mut yp = y;
            self.system
                .after_step(t, &mut yp)
                .map_err(|source| IntegrationError::System { t, y, source })?;
            self.set_state(yp)?;
            self.refresh_g()?;
            self.roots = [None; M];
            self.events_in_step = false;
            let reason = StopReason::TerminalEvent(hit);
            self.phase = Phase::Finished(reason);
            return Ok(reason);
        }
        self.end_step(at_end)
    }

    /// The end of a step once its events are reported (or it had none): the event values at
    /// the new state, and the reason to return.
    #[inline]
    pub(super) fn end_step(&mut self, at_end: bool) -> Result<StopReason<T, N>, ErrorFor<T, S, N>> {
        if M > 0 {
            if !self.projected && !self.events_in_step {
                self.g = self.g_end;
            } else {
                self.refresh_g()?;
            }
        }
        self.events_in_step = false;
        let t = self.t;
        let reason = if at_end {
            let reason = StopReason::ReachedEnd { t };
            self.phase = Phase::Finished(reason);
            reason
        } else {
            self.phase = Phase::Stepping;
            StopReason::Stepped { t }
        };
        Ok(reason)
    }
}

/// One counted event-function evaluation, with the system's error wrapped.
#[inline]
fn event_value<T, S, E, const N: usize, const M: usize>(
    events: &mut E,
    system: &S,
    stats: &mut Stats,
    index: usize,
    t: T,
    y: &SVector<T, N>,
) -> Result<T, ErrorFor<T, S, N>>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
    E: EventSet<T, S, N, M>,
{
    stats.n_event_eval += 1;
    events
        .value(system, index, t, y)
        .map_err(|source| IntegrationError::System { t, y: *y, source })
}
