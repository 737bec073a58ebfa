//! The right-hand side of Eq. 28: the reduced equations of motion `M̂ ω̂̇ = τ̂_ext − τ̂_non`
//! (SPEC sections 3 and 4) with the kinematics of `r_s`, `r_w` and the quaternions.
//!
//! `M̂ = Πᵀ M Π`, `τ̂_non = Πᵀ (M Π̇ ω̂ + h)` and `τ̂_ext = Πᵀ f_ext` are formed blockwise,
//! never as 9×9 products: with `A = −r n× C_siᵀ` (the top block of `Π`), `n_s = C_si n`,
//! `c_s = C_psᵀ c_p` and `J_ps = C_psᵀ J_p C_ps` (the pendulum's moments in F_s),
//!
//! - `m_hat[ω,ω] = m r² (1 − n_s n_sᵀ) + J_s + J_ps − r (n_s× c_s× + c_s× n_s×)`,
//! - `m_hat[ω,θ] = J_ps e2 − r n_s× (c_s × e2)`, `m_hat[θ,θ] = e2ᵀ J_p e2`,
//! - with `ν̇₀ = Π̇ ω̂ = [a₁; 0; a₃]`, `a₁ = −r ṅ × (C_siᵀ ω_s)` (the `ω_s× ω_s` term vanishes),
//!   `a₃ = −θ̇ e2 × (C_ps ω_s)`, and `k = M ν̇₀ + h = [k₁; k₂; k₃]`:
//!   `tau_non[ω] = Aᵀ k₁ + k₂ + C_psᵀ k₃ = r n_s × (C_si k₁) + k₂ + C_psᵀ k₃`,
//!   `tau_non[θ] = e2ᵀ k₃`,
//! - `tau_ext[ω] = r n_s × (C_si F) − b_s n_s (n_s·ω_s)` (`F = −b_r ṙ_s + f_w`; the hinge
//!   torques cancel here, see below), `tau_ext[θ] = τ_m − b_p θ̇`.
//!
//! **Hinge torques.** The generator's damping `b_p θ̇` and the motor's input torque `τ_m`
//! ([`Dynamics::set_motor_torque`]) act as one action–reaction pair about the hinge axis
//! `s2 = p2`: `(b_p θ̇ − τ_m) e2` on the sphere (F_s) and `(τ_m − b_p θ̇) e2` on the pendulum
//! (F_p), so `f_ext = [F ; −b_s n_s n_sᵀ ω_s + (b_p θ̇ − τ_m) e2 ; (τ_m − b_p θ̇) e2]`. With
//! `Πᵀ = [[Aᵀ, 1, C_psᵀ], [0, 0, e2ᵀ]]`, `τ̂_ext = Πᵀ f_ext` has
//!
//! - `ω` rows: `Aᵀ F − b_s n_s (n_s·ω_s) + (b_p θ̇ − τ_m) e2 + C_psᵀ (τ_m − b_p θ̇) e2`, and
//!   `C_ps = C2(θ)` turns about `e2`, so `C_psᵀ e2 = e2` and the two hinge terms cancel:
//!   an internal torque cannot turn the sphere about its centre directly — it acts through
//!   the pendulum's inertial coupling in `M̂`;
//! - `θ` row: `e2ᵀ (τ_m − b_p θ̇) e2 = τ_m − b_p θ̇`.
//!
//! The power of the pair is `ν·f_ext` restricted to it: `ω_s·(b_p θ̇ − τ_m) e2 + ω_p·(τ_m −
//! b_p θ̇) e2 = (τ_m − b_p θ̇)(ω_p − C_ps ω_s)·e2 = (τ_m − b_p θ̇) θ̇`, so
//! `dE/dt` gains the motor power `τ_m θ̇` beside the generator's `−b_p θ̇²`
//! ([`crate::Diagnostics::power_motor`]). Positive τ_m drives θ̇ up; rolling forward
//! (`ω_s2 > 0`) with the pendulum hanging makes `θ̇ < 0`, where a positive τ_m brakes.
//!
//! The right-hand side itself is straight-line scalar code over these formulas (module
//! `reduced`): `C_ps` as its two numbers, `e2 ×` as a permutation, the symmetric `M̂` as ten
//! entries, solved by a square-root-free `L D Lᵀ` that takes the constant `θ θ` pivot first.
//! Everything lives on the stack; one surface evaluation per call.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix3, Matrix4, RealField, SVector, Vector3, Vector4};

mod constants;
mod mass;
mod reduced;
mod terms;

pub use terms::{ContactTerms, Terms};

use crate::environment::Environment;
use crate::kinematics::{dcm, lit, ContactGeometry};
use crate::rover::{ParamError, Rover};
use crate::state::{State, STATE_LEN};
use crate::surface::{Prepared, Surface};

/// Default threshold on the smallest principal factor `1 + r κ_min` of `1 + Q`.
///
/// `(1 + Q)⁻¹` multiplies the tangential speed of the contact point by `1/(1 + r κ_min)`;
/// at `10⁻³` the contact point runs a thousand times faster than the centre and the hollow's
/// radius of curvature is within 0.1 % of `r`: the rigid-contact model has lost its meaning
/// and the integrator's steps collapse. The wavefield's legitimate minimum is a few hundredths
/// (SPEC section 2; 0.016 measured along the paper's 60 s run), fifteen times above the
/// threshold.
pub const DEFAULT_CURVATURE_THRESHOLD: f64 = 1e-3;

/// Why the right-hand side cannot be evaluated at a state.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum DynamicsError<T: RealField + Copy> {
    /// `∇f` vanishes at the contact point.
    #[error("∇f vanishes at the contact point ({x}, {y}, {z})")]
    VanishingGradient {
        /// Contact point x.
        x: T,
        /// Contact point y.
        y: T,
        /// Contact point z.
        z: T,
    },
    /// The terrain function's value or derivatives are NaN or infinite at the contact point
    /// (the log or root of a negative number, a division by zero, an overflowing exp in the
    /// expression; a point off a terrain model's grid).
    #[error("the terrain f or its derivatives are not finite (NaN or infinite) at the contact point ({x}, {y}, {z}): the expression is undefined there")]
    NonFiniteSurface {
        /// Contact point x.
        x: T,
        /// Contact point y.
        y: T,
        /// Contact point z.
        z: T,
    },
    /// A hollow of the surface is (almost) as tight as the sphere: `1 + Q` is near singular.
    #[error("surface too curved for radius r = {r} at ({x}, {y}, {z}): 1 + r·κ_min = {margin} is below {threshold}")]
    TooCurved {
        /// Sphere radius.
        r: T,
        /// Contact point x.
        x: T,
        /// Contact point y.
        y: T,
        /// Contact point z.
        z: T,
        /// The smallest principal factor of `1 + Q`.
        margin: T,
        /// The threshold it fell below.
        threshold: T,
    },
    /// The foot-point Newton of the projection did not converge (the surface folds back
    /// within a sphere radius, or the state is far off the manifold).
    #[error("projection onto the surface did not converge near ({x}, {y}, {z})")]
    ProjectionFailed {
        /// Last iterate x.
        x: T,
        /// Last iterate y.
        y: T,
        /// Last iterate z.
        z: T,
    },
    /// The motor controller's torque demand is not a finite number (NaN or infinite).
    #[error("the motor controller's torque demand is not a finite number")]
    TorqueNotFinite,
    /// `M̂` lost positive definiteness (only with a non-finite state or absurd parameters).
    #[error("reduced mass matrix is not positive definite at ({x}, {y}, {z})")]
    MassMatrix {
        /// Contact point x.
        x: T,
        /// Contact point y.
        y: T,
        /// Contact point z.
        z: T,
    },
}

impl<T: RealField + Copy> DynamicsError<T> {
    /// The failure of a surface whose gradient has the norm `grad_norm` at `p` (too small,
    /// or not a number): [`NonFiniteSurface`](Self::NonFiniteSurface) when it is NaN or
    /// infinite, [`VanishingGradient`](Self::VanishingGradient) otherwise.
    pub fn bad_gradient(grad_norm: T, p: &Vector3<T>) -> Self {
        let (x, y, z) = (p.x, p.y, p.z);
        if grad_norm.is_finite() {
            DynamicsError::VanishingGradient { x, y, z }
        } else {
            DynamicsError::NonFiniteSurface { x, y, z }
        }
    }
}

/// A rover on a surface in an environment: the system whose right-hand side is Eq. 28.
#[derive(Clone, Copy, Debug)]
pub struct Dynamics<T: RealField + Copy, S> {
    surface: S,
    rover: Rover<T>,
    env: Environment<T>,
    curvature_threshold: T,
    motor_torque: T,
    /// Derived from `rover` and `env` (both fixed after construction).
    constants: constants::Constants<T>,
    /// The surface's parameter-only values ([`Surface::prepare`]; the surface is fixed after
    /// construction too).
    prepared: Prepared<T>,
}

impl<T: RealField + Copy, S: Surface<T>> Dynamics<T, S> {
    /// Checks the environment (the rover is validated by its type).
    pub fn new(surface: S, rover: Rover<T>, env: Environment<T>) -> Result<Self, ParamError> {
        env.validate()?;
        let prepared = surface.prepare();
        Ok(Dynamics {
            surface,
            rover,
            env,
            curvature_threshold: lit(DEFAULT_CURVATURE_THRESHOLD),
            motor_torque: T::zero(),
            constants: constants::Constants::new(rover.params(), &env),
            prepared,
        })
    }

    /// Sets the motor's input torque `τ_m` on the hinge (N·m): `+τ_m e2` on the pendulum,
    /// `−τ_m e2` on the sphere (module documentation). It stays until set again; 0 (the
    /// default) is the passive rover. The caller (a controller) applies any limits.
    #[inline]
    pub fn set_motor_torque(&mut self, tau_m: T) {
        self.motor_torque = tau_m;
    }

    /// The motor's input torque `τ_m` (N·m).
    #[inline]
    pub fn motor_torque(&self) -> T {
        self.motor_torque
    }

    /// Replaces the threshold of the "surface too curved" check (see
    /// [`DEFAULT_CURVATURE_THRESHOLD`]); must be in (0, 1).
    pub fn with_curvature_threshold(mut self, threshold: T) -> Result<Self, ParamError> {
        if !(threshold > T::zero() && threshold < T::one()) {
            return Err(ParamError {
                field: "curvature_threshold",
                reason: "must be in (0, 1)",
            });
        }
        self.curvature_threshold = threshold;
        Ok(self)
    }

    /// The surface.
    #[inline]
    pub fn surface(&self) -> &S {
        &self.surface
    }
    /// The rover.
    #[inline]
    pub fn rover(&self) -> &Rover<T> {
        &self.rover
    }
    /// The environment.
    #[inline]
    pub fn environment(&self) -> &Environment<T> {
        &self.env
    }
    /// `½ ρ A C_d`, the drag force's factor (`f_w = ½ ρ A C_d ‖v_rel‖ v_rel`), as the
    /// right-hand side takes it.
    #[inline]
    pub fn drag_factor(&self) -> T {
        self.constants.drag
    }
    /// `1/r`.
    #[inline]
    pub fn inv_r(&self) -> T {
        self.constants.inv_r
    }
    /// The threshold of the curvature check.
    #[inline]
    pub fn curvature_threshold(&self) -> T {
        self.curvature_threshold
    }

    /// Eq. 28: `dydt = [ṙ_s; ṙ_w; Γ(q_si) ω_s; ½[η; −ε2] θ̇; M̂⁻¹(τ̂_ext − τ̂_non)]`.
    #[inline]
    pub fn rhs(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<(), DynamicsError<T>> {
        reduced::evaluate::<T, S, true>(self, y, dydt)?;
        Ok(())
    }

    /// As [`Dynamics::rhs`] at a trial stage of a step: without the curvature check (the
    /// margin `1 + r κ_min` is neither computed nor compared with the threshold), only
    /// `det(1 + Q) > 0`. The integration checks the curvature at every step's last stage
    /// ([`Dynamics::rhs_contact`]), so a step whose end is too curved stops the run there.
    /// Always inlined, as [`Dynamics::rhs_contact`] is: every integrator's evaluation goes
    /// through one out-of-line function that holds it (left to the inliner, a larger program
    /// compiled it out of line, a call per trial stage).
    #[inline(always)]
    pub fn rhs_trial(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<(), DynamicsError<T>> {
        reduced::evaluate::<T, S, false>(self, y, dydt)?;
        Ok(())
    }

    /// As [`Dynamics::rhs`], also returning the terms the end-of-step checks at `y` need
    /// ([`ContactTerms`]), which costs a few stores.
    #[inline(always)]
    pub fn rhs_contact(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<ContactTerms<T>, DynamicsError<T>> {
        let k = reduced::evaluate::<T, S, true>(self, y, dydt)?;
        Ok(ContactTerms::from_reduced(&k))
    }

    /// As [`Dynamics::rhs_contact`], the terms written into `terms` (untouched on an error).
    /// Each form of the rover (axial, inlined; general, a call) stores its own terms there,
    /// so the terms go from the registers straight to `terms`: a value returned from the two
    /// forms would be merged in a temporary first and copied twice (about 40 instructions).
    #[inline(always)]
    pub fn rhs_contact_into(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
        terms: &mut ContactTerms<T>,
    ) -> Result<(), DynamicsError<T>> {
        if self.constants.axial {
            let k = reduced::evaluate_as::<T, S, true, true>(self, y, dydt)?;
            *terms = ContactTerms::from_reduced(&k);
            Ok(())
        } else {
            self.rhs_contact_general(y, dydt, terms)
        }
    }

    /// [`Dynamics::rhs_contact_into`] for a rover that is not axial (out of line: not the
    /// common case).
    #[inline(never)]
    fn rhs_contact_general(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
        terms: &mut ContactTerms<T>,
    ) -> Result<(), DynamicsError<T>> {
        let k = reduced::evaluate_as::<T, S, true, false>(self, y, dydt)?;
        *terms = ContactTerms::from_reduced(&k);
        Ok(())
    }

    /// The normal force `N = F_c·n` from the [`ContactTerms`] of an evaluation:
    /// `N = m n·a₁ + (C_ps n_s)·(ω̇_p × c_p + ω_p × (ω_p × c_p)) + m g n₃ − n·F`
    /// (`F_c` of the module [`crate::diagnostics`] dotted with `n`; its `r (C_siᵀ ω̇_s) × n`
    /// part is normal to `n`), with `ω̇_p = a₃ + C_ps ω̇_s + e2 θ̈`. Always inlined (once per
    /// step, a few dozen instructions; a call costs a fifth of that again).
    #[inline(always)]
    pub fn normal_force_of(&self, k: &ContactTerms<T>) -> T {
        let p = self.rover.params();
        let m = p.m_s + p.m_p;
        let hinge = mass::Hinge {
            c: k.hinge.0,
            s: k.hinge.1,
        };
        let n_p = hinge.rotate(&k.n_s);
        let w = hinge.rotate(&k.omega_hat_dot.xyz());
        let omega_p_dot =
            Vector3::new(k.a3.x + w.x, k.a3.y + w.y + k.omega_hat_dot.w, k.a3.z + w.z);
        let c_p = &p.c_p;
        let rot = if self.constants.axial {
            // `c_p = c e3`: the same products as the general crosses below, without those
            // by the zero components of `c_p` (only the sign of a zero can differ).
            let (c, w, o) = (c_p.z, &omega_p_dot, &k.omega_p);
            let (ux, uy) = (o.y * c, -(o.x * c)); // ω_p × c_p (its third component 0)
            Vector3::new(
                w.y * c + -(o.z * uy),
                -(w.x * c) + o.z * ux,
                o.x * uy - o.y * ux,
            )
        } else {
            omega_p_dot.cross(c_p) + k.omega_p.cross(&k.omega_p.cross(c_p))
        };
        m * k.n.dot(&k.a1) + n_p.dot(&rot) + m * self.env.g * k.n.z - k.n.dot(&k.force)
    }

    /// The curvature margin `1 + r κ_min` of the evaluation that kept `k` (its square root
    /// taken here: the evaluation keeps only what it is computed from); the same number as
    /// [`Terms::margin`] of that evaluation, bit for bit.
    #[inline]
    pub fn margin_of(&self, k: &ContactTerms<T>) -> T {
        k.margin.margin(&k.n, S::HEIGHT_FIELD)
    }

    /// The full terms of an evaluation at `y` from its [`ContactTerms`] (the attitudes
    /// `C_si`, `C_ps` rebuilt from `y`, the margin from its inputs): equal, bit for bit, to
    /// [`Dynamics::terms`] at `y`.
    #[inline(always)]
    pub fn terms_of_contact(&self, y: &SVector<T, STATE_LEN>, k: &ContactTerms<T>) -> Terms<T> {
        Terms::from_contact(y, k, self.margin_of(k))
    }

    /// As [`Dynamics::rhs`], also returning the intermediate [`Terms`].
    #[inline(always)]
    pub fn rhs_terms(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<Terms<T>, DynamicsError<T>> {
        let k = reduced::evaluate::<T, S, true>(self, y, dydt)?;
        Ok(self.terms_of_contact(y, &ContactTerms::from_reduced(&k)))
    }

    /// Everything one right-hand side computes, from one surface evaluation.
    #[inline(always)]
    pub fn terms(&self, y: &SVector<T, STATE_LEN>) -> Result<Terms<T>, DynamicsError<T>> {
        let mut dydt = SVector::zeros();
        reduced::evaluate::<T, S, true>(self, y, &mut dydt)
            .map(|k| self.terms_of_contact(y, &ContactTerms::from_reduced(&k)))
    }

    /// `M̂` alone (for tests and diagnostics), by the same formula the right-hand side uses
    /// (module documentation).
    pub fn m_hat(&self, y: &SVector<T, STATE_LEN>) -> Result<Matrix4<T>, DynamicsError<T>> {
        let p = self.rover.params();
        let s = State(*y);
        let r_w = s.r_w();
        let eval = self.surface.eval(&r_w);
        let geom = ContactGeometry::new(&eval, p.r)
            .map_err(|_| DynamicsError::bad_gradient(eval.grad.norm(), &r_w))?;
        let n_s = dcm(&s.q_si()) * geom.n;
        let q_ps = s.q_ps();
        let hinge = mass::Hinge::new(q_ps.x, q_ps.y);
        let mm = mass::mass_matrix::<T, false>(p, &self.constants, &n_s, &hinge);
        let a = mm.m11;
        let u = mm.m12;
        Ok(Matrix4::new(
            a[0],
            a[1],
            a[2],
            u.x,
            a[1],
            a[3],
            a[4],
            u.y,
            a[2],
            a[4],
            a[5],
            u.z,
            u.x,
            u.y,
            u.z,
            p.j_p[(1, 1)],
        ))
    }
}

/// The 9×9 mass matrix `M = [[m 1, 0, −C_piᵀ c_p×], [0, J_s, 0], [c_p× C_pi, 0, J_p]]`
/// (for diagnostics and tests; the right-hand side never forms it).
pub fn mass_matrix<T: RealField + Copy>(
    rover: &Rover<T>,
    c_si: &Matrix3<T>,
    c_ps: &Matrix3<T>,
) -> nalgebra::SMatrix<T, 9, 9> {
    let p = rover.params();
    let c_pi = c_ps * c_si;
    let cx = crate::kinematics::skew(&p.c_p);
    let mut mm = nalgebra::SMatrix::<T, 9, 9>::zeros();
    mm.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * (p.m_s + p.m_p)));
    mm.fixed_view_mut::<3, 3>(0, 6)
        .copy_from(&(-c_pi.transpose() * cx));
    mm.fixed_view_mut::<3, 3>(3, 3).copy_from(&p.j_s);
    mm.fixed_view_mut::<3, 3>(6, 0).copy_from(&(cx * c_pi));
    mm.fixed_view_mut::<3, 3>(6, 6).copy_from(&p.j_p);
    mm
}

/// Solves `a x = b` for symmetric positive definite `a` by Cholesky factorisation in its
/// square-root-free form `a = L D Lᵀ` (`L` unit lower triangular); `None` when a pivot `D_jj`
/// is not positive (or NaN), i.e. `a` is not positive definite. Only the lower triangle of `a`
/// is read. Four reciprocals, no square roots.
#[inline(always)]
pub fn cholesky_solve4<T: RealField + Copy>(a: &Matrix4<T>, b: &Vector4<T>) -> Option<Vector4<T>> {
    // Column j: D_j = a_jj − Σ_k L_jk² D_k, L_ij = (a_ij − Σ_k L_ik L_jk D_k) / D_j.
    let mut l = Matrix4::<T>::identity();
    let mut d = Vector4::<T>::zeros();
    let mut d_inv = Vector4::<T>::zeros();
    for j in 0..4 {
        let mut dj = a[(j, j)];
        for k in 0..j {
            dj -= l[(j, k)] * l[(j, k)] * d[k];
        }
        if !(dj > T::zero()) {
            return None;
        }
        d[j] = dj;
        d_inv[j] = T::one() / dj;
        for i in (j + 1)..4 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)] * d[k];
            }
            l[(i, j)] = s * d_inv[j];
        }
    }
    // L z = b, then Lᵀ x = D⁻¹ z.
    let mut z = *b;
    for i in 1..4 {
        for k in 0..i {
            let zk = z[k];
            z[i] -= l[(i, k)] * zk;
        }
    }
    for i in 0..4 {
        z[i] *= d_inv[i];
    }
    for i in (0..3).rev() {
        for k in (i + 1)..4 {
            let zk = z[k];
            z[i] -= l[(k, i)] * zk;
        }
    }
    Some(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_spd_and_rejects_indefinite() {
        let b = Matrix4::new(
            4.0, 1.0, 0.5, 0.2, 1.0, 3.0, 0.1, 0.3, 0.5, 0.1, 2.0, 0.4, 0.2, 0.3, 0.4, 1.5,
        );
        let rhs = Vector4::new(1.0, -2.0, 0.5, 3.0);
        let x = cholesky_solve4(&b, &rhs).unwrap();
        assert!((b * x - rhs).norm() < 1e-14);
        let mut bad = b;
        bad[(2, 2)] = -1.0;
        assert!(cholesky_solve4(&bad, &rhs).is_none());
    }
}
