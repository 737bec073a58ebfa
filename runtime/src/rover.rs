//! The rover's parameters (SPEC section 6): either derived from the paper's component table
//! (Table 2) or given directly, and validated with the offending field's name.

use nalgebra::{Matrix3, RealField, Vector3};

use crate::kinematics::lit;

/// A rejected parameter: which one, and why. Field names are the scenario-file keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("invalid parameter `{field}`: {reason}")]
pub struct ParamError {
    /// The parameter's name (`m_s`, `j_p`, `air_density`, …).
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: &'static str,
}

/// The rigid-body and damping parameters the equations of motion use (SPEC sections 4 and 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoverParams<T: RealField + Copy> {
    /// Sphere radius `r` (m).
    pub r: T,
    /// Mass of the sphere (shell, central rod, annulus) `m_S` (kg).
    pub m_s: T,
    /// Mass of the pendulum (rod and payload) `m_P` (kg).
    pub m_p: T,
    /// First moment of the pendulum about the pivot (the sphere centre), in F_p (kg m).
    pub c_p: Vector3<T>,
    /// Second moment of the sphere about its centre, in F_s (kg m²).
    pub j_s: Matrix3<T>,
    /// Second moment of the pendulum about the pivot, in F_p (kg m²).
    pub j_p: Matrix3<T>,
    /// Translational rolling damping `b_r` (kg/s acting on `ṙ_s`).
    pub b_r: T,
    /// Spin damping `b_s` about the normal (kg m²/s).
    pub b_s: T,
    /// Generator (hinge) damping `b_p` (kg m²/s).
    pub b_p: T,
}

/// A validated rover: every mass and the radius positive, inertias symmetric positive
/// definite, damping non-negative, everything finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rover<T: RealField + Copy> {
    params: RoverParams<T>,
}

impl<T: RealField + Copy> Rover<T> {
    /// Validates `params`; the error names the first offending field.
    pub fn new(params: RoverParams<T>) -> Result<Self, ParamError> {
        positive("r", params.r)?;
        positive("m_s", params.m_s)?;
        positive("m_p", params.m_p)?;
        for i in 0..3 {
            if !params.c_p[i].is_finite() {
                return Err(ParamError {
                    field: "c_p",
                    reason: "must be finite",
                });
            }
        }
        positive_definite("j_s", &params.j_s)?;
        positive_definite("j_p", &params.j_p)?;
        non_negative("b_r", params.b_r)?;
        non_negative("b_s", params.b_s)?;
        non_negative("b_p", params.b_p)?;
        Ok(Rover { params })
    }

    /// Derives the parameters from the component table and validates them.
    pub fn from_components(components: &Components<T>) -> Result<Self, ParamError> {
        Rover::new(components.derive()?)
    }

    /// The validated parameters.
    #[inline]
    pub fn params(&self) -> &RoverParams<T> {
        &self.params
    }

    /// Total mass `m = m_S + m_P`.
    #[inline]
    pub fn total_mass(&self) -> T {
        self.params.m_s + self.params.m_p
    }
}

/// The paper's component table (Table 2), from which [`RoverParams`] are derived.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Components<T: RealField + Copy> {
    /// Mass of the inflated sphere `m_IS` (kg).
    pub m_is: T,
    /// Mass of the central rod `m_CR` (kg).
    pub m_cr: T,
    /// Mass of the spherical annulus `m_SA` (kg); 0 removes the annulus.
    pub m_sa: T,
    /// Mass of the pendulum rod `m_PR` (kg).
    pub m_pr: T,
    /// Mass of the payload `m_PA` (kg).
    pub m_pa: T,
    /// Length of the pendulum rod `ℓ_PR` (m).
    pub l_pr: T,
    /// Length of the central rod `ℓ_CR` (m).
    pub l_cr: T,
    /// Width of the pendulum rod `w_PR` (m).
    pub w_pr: T,
    /// Width of the central rod `w_CR` (m).
    pub w_cr: T,
    /// Width of the spherical annulus `w_SA` (m), used as its `h_SA`.
    pub w_sa: T,
    /// Height of the payload `h_P` (m).
    pub h_p: T,
    /// Radius of the inflated sphere `r` (m).
    pub r: T,
    /// Rolling damping `b_r`.
    pub b_r: T,
    /// Spin damping `b_s` (the paper: `r² b_r`).
    pub b_s: T,
    /// Generator damping `b_p`.
    pub b_p: T,
}

impl<T: RealField + Copy> Components<T> {
    /// Table 2 of the paper.
    pub fn paper() -> Self {
        let r = lit(1.0);
        let b_r = lit(3.5);
        Components {
            m_is: lit(5.0),
            m_cr: lit(5.0),
            m_sa: lit(5.0),
            m_pr: lit(1.0),
            m_pa: lit(10.0),
            l_pr: lit(0.9),
            l_cr: lit(1.0),
            w_pr: lit(0.025),
            w_cr: lit(0.025),
            w_sa: lit(0.2),
            h_p: lit(0.1),
            r,
            b_r,
            b_s: r * r * b_r,
            b_p: lit(1.5),
        }
    }

    /// The derived masses, first moment and inertias (SPEC section 6):
    /// `c_p = −ℓ_PR (½ m_PR + m_PA) e3`, `J_s = J_IS + J_CR + J_SA`, `J_p = J_PR + J_PA` with
    /// `J_IS = ⅔ m r² 1`, `J_SA = diag(m(3r² + 2h²)/6, m r², m(3r² + 2h²)/6)`,
    /// `J_CR = diag(m(ℓ² + w²)/12, m w²/4, m(ℓ² + w²)/12)`,
    /// `J_PR = diag(m(4ℓ² + w²)/12, m(4ℓ² + w²)/12, m w²/2)`,
    /// `J_PA = diag(m(h² + 6ℓ²)/6, m(h² + 6ℓ²)/6, m h²/6)`.
    /// Component masses may be 0 (no annulus); lengths must be positive.
    pub fn derive(&self) -> Result<RoverParams<T>, ParamError> {
        let c = self;
        for (field, v) in [
            ("m_is", c.m_is),
            ("m_cr", c.m_cr),
            ("m_sa", c.m_sa),
            ("m_pr", c.m_pr),
            ("m_pa", c.m_pa),
        ] {
            non_negative(field, v)?;
        }
        for (field, v) in [
            ("l_pr", c.l_pr),
            ("l_cr", c.l_cr),
            ("w_pr", c.w_pr),
            ("w_cr", c.w_cr),
            ("w_sa", c.w_sa),
            ("h_p", c.h_p),
            ("r", c.r),
        ] {
            positive(field, v)?;
        }
        let (two, three, four, six, twelve) = (
            lit::<T>(2.0),
            lit::<T>(3.0),
            lit::<T>(4.0),
            lit::<T>(6.0),
            lit::<T>(12.0),
        );
        let half = lit::<T>(0.5);
        let r2 = c.r * c.r;
        let j_is = Matrix3::identity() * (two / three * c.m_is * r2);
        let hs = c.w_sa;
        let sa_t = c.m_sa * (three * r2 + two * hs * hs) / six;
        let j_sa = Matrix3::from_diagonal(&Vector3::new(sa_t, c.m_sa * r2, sa_t));
        let cr_t = c.m_cr * (c.l_cr * c.l_cr + c.w_cr * c.w_cr) / twelve;
        let j_cr =
            Matrix3::from_diagonal(&Vector3::new(cr_t, c.m_cr * c.w_cr * c.w_cr / four, cr_t));
        let pr_t = c.m_pr * (four * c.l_pr * c.l_pr + c.w_pr * c.w_pr) / twelve;
        let j_pr =
            Matrix3::from_diagonal(&Vector3::new(pr_t, pr_t, c.m_pr * c.w_pr * c.w_pr * half));
        let pa_t = c.m_pa * (c.h_p * c.h_p + six * c.l_pr * c.l_pr) / six;
        let j_pa = Matrix3::from_diagonal(&Vector3::new(pa_t, pa_t, c.m_pa * c.h_p * c.h_p / six));
        Ok(RoverParams {
            r: c.r,
            m_s: c.m_is + c.m_cr + c.m_sa,
            m_p: c.m_pr + c.m_pa,
            c_p: Vector3::new(T::zero(), T::zero(), -c.l_pr * (half * c.m_pr + c.m_pa)),
            j_s: j_is + j_cr + j_sa,
            j_p: j_pr + j_pa,
            b_r: c.b_r,
            b_s: c.b_s,
            b_p: c.b_p,
        })
    }
}

pub(crate) fn positive<T: RealField + Copy>(field: &'static str, v: T) -> Result<(), ParamError> {
    if v > T::zero() && v.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            reason: "must be positive and finite",
        })
    }
}

pub(crate) fn non_negative<T: RealField + Copy>(
    field: &'static str,
    v: T,
) -> Result<(), ParamError> {
    if v >= T::zero() && v.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            reason: "must be non-negative and finite",
        })
    }
}

/// Symmetric (to rounding), finite and positive definite (Cholesky succeeds).
fn positive_definite<T: RealField + Copy>(
    field: &'static str,
    m: &Matrix3<T>,
) -> Result<(), ParamError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(ParamError {
            field,
            reason: "must be finite",
        });
    }
    let scale = m.norm();
    if (m - m.transpose()).norm() > scale * lit(1e-6) {
        return Err(ParamError {
            field,
            reason: "must be symmetric",
        });
    }
    // Leading principal minors (Sylvester) of the symmetrised matrix.
    let s = (m + m.transpose()) * lit::<T>(0.5);
    let d1 = s[(0, 0)];
    let d2 = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
    let d3 = s.determinant();
    if d1 > T::zero() && d2 > T::zero() && d3 > T::zero() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            reason: "must be positive definite",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_2_derived_values() {
        let p = Components::<f64>::paper().derive().unwrap();
        assert_eq!(p.m_s, 15.0);
        assert_eq!(p.m_p, 11.0);
        // c_p = −0.9 (0.5 + 10) e3 = −9.45 e3.
        assert!((p.c_p - Vector3::new(0.0, 0.0, -9.45)).norm() < 1e-14);
        // J_s: ⅔·5 + 5(1 + 0.000625)/12 + 5(3 + 0.08)/6 about e1, ⅔·5 + 5·0.000625/4 + 5 about e2.
        let j11 = 10.0 / 3.0 + 5.0 * 1.000625 / 12.0 + 5.0 * 3.08 / 6.0;
        let j22 = 10.0 / 3.0 + 5.0 * 0.000625 / 4.0 + 5.0;
        assert!((p.j_s[(0, 0)] - j11).abs() < 1e-13, "{}", p.j_s);
        assert!((p.j_s[(0, 0)] - 6.316927083333334).abs() < 1e-13);
        assert!((p.j_s[(1, 1)] - j22).abs() < 1e-13);
        assert!((p.j_s[(1, 1)] - 8.334114583333333).abs() < 1e-13);
        assert_eq!(p.j_s[(2, 2)], p.j_s[(0, 0)]);
        // J_p: (4·0.81 + 0.000625)/12 + 10(0.01 + 4.86)/6 transverse; 0.000625/2 + 10·0.01/6 axial.
        assert!((p.j_p[(0, 0)] - 8.386718750).abs() < 1e-12, "{}", p.j_p);
        assert!((p.j_p[(1, 1)] - 8.386718750).abs() < 1e-12);
        assert!((p.j_p[(2, 2)] - (0.0003125 + 1.0 / 60.0)).abs() < 1e-15);
        assert!(p.j_s.off_diagonal_norm_is_zero());
    }

    trait OffDiag {
        fn off_diagonal_norm_is_zero(&self) -> bool;
    }
    impl OffDiag for Matrix3<f64> {
        fn off_diagonal_norm_is_zero(&self) -> bool {
            (self - Matrix3::from_diagonal(&self.diagonal())).norm() == 0.0
        }
    }

    #[test]
    fn validation_names_the_field() {
        let good = Components::<f64>::paper().derive().unwrap();
        assert!(Rover::new(good).is_ok());
        type Spoil = fn(&mut RoverParams<f64>);
        let cases: [(&str, Spoil); 7] = [
            ("r", |p| p.r = 0.0),
            ("m_s", |p| p.m_s = -1.0),
            ("m_p", |p| p.m_p = f64::NAN),
            ("j_s", |p| p.j_s[(1, 1)] = -1.0),
            ("j_p", |p| p.j_p[(0, 1)] = 3.0),
            ("b_p", |p| p.b_p = -0.1),
            ("c_p", |p| p.c_p.x = f64::INFINITY),
        ];
        for (field, spoil) in cases {
            let mut p = good;
            spoil(&mut p);
            let err = Rover::new(p).unwrap_err();
            assert_eq!(err.field, field);
            assert!(std::format!("{err}").contains(field));
        }
        let mut c = Components::<f64>::paper();
        c.l_pr = 0.0;
        assert_eq!(Rover::from_components(&c).unwrap_err().field, "l_pr");
        let mut c = Components::<f64>::paper();
        c.m_sa = 0.0; // no annulus is allowed
        assert!(Rover::from_components(&c).is_ok());
        c.m_pa = -2.0;
        assert_eq!(Rover::from_components(&c).unwrap_err().field, "m_pa");
    }
}
