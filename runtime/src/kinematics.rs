//! Attitude and contact kinematics (SPEC sections 1 and 3): direction cosine matrices from
//! quaternions, the quaternion rates `Γ`, the contact-point rate `ṙ_w = (1 + Q)⁻¹ ṙ_s`, and the
//! velocity map `Π` with its rate `Π̇` (the 9×4 matrices, for diagnostics and tests; the
//! right-hand side in `dynamics` multiplies them blockwise instead).
#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix3, RealField, SMatrix, Vector2, Vector3, Vector4};

use crate::surface::SurfaceEval;

/// A literal in generic code (`nalgebra::convert`, exact for the small constants we use).
#[inline(always)]
pub(crate) fn lit<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// The cross-product (skew) matrix `a×`, so that `a× b = a × b`.
#[inline]
pub fn skew<T: RealField + Copy>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// `C(q) = 1 + 2 ε×ε× − 2 η ε×` for `q = (ε, η)` (scalar last): maps components in F_a to
/// F_b when `q = q_ba`. `q` must have unit length.
#[inline]
pub fn dcm<T: RealField + Copy>(q: &Vector4<T>) -> Matrix3<T> {
    let (e1, e2, e3, eta) = (q.x, q.y, q.z, q.w);
    let two = lit::<T>(2.0);
    let one = T::one();
    // Expanded form of 1 + 2ε×ε× − 2ηε× (ε×ε× = εεᵀ − εᵀε 1).
    Matrix3::new(
        one - two * (e2 * e2 + e3 * e3),
        two * (e1 * e2 + eta * e3),
        two * (e1 * e3 - eta * e2),
        two * (e1 * e2 - eta * e3),
        one - two * (e1 * e1 + e3 * e3),
        two * (e2 * e3 + eta * e1),
        two * (e1 * e3 + eta * e2),
        two * (e2 * e3 - eta * e1),
        one - two * (e1 * e1 + e2 * e2),
    )
}

/// `q̇ = Γ(q) ω_b`, `Γ = ½ [η1 + ε× ; −εᵀ]`.
#[inline]
pub fn quaternion_rate<T: RealField + Copy>(q: &Vector4<T>, omega: &Vector3<T>) -> Vector4<T> {
    let half = lit::<T>(0.5);
    let eps = q.xyz();
    let eta = q.w;
    let d = (omega * eta + eps.cross(omega)) * half;
    Vector4::new(d.x, d.y, d.z, -eps.dot(omega) * half)
}

/// `C_ps = C2(θ)` from the hinge quaternion `q̂_ps = (ε2, η) = (sin θ/2, cos θ/2)`:
/// `[[1 − 2ε2², 0, −2ηε2], [0, 1, 0], [2ηε2, 0, 1 − 2ε2²]]`.
#[inline]
pub fn hinge_dcm<T: RealField + Copy>(q_ps: &Vector2<T>) -> Matrix3<T> {
    let (s, eta) = (q_ps.x, q_ps.y);
    let two = lit::<T>(2.0);
    let c = T::one() - two * s * s;
    let sn = two * eta * s;
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(c, z, -sn, z, o, z, sn, z, c)
}

/// `q̂̇_ps = ½ [η ; −ε2] θ̇`.
#[inline]
pub fn hinge_quaternion_rate<T: RealField + Copy>(q_ps: &Vector2<T>, theta_dot: T) -> Vector2<T> {
    let half = lit::<T>(0.5);
    Vector2::new(q_ps.y * theta_dot * half, -q_ps.x * theta_dot * half)
}

/// The contact geometry at `r_w` for a sphere of radius `r` (SPEC sections 2 and 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactGeometry<T: RealField + Copy> {
    /// `n = ∇f/‖∇f‖`, from the contact point towards the sphere centre (F_i).
    pub n: Vector3<T>,
    /// `‖∇f‖`.
    pub grad_norm: T,
    /// `(1/‖∇f‖)(1 − n nᵀ) H`, the derivative of `n` along the surface, so `ṅ = dn ṙ_w`
    /// and `Q = r dn`.
    pub dn: Matrix3<T>,
    /// The smallest principal factor `1 + r κ_min` of `1 + Q` on the tangent plane
    /// (`κ` the principal curvatures, negative in hollows); see [`curvature_margin`].
    pub margin: T,
}

/// Why the contact geometry is unusable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GeometryFailure {
    /// `‖∇f‖` vanishes (or is not finite) at the contact point.
    VanishingGradient,
}

impl<T: RealField + Copy> ContactGeometry<T> {
    /// Normal, `dn` and the curvature margin from one surface evaluation.
    #[inline(always)]
    pub fn new(eval: &SurfaceEval<T>, r: T) -> Result<Self, GeometryFailure> {
        let grad_norm = eval.grad.norm();
        // `!(x > tiny)` also catches NaN.
        if !(grad_norm > T::default_epsilon() * T::default_epsilon()) || !grad_norm.is_finite() {
            return Err(GeometryFailure::VanishingGradient);
        }
        let inv = T::one() / grad_norm;
        let n = eval.grad * inv;
        let hn = eval.hessian * n;
        // (1 − n nᵀ) H = H − n (H n)ᵀ since H is symmetric.
        let dn = (eval.hessian - n * hn.transpose()) * inv;
        let margin = curvature_margin(&eval.hessian, &n, &hn, r * inv);
        Ok(ContactGeometry {
            n,
            grad_norm,
            dn,
            margin,
        })
    }

    /// `1 + Q = 1 + r dn`.
    #[inline]
    pub fn one_plus_q(&self, r: T) -> Matrix3<T> {
        Matrix3::identity() + self.dn * r
    }

    /// `ṙ_w = (1 + Q)⁻¹ ṙ_s`, by Cramer's rule on the rows `a_i` of `1 + Q`:
    /// `(1 + Q)⁻¹ b = ((a2×a3) b1 + (a3×a1) b2 + (a1×a2) b3) / (a1·(a2×a3))`.
    /// `None` if the determinant is not positive (it is `(1 + rκ1)(1 + rκ2) > 0` on a
    /// surface that passes the curvature check).
    #[inline(always)]
    pub fn contact_point_rate(&self, r: T, r_s_dot: &Vector3<T>) -> Option<Vector3<T>> {
        let a = self.one_plus_q(r);
        let a1 = a.row(0).transpose();
        let a2 = a.row(1).transpose();
        let a3 = a.row(2).transpose();
        let c23 = a2.cross(&a3);
        let det = a1.dot(&c23);
        if !(det > T::zero()) {
            return None;
        }
        let x = c23 * r_s_dot.x + a3.cross(&a1) * r_s_dot.y + a1.cross(&a2) * r_s_dot.z;
        Some(x * (T::one() / det))
    }
}

/// The smallest eigenvalue of `1 + Q` restricted to the tangent plane, `1 + r κ_min`.
///
/// `K = (r/‖∇f‖) P H P` (`P = 1 − n nᵀ`) is symmetric with eigenvalues `r κ1, r κ2, 0`; in the
/// basis (t1, t2, n) `1 + Q = [[1 + K_t, b], [0, 1]]`, so `(1 + Q)⁻¹` amplifies tangential
/// motion by `1/(1 + r κ_min)`: this is the number that goes to zero when a hollow's radius of
/// curvature shrinks to `r`. From the invariants of `K` (no eigen-solver):
/// `s = tr K = ρ (tr H − nᵀHn)`, `tr K² = ρ² (‖H‖_F² − 2‖Hn‖² + (nᵀHn)²)`,
/// `p = ½ (s² − tr K²) = r² κ1 κ2`, `r κ_min = (s − √(s² − 4p))/2`, with `ρ = r/‖∇f‖`.
#[inline]
pub fn curvature_margin<T: RealField + Copy>(
    hessian: &Matrix3<T>,
    n: &Vector3<T>,
    hn: &Vector3<T>,
    rho: T,
) -> T {
    let (s, disc) = curvature_margin_parts_of(hessian, n, hn, rho);
    margin_of_parts(s, disc)
}

/// [`curvature_margin_parts`] of a full `H`.
#[inline(always)]
pub(crate) fn curvature_margin_parts_of<T: RealField + Copy>(
    hessian: &Matrix3<T>,
    n: &Vector3<T>,
    hn: &Vector3<T>,
    rho: T,
) -> (T, T) {
    curvature_margin_parts(
        hessian.trace(),
        hessian.norm_squared(),
        n.dot(hn),
        hn.norm_squared(),
        rho,
    )
}

/// The two numbers [`curvature_margin`] is made of, from `tr H`, `‖H‖²` (Frobenius), `n·Hn`,
/// `‖Hn‖²` and `ρ`: `s = tr K` and the discriminant
/// `s² − 4p = 2 tr K² − s² = (rκ1 − rκ2)²` (≥ 0 up to rounding; clamped at 0).
#[inline(always)]
pub(crate) fn curvature_margin_parts<T: RealField + Copy>(
    trace: T,
    h_norm2: T,
    nhn: T,
    hn_norm2: T,
    rho: T,
) -> (T, T) {
    let s = rho * (trace - nhn);
    let tr_k2 = rho * rho * (h_norm2 - lit::<T>(2.0) * hn_norm2 + nhn * nhn);
    let disc = (lit::<T>(2.0) * tr_k2 - s * s).max(T::zero());
    (s, disc)
}

/// Whether `1 + r κ_min ≥ threshold` for a height field, from the `x`–`y` block
/// `A = [[a00, a01], [a10, a11]]` of `1 + Q` (its third column is `e3`, so `A`'s eigenvalues are
/// `1 + r κ1` and `1 + r κ2`): both are `≥ t` (the threshold) exactly when the sum and the
/// product of `λ_i − t`, i.e. `(a00 − t) + (a11 − t)` and the characteristic polynomial
/// `det(A − t 1) = (a00 − t)(a11 − t) − a01 a10`, are `≥ 0` (false on NaN). Computed beside
/// `det A`, not after it, so that the check resolves as soon as the determinant does. As
/// [`margin_at_least`], it can differ from comparing the rounded margin only within rounding
/// of the threshold.
#[inline(always)]
pub(crate) fn margin_at_least_of_block<T: RealField + Copy>(
    a00: T,
    a01: T,
    a10: T,
    a11: T,
    threshold: T,
) -> bool {
    let (u, v) = (a00 - threshold, a11 - threshold);
    let zero = T::zero();
    (u + v >= zero) & (u * v - a01 * a10 >= zero)
}

/// What the curvature margin `1 + r κ_min` of an evaluation is computed from, kept so that
/// the square root (and, for a height field, the margin's parts) is taken only when a caller
/// reads the margin ([`MarginInputs::margin`]): the same operations on the same numbers as
/// [`curvature_margin`], so the same margin, bit for bit. For a height field (`H`'s third
/// row and column zero) `[hxx, hxy, hyy, (H n)_x, (H n)_y, ρ]` (`n` is the evaluation's own),
/// else `[s, disc, 0, 0, 0, 0]`, the parts of [`curvature_margin_parts`]. Which of the two
/// is the surface's to say ([`crate::Surface::HEIGHT_FIELD`]): a plain array, not an enum,
/// so that keeping it costs the stores of its numbers and nothing else.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MarginInputs<T>(pub [T; 6]);

impl<T: RealField + Copy> MarginInputs<T> {
    /// A height field's inputs.
    #[inline(always)]
    pub(crate) fn height_field(hxx: T, hxy: T, hyy: T, hn_x: T, hn_y: T, rho: T) -> Self {
        MarginInputs([hxx, hxy, hyy, hn_x, hn_y, rho])
    }

    /// Any surface's: the parts `(s, disc)` themselves.
    #[inline(always)]
    pub(crate) fn parts_of(s: T, disc: T) -> Self {
        let z = T::zero();
        MarginInputs([s, disc, z, z, z, z])
    }

    /// The parts `(s, disc)` of the margin ([`curvature_margin_parts`]), `n` the normal of
    /// the evaluation that kept these inputs, `height_field` its surface's
    /// [`crate::Surface::HEIGHT_FIELD`].
    #[inline(always)]
    pub(crate) fn parts(&self, n: &Vector3<T>, height_field: bool) -> (T, T) {
        let [a, b, c, hn_x, hn_y, rho] = self.0;
        if height_field {
            let (hxx, hxy, hyy) = (a, b, c);
            curvature_margin_parts(
                hxx + hyy,
                hxx * hxx + hxy * hxy + hxy * hxy + hyy * hyy,
                n.x * hn_x + n.y * hn_y,
                hn_x * hn_x + hn_y * hn_y,
                rho,
            )
        } else {
            (a, b)
        }
    }

    /// `1 + r κ_min` ([`curvature_margin`]); arguments as [`MarginInputs::parts`].
    #[inline]
    pub(crate) fn margin(&self, n: &Vector3<T>, height_field: bool) -> T {
        let (s, disc) = self.parts(n, height_field);
        margin_of_parts(s, disc)
    }
}

/// `1 + r κ_min = 1 + (s − √disc)/2` from [`curvature_margin_parts`].
#[inline(always)]
pub(crate) fn margin_of_parts<T: RealField + Copy>(s: T, disc: T) -> T {
    T::one() + (s - disc.sqrt()) * lit::<T>(0.5)
}

/// Whether `1 + (s − √disc)/2 ≥ threshold`, without the square root: with
/// `u = s + 2 (1 − threshold)` that is `u ≥ √disc`, i.e. `u ≥ 0` and `u² ≥ disc` (false on
/// NaN). It can differ from comparing the rounded margin only within rounding of the
/// threshold.
#[inline(always)]
pub(crate) fn margin_at_least<T: RealField + Copy>(s: T, disc: T, threshold: T) -> bool {
    let u = s + lit::<T>(2.0) * (T::one() - threshold);
    u >= T::zero() && u * u >= disc
}

/// `Π` (9×4): `ν = [ṙ_s; ω_s; ω_p] = Π ω̂` with
/// `Π = [[−r n× C_siᵀ, 0], [1, 0], [C_ps, e2]]`.
pub fn pi<T: RealField + Copy>(
    r: T,
    n: &Vector3<T>,
    c_si: &Matrix3<T>,
    c_ps: &Matrix3<T>,
) -> SMatrix<T, 9, 4> {
    let mut p = SMatrix::<T, 9, 4>::zeros();
    let a = -skew(n) * c_si.transpose() * r;
    p.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    p.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&Matrix3::identity());
    p.fixed_view_mut::<3, 3>(6, 0).copy_from(c_ps);
    p[(7, 3)] = T::one();
    p
}

/// `Π̇` (9×4): `[[−r ṅ× C_siᵀ − r n× C_siᵀ ω_s×, 0], [0, 0], [−θ̇ e2× C_ps, 0]]`.
pub fn pi_dot<T: RealField + Copy>(
    r: T,
    n: &Vector3<T>,
    n_dot: &Vector3<T>,
    c_si: &Matrix3<T>,
    c_ps: &Matrix3<T>,
    omega_s: &Vector3<T>,
    theta_dot: T,
) -> SMatrix<T, 9, 4> {
    let mut p = SMatrix::<T, 9, 4>::zeros();
    let ct = c_si.transpose();
    let a = -(skew(n_dot) * ct + skew(n) * ct * skew(omega_s)) * r;
    p.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    let b = -skew(&Vector3::y()) * c_ps * theta_dot;
    p.fixed_view_mut::<3, 3>(6, 0).copy_from(&b);
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The square-root-free checks agree with comparing the margin, away from the threshold:
    /// on a grid of principal curvatures `r κ1, r κ2` and thresholds (`H` diagonal, `n = e3`,
    /// `ρ = 1`, so `K = H`, `s = tr H`, `det(1 + Q) = (1 + h1)(1 + h2)`).
    #[test]
    fn margin_checks_agree_with_the_margin() {
        let grid = [-1.5, -0.9, -0.5, -0.1, 0.0, 0.2, 0.7, 1.3];
        for &h1 in &grid {
            for &h2 in &grid {
                let h = Matrix3::new(h1, 0.0, 0.0, 0.0, h2, 0.0, 0.0, 0.0, 0.0);
                let (n, hn) = (Vector3::z(), Vector3::zeros());
                let margin = curvature_margin(&h, &n, &hn, 1.0);
                assert!((margin - (1.0 + f64::min(h1, h2))).abs() < 1e-15);
                let (s, disc) = curvature_margin_parts_of(&h, &n, &hn, 1.0);
                let (a00, a11) = (1.0 + h1, 1.0 + h2);
                for thr in [0.05, 0.25, 0.45, 0.65] {
                    if (margin - thr).abs() < 1e-9 {
                        continue;
                    }
                    let expected = margin >= thr;
                    assert_eq!(margin_at_least(s, disc, thr), expected, "{h1} {h2} {thr}");
                    assert_eq!(
                        margin_at_least_of_block(a00, 0.0, 0.0, a11, thr),
                        expected,
                        "{h1} {h2} {thr}"
                    );
                    // A rotated block (the same eigenvalues), as a tilted tangent basis gives.
                    let (c, sn) = (0.6, 0.8);
                    let b00 = c * c * a00 + sn * sn * a11;
                    let b11 = sn * sn * a00 + c * c * a11;
                    let b01 = c * sn * (a11 - a00);
                    if (margin - thr).abs() > 1e-6 {
                        assert_eq!(
                            margin_at_least_of_block(b00, b01, b01, b11, thr),
                            expected,
                            "rotated {h1} {h2} {thr}"
                        );
                    }
                }
            }
        }
        assert!(!margin_at_least(f64::NAN, 0.0, 0.1));
        assert!(!margin_at_least_of_block(f64::NAN, 0.0, 0.0, 1.0, 0.1));
        assert!(!margin_at_least_of_block(1.0, f64::NAN, 0.0, 1.0, 0.1));
    }

    #[test]
    fn dcm_matches_its_definition() {
        let q = Vector4::new(0.1, -0.3, 0.5, 0.7).normalize();
        let eps = q.xyz();
        let ex = skew(&eps);
        let c = Matrix3::identity() + ex * ex * 2.0 - ex * (2.0 * q.w);
        assert!((dcm(&q) - c).norm() < 1e-15);
        assert!((dcm(&q) * dcm(&q).transpose() - Matrix3::identity()).norm() < 1e-15);
    }

    #[test]
    fn hinge_dcm_is_c2() {
        let th = 0.7_f64;
        let q = Vector2::new((th / 2.0).sin(), (th / 2.0).cos());
        let c2 = Matrix3::new(
            th.cos(),
            0.0,
            -th.sin(),
            0.0,
            1.0,
            0.0,
            th.sin(),
            0.0,
            th.cos(),
        );
        assert!((hinge_dcm(&q) - c2).norm() < 1e-15);
        let full = dcm(&Vector4::new(0.0, q.x, 0.0, q.y));
        assert!((hinge_dcm(&q) - full).norm() < 1e-15);
    }

    #[test]
    fn quaternion_rate_inverts_s() {
        // ω = S(q) q̇ with S = 2[η1 − ε×, −ε].
        let q = Vector4::new(0.2, 0.1, -0.4, 0.8).normalize();
        let w = Vector3::new(0.3, -1.2, 2.0);
        let qd = quaternion_rate(&q, &w);
        let eps = q.xyz();
        let back = ((Matrix3::identity() * q.w - skew(&eps)) * qd.xyz() - eps * qd.w) * 2.0;
        assert!((back - w).norm() < 1e-14);
    }
}
