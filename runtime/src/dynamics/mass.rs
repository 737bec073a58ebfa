//! `M̂` of Eq. 28 and its solve, specialised to the structure nalgebra's generic products
//! cannot see: `C_ps = C2(θ)` is kept as its two numbers `(cos θ, sin θ)` ([`Hinge`]), `M̂` is
//! symmetric (ten entries, [`MassMatrix`]) and its `θθ` entry `J_p,22` is a constant, so the
//! `L D Lᵀ` factorisation ([`solve`]) takes the `θ` pivot first (its reciprocal is off the
//! dependency chain). For an axial rover ([`Constants::axial`]) the products with `J`'s zero
//! entries are left out (see [`super::reduced`]).

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, Vector3, Vector4};

use super::constants::Constants;
use crate::kinematics::lit;
use crate::rover::RoverParams;

/// `C_ps = C2(θ)` as `(c, s) = (1 − 2ε2², 2ηε2)`: `C_ps v = (c v1 − s v3, v2, s v1 + c v3)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hinge<T> {
    pub c: T,
    pub s: T,
}

impl<T: RealField + Copy> Hinge<T> {
    /// From the hinge quaternion `(ε2, η)`.
    #[inline(always)]
    pub fn new(eps2: T, eta: T) -> Self {
        let two = lit::<T>(2.0);
        Hinge {
            c: T::one() - two * eps2 * eps2,
            s: two * eta * eps2,
        }
    }
    /// `C_ps v`.
    #[inline(always)]
    pub fn rotate(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.c * v.x - self.s * v.z,
            v.y,
            self.s * v.x + self.c * v.z,
        )
    }
    /// `C_psᵀ v`.
    #[inline(always)]
    pub fn rotate_back(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.c * v.x + self.s * v.z,
            v.y,
            self.c * v.z - self.s * v.x,
        )
    }
}

/// The ten distinct entries of the symmetric `M̂`: `m11` = `[00, 01, 02, 11, 12, 22]` of the
/// `ω` block, `m12` its `ω θ` column; the `θ θ` entry is `J_p,22`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct MassMatrix<T> {
    pub m11: [T; 6],
    pub m12: Vector3<T>,
}

/// `M̂ = Πᵀ M Π` (parent module documentation), from `n_s = C_si n` and `C_ps`.
///
/// `J_ps = C_psᵀ J_p C_ps` only mixes the 1 and 3 axes. With `v = r c_s` (`c_s = C_psᵀ c_p`),
/// `d = n_s·v` and `u = m r² n_s`, the `ω ω` block
/// `m r² (1 − n_s n_sᵀ) + J_s + J_ps − r (c_s n_sᵀ + n_s c_sᵀ − 2 (n_s·c_s) 1)` has the
/// diagonal `m r² + J_s,ii + J_ps,ii + 2d − n_i (u_i + 2 v_i)` and the off-diagonal
/// `J_s,ij + J_ps,ij − (n_j (u_i + v_i) + n_i v_j)`; the `ω θ` column
/// `J_ps e2 − r n_s × (c_s × e2)` is `J_ps e2 − n_2 v + d e2`.
#[inline(always)]
pub(crate) fn mass_matrix<T: RealField + Copy, const AXIAL: bool>(
    p: &RoverParams<T>,
    k: &Constants<T>,
    n_s: &Vector3<T>,
    hinge: &Hinge<T>,
) -> MassMatrix<T> {
    let (c, s) = (hinge.c, hinge.s);
    let jp = &p.j_p;
    let js = &p.j_s;
    let (jxx, jzz) = (jp[(0, 0)], jp[(2, 2)]);
    let (nx, ny, nz) = (n_s.x, n_s.y, n_s.z);
    // J_ps = C_psᵀ J_p C_ps, columns of C_ps: (c, 0, s), e2, (−s, 0, c).
    let (cc, ss, cs) = (c * c, s * s, c * s);
    if AXIAL {
        // J_p = diag, J_s = diag, r c_p = (0, 0, ρ): v = C_psᵀ r c_p = (s ρ, 0, c ρ).
        let jps00 = cc * jxx + ss * jzz;
        let jps22 = ss * jxx + cc * jzz;
        let jps02 = cs * (jzz - jxx);
        let rc = k.rc_p.z;
        let (vx, vz) = (s * rc, c * rc);
        let d = nx * vx + nz * vz;
        let d2 = d + d;
        let (ux, uy, uz) = (nx * k.mr2, ny * k.mr2, nz * k.mr2);
        let (uvx, uvz) = (ux + vx, uz + vz);
        let w00 = k.diag.x + jps00 + d2 - nx * (uvx + vx);
        let w11 = k.diag.y + d2 - ny * uy;
        let w22 = k.diag.z + jps22 + d2 - nz * (uvz + vz);
        let w01 = -(ny * uvx);
        let w02 = jps02 - (nz * uvx + nx * vz);
        let w12 = -(nz * uy + ny * vz);
        return MassMatrix {
            m11: [w00, w01, w02, w11, w12, w22],
            m12: Vector3::new(-(ny * vx), jp[(1, 1)] + d, -(ny * vz)),
        };
    }
    let (jxy, jxz, jyz) = (jp[(0, 1)], jp[(0, 2)], jp[(1, 2)]);
    let cs_xz = (cs + cs) * jxz;
    let jps00 = cc * jxx + cs_xz + ss * jzz;
    let jps22 = ss * jxx - cs_xz + cc * jzz;
    let jps02 = cs * (jzz - jxx) + (cc - ss) * jxz;
    let jps01 = c * jxy + s * jyz;
    let jps12 = c * jyz - s * jxy;
    let v = hinge.rotate_back(&k.rc_p);
    let d = n_s.dot(&v);
    let d2 = d + d;
    let u = n_s * k.mr2;
    let uv = u + v;
    let t = uv + v;
    let w00 = k.diag.x + jps00 + d2 - nx * t.x;
    let w11 = k.diag.y + d2 - ny * t.y;
    let w22 = k.diag.z + jps22 + d2 - nz * t.z;
    let w01 = js[(0, 1)] + jps01 - (ny * uv.x + nx * v.y);
    let w02 = js[(0, 2)] + jps02 - (nz * uv.x + nx * v.z);
    let w12 = js[(1, 2)] + jps12 - (nz * uv.y + ny * v.z);
    let col = Vector3::new(
        jps01 - ny * v.x,
        jp[(1, 1)] + d - ny * v.y,
        jps12 - ny * v.z,
    );
    MassMatrix {
        m11: [w00, w01, w02, w11, w12, w22],
        m12: col,
    }
}

/// Solves `M̂ x = b` by `L D Lᵀ` in the order (θ, ω1, ω2, ω3), the `θ θ` pivot's reciprocal
/// `d0i = 1/J_p,22` given (positive: `J_p` is positive definite); `None` if another pivot is
/// not positive (or NaN), i.e. `M̂` is not positive definite.
#[inline(always)]
pub(crate) fn solve<T: RealField + Copy>(
    mm: &MassMatrix<T>,
    d0i: T,
    b: &Vector4<T>,
) -> Option<Vector4<T>> {
    // Pivot 0 (θ): D0 = J_p,22, L_i0 = m12_i / D0; the Schur complement S = m11 − m12 m12ᵀ/D0.
    let u = mm.m12;
    let l = u * d0i; // L_10, L_20, L_30
    let a = &mm.m11;
    let s00 = a[0] - l.x * u.x;
    let s01 = a[1] - l.x * u.y;
    let s02 = a[2] - l.x * u.z;
    let s11 = a[3] - l.y * u.y;
    let s12 = a[4] - l.y * u.z;
    let s22 = a[5] - l.z * u.z;
    // 3×3 L D Lᵀ of S.
    if !(s00 > T::zero()) {
        return None;
    }
    let d1i = T::one() / s00;
    let l21 = s01 * d1i;
    let l31 = s02 * d1i;
    let d2 = s11 - l21 * s01;
    if !(d2 > T::zero()) {
        return None;
    }
    let d2i = T::one() / d2;
    let t12 = s12 - l31 * s01;
    let l32 = t12 * d2i;
    let d3 = s22 - l31 * s02 - l32 * t12;
    if !(d3 > T::zero()) {
        return None;
    }
    let d3i = T::one() / d3;
    // Forward: z0 = b_θ, z_i = b_i − L_i0 z0 − …; then D⁻¹; then back.
    let z0 = b.w;
    let z1 = b.x - l.x * z0;
    let z2 = b.y - l.y * z0 - l21 * z1;
    let z3 = b.z - l.z * z0 - l31 * z1 - l32 * z2;
    let x3 = z3 * d3i;
    let x2 = z2 * d2i - l32 * x3;
    let x1 = z1 * d1i - l21 * x2 - l31 * x3;
    let x0 = z0 * d0i - l.x * x1 - l.y * x2 - l.z * x3;
    Some(Vector4::new(x1, x2, x3, x0))
}
