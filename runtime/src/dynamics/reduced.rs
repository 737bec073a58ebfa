//! The right-hand side of Eq. 28 as straight-line scalar code (the formulas of the parent
//! module's documentation), specialised to the structure nalgebra's generic products cannot
//! see: `C_ps = C2(θ)` is kept as its two numbers `(cos θ, sin θ)` (its zeros and its unit
//! `e2` row are never multiplied), `e2 ×` is a permutation, `a₃` has no `e2` component; `M̂` and
//! its solve are [`super::mass`]'s.
//!
//! Two sums of the blockwise form are merged: `τ̂_ext[ω] − τ̂_non[ω]` crosses
//! `r n_s × (C_si F − k₁)` once, and `k₃`'s two `c_p ×` terms become
//! `c_p × C_ps (C_si a₁ + g C_si e3)`.
//!
//! **Axial rovers.** When the pendulum's first moment lies on its axis (`c_p = c e3`) and both
//! second moments are diagonal ([`Constants::axial`]: the paper's rover and every rover built
//! from its component table), the code is specialised to that structure (`AXIAL`): the
//! products with the zero entries are left out. IEEE arithmetic cannot drop them on its own
//! (`x · 0` is not `0` for an infinite `x`, `x + 0` not `x` for `x = −0`), but for finite
//! values each left-out term is an exact `±0` added to a sum, so both forms give the same
//! numbers up to the sign of a zero (tested). Any other rover takes the general form.
//!
//! [`Constants::axial`]: super::constants::Constants::axial

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix3, RealField, SVector, Vector3, Vector4};

use super::mass::{mass_matrix, solve, Hinge};
use super::{Dynamics, DynamicsError};
use crate::kinematics::{
    curvature_margin, curvature_margin_parts_of, dcm, lit, margin_at_least,
    margin_at_least_of_block, MarginInputs,
};
use crate::state::STATE_LEN;
use crate::surface::Surface;

/// What one evaluation computes: the derivative and the terms the diagnostics and the
/// contact force need (frames as in [`super::Terms`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reduced<T: RealField + Copy> {
    pub omega_hat_dot: Vector4<T>,
    pub f: T,
    pub n: Vector3<T>,
    pub n_s: Vector3<T>,
    pub n_dot: Vector3<T>,
    pub r_s_dot: Vector3<T>,
    pub r_w_dot: Vector3<T>,
    pub omega_p: Vector3<T>,
    pub a1: Vector3<T>,
    pub a3: Vector3<T>,
    pub force: Vector3<T>,
    pub f_w: Vector3<T>,
    /// What the margin `1 + r κ_min` is computed from ([`MarginInputs::margin`], with the
    /// surface's `HEIGHT_FIELD`).
    pub margin: MarginInputs<T>,
    pub hinge: Hinge<T>,
}

/// `J v` for a 3×3 `J` whose middle input component is zero.
#[inline(always)]
fn mul_xz<T: RealField + Copy>(j: &Matrix3<T>, x: T, z: T) -> Vector3<T> {
    Vector3::new(
        j[(0, 0)] * x + j[(0, 2)] * z,
        j[(1, 0)] * x + j[(1, 2)] * z,
        j[(2, 0)] * x + j[(2, 2)] * z,
    )
}

/// `J v`; `J` diagonal when `AXIAL`.
#[inline(always)]
fn j_mul<T: RealField + Copy, const AXIAL: bool>(j: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    if AXIAL {
        Vector3::new(j[(0, 0)] * v.x, j[(1, 1)] * v.y, j[(2, 2)] * v.z)
    } else {
        j * v
    }
}

/// Eq. 28 at `y` into `dydt`, with the terms of [`Reduced`], for the rover's structure
/// ([`Constants::axial`] picks the specialised form, inlined; the general form is a call).
/// With `CHECK_CURVATURE`, the conditioning `1 + r κ_min` of `1 + Q` is checked against the
/// threshold without its square root (for a height field from the `x`–`y` block of `1 + Q`,
/// [`margin_at_least_of_block`]; else [`margin_at_least`]), and what it is computed from is kept
/// in [`Reduced::margin`], so that only a caller that reads the margin takes the square root;
/// without, only the sign of `det(1 + Q)` is checked (a trial stage, whose step end is
/// checked; `margin` is then NaN). `dydt` is written only on success.
///
/// [`Constants::axial`]: super::constants::Constants::axial
#[inline(always)]
pub(crate) fn evaluate<T: RealField + Copy, S: Surface<T>, const CHECK_CURVATURE: bool>(
    dynamics: &Dynamics<T, S>,
    y: &SVector<T, STATE_LEN>,
    dydt: &mut SVector<T, STATE_LEN>,
) -> Result<Reduced<T>, DynamicsError<T>> {
    if dynamics.constants.axial {
        evaluate_as::<T, S, CHECK_CURVATURE, true>(dynamics, y, dydt)
    } else {
        evaluate_general::<T, S, CHECK_CURVATURE>(dynamics, y, dydt)
    }
}

/// [`evaluate`] for a rover that is not axial (out of line: it is not the common case).
#[inline(never)]
fn evaluate_general<T: RealField + Copy, S: Surface<T>, const CHECK_CURVATURE: bool>(
    dynamics: &Dynamics<T, S>,
    y: &SVector<T, STATE_LEN>,
    dydt: &mut SVector<T, STATE_LEN>,
) -> Result<Reduced<T>, DynamicsError<T>> {
    evaluate_as::<T, S, CHECK_CURVATURE, false>(dynamics, y, dydt)
}

/// [`evaluate`] in the general (`AXIAL = false`) or the axial form.
#[inline(always)]
pub(crate) fn evaluate_as<
    T: RealField + Copy,
    S: Surface<T>,
    const CHECK_CURVATURE: bool,
    const AXIAL: bool,
>(
    dynamics: &Dynamics<T, S>,
    y: &SVector<T, STATE_LEN>,
    dydt: &mut SVector<T, STATE_LEN>,
) -> Result<Reduced<T>, DynamicsError<T>> {
    let p = dynamics.rover.params();
    let k = &dynamics.constants;
    let env = &dynamics.env;
    let (r, m, g) = (p.r, k.m, env.g);
    let half = lit::<T>(0.5);
    let r_w = Vector3::new(y[3], y[4], y[5]);

    // Surface and contact geometry (SPEC 2 and 3); for a height field `∂f/∂z = 1` and `H`'s
    // third row and column are zero (`Surface::HEIGHT_FIELD`: those entries are not read).
    let hf = S::HEIGHT_FIELD;
    let eval = dynamics.surface.eval_prepared(&dynamics.prepared, &r_w);
    // The state's other components are read after the surface's call (fewer values live
    // across a libm call in the kernel).
    let q = Vector4::new(y[6], y[7], y[8], y[9]);
    let (eps2, eta) = (y[10], y[11]);
    let omega = Vector3::new(y[12], y[13], y[14]);
    let theta_dot = y[15];
    let (gx, gy) = (eval.grad.x, eval.grad.y);
    let grad_norm2 = if hf {
        gx * gx + gy * gy + T::one()
    } else {
        eval.grad.norm_squared()
    };
    // `‖∇f‖ > ε²` and finite, checked on `‖∇f‖²` (`> ε⁴`), so that the check does not wait for
    // the square root; `!(x > tiny)` also catches NaN.
    let tiny = T::default_epsilon() * T::default_epsilon();
    if !(grad_norm2 > tiny * tiny) || !grad_norm2.is_finite() {
        return Err(DynamicsError::bad_gradient(grad_norm2.sqrt(), &r_w));
    }
    let grad_norm = grad_norm2.sqrt();
    let inv = T::one() / grad_norm;
    let h = &eval.hessian;
    let (n, hn) = if hf {
        let n = Vector3::new(gx * inv, gy * inv, inv);
        let (hxx, hxy, hyy) = (h[(0, 0)], h[(0, 1)], h[(1, 1)]);
        let hn = Vector3::new(hxx * n.x + hxy * n.y, hxy * n.x + hyy * n.y, T::zero());
        (n, hn)
    } else {
        let n = eval.grad * inv;
        (n, h * n)
    };
    let rho = r * inv;
    let too_curved = || DynamicsError::TooCurved {
        r,
        x: r_w.x,
        y: r_w.y,
        z: r_w.z,
        margin: curvature_margin(h, &n, &hn, rho),
        threshold: dynamics.curvature_threshold,
    };
    // The margin's inputs (its square root only where a caller reads it) and, for a surface
    // that is not a height field, its check without the square root (false on NaN), tested
    // with `det(1 + Q) > 0` below (the same error); a height field's from `det(1 + Q)` itself.
    let (margin, margin_ok) = if !CHECK_CURVATURE {
        let nan = T::zero() / T::zero();
        (MarginInputs::parts_of(nan, nan), true)
    } else if hf {
        let (hxx, hxy, hyy) = (h[(0, 0)], h[(0, 1)], h[(1, 1)]);
        (
            MarginInputs::height_field(hxx, hxy, hyy, hn.x, hn.y, rho),
            true,
        )
    } else {
        let (s, disc) = curvature_margin_parts_of(h, &n, &hn, rho);
        let ok = margin_at_least(s, disc, dynamics.curvature_threshold);
        (MarginInputs::parts_of(s, disc), ok)
    };
    // ṙ_s = r (C_siᵀ ω_s) × n.
    let c_si = dcm(&q);
    let omega_i = c_si.tr_mul(&omega);
    let r_s_dot = omega_i.cross(&n) * r;
    // ṙ_w = (1 + Q)⁻¹ ṙ_s, 1 + Q = 1 + r (1/‖∇f‖)(1 − n nᵀ) H = 1 + ρ (H − n (H n)ᵀ).
    let r_w_dot = if hf {
        // The third column of 1 + Q is e3: a 2×2 solve for x, y, then z by substitution.
        let (hxx, hxy, hyy) = (h[(0, 0)], h[(0, 1)], h[(1, 1)]);
        let a00 = T::one() + rho * (hxx - n.x * hn.x);
        let a01 = rho * (hxy - n.x * hn.y);
        let a10 = rho * (hxy - n.y * hn.x);
        let a11 = T::one() + rho * (hyy - n.y * hn.y);
        let rnz = rho * n.z;
        let det = a00 * a11 - a01 * a10;
        // The margin's check from the block's characteristic polynomial at the threshold, in
        // parallel with `det` (`margin_ok` is true here).
        let curved_ok = !CHECK_CURVATURE
            || margin_at_least_of_block(a00, a01, a10, a11, dynamics.curvature_threshold);
        if !(margin_ok & curved_ok & (det > T::zero())) {
            return Err(too_curved());
        }
        let d_inv = T::one() / det;
        let wx = (a11 * r_s_dot.x - a01 * r_s_dot.y) * d_inv;
        let wy = (a00 * r_s_dot.y - a10 * r_s_dot.x) * d_inv;
        // Row 3: −ρ n_z (hn_x w_x + hn_y w_y) + w_z = ṙ_s,z.
        Vector3::new(wx, wy, r_s_dot.z + rnz * (hn.x * wx + hn.y * wy))
    } else {
        // Cramer's rule on the rows of 1 + Q.
        let a = Matrix3::identity() + (h - n * hn.transpose()) * rho;
        let a1r = a.row(0).transpose();
        let a2r = a.row(1).transpose();
        let a3r = a.row(2).transpose();
        let c23 = a2r.cross(&a3r);
        let det = a1r.dot(&c23);
        if !(margin_ok & (det > T::zero())) {
            return Err(too_curved());
        }
        (c23 * r_s_dot.x + a3r.cross(&a1r) * r_s_dot.y + a1r.cross(&a2r) * r_s_dot.z)
            * (T::one() / det)
    };
    // r_s = r_w + r n, so ṅ = (ṙ_s − ṙ_w)/r (= (1/‖∇f‖)(1 − n nᵀ) H ṙ_w, SPEC 3).
    let n_dot = (r_s_dot - r_w_dot) * k.inv_r;

    // Attitudes and rates in F_s and F_p.
    let hinge = Hinge::new(eps2, eta);
    let n_s = c_si * n;
    let w_p0 = hinge.rotate(&omega); // C_ps ω_s
    let omega_p = Vector3::new(w_p0.x, w_p0.y + theta_dot, w_p0.z);
    // Π̇ ω̂ = [a₁; 0; a₃]: a₁ = −r ṅ × (C_siᵀ ω_s), a₃ = −θ̇ e2 × (C_ps ω_s) = θ̇ (−w3, 0, w1).
    let a1 = omega_i.cross(&n_dot) * r;
    let (a3x, a3z) = (-theta_dot * w_p0.z, theta_dot * w_p0.x);

    // k = M Π̇ ω̂ + h (blocks k₁ in F_s, k₂, k₃), with z = C_si (a₁ + g e3) shared by both.
    let c_p = &p.c_p;
    let jp = &p.j_p;
    let up_s = Vector3::new(c_si[(0, 2)], c_si[(1, 2)], c_si[(2, 2)]); // C_si e3
    let z = c_si * a1 + up_s * g;
    let zp = hinge.rotate(&z);
    let wjw = omega_p.cross(&j_mul::<T, AXIAL>(jp, &omega_p));
    let (inner, k3) = if AXIAL {
        // c_p = (0, 0, c): ω_p × c_p = c (ω_p2, −ω_p1, 0), c_p × a₃ = (0, c a₃1, 0).
        let cz = c_p.z;
        let (ux, uy) = (omega_p.y * cz, -(omega_p.x * cz));
        let inner = Vector3::new(
            -(omega_p.z * uy),
            omega_p.z * ux - cz * a3x,
            omega_p.x * uy - omega_p.y * ux,
        );
        // c_p × (C_ps z) = c (−zp2, zp1, 0); J_p a₃ = (J_p,11 a₃1, 0, J_p,33 a₃3).
        let k3 = Vector3::new(
            jp[(0, 0)] * a3x - cz * zp.y + wjw.x,
            cz * zp.x + wjw.y,
            jp[(2, 2)] * a3z + wjw.z,
        );
        (inner, k3)
    } else {
        let cp_x_a3 = Vector3::new(c_p.y * a3z, c_p.z * a3x - c_p.x * a3z, -c_p.y * a3x);
        let inner = omega_p.cross(&omega_p.cross(c_p)) - cp_x_a3;
        let k3 = c_p.cross(&zp) + mul_xz(jp, a3x, a3z) + wjw;
        (inner, k3)
    };
    let k1_s = z * m + hinge.rotate_back(&inner);
    let k2 = omega.cross(&j_mul::<T, AXIAL>(&p.j_s, &omega));

    // F = −b_r ṙ_s + f_w (f_w = ½ ρ A C_d ‖v_rel‖ v_rel); b = τ̂_ext − τ̂_non.
    let v_rel = env.wind - r_s_dot;
    let f_w = v_rel * (k.drag * v_rel.norm());
    let force = f_w - r_s_dot * p.b_r;
    let c_si_f = c_si * force;
    let b_w = n_s.cross(&(c_si_f - k1_s)) * r
        - n_s * (p.b_s * n_s.dot(&omega))
        - k2
        - hinge.rotate_back(&k3);
    // τ̂_ext[θ] = τ_m − b_p θ̇ (the hinge pair cancels in the ω rows, module documentation).
    let b = Vector4::new(
        b_w.x,
        b_w.y,
        b_w.z,
        dynamics.motor_torque - p.b_p * theta_dot - k3.y,
    );

    let mm = mass_matrix::<T, AXIAL>(p, k, &n_s, &hinge);
    let omega_hat_dot = solve(&mm, k.inv_jp22, &b).ok_or(DynamicsError::MassMatrix {
        x: r_w.x,
        y: r_w.y,
        z: r_w.z,
    })?;

    // dydt = [ṙ_s; ṙ_w; Γ(q_si) ω_s; ½[η; −ε2] θ̇; ω̂̇].
    let eps = q.xyz();
    let q_dot = (omega * q.w + eps.cross(&omega)) * half;
    dydt[0] = r_s_dot.x;
    dydt[1] = r_s_dot.y;
    dydt[2] = r_s_dot.z;
    dydt[3] = r_w_dot.x;
    dydt[4] = r_w_dot.y;
    dydt[5] = r_w_dot.z;
    dydt[6] = q_dot.x;
    dydt[7] = q_dot.y;
    dydt[8] = q_dot.z;
    dydt[9] = -eps.dot(&omega) * half;
    dydt[10] = eta * theta_dot * half;
    dydt[11] = -eps2 * theta_dot * half;
    dydt[12] = omega_hat_dot.x;
    dydt[13] = omega_hat_dot.y;
    dydt[14] = omega_hat_dot.z;
    dydt[15] = omega_hat_dot.w;

    Ok(Reduced {
        omega_hat_dot,
        f: eval.f,
        n,
        n_s,
        n_dot,
        r_s_dot,
        r_w_dot,
        omega_p,
        a1,
        a3: Vector3::new(a3x, T::zero(), a3z),
        force,
        f_w,
        margin,
        hinge,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::Environment;
    use crate::rover::{Components, Rover};
    use crate::surface::SurfaceEval;

    /// `f = z − (x² + x y − y²)/8`: a saddle with all of `H`'s `x`–`y` entries non-zero.
    #[derive(Clone, Copy, Debug)]
    struct Saddle;

    impl Surface<f64> for Saddle {
        fn eval(&self, p: &Vector3<f64>) -> SurfaceEval<f64> {
            let (x, y) = (p.x, p.y);
            SurfaceEval {
                f: self.value(p),
                grad: Vector3::new(-(2.0 * x + y) / 8.0, -(x - 2.0 * y) / 8.0, 1.0),
                hessian: Matrix3::new(-0.25, -0.125, 0.0, -0.125, 0.25, 0.0, 0.0, 0.0, 0.0),
            }
        }
        fn value(&self, p: &Vector3<f64>) -> f64 {
            p.z - (p.x * p.x + p.x * p.y - p.y * p.y) / 8.0
        }
    }

    /// [`Saddle`] declared as the height field it is.
    #[derive(Clone, Copy, Debug)]
    struct HeightSaddle;

    impl Surface<f64> for HeightSaddle {
        const HEIGHT_FIELD: bool = true;
        fn eval(&self, p: &Vector3<f64>) -> SurfaceEval<f64> {
            Saddle.eval(p)
        }
        fn value(&self, p: &Vector3<f64>) -> f64 {
            Saddle.value(p)
        }
    }

    /// A deterministic state generator (xorshift64*), uniform in [lo, hi).
    fn uniform(seed: &mut u64, lo: f64, hi: f64) -> f64 {
        *seed ^= *seed >> 12;
        *seed ^= *seed << 25;
        *seed ^= *seed >> 27;
        let v = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        lo + (hi - lo) * (v as f64 / (1u64 << 53) as f64)
    }

    /// The paper's rover is axial, a tilted pendulum is not; at random states the axial
    /// form gives the general form's numbers exactly (only the sign of a zero may differ,
    /// which `==` does not see).
    #[test]
    fn axial_form_equals_the_general_form() {
        let rover = Rover::from_components(&Components::paper()).expect("Table 2 is valid");
        let d = Dynamics::new(Saddle, rover, Environment::paper(1.0)).expect("valid");
        assert!(d.constants.axial);
        let mut tilted = *rover.params();
        tilted.c_p.x = 0.01;
        let t = Dynamics::new(Saddle, Rover::new(tilted).unwrap(), Environment::paper(1.0));
        assert!(!t.unwrap().constants.axial);
        let mut inertia = *rover.params();
        inertia.j_p[(0, 2)] = 0.01;
        inertia.j_p[(2, 0)] = 0.01;
        let i = Dynamics::new(
            Saddle,
            Rover::new(inertia).unwrap(),
            Environment::paper(1.0),
        );
        assert!(!i.unwrap().constants.axial);

        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..500 {
            let mut y = SVector::<f64, STATE_LEN>::zeros();
            let (x, yy) = (uniform(&mut seed, -2.0, 2.0), uniform(&mut seed, -2.0, 2.0));
            let r_w = Vector3::new(x, yy, (x * x + x * yy - yy * yy) / 8.0);
            let e = Saddle.eval(&r_w);
            let r_s = r_w + e.grad.normalize() * rover.params().r;
            let q = Vector4::from_fn(|_, _| uniform(&mut seed, -1.0, 1.0)).normalize();
            let th: f64 = uniform(&mut seed, -3.0, 3.0);
            for i in 0..3 {
                y[i] = r_s[i];
                y[3 + i] = r_w[i];
                y[12 + i] = uniform(&mut seed, -8.0, 8.0);
            }
            for i in 0..4 {
                y[6 + i] = q[i];
            }
            y[10] = (th / 2.0).sin();
            y[11] = (th / 2.0).cos();
            y[15] = uniform(&mut seed, -5.0, 5.0);
            let (mut axial, mut general) = (SVector::zeros(), SVector::zeros());
            let ka = evaluate_as::<f64, Saddle, true, true>(&d, &y, &mut axial).unwrap();
            let kg = evaluate_as::<f64, Saddle, true, false>(&d, &y, &mut general).unwrap();
            assert_eq!(axial, general, "at {y}");
            assert_eq!(ka.force, kg.force);
            assert_eq!(ka.a1, kg.a1);
            // The height-field form of the contact geometry: the same to rounding.
            let hd = Dynamics::new(HeightSaddle, rover, Environment::paper(1.0)).unwrap();
            let mut height = SVector::zeros();
            let kh = evaluate_as::<f64, HeightSaddle, true, true>(&hd, &y, &mut height).unwrap();
            let rel = (height - general).norm() / general.norm();
            assert!(rel < 1e-14, "height field {height} vs {general}: {rel:e}");
            let (mh, mg) = (
                kh.margin.margin(&kh.n, true),
                kg.margin.margin(&kg.n, false),
            );
            assert!((mh - mg).abs() < 1e-14 * mg.abs());
            // The kept inputs give the margin of the full formula, bit for bit.
            let inv = 1.0 / e.grad.norm_squared().sqrt();
            let (n, r) = (e.grad * inv, rover.params().r);
            assert_eq!(
                mg,
                curvature_margin(&e.hessian, &n, &(e.hessian * n), r * inv)
            );
            assert!((kh.r_w_dot - kg.r_w_dot).norm() < 1e-14 * kg.r_w_dot.norm());
        }
    }
}
