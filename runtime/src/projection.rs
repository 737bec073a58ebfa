//! Projection back onto the constraint manifold after an accepted step (SPEC section 5).
//!
//! What is kept and what is changed:
//! - the quaternions are normalised (their direction, i.e. the attitude, is kept);
//! - the sphere centre's position *along* the surface is kept: the new contact point is the
//!   foot point of the old centre `r_s` on the surface, found by Newton on
//!   `p + d n(p) = r_s, f(p) = 0` in the four unknowns `(p, d)`, starting from the integrated
//!   `r_w` and `d = r`; then `r_w = p` and `r_s = p + r n(p)`, so the centre moves only along
//!   the normal, by `r − d` (the drift of the centre's height above the surface);
//! - the reduced speeds `ω̂ = (ω_s, θ̇)` are kept bit for bit, so `ṙ_s = −r n× C_siᵀ ω_s` stays
//!   the rolling velocity at the corrected contact.
//!
//! Each correction is of the size of the integration error, and the integrator's error
//! control bounds that, so the projection does not change the physics; it only stops the drift
//! from accumulating over long runs.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix4, RealField, SVector, Vector4};

use crate::diagnostics::{residuals, Residuals};
use crate::dynamics::DynamicsError;
use crate::kinematics::lit;
use crate::state::{State, STATE_LEN};
use crate::surface::Surface;

/// Projects `y` onto the constraints if any residual exceeds `tolerance` (else `y` stays
/// bit-for-bit unchanged, so the integrator may keep its FSAL stage). Returns the residuals
/// *before* projection.
pub fn project<T: RealField + Copy, S: Surface<T>>(
    surface: &S,
    r: T,
    y: &mut SVector<T, STATE_LEN>,
    tolerance: T,
) -> Result<Residuals<T>, DynamicsError<T>> {
    let before = residuals(surface, r, y);
    project_from(surface, r, y, tolerance, &before)?;
    Ok(before)
}

/// The residuals of `y` from `f(r_w)` and `n(r_w)` already evaluated there (as
/// [`residuals`], without the surface evaluation).
#[inline]
pub fn residuals_from<T: RealField + Copy>(
    y: &SVector<T, STATE_LEN>,
    r: T,
    f: T,
    n: &nalgebra::Vector3<T>,
) -> Residuals<T> {
    let s = State(*y);
    Residuals {
        quaternion: (s.q_si().norm() - T::one())
            .abs()
            .max((s.q_ps().norm() - T::one()).abs()),
        surface: f.abs(),
        offset: (s.r_s() - s.r_w() - n * r).norm(),
    }
}

/// As [`project`], given the residuals `before` of `y`; returns whether it changed `y`.
/// The test against the tolerance is inline (it is all that most steps do here); the
/// projection itself is out of line.
#[inline]
pub fn project_from<T: RealField + Copy, S: Surface<T>>(
    surface: &S,
    r: T,
    y: &mut SVector<T, STATE_LEN>,
    tolerance: T,
    before: &Residuals<T>,
) -> Result<bool, DynamicsError<T>> {
    if before.quaternion <= tolerance && before.surface <= tolerance && before.offset <= tolerance {
        return Ok(false);
    }
    project_newton(surface, r, y)
}

/// The projection of [`project_from`] once a residual exceeds the tolerance.
#[inline(never)]
fn project_newton<T: RealField + Copy, S: Surface<T>>(
    surface: &S,
    r: T,
    y: &mut SVector<T, STATE_LEN>,
) -> Result<bool, DynamicsError<T>> {
    let mut s = State(*y);
    s.set_q_si(&s.q_si().normalize());
    s.set_q_ps(&s.q_ps().normalize());

    let r_s = s.r_s();
    let mut p = s.r_w();
    let mut d = r;
    let tol = lit::<T>(16.0) * T::default_epsilon();
    let mut converged = false;
    for _ in 0..10 {
        let e = surface.eval(&p);
        let gn = e.grad.norm();
        if !e.f.is_finite() {
            return Err(DynamicsError::bad_gradient(e.f, &p));
        }
        if !(gn > T::zero()) || !gn.is_finite() {
            return Err(DynamicsError::bad_gradient(gn, &p));
        }
        let n = e.grad / gn;
        let hn = e.hessian * n;
        let dn = (e.hessian - n * hn.transpose()) / gn;
        let res3 = p + n * d - r_s;
        let g = Vector4::new(res3.x, res3.y, res3.z, e.f);
        // J = [[1 + d dn, n], [∇fᵀ, 0]].
        let mut jac = Matrix4::zeros();
        let top = nalgebra::Matrix3::identity() + dn * d;
        jac.fixed_view_mut::<3, 3>(0, 0).copy_from(&top);
        jac.fixed_view_mut::<3, 1>(0, 3).copy_from(&n);
        jac.fixed_view_mut::<1, 3>(3, 0)
            .copy_from(&e.grad.transpose());
        let Some(step) = jac.lu().solve(&g) else {
            break;
        };
        p -= step.xyz();
        d -= step.w;
        // The residual `p + d n − r_s` is computed at the scale of ‖r_s‖, so both `p` and
        // `d` are resolved to rounding at that scale.
        if step.norm() <= tol * (T::one() + r_s.norm()) {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(DynamicsError::ProjectionFailed {
            x: p.x,
            y: p.y,
            z: p.z,
        });
    }
    let e = surface.eval(&p);
    let n = e.grad / e.grad.norm();
    s.set_r_w(&p);
    s.set_r_s(&(p + n * r));
    *y = s.0;
    Ok(true)
}
