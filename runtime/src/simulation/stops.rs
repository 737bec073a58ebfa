//! The stop rules of a run: the built-in event functions the integrator watches, and the same
//! rules checked once at the start, where an event function that already has its "stopped"
//! sign shows no crossing and would never fire.
//!
//! Built-in events (each optional):
//! - **lost contact**: the normal force `N = F_c·n` falls through zero. The rover would leave
//!   the ground and the model no longer holds, so the run stops with
//!   [`SimError::LostContact`] giving the time and where.
//! - **at rest**: the centre's speed `‖ṙ_s‖` stays below a threshold for a hold time. Two
//!   event functions: `‖ṙ_s‖ − v_rest` (both directions, arms and disarms a timer) and
//!   `t − t_below − hold` (terminal, while armed).
//! - **left the region**: the centre leaves an `x`–`y` box (`min` of the four signed
//!   distances falls through zero).
//! - **left the terrain**: the contact point leaves the surface's [`Surface::domain`] (a
//!   terrain model's grid), likewise; always on when the surface has a domain.
//!
//! At the start (`RoverEvents::at_start`): `N ≤ 0` is lost contact at `t0`; a centre outside
//! the region or a contact point off the domain finishes the run at `t0`; a speed already below
//! the threshold arms the at-rest timer at `t0` (and with a zero hold the run is at rest there).

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, SVector};

use super::{ContactLoss, Finish, RoverSystem, SimError};
use crate::control::Controller;
use crate::dynamics::{Dynamics, DynamicsError};
use crate::integrate::{Crossing, Direction, EventHit, EventSet, EventSpec};
use crate::state::{State, STATE_LEN};
use crate::surface::{Domain, Surface};

/// Number of built-in event functions.
pub const EVENT_COUNT: usize = 5;
pub(super) const LOST_CONTACT: usize = 0;
const SPEED: usize = 1;
const HOLD: usize = 2;
const REGION: usize = 3;
const TERRAIN: usize = 4;

/// "At rest": speed below `speed` (m/s) for `hold` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestCriterion<T> {
    /// Speed threshold of the centre (m/s).
    pub speed: T,
    /// How long the speed must stay below it (s).
    pub hold: T,
}

/// An axis-aligned box in `x`, `y` that the sphere centre must stay in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region<T> {
    /// Smallest x.
    pub x_min: T,
    /// Largest x.
    pub x_max: T,
    /// Smallest y.
    pub y_min: T,
    /// Largest y.
    pub y_max: T,
}

impl<T: RealField + Copy> Region<T> {
    /// The smallest signed distance of `(x, y)` to the box's sides (negative outside).
    fn margin(&self, x: T, y: T) -> T {
        (x - self.x_min)
            .min(self.x_max - x)
            .min(y - self.y_min)
            .min(self.y_max - y)
    }
}

/// The built-in event functions (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoverEvents<T: RealField + Copy> {
    pub(super) lost_contact: bool,
    rest: Option<RestCriterion<T>>,
    region: Option<Region<T>>,
    terrain: Option<Domain<T>>,
    below_since: Option<T>,
}

impl<T: RealField + Copy> RoverEvents<T> {
    /// The events of a run; `terrain` is the surface's domain, if it has one.
    pub(super) fn new(
        lost_contact: bool,
        rest: Option<RestCriterion<T>>,
        region: Option<Region<T>>,
        terrain: Option<Domain<T>>,
    ) -> Self {
        RoverEvents {
            lost_contact,
            rest,
            region,
            terrain,
            below_since: None,
        }
    }

    /// The stop rules at the start `(t0, y0)`, before the integrator evaluates the event
    /// functions there: `Ok(Some(_))` if the run is over at `t0`, `Err` if it failed there
    /// (lost contact); arms the at-rest timer if the speed is already below the threshold.
    pub(super) fn at_start<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        t0: T,
        y0: &SVector<T, STATE_LEN>,
    ) -> Result<Option<Finish<T>>, SimError<T>> {
        let s = State(*y0);
        let fail = |source| SimError::Dynamics {
            t: t0,
            state: s,
            source,
        };
        if self.lost_contact && !(dynamics.normal_force(y0).map_err(fail)? > T::zero()) {
            return Err(SimError::lost_contact(t0, ContactLoss::NotPositive, s));
        }
        let r_w = s.r_w();
        if let Some(d) = self.terrain {
            if !(d.margin(r_w.x, r_w.y) >= T::zero()) {
                return Ok(Some(Finish::LeftTerrain { t: t0, r_w }));
            }
        }
        let r_s = s.r_s();
        if let Some(b) = self.region {
            if !(b.margin(r_s.x, r_s.y) >= T::zero()) {
                return Ok(Some(Finish::LeftRegion { t: t0, r_s }));
            }
        }
        if let Some(rest) = self.rest {
            if speed(dynamics, y0).map_err(fail)? < rest.speed {
                self.below_since = Some(t0);
                if rest.hold == T::zero() {
                    return Ok(Some(Finish::AtRest { t: t0 }));
                }
            }
        }
        Ok(None)
    }

    /// What a terminal event means for the run.
    pub(super) fn finish(hit: &EventHit<T, STATE_LEN>) -> Result<Finish<T>, SimError<T>> {
        let s = State(hit.y);
        Ok(match hit.index {
            LOST_CONTACT => return Err(SimError::lost_contact(hit.t, ContactLoss::FellToZero, s)),
            HOLD => Finish::AtRest { t: hit.t },
            TERRAIN => Finish::LeftTerrain {
                t: hit.t,
                r_w: s.r_w(),
            },
            _ => Finish::LeftRegion {
                t: hit.t,
                r_s: s.r_s(),
            },
        })
    }
}

impl<T: RealField + Copy, S: Surface<T>, C: Controller<T>>
    EventSet<T, RoverSystem<T, S, C>, STATE_LEN, EVENT_COUNT> for RoverEvents<T>
{
    #[inline]
    fn spec(&self, index: usize) -> EventSpec {
        match index {
            LOST_CONTACT => EventSpec::terminal(Direction::Falling),
            SPEED => EventSpec::report(Direction::Either),
            HOLD => EventSpec::terminal(Direction::Rising),
            _ => EventSpec::terminal(Direction::Falling),
        }
    }

    #[inline]
    fn value(
        &mut self,
        system: &RoverSystem<T, S, C>,
        index: usize,
        t: T,
        y: &SVector<T, STATE_LEN>,
    ) -> Result<T, DynamicsError<T>> {
        let one = T::one();
        match index {
            LOST_CONTACT if self.lost_contact => system.normal_force(y),
            SPEED => match self.rest {
                Some(rest) => Ok(speed(system.dynamics(), y)? - rest.speed),
                None => Ok(one),
            },
            HOLD => match (self.rest, self.below_since) {
                (Some(rest), Some(t0)) => Ok(t - t0 - rest.hold),
                (Some(rest), None) => Ok(-rest.hold - one),
                _ => Ok(-one),
            },
            REGION => match self.region {
                Some(b) => Ok(b.margin(y[0], y[1])),
                None => Ok(one),
            },
            TERRAIN => match self.terrain {
                Some(d) => Ok(d.margin(y[3], y[4])),
                None => Ok(one),
            },
            _ => Ok(one),
        }
    }

    /// Off: lost contact when not asked for, the speed and the region when not set, the
    /// terrain without a domain, and the hold while it is not armed (its value is then the
    /// constant `−hold − 1`; arming happens in [`on_event`](Self::on_event)).
    #[inline]
    fn watched(&self, index: usize) -> bool {
        match index {
            LOST_CONTACT => self.lost_contact,
            SPEED => self.rest.is_some(),
            HOLD => self.rest.is_some() && self.below_since.is_some(),
            REGION => self.region.is_some(),
            TERRAIN => self.terrain.is_some(),
            _ => false,
        }
    }

    fn on_event(&mut self, hit: &EventHit<T, STATE_LEN>) {
        if hit.index == SPEED {
            self.below_since = match hit.crossing {
                Crossing::Falling => Some(hit.t),
                Crossing::Rising => None,
            };
        }
    }
}

/// `‖ṙ_s‖ = r ‖n × C_siᵀ ω_s‖` (one surface evaluation, no dynamics).
fn speed<T: RealField + Copy, S: Surface<T>>(
    dynamics: &Dynamics<T, S>,
    y: &SVector<T, STATE_LEN>,
) -> Result<T, DynamicsError<T>> {
    let s = State(*y);
    let r_w = s.r_w();
    let g = dynamics.surface().eval(&r_w).grad;
    let gn = g.norm();
    if !(gn > T::zero()) || !gn.is_finite() {
        return Err(DynamicsError::bad_gradient(gn, &r_w));
    }
    let c_si = crate::kinematics::dcm(&s.q_si());
    Ok((g / gn).cross(&c_si.tr_mul(&s.omega_s())).norm() * dynamics.rover().params().r)
}
