//! Events: times at which a user function `g(t, y)` crosses zero, located on the dense output.
//!
//! After every accepted step from `t₀` to `t₁`, each event function is evaluated at the step's
//! end; a change of sign from its value at `t₀` (in the direction asked for) means a crossing
//! inside the step. The crossing is then bracketed by root finding on
//! `φ(t) = g(t, y_dense(t))`, which costs no right-hand-side evaluations:
//!
//! * Anderson–Björck's variant of regula falsi: the secant through the bracket ends; when the
//!   same end is kept twice in a row its function value is scaled by `m = 1 − φ(c)/φ(b)`
//!   (`½` if `m ≤ 0`), which removes regula falsi's one-sided stagnation and gives
//!   superlinear convergence;
//! * a bisection step whenever the bracket did not halve over the last three iterations, and
//!   whenever the secant point falls outside the bracket, which bounds the work by that of
//!   bisection;
//! * trial points at least half the tolerance inside the bracket, so that a root found next
//!   to one end is closed in by one more evaluation just across it;
//! * stop when the bracket is narrower than
//!   `max(event_rtol, 8ε) · max(|t₀|, |t₁|, |t₁ − t₀|)`.
//!
//! The reported time is the end of the final bracket on the *far* side of the crossing, so
//! that `g` at the reported point already has its new sign and the same crossing is never
//! found twice. A value of exactly zero counts as the far side: a function that touches zero
//! at a step end is reported once, in the step that reaches it; a function that is zero at the
//! initial time is not reported there. A NaN value never counts as a crossing.
//!
//! Two crossings of one function inside one step show no sign change and are missed, as in
//! every sign-change detector (`h_max` bounds the step if that matters). The events found in
//! a step are reported in time order, ties by index.
//!
//! [`EventSet::on_event`] may change the event set's own state (arm a timer, switch a
//! threshold). The change takes effect at once: after a non-terminal event, every function
//! without a pending crossing in the step, the one just reported included, is evaluated
//! again at the event and at the step end and searched for a crossing in the rest of the
//! step. This is how "below a speed for a hold time" is found in the step where the hold
//! ends, even if that is the step where the speed dropped.
//!
//! The values at a step's start are taken at the state after `after_step`, those at its end
//! on the unprojected solution (the dense output's end). A projection that moves `g` across
//! zero at a step end can therefore create or hide a crossing there; projections of the size
//! of the integration tolerance only matter for `|g|` of that size.
//!
//! Cost: `M` evaluations per step at the step end, `M` more when `after_step` changed the
//! state or an event happened, and the root finder's evaluations (about 5–10 per event in
//! `f64`), all counted in [`Stats::n_event_eval`](super::Stats::n_event_eval).

use nalgebra::{RealField, SVector};

use super::dopri5::is_nan;
use super::system::OdeSystem;

/// Which zero crossings of `g` count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// From `g < 0` to `g ≥ 0`.
    Rising,
    /// From `g > 0` to `g ≤ 0`.
    Falling,
    /// Both.
    Either,
}

/// The direction of a crossing that happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Crossing {
    /// `g` went from negative to non-negative.
    Rising,
    /// `g` went from positive to non-positive.
    Falling,
}

/// What happens when an event function crosses zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EventAction {
    /// Report the event and go on integrating.
    Continue,
    /// Report the event and stop the integration at the event (the integrator's state is set
    /// to the interpolated state at the event time, then passed through `after_step`).
    Stop,
}

/// How one event function is watched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EventSpec {
    /// The crossings that count.
    pub direction: Direction,
    /// Whether integration stops at the event.
    pub action: EventAction,
}

impl EventSpec {
    /// An event that is reported and integration continues.
    pub const fn report(direction: Direction) -> Self {
        Self {
            direction,
            action: EventAction::Continue,
        }
    }

    /// An event that stops the integration.
    pub const fn terminal(direction: Direction) -> Self {
        Self {
            direction,
            action: EventAction::Stop,
        }
    }
}

/// A located event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventHit<T, const N: usize> {
    /// Which event function crossed zero (`0..M`).
    pub index: usize,
    /// The event time (the far end of the final bracket; see the module documentation).
    pub t: T,
    /// The interpolated state at `t` (before any `after_step` projection).
    pub y: SVector<T, N>,
    /// The direction of the crossing.
    pub crossing: Crossing,
    /// Whether the event stopped the integration.
    pub action: EventAction,
}

/// `M` event functions `g_i(t, y)`, `i = 0..M`, watched by an integrator over `N` states of
/// system `S`.
///
/// The event functions get read access to the system, so that an event such as "the normal
/// force reaches zero" can use the model; they fail with the system's error type.
pub trait EventSet<T: RealField + Copy, S: OdeSystem<T, N>, const N: usize, const M: usize> {
    /// How event `index` is watched. May change over time (read after every step).
    fn spec(&self, index: usize) -> EventSpec;

    /// `g_index(t, y)`; must be continuous in `t` along the solution.
    fn value(&mut self, system: &S, index: usize, t: T, y: &SVector<T, N>) -> Result<T, S::Error>;

    /// Whether event `index` is watched now. `false` promises that `g_index` is a constant
    /// until [`on_event`](Self::on_event) changes the set (an event that is switched off), so
    /// it cannot cross zero and the integrator skips its evaluation at the step ends; after
    /// an event every function is evaluated again. The default watches every function.
    #[inline]
    fn watched(&self, index: usize) -> bool {
        let _ = index;
        true
    }

    /// Called once for every located event, in time order, before it is reported.
    fn on_event(&mut self, hit: &EventHit<T, N>) {
        let _ = hit;
    }
}

/// The empty event set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoEvents;

impl<T, S, const N: usize> EventSet<T, S, N, 0> for NoEvents
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
{
    fn spec(&self, _index: usize) -> EventSpec {
        EventSpec::report(Direction::Either)
    }

    fn value(
        &mut self,
        _system: &S,
        _index: usize,
        _t: T,
        _y: &SVector<T, N>,
    ) -> Result<T, S::Error> {
        Ok(T::zero())
    }
}

/// The crossing of a function that is `g0` at the start and `g1` at the end of an interval,
/// if it counts for `direction` (see the module documentation for the treatment of zeros).
#[inline]
pub fn crossing<T: RealField + Copy>(direction: Direction, g0: T, g1: T) -> Option<Crossing> {
    let zero = T::zero();
    let rising = g0 < zero && g1 >= zero;
    let falling = g0 > zero && g1 <= zero;
    match direction {
        Direction::Rising if rising => Some(Crossing::Rising),
        Direction::Falling if falling => Some(Crossing::Falling),
        Direction::Either if rising => Some(Crossing::Rising),
        Direction::Either if falling => Some(Crossing::Falling),
        _ => None,
    }
}

/// Iteration limit of [`locate`]; bisection alone needs at most ~60 halvings in `f64` to
/// reach the tolerance, so this is a guard against NaN times, never reached otherwise.
const MAX_ITERATIONS: usize = 200;

/// Brackets the zero of `phi` between `a` (value `fa`, on the near side) and `b` (`fb`, on
/// the far side: `fb = 0` or sign opposite to `fa`), until `|b − a| ≤ tol`; returns the far
/// end. `a` may be greater than `b` (backward integration).
pub fn locate<T, E>(
    mut a: T,
    mut fa: T,
    mut b: T,
    mut fb: T,
    tol: T,
    mut phi: impl FnMut(T) -> Result<T, E>,
) -> Result<T, E>
where
    T: RealField + Copy,
{
    let zero = T::zero();
    let half: T = nalgebra::convert(0.5);
    let near_negative = fa < zero;
    // The far side includes zero.
    let far = |g: T| if near_negative { g >= zero } else { g <= zero };
    // Which end was replaced in the previous iteration: Some(true) = b, Some(false) = a.
    let mut last_replaced: Option<bool> = None;
    let mut widths = [(b - a).abs(); 3];
    for iteration in 0..MAX_ITERATIONS {
        if fb == zero {
            break;
        }
        let width = (b - a).abs();
        if width <= tol || is_nan(width) {
            break;
        }
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let secant = b - fb * (b - a) / (fb - fa);
        let stalled = iteration >= 3 && width > half * widths[iteration % 3];
        // Keep the trial point at least tol/2 inside the bracket: once the secant has found
        // the root next to one end, the next trial lands just across it and closes the
        // bracket, instead of creeping towards it.
        let margin = tol * half;
        let c = if !stalled && secant >= lo && secant <= hi {
            secant.max(lo + margin).min(hi - margin)
        } else {
            a + (b - a) * half
        };
        widths[iteration % 3] = width;
        if !(c > lo && c < hi) {
            // The bracket is down to adjacent floating-point numbers.
            break;
        }
        let fc = phi(c)?;
        if far(fc) {
            if last_replaced == Some(true) {
                let m = T::one() - fc / fb;
                fa *= if m > zero { m } else { half };
            }
            b = c;
            fb = fc;
            last_replaced = Some(true);
        } else {
            if last_replaced == Some(false) {
                let m = T::one() - fc / fa;
                fb *= if m > zero { m } else { half };
            }
            a = c;
            fa = fc;
            last_replaced = Some(false);
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::convert::Infallible;

    fn solve(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, usize) {
        let mut n = 0;
        let r = locate::<f64, Infallible>(a, f(a), b, f(b), tol, |t| {
            n += 1;
            Ok(f(t))
        })
        .unwrap_or_else(|e| match e {});
        (r, n)
    }

    #[test]
    fn finds_simple_roots_fast() {
        let (r, n) = solve(|t| t.sin(), 3.0, 3.5, 1e-14);
        assert!((r - core::f64::consts::PI).abs() < 1e-14, "{r}");
        assert!(n <= 12, "{n} evaluations");
        // Far side: sin is negative just past π.
        assert!(r.sin() <= 0.0);
    }

    #[test]
    fn handles_flat_one_sided_functions() {
        // A function on which plain regula falsi stagnates.
        let f = |t: f64| t.powi(9) - 1e-9;
        let root = 1e-1;
        let (r, n) = solve(f, 0.0, 1.0, 1e-15);
        assert!((r - root).abs() < 1e-15, "{r}");
        assert!(f(r) >= 0.0);
        assert!(n <= 80, "{n} evaluations");
    }

    #[test]
    fn works_backwards() {
        let (r, _) = solve(|t| 2.0 - t, 3.0, 1.0, 1e-14);
        assert!((r - 2.0).abs() < 1e-14);
    }

    #[test]
    fn crossing_treats_zero_as_the_far_side() {
        assert_eq!(
            crossing(Direction::Rising, -1.0, 0.0),
            Some(Crossing::Rising)
        );
        assert_eq!(crossing(Direction::Rising, 0.0, 1.0), None);
        assert_eq!(crossing(Direction::Falling, -1.0, 1.0), None);
        assert_eq!(
            crossing(Direction::Either, 1.0, -1.0),
            Some(Crossing::Falling)
        );
        assert_eq!(crossing(Direction::Either, f64::NAN, -1.0), None);
    }
}
