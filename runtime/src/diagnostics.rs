//! Quantities derived from a state (SPEC sections 4, 5 and 7): energy and the power of each
//! channel, the contact force with the normal force and the friction it needs, the angles the
//! paper plots, the lateral points A and B, and the constraint residuals.

use nalgebra::{Matrix3, RealField, SVector, Vector2, Vector3};

use crate::dynamics::{Dynamics, DynamicsError, Terms};
use crate::kinematics::{dcm, hinge_dcm, lit};
use crate::rover::Rover;
use crate::state::{State, STATE_LEN};
use crate::surface::Surface;

/// Everything [`Dynamics::diagnostics`] reports at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<T: RealField + Copy> {
    /// `T = ½ νᵀ M ν`.
    pub kinetic_energy: T,
    /// `U = m g e3·r_s + g c_p·(C_pi e3)`.
    pub potential_energy: T,
    /// `E = T + U`.
    pub energy: T,
    /// Rolling dissipation `b_r ‖ṙ_s‖²` (W, ≥ 0).
    pub power_rolling: T,
    /// Spin dissipation `b_s (n_s·ω_s)²` (W, ≥ 0).
    pub power_spin: T,
    /// Generator (harvested) power `P_gen = b_p θ̇²` (W, ≥ 0).
    pub power_generator: T,
    /// Power of the aerodynamic force on the rover `f_w·ṙ_s` (W, either sign).
    pub power_wind: T,
    /// Power of the hinge motor `τ_m θ̇` (W, either sign: positive when it drives).
    pub power_motor: T,
    /// `dE/dt = −power_rolling − power_spin − power_generator + power_wind + power_motor`.
    pub energy_rate: T,
    /// Contact force of the ground on the sphere `F_c` (F_i).
    pub contact_force: Vector3<T>,
    /// Normal force `N = F_c·n`; the model holds while `N > 0`.
    pub normal_force: T,
    /// Friction coefficient rolling without slip needs, `‖F_c − N n‖/N`; `None` if `N ≤ 0`.
    pub mu_required: Option<T>,
    /// Speed of the centre `‖ṙ_s‖`.
    pub speed: T,
    /// 3-1-2 Euler angles `(α, β, γ)` (pitch, roll, yaw) of `C_si = C2(α) C1(β) C3(γ)`.
    pub euler: Vector3<T>,
    /// Pendulum swing angle from its downright vertical, `atan2(u1, u3)`, `u = C_pi e3`.
    pub swing_angle: T,
    /// Hinge angle `θ = 2 atan2(ε2, η)` (wrapped to (−2π, 2π]).
    pub hinge_angle: T,
    /// Lateral point A `= r_s + r C_siᵀ e2`.
    pub lateral_a: Vector3<T>,
    /// Lateral point B `= r_s − r C_siᵀ e2`.
    pub lateral_b: Vector3<T>,
    /// Smallest principal factor of `1 + Q`.
    pub curvature_margin: T,
    /// Constraint residuals.
    pub residuals: Residuals<T>,
}

/// How far a state is from the constraint manifold (SPEC section 5).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Residuals<T> {
    /// `max(|‖q_si‖ − 1|, |‖q̂_ps‖ − 1|)`.
    pub quaternion: T,
    /// `|f(r_w)|`.
    pub surface: T,
    /// `‖r_s − r_w − r n(r_w)‖`.
    pub offset: T,
}

impl<T: RealField + Copy> Residuals<T> {
    /// Componentwise maximum.
    pub fn max(&self, other: &Self) -> Self {
        Residuals {
            quaternion: self.quaternion.max(other.quaternion),
            surface: self.surface.max(other.surface),
            offset: self.offset.max(other.offset),
        }
    }
}

impl<T: RealField + Copy, S: Surface<T>> Dynamics<T, S> {
    /// All diagnostics at `y` (one right-hand side and one more surface evaluation).
    pub fn diagnostics(
        &self,
        y: &SVector<T, STATE_LEN>,
    ) -> Result<Diagnostics<T>, DynamicsError<T>> {
        let k = self.terms(y)?;
        let s = State(*y);
        let rover = self.rover();
        let p = rover.params();
        let env = self.environment();
        let (kinetic_energy, potential_energy) = energy_parts(rover, env.g, &s, &k);
        let omega = s.omega_s();
        let theta_dot = s.theta_dot();
        let n_s = k.c_si * k.n;
        let power_rolling = p.b_r * k.r_s_dot.norm_squared();
        let ns_w = n_s.dot(&omega);
        let power_spin = p.b_s * ns_w * ns_w;
        let power_generator = p.b_p * theta_dot * theta_dot;
        let power_wind = k.f_w.dot(&k.r_s_dot);
        let power_motor = self.motor_torque() * theta_dot;

        let contact_force = contact_force(rover, env.g, &k);
        let normal_force = contact_force.dot(&k.n);
        let tangential = (contact_force - k.n * normal_force).norm();
        let mu_required = if normal_force > T::zero() {
            Some(tangential / normal_force)
        } else {
            None
        };
        let (lateral_a, lateral_b) = lateral_points(&s.r_s(), &k.c_si, p.r);
        Ok(Diagnostics {
            kinetic_energy,
            potential_energy,
            energy: kinetic_energy + potential_energy,
            power_rolling,
            power_spin,
            power_generator,
            power_wind,
            power_motor,
            energy_rate: power_wind + power_motor - power_rolling - power_spin - power_generator,
            contact_force,
            normal_force,
            mu_required,
            speed: k.r_s_dot.norm(),
            euler: euler_312(&k.c_si),
            swing_angle: swing_angle(&k.c_si, &k.c_ps),
            hinge_angle: hinge_angle(&s.q_ps()),
            lateral_a,
            lateral_b,
            curvature_margin: k.margin,
            residuals: residuals(self.surface(), p.r, y),
        })
    }

    /// Total energy `E = ½ νᵀ M ν + m g e3·r_s + g c_p·(C_pi e3)` at `y`.
    pub fn energy(&self, y: &SVector<T, STATE_LEN>) -> Result<T, DynamicsError<T>> {
        let k = self.terms(y)?;
        let (t, u) = energy_parts(self.rover(), self.environment().g, &State(*y), &k);
        Ok(t + u)
    }

    /// The normal force `N = F_c·n` at `y` (the event function of "lost contact").
    pub fn normal_force(&self, y: &SVector<T, STATE_LEN>) -> Result<T, DynamicsError<T>> {
        let k = self.terms(y)?;
        Ok(self.normal_force_from(&k))
    }

    /// The normal force from the [`Terms`] of a right-hand side already evaluated.
    #[inline]
    pub fn normal_force_from(&self, k: &Terms<T>) -> T {
        contact_force(self.rover(), self.environment().g, k).dot(&k.n)
    }

    /// The contact force `F_c` from the [`Terms`] of a right-hand side already evaluated.
    #[inline]
    pub fn contact_force_from(&self, k: &Terms<T>) -> Vector3<T> {
        contact_force(self.rover(), self.environment().g, k)
    }

    /// The energy `E` at `y` from the [`Terms`] of a right-hand side evaluated at `y`.
    #[inline]
    pub fn energy_from(&self, y: &SVector<T, STATE_LEN>, k: &Terms<T>) -> T {
        let (t, u) = energy_parts(self.rover(), self.environment().g, &State(*y), k);
        t + u
    }
}

/// `(T, U)`: `T = ½ m ‖ṙ_s‖² − (C_pi ṙ_s)·(c_p × ω_p) + ½ ω_sᵀ J_s ω_s + ½ ω_pᵀ J_p ω_p`
/// (the expansion of `½ νᵀ M ν`), `U = m g e3·r_s + g c_p·(C_pi e3)`.
fn energy_parts<T: RealField + Copy>(rover: &Rover<T>, g: T, s: &State<T>, k: &Terms<T>) -> (T, T) {
    let p = rover.params();
    let m = p.m_s + p.m_p;
    let half = lit::<T>(0.5);
    let omega = s.omega_s();
    let c_pi = k.c_ps * k.c_si;
    let kinetic = half * m * k.r_s_dot.norm_squared()
        - (c_pi * k.r_s_dot).dot(&p.c_p.cross(&k.omega_p))
        + half * omega.dot(&(p.j_s * omega))
        + half * k.omega_p.dot(&(p.j_p * k.omega_p));
    let potential = m * g * s.r_s().z + g * p.c_p.dot(&c_pi.column(2));
    (kinetic, potential)
}

/// `F_c = ṗ + m g e3 − F` with `p = m ṙ_s + C_piᵀ (ω_p × c_p)`:
/// `ṗ = m r̈_s + C_piᵀ (ω̇_p × c_p + ω_p × (ω_p × c_p))`, `r̈_s = a₁ + r (C_siᵀ ω̇_s) × n`,
/// `ω̇_p = a₃ + C_ps ω̇_s + e2 θ̈`.
fn contact_force<T: RealField + Copy>(rover: &Rover<T>, g: T, k: &Terms<T>) -> Vector3<T> {
    let p = rover.params();
    let m = p.m_s + p.m_p;
    let w_dot = k.omega_hat_dot.xyz();
    let theta_ddot = k.omega_hat_dot.w;
    let r_s_ddot = k.a1 + k.c_si.tr_mul(&w_dot).cross(&k.n) * p.r;
    let omega_p_dot = k.a3 + k.c_ps * w_dot + Vector3::y() * theta_ddot;
    let c_pi = k.c_ps * k.c_si;
    let p_dot = r_s_ddot * m
        + c_pi.tr_mul(&(omega_p_dot.cross(&p.c_p) + k.omega_p.cross(&k.omega_p.cross(&p.c_p))));
    p_dot + Vector3::z() * (m * g) - k.force
}

/// 3-1-2 Euler angles `(α, β, γ)` with `C = C2(α) C1(β) C3(γ)`:
/// `β = asin C₂₃`, `α = atan2(−C₁₃, C₃₃)`, `γ = atan2(−C₂₁, C₂₂)` (1-based indices).
pub fn euler_312<T: RealField + Copy>(c: &Matrix3<T>) -> Vector3<T> {
    let s = c[(1, 2)].clamp(-T::one(), T::one());
    Vector3::new(
        (-c[(0, 2)]).atan2(c[(2, 2)]),
        s.asin(),
        (-c[(1, 0)]).atan2(c[(1, 1)]),
    )
}

/// `C2(α) C1(β) C3(γ)` (Hughes' principal rotations, `C_ba` convention).
pub fn dcm_312<T: RealField + Copy>(alpha: T, beta: T, gamma: T) -> Matrix3<T> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    let (z, o) = (T::zero(), T::one());
    let c2 = Matrix3::new(ca, z, -sa, z, o, z, sa, z, ca);
    let c1 = Matrix3::new(o, z, z, z, cb, sb, z, -sb, cb);
    let c3 = Matrix3::new(cg, sg, z, -sg, cg, z, z, z, o);
    c2 * c1 * c3
}

/// Pendulum swing angle from its downright vertical: `u = C_pi e3`, `atan2(u1, u3)`.
pub fn swing_angle<T: RealField + Copy>(c_si: &Matrix3<T>, c_ps: &Matrix3<T>) -> T {
    let u = c_ps * c_si.column(2);
    u.x.atan2(u.z)
}

/// Hinge angle `θ = 2 atan2(ε2, η)`.
pub fn hinge_angle<T: RealField + Copy>(q_ps: &Vector2<T>) -> T {
    lit::<T>(2.0) * q_ps.x.atan2(q_ps.y)
}

/// Lateral points A, B `= r_s ± r C_siᵀ e2` (the ends of the central rod's axis on the shell).
pub fn lateral_points<T: RealField + Copy>(
    r_s: &Vector3<T>,
    c_si: &Matrix3<T>,
    r: T,
) -> (Vector3<T>, Vector3<T>) {
    let axis = c_si.row(1).transpose() * r;
    (r_s + axis, r_s - axis)
}

/// Constraint residuals of `y` (one surface evaluation).
pub fn residuals<T: RealField + Copy, S: Surface<T>>(
    surface: &S,
    r: T,
    y: &SVector<T, STATE_LEN>,
) -> Residuals<T> {
    let s = State(*y);
    let e = surface.eval(&s.r_w());
    let n = e.grad / e.grad.norm();
    Residuals {
        quaternion: (s.q_si().norm() - T::one())
            .abs()
            .max((s.q_ps().norm() - T::one()).abs()),
        surface: e.f.abs(),
        offset: (s.r_s() - s.r_w() - n * r).norm(),
    }
}

/// `C_si` and `C_ps` of a state.
pub fn attitudes<T: RealField + Copy>(y: &SVector<T, STATE_LEN>) -> (Matrix3<T>, Matrix3<T>) {
    let s = State(*y);
    (dcm(&s.q_si()), hinge_dcm(&s.q_ps()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip() {
        for &(a, b, g) in &[
            (0.3, -0.2, 1.4),
            (-2.9, 1.2, -3.0),
            (1.0, 0.0, 0.0),
            (0.0, -1.5, 2.5),
            (3.1, 0.7, -0.1),
        ] {
            let c = dcm_312(a, b, g);
            let e = euler_312(&c);
            assert!(
                (e - Vector3::new(a, b, g)).norm() < 1e-13,
                "{e} vs {a} {b} {g}"
            );
        }
    }

    #[test]
    fn euler_of_a_quaternion_rotation() {
        // A pure yaw γ about e3: q = (0, 0, sin γ/2, cos γ/2) gives C = C3(γ).
        let g = 0.8_f64;
        let q = nalgebra::Vector4::new(0.0, 0.0, (g / 2.0).sin(), (g / 2.0).cos());
        let e = euler_312(&dcm(&q));
        assert!((e - Vector3::new(0.0, 0.0, g)).norm() < 1e-15);
    }

    #[test]
    fn swing_and_hinge_angles() {
        let th = 0.6_f64;
        let q_ps = Vector2::new((th / 2.0).sin(), (th / 2.0).cos());
        assert!((hinge_angle(&q_ps) - th).abs() < 1e-15);
        // Sphere upright, pendulum turned by θ about e2: u = C2(θ) e3 = (−sin θ, 0, cos θ).
        let sw = swing_angle(&Matrix3::identity(), &hinge_dcm(&q_ps));
        assert!((sw + th).abs() < 1e-15);
        // Sphere pitched by α and the pendulum back by −α: hanging straight down again.
        let c_si = dcm_312(0.9, 0.0, 0.0);
        let back = Vector2::new((-0.45_f64).sin(), (-0.45_f64).cos());
        assert!(swing_angle(&c_si, &hinge_dcm(&back)).abs() < 1e-15);
    }
}
