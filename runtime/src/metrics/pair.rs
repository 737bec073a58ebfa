//! The two interior Lobatto nodes of a step at once ([`pair`]): [`Node::interpolated`]'s
//! formulas, lane by lane on `[a, b]` pairs, so that the compiler can take both nodes in one
//! pass of two-wide vector operations (they are the same operations on different numbers).
//! The results are [`Node::interpolated`]'s, bit for bit (the test below): every lane
//! computes the same expression in the same order.

use nalgebra::{RealField, SVector, Vector3};

use crate::kinematics::lit;
use crate::rover::RoverParams;
use crate::state::STATE_LEN;

use super::angle;
use super::integrals::Integrals;
use super::node::{unwrap, Node};

/// What [`pair`] computes at two states, lane `l` for state `l`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pair<T> {
    pub(super) harvested: [T; 2],
    pub(super) dissipated: [T; 2],
    pub(super) wind_work: [T; 2],
    pub(super) motor_work: [T; 2],
    pub(super) motor_spent: [T; 2],
    pub(super) speed: [T; 2],
    pub(super) theta_dot: [T; 2],
    pub(super) sin_roll: [T; 2],
    /// `u = C_pi e3`'s first and third components (the swing's pseudo-angle is taken from
    /// them lane by lane, [`Pair::node`]).
    pub(super) up_x: [T; 2],
    pub(super) up_z: [T; 2],
}

/// The model's numbers [`pair`] reads.
#[derive(Clone, Copy, Debug)]
pub(super) struct Model<'a, T: RealField + Copy> {
    pub(super) p: &'a RoverParams<T>,
    pub(super) wind: Vector3<T>,
    pub(super) drag: T,
    pub(super) inv_r: T,
}

/// [`Node::interpolated`]'s integrands and tracked values at the states `y[0]`, `y[1]`
/// with the motor torques `tau` there (module documentation). Not inlined: its own body
/// is where the two lanes are paired.
#[inline(never)]
pub(super) fn pair<T: RealField + Copy>(
    m: &Model<'_, T>,
    y: [&SVector<T, STATE_LEN>; 2],
    tau: [T; 2],
) -> Pair<T> {
    let (one, two) = (T::one(), lit::<T>(2.0));
    let p = m.p;
    let lane = |i: usize| [y[0][i], y[1][i]];
    let (e1, e2, e3, eta) = (lane(6), lane(7), lane(8), lane(9));
    // `dcm` (kinematics), entry by entry.
    let m00 = map2(|l| one - two * (e2[l] * e2[l] + e3[l] * e3[l]));
    let m01 = map2(|l| two * (e1[l] * e2[l] + eta[l] * e3[l]));
    let m02 = map2(|l| two * (e1[l] * e3[l] - eta[l] * e2[l]));
    let m10 = map2(|l| two * (e1[l] * e2[l] - eta[l] * e3[l]));
    let m11 = map2(|l| one - two * (e1[l] * e1[l] + e3[l] * e3[l]));
    let m12 = map2(|l| two * (e2[l] * e3[l] + eta[l] * e1[l]));
    let m20 = map2(|l| two * (e1[l] * e3[l] + eta[l] * e2[l]));
    let m21 = map2(|l| two * (e2[l] * e3[l] - eta[l] * e1[l]));
    let m22 = map2(|l| one - two * (e1[l] * e1[l] + e2[l] * e2[l]));
    // `ω_i = C_siᵀ ω_s` (each component a column's dot product, as `tr_mul`).
    let (w0, w1, w2) = (lane(12), lane(13), lane(14));
    let oi_x = map2(|l| m00[l] * w0[l] + m10[l] * w1[l] + m20[l] * w2[l]);
    let oi_y = map2(|l| m01[l] * w0[l] + m11[l] * w1[l] + m21[l] * w2[l]);
    let oi_z = map2(|l| m02[l] * w0[l] + m12[l] * w1[l] + m22[l] * w2[l]);
    // `d = r_s − r_w`, `ṙ_s = ω_i × d`, the spin `ω_i·d / r`.
    let dx = map2(|l| y[l][0] - y[l][3]);
    let dy = map2(|l| y[l][1] - y[l][4]);
    let dz = map2(|l| y[l][2] - y[l][5]);
    let vx = map2(|l| oi_y[l] * dz[l] - oi_z[l] * dy[l]);
    let vy = map2(|l| oi_z[l] * dx[l] - oi_x[l] * dz[l]);
    let vz = map2(|l| oi_x[l] * dy[l] - oi_y[l] * dx[l]);
    let spin = map2(|l| (oi_x[l] * dx[l] + oi_y[l] * dy[l] + oi_z[l] * dz[l]) * m.inv_r);
    let v2 = map2(|l| vx[l] * vx[l] + vy[l] * vy[l] + vz[l] * vz[l]);
    let speed = map2(|l| v2[l].sqrt());
    // The wind's power `(v_rel k ‖v_rel‖)·ṙ_s`, `v_rel = w − ṙ_s`.
    let rx = map2(|l| m.wind.x - vx[l]);
    let ry = map2(|l| m.wind.y - vy[l]);
    let rz = map2(|l| m.wind.z - vz[l]);
    let k = map2(|l| m.drag * (rx[l] * rx[l] + ry[l] * ry[l] + rz[l] * rz[l]).sqrt());
    let wind = map2(|l| (rx[l] * k[l]) * vx[l] + (ry[l] * k[l]) * vy[l] + (rz[l] * k[l]) * vz[l]);
    // `rates_from`.
    let theta_dot = lane(15);
    let generator = map2(|l| p.b_p * theta_dot[l] * theta_dot[l]);
    let motor = map2(|l| tau[l] * theta_dot[l]);
    // `C_ps` and `u = C_ps (C_si e3)`'s first and third components (`Attitude::up_p`).
    let (eps2, eta_h) = (lane(10), lane(11));
    let c = map2(|l| one - two * eps2[l] * eps2[l]);
    let s = map2(|l| two * eta_h[l] * eps2[l]);
    Pair {
        harvested: generator,
        dissipated: map2(|l| p.b_r * v2[l] + p.b_s * spin[l] * spin[l] + generator[l]),
        wind_work: wind,
        motor_work: motor,
        motor_spent: map2(|l| {
            if motor[l] > T::zero() {
                motor[l]
            } else {
                T::zero()
            }
        }),
        speed,
        theta_dot,
        sin_roll: m12,
        up_x: map2(|l| c[l] * m02[l] - s[l] * m22[l]),
        up_z: map2(|l| s[l] * m02[l] + c[l] * m22[l]),
    }
}

/// `[f(0), f(1)]`: one expression on both lanes.
#[inline(always)]
fn map2<T, F: Fn(usize) -> T>(f: F) -> [T; 2] {
    [f(0), f(1)]
}

impl<T: RealField + Copy> Pair<T> {
    /// Lane `l`'s integrands.
    #[inline(always)]
    pub(super) fn rates(&self, l: usize) -> Integrals<T> {
        Integrals {
            harvested: self.harvested[l],
            dissipated: self.dissipated[l],
            wind_work: self.wind_work[l],
            motor_work: self.motor_work[l],
            motor_spent: self.motor_spent[l],
            distance: self.speed[l],
        }
    }

    /// Lane `l`'s swing pseudo-angle, unwrapped next to `last`.
    #[inline(always)]
    pub(super) fn swing(&self, l: usize, last: T) -> T {
        unwrap(angle::pseudo(self.up_x[l], self.up_z[l]), last)
    }

    /// Lane `l`'s node at time `t` with its unwrapped swing `swing` ([`swing`](Self::swing)):
    /// the test's comparison with [`Node::interpolated`] (the extremes read the lanes).
    #[cfg_attr(not(test), allow(dead_code))] // reason: only the test builds the nodes
    #[inline(always)]
    pub(super) fn node(&self, l: usize, t: T, swing: T) -> Node<T> {
        Node {
            t,
            rates: self.rates(l),
            theta_dot: self.theta_dot[l],
            sin_roll: self.sin_roll[l],
            swing,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Dynamics;
    use crate::environment::Environment;
    use crate::rover::{Components, Rover};
    use crate::surface::{Surface, SurfaceEval};
    use nalgebra::Matrix3;

    #[derive(Clone, Copy, Debug)]
    struct Flat;

    impl Surface<f64> for Flat {
        fn eval(&self, p: &Vector3<f64>) -> SurfaceEval<f64> {
            SurfaceEval {
                f: p.z,
                grad: Vector3::z(),
                hessian: Matrix3::zeros(),
            }
        }
        fn value(&self, p: &Vector3<f64>) -> f64 {
            p.z
        }
    }

    /// The pair gives [`Node::interpolated`]'s nodes, bit for bit.
    #[test]
    fn pairs_are_two_interpolated_nodes_bit_for_bit() {
        let rover = Rover::from_components(&Components::paper()).expect("Table 2 is valid");
        let mut env = Environment::paper(1.0);
        env.wind = Vector3::new(6.0, -2.5, 0.5);
        let dynamics = Dynamics::new(Flat, rover, env).expect("valid");
        assert!(dynamics.drag_factor() > 0.0);
        let model = Model {
            p: dynamics.rover().params(),
            wind: dynamics.environment().wind,
            drag: dynamics.drag_factor(),
            inv_r: dynamics.inv_r(),
        };
        let state = |s: f64| {
            let mut y = SVector::<f64, STATE_LEN>::from_fn(|i, _| 3.0 * (1.3 * i as f64 + s).sin());
            let q = nalgebra::Vector4::new(y[6], y[7], y[8], y[9]).normalize();
            (y[6], y[7], y[8], y[9]) = (q.x, q.y, q.z, q.w);
            let h = nalgebra::Vector2::new(y[10], y[11]).normalize();
            (y[10], y[11]) = (h.x, h.y);
            y
        };
        for s in [0.0, 0.7, 2.9, -4.1, 11.3] {
            let (ya, yb) = (state(s), state(s + 0.3));
            let tau = [0.25 * s, -1.5];
            let pr = pair(&model, [&ya, &yb], tau);
            let na = Node::interpolated(&dynamics, 1.0, &ya, 0.3, tau[0]);
            let nb = Node::interpolated(&dynamics, 2.0, &yb, na.swing, tau[1]);
            let swing_a = pr.swing(0, 0.3);
            assert_eq!(pr.node(0, 1.0, swing_a), na, "{s}");
            assert_eq!(pr.node(1, 2.0, pr.swing(1, swing_a)), nb, "{s}");
        }
    }
}
