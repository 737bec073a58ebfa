//! The rover's surroundings: gravity and the wind with its aerodynamic drag (SPEC sections 4
//! and 6).

use nalgebra::{RealField, Vector3};

use crate::kinematics::lit;
use crate::rover::{non_negative, positive, ParamError};

/// Gravity and wind. The drag on the sphere centre is
/// `f_w = ½ ρ A C_d ‖v_rel‖ v_rel`, `v_rel = v_wind − ṙ_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment<T: RealField + Copy> {
    /// Gravitational acceleration `g` (m/s²), along `−e3`.
    pub g: T,
    /// Absolute wind velocity `v_wind` in F_i (m/s).
    pub wind: Vector3<T>,
    /// Air density `ρ` (kg/m³); 0 switches the aerodynamic force off entirely.
    pub air_density: T,
    /// Drag coefficient `C_d`.
    pub drag_coefficient: T,
    /// Frontal area `A` (m²).
    pub frontal_area: T,
}

impl<T: RealField + Copy> Environment<T> {
    /// The paper's environment (Table 2) with SPEC section 6's defaults for what the paper
    /// leaves out: `g = 9.81`, `v_wind = 8.3 e1`, `C_d = 0.1`, `ρ = 0.020` (Mars surface),
    /// `A = π r²` for a sphere of radius `r`.
    pub fn paper(r: T) -> Self {
        Environment {
            g: lit(9.81),
            wind: Vector3::new(lit(8.3), T::zero(), T::zero()),
            air_density: lit(0.020),
            drag_coefficient: lit(0.1),
            frontal_area: T::pi() * r * r,
        }
    }

    /// The same gravity with no air at all (no wind, no drag from the rover's own motion).
    pub fn vacuum(g: T) -> Self {
        Environment {
            g,
            wind: Vector3::zeros(),
            air_density: T::zero(),
            drag_coefficient: T::zero(),
            frontal_area: T::zero(),
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("g", self.g)?;
        if self.wind.iter().any(|w| !w.is_finite()) {
            return Err(ParamError {
                field: "wind",
                reason: "must be finite",
            });
        }
        non_negative("air_density", self.air_density)?;
        non_negative("drag_coefficient", self.drag_coefficient)?;
        non_negative("frontal_area", self.frontal_area)?;
        Ok(())
    }

    /// Aerodynamic force on the sphere centre (F_i) when it moves with `r_s_dot`.
    #[inline]
    pub fn drag_force(&self, r_s_dot: &Vector3<T>) -> Vector3<T> {
        let k = lit::<T>(0.5) * self.air_density * self.frontal_area * self.drag_coefficient;
        let v_rel = self.wind - r_s_dot;
        v_rel * (k * v_rel.norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_validation() {
        let e = Environment::<f64>::paper(1.0);
        assert!(e.validate().is_ok());
        assert!((e.frontal_area - core::f64::consts::PI).abs() < 1e-15);
        // At rest in the wind: ½ · 0.02 · π · 0.1 · 8.3² along e1.
        let f = e.drag_force(&Vector3::zeros());
        assert!((f.x - 0.5 * 0.02 * core::f64::consts::PI * 0.1 * 8.3 * 8.3).abs() < 1e-15);
        let mut bad = e;
        bad.air_density = -1.0;
        assert_eq!(bad.validate().unwrap_err().field, "air_density");
        let mut bad = e;
        bad.g = f64::NAN;
        assert_eq!(bad.validate().unwrap_err().field, "g");
        assert_eq!(
            Environment::vacuum(9.81).drag_force(&Vector3::x()),
            Vector3::zeros()
        );
    }
}
