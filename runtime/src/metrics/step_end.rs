//! What the metrics read at a step end: the right-hand side's terms there ([`EndTerms`]),
//! the attitudes rebuilt from the state, and `N`, `μ_req` and `E` from them, in the axial form
//! when the rover is axial.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix3, RealField, SVector, Vector3, Vector4};

use crate::dynamics::{ContactTerms, Dynamics, Terms};
use crate::kinematics::{dcm, lit};
use crate::rover::RoverParams;
use crate::state::STATE_LEN;
use crate::surface::Surface;

use super::angle;

/// The terms of the right-hand side at a step end that the metrics read there (frames as
/// in [`Terms`]), from the full [`Terms`] or from the integration's cached [`ContactTerms`]:
/// the same numbers either way, so both give the same metrics, bit for bit. The attitudes
/// are rebuilt from the state.
#[derive(Clone, Copy, Debug)]
pub struct EndTerms<'a, T: RealField + Copy> {
    pub(super) n: &'a Vector3<T>,
    /// `n_s = C_si n` if the evaluation kept it.
    pub(super) n_s: Option<&'a Vector3<T>>,
    pub(super) r_s_dot: &'a Vector3<T>,
    pub(super) omega_p: &'a Vector3<T>,
    pub(super) a1: &'a Vector3<T>,
    pub(super) a3: &'a Vector3<T>,
    pub(super) force: &'a Vector3<T>,
    pub(super) f_w: &'a Vector3<T>,
    pub(super) omega_hat_dot: &'a Vector4<T>,
}

impl<'a, T: RealField + Copy> From<&'a Terms<T>> for EndTerms<'a, T> {
    fn from(k: &'a Terms<T>) -> Self {
        EndTerms {
            n: &k.n,
            n_s: None,
            r_s_dot: &k.r_s_dot,
            omega_p: &k.omega_p,
            a1: &k.a1,
            a3: &k.a3,
            force: &k.force,
            f_w: &k.f_w,
            omega_hat_dot: &k.omega_hat_dot,
        }
    }
}

impl<'a, T: RealField + Copy> From<&'a ContactTerms<T>> for EndTerms<'a, T> {
    fn from(k: &'a ContactTerms<T>) -> Self {
        EndTerms {
            n: &k.n,
            n_s: Some(&k.n_s),
            r_s_dot: &k.r_s_dot,
            omega_p: &k.omega_p,
            a1: &k.a1,
            a3: &k.a3,
            force: &k.force,
            f_w: &k.f_w,
            omega_hat_dot: &k.omega_hat_dot,
        }
    }
}

/// The attitudes at a state: `C_si`, and `C_ps = C2(θ)` as `(c, s) = (1 − 2ε2², 2ηε2)`
/// (the right-hand side's own formulas, so the same numbers).
#[derive(Clone, Copy, Debug)]
pub(super) struct Attitude<T: RealField + Copy> {
    pub(super) c_si: Matrix3<T>,
    pub(super) c: T,
    pub(super) s: T,
}

impl<T: RealField + Copy> Attitude<T> {
    #[inline(always)]
    pub(super) fn of(y: &SVector<T, STATE_LEN>) -> Self {
        let two = lit::<T>(2.0);
        let (eps2, eta) = (y[10], y[11]);
        Attitude {
            c_si: dcm(&Vector4::new(y[6], y[7], y[8], y[9])),
            c: T::one() - two * eps2 * eps2,
            s: two * eta * eps2,
        }
    }
    /// `C_ps v`.
    #[inline(always)]
    pub(super) fn hinge(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.c * v.x - self.s * v.z,
            v.y,
            self.s * v.x + self.c * v.z,
        )
    }
    /// `C_psᵀ v`.
    #[inline(always)]
    pub(super) fn hinge_back(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.c * v.x + self.s * v.z,
            v.y,
            self.c * v.z - self.s * v.x,
        )
    }
    /// `u = C_pi e3 = C_ps C_si e3`, the pendulum frame's view of the vertical.
    #[inline(always)]
    pub(super) fn up_p(&self) -> Vector3<T> {
        let m = &self.c_si;
        self.hinge(&Vector3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]))
    }
    /// The swing angle `atan2(u1, u3)` (as [`crate::diagnostics::swing_angle`]) as the
    /// pseudo-angle the metrics track (module `angle`).
    #[inline(always)]
    pub(super) fn swing(&self) -> T {
        let u = self.up_p();
        angle::pseudo(u.x, u.z)
    }
}

/// `a × c_p`; for an axial rover (`c_p = c e3`) without the products with `c_p`'s zeros
/// (the same numbers for finite values, up to the sign of a zero: module `dynamics::reduced`).
#[inline(always)]
pub(super) fn cross_cp<T: RealField + Copy, const AXIAL: bool>(
    a: &Vector3<T>,
    c_p: &Vector3<T>,
) -> Vector3<T> {
    if AXIAL {
        Vector3::new(a.y * c_p.z, -(a.x * c_p.z), T::zero())
    } else {
        a.cross(c_p)
    }
}

/// `v·(J v)`; for an axial rover (`J` diagonal) without the products with `J`'s zeros.
#[inline(always)]
pub(super) fn quadratic<T: RealField + Copy, const AXIAL: bool>(
    j: &Matrix3<T>,
    v: &Vector3<T>,
) -> T {
    if AXIAL {
        v.x * (j[(0, 0)] * v.x) + v.y * (j[(1, 1)] * v.y) + v.z * (j[(2, 2)] * v.z)
    } else {
        v.dot(&(j * v))
    }
}

/// `N`, `μ_req` and `E` at a step end from its terms (the formulas of
/// [`crate::diagnostics`], with `C_pi = C_ps C_si` applied factor by factor), in the axial
/// form or the general one ([`cross_cp`], [`quadratic`]): the contact force
/// `F_c = m r̈_s + C_piᵀ (ω̇_p × c_p + ω_p × (ω_p × c_p)) + m g e3 − F` with
/// `r̈_s = a₁ + r (C_siᵀ ω̇_s) × n`, `N = F_c·n`, `μ_req = ‖F_c − N n‖ / N`.
#[inline(always)]
pub(super) fn contact_and_energy<T: RealField + Copy, S: Surface<T>, const AXIAL: bool>(
    dynamics: &Dynamics<T, S>,
    y: &SVector<T, STATE_LEN>,
    att: &Attitude<T>,
    k: &EndTerms<'_, T>,
    energy: bool,
) -> (T, T, T) {
    let p = dynamics.rover().params();
    let g = dynamics.environment().g;
    let m = p.m_s + p.m_p;
    let c_si = &att.c_si;
    let w_dot = k.omega_hat_dot.xyz();
    let wp = att.hinge(&w_dot);
    let omega_p_dot = Vector3::new(
        k.a3.x + wp.x,
        k.a3.y + wp.y + k.omega_hat_dot.w,
        k.a3.z + wp.z,
    );
    let rot = cross_cp::<T, AXIAL>(&omega_p_dot, &p.c_p)
        + k.omega_p.cross(&cross_cp::<T, AXIAL>(k.omega_p, &p.c_p));
    let r_s_ddot = k.a1 + c_si.tr_mul(&w_dot).cross(k.n) * p.r;
    let mut f_c = r_s_ddot * m + c_si.tr_mul(&att.hinge_back(&rot)) - k.force;
    f_c.z += m * g;
    let n = f_c.dot(k.n);
    let mu = if n > T::zero() {
        (f_c - k.n * n).norm() / n
    } else {
        // Infinite (overflows): rolling without slip is impossible without contact.
        T::max_value().unwrap_or_else(|| lit(f64::MAX)) * lit(2.0)
    };
    if !energy {
        return (n, mu, T::zero());
    }
    // E = ½ m ‖ṙ_s‖² − (C_pi ṙ_s)·(c_p × ω_p) + ½ ω_sᵀ J_s ω_s + ½ ω_pᵀ J_p ω_p
    //     + m g e3·r_s + g c_p·(C_pi e3).
    let half = lit::<T>(0.5);
    let omega = Vector3::new(y[12], y[13], y[14]);
    let cp_x_wp = -cross_cp::<T, AXIAL>(k.omega_p, &p.c_p);
    let kinetic = half * m * k.r_s_dot.norm_squared()
        - att.hinge(&(c_si * k.r_s_dot)).dot(&cp_x_wp)
        + half * quadratic::<T, AXIAL>(&p.j_s, &omega)
        + half * quadratic::<T, AXIAL>(&p.j_p, k.omega_p);
    let up = att.up_p();
    let cp_up = if AXIAL {
        p.c_p.z * up.z
    } else {
        p.c_p.dot(&up)
    };
    let potential = m * g * y[2] + g * cp_up;
    (n, mu, kinetic + potential)
}

/// Whether `c_p = c e3` and `J_s`, `J_p` are diagonal, exactly (the right-hand side's own
/// test for its axial form, module `dynamics::reduced`).
pub(super) fn is_axial<T: RealField + Copy>(p: &RoverParams<T>) -> bool {
    let zero = T::zero();
    let diagonal = |j: &Matrix3<T>| (0..3).all(|a| (0..3).all(|b| a == b || j[(a, b)] == zero));
    p.c_p.x == zero && p.c_p.y == zero && diagonal(&p.j_s) && diagonal(&p.j_p)
}
