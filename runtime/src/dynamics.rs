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
//! The 4×4 system is solved by a fixed-size Cholesky factorisation (square-root-free, `L D Lᵀ`). Everything lives on the
//! stack; one surface evaluation per call.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix3, Matrix4, RealField, SVector, Vector3, Vector4};

use crate::environment::Environment;
use crate::kinematics::{
    dcm, hinge_dcm, hinge_quaternion_rate, lit, quaternion_rate, ContactGeometry, GeometryFailure,
};
use crate::rover::{ParamError, Rover};
use crate::state::{State, STATE_LEN};
use crate::surface::Surface;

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
    /// `∇f` vanishes (or is not finite) at the contact point.
    #[error("∇f vanishes at the contact point ({x}, {y}, {z})")]
    VanishingGradient {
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

/// A rover on a surface in an environment: the system whose right-hand side is Eq. 28.
#[derive(Clone, Copy, Debug)]
pub struct Dynamics<T: RealField + Copy, S> {
    surface: S,
    rover: Rover<T>,
    env: Environment<T>,
    curvature_threshold: T,
    motor_torque: T,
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

impl<T: RealField + Copy, S: Surface<T>> Dynamics<T, S> {
    /// Checks the environment (the rover is validated by its type).
    pub fn new(surface: S, rover: Rover<T>, env: Environment<T>) -> Result<Self, ParamError> {
        env.validate()?;
        Ok(Dynamics {
            surface,
            rover,
            env,
            curvature_threshold: lit(DEFAULT_CURVATURE_THRESHOLD),
            motor_torque: T::zero(),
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
        self.rhs_terms(y, dydt).map(|_| ())
    }

    /// As [`Dynamics::rhs`], also returning the intermediate [`Terms`].
    #[inline(always)]
    pub fn rhs_terms(
        &self,
        y: &SVector<T, STATE_LEN>,
        dydt: &mut SVector<T, STATE_LEN>,
    ) -> Result<Terms<T>, DynamicsError<T>> {
        let k = self.terms(y)?;
        let s = State(*y);
        dydt.fixed_rows_mut::<3>(0).copy_from(&k.r_s_dot);
        dydt.fixed_rows_mut::<3>(3).copy_from(&k.r_w_dot);
        dydt.fixed_rows_mut::<4>(6)
            .copy_from(&quaternion_rate(&s.q_si(), &s.omega_s()));
        dydt.fixed_rows_mut::<2>(10)
            .copy_from(&hinge_quaternion_rate(&s.q_ps(), s.theta_dot()));
        dydt.fixed_rows_mut::<4>(12).copy_from(&k.omega_hat_dot);
        Ok(k)
    }

    /// Everything one right-hand side computes, from one surface evaluation.
    #[inline(always)]
    pub fn terms(&self, y: &SVector<T, STATE_LEN>) -> Result<Terms<T>, DynamicsError<T>> {
        let p = self.rover.params();
        let r = p.r;
        let m = p.m_s + p.m_p;
        let g = self.env.g;
        let e2 = Vector3::y();
        let s = State(*y);
        let r_w = s.r_w();
        let omega = s.omega_s();
        let theta_dot = s.theta_dot();
        let c_si = dcm(&s.q_si());
        let c_ps = hinge_dcm(&s.q_ps());

        let eval = self.surface.eval(&r_w);
        let geom = ContactGeometry::new(&eval, r).map_err(|e| match e {
            GeometryFailure::VanishingGradient => DynamicsError::VanishingGradient {
                x: r_w.x,
                y: r_w.y,
                z: r_w.z,
            },
        })?;
        let too_curved = DynamicsError::TooCurved {
            r,
            x: r_w.x,
            y: r_w.y,
            z: r_w.z,
            margin: geom.margin,
            threshold: self.curvature_threshold,
        };
        // `!(a >= b)` also stops on NaN.
        if !(geom.margin >= self.curvature_threshold) {
            return Err(too_curved);
        }
        let n = geom.n;

        // Kinematics (SPEC 3): ṙ_s = −r n× C_siᵀ ω_s, ṙ_w = (1 + Q)⁻¹ ṙ_s, ṅ = dn ṙ_w.
        let omega_i = c_si.tr_mul(&omega);
        let r_s_dot = omega_i.cross(&n) * r;
        let r_w_dot = geom.contact_point_rate(r, &r_s_dot).ok_or(too_curved)?;
        let n_dot = geom.dn * r_w_dot;
        let omega_p = c_ps * omega + e2 * theta_dot;

        // Quantities in F_s.
        let n_s = c_si * n;
        let c_p = p.c_p;
        let m_hat = m_hat_blockwise(p, m, &n_s, &c_ps);

        // Π̇ ω̂ = [a₁; 0; a₃].
        let a1 = -n_dot.cross(&omega_i) * r;
        let a3 = -e2.cross(&(c_ps * omega)) * theta_dot;

        // k = M Π̇ ω̂ + h, with h from SPEC 4; k₁ in F_s (C_si k₁) to apply Aᵀ cheaply.
        let c_si_a1 = c_si * a1;
        let wp_wp_cp = omega_p.cross(&omega_p.cross(&c_p));
        let up_s = c_si.column(2).into_owned(); // C_si e3
        let up_p = c_ps * up_s; // C_pi e3
        let k1_s = c_si_a1 * m + c_ps.tr_mul(&(wp_wp_cp - c_p.cross(&a3))) + up_s * (m * g);
        let k2 = omega.cross(&(p.j_s * omega));
        let k3 = c_p.cross(&(c_ps * c_si_a1))
            + p.j_p * a3
            + omega_p.cross(&(p.j_p * omega_p))
            + c_p.cross(&up_p) * g;
        let tau_non_w = n_s.cross(&k1_s) * r + k2 + c_ps.tr_mul(&k3);
        let tau_non = Vector4::new(tau_non_w.x, tau_non_w.y, tau_non_w.z, k3.y);

        // tau_ext = Πᵀ f_ext.
        let f_w = self.env.drag_force(&r_s_dot);
        let force = f_w - r_s_dot * p.b_r;
        let tau_ext_w = n_s.cross(&(c_si * force)) * r - n_s * (p.b_s * n_s.dot(&omega));
        let tau_ext = Vector4::new(
            tau_ext_w.x,
            tau_ext_w.y,
            tau_ext_w.z,
            self.motor_torque - p.b_p * theta_dot,
        );

        let omega_hat_dot =
            cholesky_solve4(&m_hat, &(tau_ext - tau_non)).ok_or(DynamicsError::MassMatrix {
                x: r_w.x,
                y: r_w.y,
                z: r_w.z,
            })?;

        Ok(Terms {
            c_si,
            c_ps,
            n,
            n_dot,
            r_s_dot,
            r_w_dot,
            omega_p,
            a1,
            a3,
            force,
            f_w,
            omega_hat_dot,
            margin: geom.margin,
        })
    }

    /// `M̂` alone (for tests and diagnostics), by the same blockwise formula the right-hand
    /// side uses (module documentation).
    pub fn m_hat(&self, y: &SVector<T, STATE_LEN>) -> Result<Matrix4<T>, DynamicsError<T>> {
        let p = self.rover.params();
        let s = State(*y);
        let r_w = s.r_w();
        let eval = self.surface.eval(&r_w);
        let geom =
            ContactGeometry::new(&eval, p.r).map_err(|_| DynamicsError::VanishingGradient {
                x: r_w.x,
                y: r_w.y,
                z: r_w.z,
            })?;
        let n_s = dcm(&s.q_si()) * geom.n;
        Ok(m_hat_blockwise(
            p,
            p.m_s + p.m_p,
            &n_s,
            &hinge_dcm(&s.q_ps()),
        ))
    }
}

/// `m_hat = Πᵀ M Π` without the 9×9 matrices (module documentation), from `n_s = C_si n` and
/// `C_ps`; `m` is the total mass.
#[inline(always)]
fn m_hat_blockwise<T: RealField + Copy>(
    p: &crate::rover::RoverParams<T>,
    m: T,
    n_s: &Vector3<T>,
    c_ps: &Matrix3<T>,
) -> Matrix4<T> {
    let r = p.r;
    let e2 = Vector3::y();
    let c_s = c_ps.tr_mul(&p.c_p);
    let j_ps = c_ps.tr_mul(&(p.j_p * c_ps));
    let ns_cs = n_s.dot(&c_s);
    let sym = c_s * n_s.transpose() + n_s * c_s.transpose() - Matrix3::identity() * (ns_cs + ns_cs);
    let m11 = (Matrix3::identity() - n_s * n_s.transpose()) * (m * r * r) + p.j_s + j_ps - sym * r;
    let m12 = j_ps.column(1).into_owned() - n_s.cross(&c_s.cross(&e2)) * r;
    let mut m_hat = Matrix4::zeros();
    m_hat.fixed_view_mut::<3, 3>(0, 0).copy_from(&m11);
    m_hat.fixed_view_mut::<3, 1>(0, 3).copy_from(&m12);
    m_hat
        .fixed_view_mut::<1, 3>(3, 0)
        .copy_from(&m12.transpose());
    m_hat[(3, 3)] = p.j_p[(1, 1)];
    m_hat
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
