//! The 16-number state of Eq. 28 (SPEC section 1) and a builder that puts a rover on a surface.
//!
//! Layout: `r_s` (0..3), `r_w` (3..6), `q_si = (ε, η)` (6..10), `q̂_ps = (ε2, η)` (10..12),
//! `ω_s` (12..15, F_s), `θ̇` (15).
#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, SVector, Vector2, Vector3, Vector4};

use crate::kinematics::{lit, ContactGeometry};
use crate::surface::Surface;

/// Number of state components.
pub const STATE_LEN: usize = 16;

/// The state vector of Eq. 28 with named accessors. `State` is `Copy` and as large as its
/// 16 numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<T: RealField + Copy>(pub SVector<T, STATE_LEN>);

impl<T: RealField + Copy> State<T> {
    /// Sphere centre `r_s` (F_i).
    #[inline]
    pub fn r_s(&self) -> Vector3<T> {
        self.0.fixed_rows::<3>(0).into_owned()
    }
    /// Contact point `r_w` on the surface (F_i).
    #[inline]
    pub fn r_w(&self) -> Vector3<T> {
        self.0.fixed_rows::<3>(3).into_owned()
    }
    /// Sphere attitude `q_si = (ε1, ε2, ε3, η)`.
    #[inline]
    pub fn q_si(&self) -> Vector4<T> {
        self.0.fixed_rows::<4>(6).into_owned()
    }
    /// Hinge quaternion `q̂_ps = (ε2, η)`.
    #[inline]
    pub fn q_ps(&self) -> Vector2<T> {
        self.0.fixed_rows::<2>(10).into_owned()
    }
    /// Sphere angular velocity `ω_s` (F_s).
    #[inline]
    pub fn omega_s(&self) -> Vector3<T> {
        self.0.fixed_rows::<3>(12).into_owned()
    }
    /// Hinge rate `θ̇`.
    #[inline]
    pub fn theta_dot(&self) -> T {
        self.0[15]
    }
    /// Reduced speeds `ω̂ = (ω_s, θ̇)`.
    #[inline]
    pub fn omega_hat(&self) -> Vector4<T> {
        self.0.fixed_rows::<4>(12).into_owned()
    }

    /// Sets `r_s`.
    #[inline]
    pub fn set_r_s(&mut self, v: &Vector3<T>) {
        self.0.fixed_rows_mut::<3>(0).copy_from(v);
    }
    /// Sets `r_w`.
    #[inline]
    pub fn set_r_w(&mut self, v: &Vector3<T>) {
        self.0.fixed_rows_mut::<3>(3).copy_from(v);
    }
    /// Sets `q_si`.
    #[inline]
    pub fn set_q_si(&mut self, q: &Vector4<T>) {
        self.0.fixed_rows_mut::<4>(6).copy_from(q);
    }
    /// Sets `q̂_ps`.
    #[inline]
    pub fn set_q_ps(&mut self, q: &Vector2<T>) {
        self.0.fixed_rows_mut::<2>(10).copy_from(q);
    }
    /// Sets `ω_s`.
    #[inline]
    pub fn set_omega_s(&mut self, w: &Vector3<T>) {
        self.0.fixed_rows_mut::<3>(12).copy_from(w);
    }
    /// Sets `θ̇`.
    #[inline]
    pub fn set_theta_dot(&mut self, v: T) {
        self.0[15] = v;
    }
}

/// Why an initial state could not be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum StateError<T: RealField + Copy> {
    /// A quaternion of zero (or non-finite) length was given.
    #[error("initial state: quaternion `{field}` has zero or non-finite length")]
    BadQuaternion {
        /// `q_si` or `q_ps`.
        field: &'static str,
    },
    /// A rate or coordinate is not finite.
    #[error("initial state: `{field}` is not finite")]
    NotFinite {
        /// The offending field.
        field: &'static str,
    },
    /// `f` or `∇f` is NaN or infinite where the contact point was sought: the surface's
    /// expression is undefined there.
    #[error("initial state: the surface's {what} is not finite at ({x}, {y}, {z}) ({what} = {value}): its expression is undefined there (e.g. ln or sqrt of a negative number, a division by zero, exp overflowing)")]
    NotFiniteSurface {
        /// `f` or `|∇f|`.
        what: &'static str,
        /// The value (NaN or infinite).
        value: T,
        /// Where.
        x: T,
        /// Where.
        y: T,
        /// Where.
        z: T,
    },
    /// `∇f` vanishes where the contact point was sought.
    #[error("initial state: ∇f vanishes near ({x}, {y}, {z})")]
    VanishingGradient {
        /// Where Newton stopped.
        x: T,
        /// Where Newton stopped.
        y: T,
        /// Where Newton stopped.
        z: T,
    },
    /// Newton on `f` did not converge.
    #[error("initial state: no point of the surface found from ({x}, {y}) (|f| = {residual} after the last iteration)")]
    NoContactPoint {
        /// Requested x.
        x: T,
        /// Requested y.
        y: T,
        /// `|f|` at the last iterate.
        residual: T,
    },
}

/// Initial conditions as the paper states them: the contact point's `(x, y)`, attitudes and
/// rates. [`InitialState::build`] finds the contact point on the surface and sets
/// `r_s = r_w + r n(r_w)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialState<T: RealField + Copy> {
    /// Contact point x (m).
    pub x: T,
    /// Contact point y (m).
    pub y: T,
    /// Starting guess for z (m); Newton starts here.
    pub z_guess: T,
    /// Sphere attitude `q_si = (ε, η)`; normalised by `build`.
    pub q_si: Vector4<T>,
    /// Hinge quaternion `q̂_ps = (ε2, η)`; normalised by `build`.
    pub q_ps: Vector2<T>,
    /// `ω_s` (F_s, rad/s).
    pub omega_s: Vector3<T>,
    /// `θ̇` (rad/s).
    pub theta_dot: T,
}

impl<T: RealField + Copy> InitialState<T> {
    /// At rest with identity attitudes, contact point above `(x, y)`.
    pub fn at_rest(x: T, y: T) -> Self {
        InitialState {
            x,
            y,
            z_guess: T::zero(),
            q_si: Vector4::new(T::zero(), T::zero(), T::zero(), T::one()),
            q_ps: Vector2::new(T::zero(), T::one()),
            omega_s: Vector3::zeros(),
            theta_dot: T::zero(),
        }
    }

    /// The same with sphere angular velocity `omega_s` (F_s).
    pub fn with_omega_s(mut self, omega_s: Vector3<T>) -> Self {
        self.omega_s = omega_s;
        self
    }

    /// Puts the contact point on the surface and assembles the state.
    ///
    /// The contact point is found by Newton on `f`: along the vertical through `(x, y)` while
    /// `|∂f/∂z| ≥ 10⁻³ ‖∇f‖` (a height field, or a surface that is not too steep there), which
    /// keeps `(x, y)` exactly; where the surface is (nearly) vertical the step is taken along
    /// `∇f` instead (`p ← p − f ∇f/‖∇f‖²`, the Newton step towards the nearest point), so
    /// `(x, y)` moves as little as needed. At most 100 iterations; converged when the step is
    /// below `8 ε (1 + ‖p‖)`.
    pub fn build<S: Surface<T>>(&self, surface: &S, r: T) -> Result<State<T>, StateError<T>> {
        for (field, v) in [
            ("x", self.x),
            ("y", self.y),
            ("z_guess", self.z_guess),
            ("theta_dot", self.theta_dot),
        ] {
            if !v.is_finite() {
                return Err(StateError::NotFinite { field });
            }
        }
        if self.omega_s.iter().any(|w| !w.is_finite()) {
            return Err(StateError::NotFinite { field: "omega_s" });
        }
        let nq = self.q_si.norm();
        if !(nq > T::zero()) || !nq.is_finite() {
            return Err(StateError::BadQuaternion { field: "q_si" });
        }
        let np = self.q_ps.norm();
        if !(np > T::zero()) || !np.is_finite() {
            return Err(StateError::BadQuaternion { field: "q_ps" });
        }
        let r_w = contact_point(surface, Vector3::new(self.x, self.y, self.z_guess))?;
        let e = surface.eval(&r_w);
        let geom = ContactGeometry::new(&e, r).map_err(|_| StateError::VanishingGradient {
            x: r_w.x,
            y: r_w.y,
            z: r_w.z,
        })?;
        let mut s = State(SVector::zeros());
        s.set_r_w(&r_w);
        s.set_r_s(&(r_w + geom.n * r));
        s.set_q_si(&(self.q_si / nq));
        s.set_q_ps(&(self.q_ps / np));
        s.set_omega_s(&self.omega_s);
        s.set_theta_dot(self.theta_dot);
        Ok(s)
    }
}

/// Newton on `f` from `p` (see [`InitialState::build`]).
fn contact_point<T: RealField + Copy, S: Surface<T>>(
    surface: &S,
    start: Vector3<T>,
) -> Result<Vector3<T>, StateError<T>> {
    let mut p = start;
    let tol = lit::<T>(8.0) * T::default_epsilon();
    let vertical_share = lit::<T>(1e-3);
    for _ in 0..100 {
        let e = surface.eval(&p);
        let f = e.f;
        let gn2 = e.grad.norm_squared();
        let not_finite = |what, value: T| StateError::NotFiniteSurface {
            what,
            value,
            x: p.x,
            y: p.y,
            z: p.z,
        };
        if !f.is_finite() {
            return Err(not_finite("f", f));
        }
        if !(e.grad.x.is_finite() && e.grad.y.is_finite() && e.grad.z.is_finite()) {
            return Err(not_finite("∇f", e.grad.norm()));
        }
        if !(gn2 > T::zero()) || !gn2.is_finite() {
            return Err(StateError::VanishingGradient {
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
        let step = if e.grad.z.abs() >= vertical_share * gn2.sqrt() {
            Vector3::new(T::zero(), T::zero(), f / e.grad.z)
        } else {
            e.grad * (f / gn2)
        };
        p -= step;
        if step.norm() <= tol * (T::one() + p.norm()) {
            return Ok(p);
        }
    }
    // Accept a point whose residual is at rounding level even if the step test never fired
    // (steps can dither at the last bit).
    let e = surface.eval(&p);
    if e.f.abs() <= lit::<T>(64.0) * T::default_epsilon() * (T::one() + p.norm()) * e.grad.norm() {
        return Ok(p);
    }
    Err(StateError::NoContactPoint {
        x: start.x,
        y: start.y,
        residual: e.f.abs(),
    })
}
