//! The quadrature states of the metrics ([`Integrals`]), their integrands ([`rates`]) and the
//! 4-point Gauss–Lobatto rule they are integrated with over each accepted step (parent
//! module's documentation). Adding a quadrature is one name in `integrals!` below and its
//! integrand in [`rates`].

use nalgebra::{RealField, Vector3};

use crate::dynamics::Dynamics;
use crate::kinematics::lit;
use crate::rover::RoverParams;
use crate::surface::Surface;

/// Declares [`Integrals`] from its field names.
macro_rules! integrals {
    ($( $(#[$m:meta])* $name:ident ),* $(,)?) => {
        /// The quadrature states of a run (module documentation), or their rates.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Integrals<T> {
            $( $(#[$m])* pub $name: T, )*
        }

        impl<T: RealField + Copy> Integrals<T> {
            /// All zero.
            pub fn zero() -> Self {
                Integrals { $( $name: T::zero(), )* }
            }

            /// `self + w · rate`, componentwise.
            #[inline]
            pub fn add_scaled(&self, w: T, rate: &Self) -> Self {
                Integrals { $( $name: self.$name + w * rate.$name, )* }
            }
        }
    };
}

integrals! {
    /// Energy harvested by the generator, `∫ b_p θ̇² dt` (J).
    harvested,
    /// Energy dissipated by all dampers, generator included (J).
    dissipated,
    /// Work of the aerodynamic force, `∫ f_w·ṙ_s dt` (J).
    wind_work,
    /// Work of the hinge motor, `∫ τ_m θ̇ dt` (J).
    motor_work,
    /// Energy the motor spent driving, `∫ max(τ_m θ̇, 0) dt` (J): its positive work; the
    /// braking part is `motor_spent − motor_work`.
    motor_spent,
    /// Path length of the centre, `∫ ‖ṙ_s‖ dt` (m).
    distance,
}

/// The integrands of [`Integrals`] from the centre's velocity `ṙ_s`, the spin rate
/// `n·ω_i = n_s·ω_s`, `θ̇` and the motor torque `τ_m` acting there.
#[inline]
pub fn rates<T: RealField + Copy, S: Surface<T>>(
    dynamics: &Dynamics<T, S>,
    r_s_dot: &Vector3<T>,
    spin: T,
    theta_dot: T,
    tau_m: T,
) -> Integrals<T> {
    let v2 = r_s_dot.norm_squared();
    let wind = dynamics.environment().drag_force(r_s_dot).dot(r_s_dot);
    rates_from(
        dynamics.rover().params(),
        v2,
        v2.sqrt(),
        spin,
        theta_dot,
        tau_m,
        wind,
    )
}

/// [`rates`] from `‖ṙ_s‖²`, `‖ṙ_s‖` and the wind's power `f_w·ṙ_s`.
#[inline(always)]
pub(super) fn rates_from<T: RealField + Copy>(
    p: &RoverParams<T>,
    v2: T,
    speed: T,
    spin: T,
    theta_dot: T,
    tau_m: T,
    wind: T,
) -> Integrals<T> {
    let generator = p.b_p * theta_dot * theta_dot;
    let motor = tau_m * theta_dot;
    Integrals {
        harvested: generator,
        dissipated: p.b_r * v2 + p.b_s * spin * spin + generator,
        wind_work: wind,
        motor_work: motor,
        motor_spent: if motor > T::zero() { motor } else { T::zero() },
        distance: speed,
    }
}

/// Lobatto nodes inside the unit interval, `(1 ∓ 1/√5)/2`.
pub(super) fn lobatto<T: RealField + Copy>() -> (T, T) {
    let half = lit::<T>(0.5);
    let a = half - half / lit::<T>(5.0).sqrt();
    (a, T::one() - a)
}

/// `q0 + h (r0 + 5 ra + 5 rb + r1)/12`.
#[inline]
pub(super) fn lobatto_sum<T: RealField + Copy>(
    q0: &Integrals<T>,
    h: T,
    r0: &Integrals<T>,
    ra: &Integrals<T>,
    rb: &Integrals<T>,
    r1: &Integrals<T>,
) -> Integrals<T> {
    let w1 = h * lit(1.0 / 12.0);
    let w5 = w1 * lit(5.0);
    q0.add_scaled(w1, r0)
        .add_scaled(w5, ra)
        .add_scaled(w5, rb)
        .add_scaled(w1, r1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lobatto_integrates_quintics_exactly() {
        let (a, b) = lobatto::<f64>();
        let f = |x: f64| 1.0 + x - 3.0 * x.powi(3) + 6.0 * x.powi(5);
        let exact = 1.0 + 0.5 - 0.75 + 1.0;
        let one = |v: f64| Integrals {
            harvested: v,
            ..Integrals::zero()
        };
        let q = lobatto_sum(
            &Integrals::zero(),
            1.0,
            &one(f(0.0)),
            &one(f(a)),
            &one(f(b)),
            &one(f(1.0)),
        );
        assert!((q.harvested - exact).abs() < 1e-14, "{}", q.harvested);
    }
}
