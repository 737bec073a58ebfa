//! What the metrics need at one node of a step ([`Node`]): the integrands and the tracked
//! quantities, at an interpolated state or at a step end.

use nalgebra::{RealField, SVector, Vector3};

use crate::dynamics::Dynamics;
use crate::kinematics::lit;
use crate::state::STATE_LEN;
use crate::surface::Surface;

use super::integrals::{rates_from, Integrals};
use super::step_end::{contact_and_energy, Attitude, EndTerms};

/// What the metrics need at one node: the integrands and the tracked quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Node<T> {
    pub(super) t: T,
    pub(super) rates: Integrals<T>,
    /// `θ̇` (for the motor's rate when the torque jumps at the node).
    pub(super) theta_dot: T,
    /// `C_si[1,2] = sin β`.
    pub(super) sin_roll: T,
    /// The swing angle's pseudo-angle (module `angle`), unwrapped. (The speed `‖ṙ_s‖` is
    /// `rates.distance`.)
    pub(super) swing: T,
}

impl<T: RealField + Copy> Node<T> {
    /// A node at `t` with zero values, to be filled by [`at_end`](Self::at_end).
    pub(super) fn placeholder(t: T) -> Self {
        Node {
            t,
            rates: Integrals::zero(),
            theta_dot: T::zero(),
            sin_roll: T::zero(),
            swing: T::zero(),
        }
    }

    /// At an interpolated state (module documentation: the state-only formulas).
    #[inline]
    pub(super) fn interpolated<S: Surface<T>>(
        dynamics: &Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        last: T,
        tau_m: T,
    ) -> Self {
        let p = dynamics.rover().params();
        let att = Attitude::of(y);
        let omega_i = att.c_si.tr_mul(&Vector3::new(y[12], y[13], y[14]));
        let d = Vector3::new(y[0] - y[3], y[1] - y[4], y[2] - y[5]);
        let r_s_dot = omega_i.cross(&d);
        let spin = omega_i.dot(&d) * dynamics.inv_r();
        let v2 = r_s_dot.norm_squared();
        let speed = v2.sqrt();
        let v_rel = dynamics.environment().wind - r_s_dot;
        let wind = (v_rel * (dynamics.drag_factor() * v_rel.norm())).dot(&r_s_dot);
        let theta_dot = y[15];
        Node {
            t,
            rates: rates_from(p, v2, speed, spin, theta_dot, tau_m, wind),
            theta_dot,
            sin_roll: att.c_si[(1, 2)],
            swing: unwrap(att.swing(), last),
        }
    }

    /// At a step end, from the right-hand side's terms there, into `node`; returns `N`,
    /// `μ_req` and `E`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // reason: the step end's parts, passed by reference
    pub(super) fn at_end<S: Surface<T>>(
        node: &mut Self,
        dynamics: &Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        k: &EndTerms<'_, T>,
        last: Option<T>,
        tau_m: T,
        axial: bool,
    ) -> (T, T, T) {
        let p = dynamics.rover().params();
        let att = Attitude::of(y);
        let omega = Vector3::new(y[12], y[13], y[14]);
        let n_s = match k.n_s {
            Some(n_s) => *n_s,
            None => att.c_si * k.n,
        };
        let spin = n_s.dot(&omega);
        let v2 = k.r_s_dot.norm_squared();
        let speed = v2.sqrt();
        let wrapped = att.swing();
        let theta_dot = y[15];
        let wind = k.f_w.dot(k.r_s_dot);
        *node = Node {
            t,
            rates: rates_from(p, v2, speed, spin, theta_dot, tau_m, wind),
            theta_dot,
            sin_roll: att.c_si[(1, 2)],
            swing: last.map_or(wrapped, |l| unwrap(wrapped, l)),
        };
        if axial {
            contact_and_energy::<T, S, true>(dynamics, y, &att, k, true)
        } else {
            contact_and_energy::<T, S, false>(dynamics, y, &att, k, true)
        }
    }
}

/// The branch of the pseudo-angle `wrapped` (in (−4, 4], period 8: module `angle`) nearest
/// to `last`.
#[inline]
pub(super) fn unwrap<T: RealField + Copy>(wrapped: T, last: T) -> T {
    let (half, period) = (lit::<T>(4.0), lit::<T>(8.0));
    // Nearly always the same branch: no rounding then.
    if (last - wrapped).abs() < half {
        return wrapped;
    }
    let turns = ((last - wrapped) / period).round();
    wrapped + turns * period
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_picks_the_nearest_branch() {
        assert_eq!(unwrap(-3.5, 3.9), 4.5);
        assert_eq!(unwrap(0.5f64, 0.4), 0.5);
        assert_eq!(unwrap(3.5, -3.9 - 16.0), 3.5 - 24.0);
    }
}
