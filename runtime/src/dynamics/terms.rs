//! What one right-hand-side evaluation leaves for its callers: [`ContactTerms`], the part the
//! integration keeps between a step's last stage and its end (normal force, residuals, the
//! margin's inputs), and [`Terms`], the whole set the diagnostics and metrics read
//! (`ContactTerms` and the attitudes rebuilt from the state).

use nalgebra::{Matrix3, RealField, SVector, Vector3, Vector4};

use super::reduced::Reduced;
use crate::kinematics::{dcm, hinge_dcm, MarginInputs};
use crate::state::{State, STATE_LEN};

/// The terms of one evaluation that the end-of-step checks need, kept by the integration
/// between the last (FSAL) stage of a step and its end: the normal force
/// ([`Dynamics::normal_force_of`]), the constraint residuals, and the full [`Terms`] of the
/// metrics ([`Dynamics::terms_of_contact`]), which add only the attitudes rebuilt from the
/// state, and the curvature margin ([`Dynamics::margin_of`]).
/// Frames as in [`Terms`].
///
/// [`Dynamics::normal_force_of`]: super::Dynamics::normal_force_of
/// [`Dynamics::terms_of_contact`]: super::Dynamics::terms_of_contact
/// [`Dynamics::margin_of`]: super::Dynamics::margin_of
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactTerms<T: RealField + Copy> {
    /// `f(r_w)`.
    pub f: T,
    /// `n(r_w)` (F_i).
    pub n: Vector3<T>,
    /// `n_s = C_si n` (F_s).
    pub n_s: Vector3<T>,
    /// `ṅ` (F_i).
    pub n_dot: Vector3<T>,
    /// `ṙ_s` (F_i).
    pub r_s_dot: Vector3<T>,
    /// `ṙ_w` (F_i).
    pub r_w_dot: Vector3<T>,
    /// `C_ps = C2(θ)` as `(1 − 2ε2², 2ηε2)`.
    pub hinge: (T, T),
    /// `a₁` (F_i).
    pub a1: Vector3<T>,
    /// `a₃` (F_p).
    pub a3: Vector3<T>,
    /// `ω_p` (F_p).
    pub omega_p: Vector3<T>,
    /// `F = −b_r ṙ_s + f_w` (F_i).
    pub force: Vector3<T>,
    /// The aerodynamic part `f_w` of it.
    pub f_w: Vector3<T>,
    /// `ω̂̇`.
    pub omega_hat_dot: Vector4<T>,
    /// What `1 + r κ_min`, the conditioning of `1 + Q`, is computed from
    /// ([`margin_of`](super::Dynamics::margin_of)): the evaluation keeps its inputs, and the
    /// square root is taken only when the margin is read.
    pub(super) margin: MarginInputs<T>,
}

impl<T: RealField + Copy> ContactTerms<T> {
    /// All zeros: a placeholder for storage that is filled before it is read.
    pub(crate) fn zeros() -> Self {
        let z = Vector3::zeros();
        ContactTerms {
            f: T::zero(),
            n: z,
            n_s: z,
            n_dot: z,
            r_s_dot: z,
            r_w_dot: z,
            hinge: (T::zero(), T::zero()),
            a1: z,
            a3: z,
            omega_p: z,
            force: z,
            f_w: z,
            omega_hat_dot: Vector4::zeros(),
            margin: MarginInputs::parts_of(T::zero(), T::zero()),
        }
    }

    /// What the caller keeps of one evaluation.
    #[inline(always)]
    pub(super) fn from_reduced(k: &Reduced<T>) -> Self {
        ContactTerms {
            f: k.f,
            n: k.n,
            n_s: k.n_s,
            n_dot: k.n_dot,
            r_s_dot: k.r_s_dot,
            r_w_dot: k.r_w_dot,
            hinge: (k.hinge.c, k.hinge.s),
            a1: k.a1,
            a3: k.a3,
            omega_p: k.omega_p,
            force: k.force,
            f_w: k.f_w,
            omega_hat_dot: k.omega_hat_dot,
            margin: k.margin,
        }
    }
}

/// The intermediate quantities of one right-hand-side evaluation (for diagnostics).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terms<T: RealField + Copy> {
    /// `C_si`.
    pub c_si: Matrix3<T>,
    /// `C_ps`.
    pub c_ps: Matrix3<T>,
    /// `n(r_w)`.
    pub n: Vector3<T>,
    /// `ṅ`.
    pub n_dot: Vector3<T>,
    /// `ṙ_s = −r n× C_siᵀ ω_s`.
    pub r_s_dot: Vector3<T>,
    /// `ṙ_w = (1 + Q)⁻¹ ṙ_s`.
    pub r_w_dot: Vector3<T>,
    /// `ω_p = C_ps ω_s + e2 θ̇` (F_p).
    pub omega_p: Vector3<T>,
    /// `a₁`, the first block of `Π̇ ω̂` (F_i).
    pub a1: Vector3<T>,
    /// `a₃`, the last block of `Π̇ ω̂` (F_p).
    pub a3: Vector3<T>,
    /// The force on the centre `F = −b_r ṙ_s + f_w` (F_i).
    pub force: Vector3<T>,
    /// The aerodynamic part `f_w` of it.
    pub f_w: Vector3<T>,
    /// `ω̂̇`.
    pub omega_hat_dot: Vector4<T>,
    /// `1 + r κ_min`, the conditioning of `1 + Q`.
    pub margin: T,
}

impl<T: RealField + Copy> Terms<T> {
    /// The terms of an evaluation at `y` from its [`ContactTerms`] and its `margin`
    /// ([`terms_of_contact`](super::Dynamics::terms_of_contact)).
    #[inline(always)]
    pub(super) fn from_contact(y: &SVector<T, STATE_LEN>, k: &ContactTerms<T>, margin: T) -> Self {
        let s = State(*y);
        Terms {
            c_si: dcm(&s.q_si()),
            c_ps: hinge_dcm(&s.q_ps()),
            n: k.n,
            n_dot: k.n_dot,
            r_s_dot: k.r_s_dot,
            r_w_dot: k.r_w_dot,
            omega_p: k.omega_p,
            a1: k.a1,
            a3: k.a3,
            force: k.force,
            f_w: k.f_w,
            omega_hat_dot: k.omega_hat_dot,
            margin,
        }
    }
}
