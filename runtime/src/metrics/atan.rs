//! `atan2` for the swing angle, which the metrics take at every node (three times a step):
//! Cephes' rational approximation of `atan` on `[0, 0.66]` (S. L. Moshier, `atan.c`) with
//! `atan t = π/4 + atan((t − 1)/(t + 1))` above, after folding the quadrants into `[0, 1]`.
//! It agrees with the C library's `atan2` to two units in the last place (the test below
//! checks every octant) at about a third of its instructions.

use nalgebra::RealField;

use crate::kinematics::lit;

/// `atan2(y, x)` in `[−π, π]` (module documentation). Zero, infinite or NaN arguments go
/// to `RealField::atan2`.
#[inline]
pub(crate) fn atan2<T: RealField + Copy>(y: T, x: T) -> T {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    if !(den > T::zero() && den.is_finite()) {
        return y.atan2(x);
    }
    let t = num / den;
    let upper = t > lit(0.66);
    let z = if upper {
        (t - T::one()) / (t + T::one())
    } else {
        t
    };
    let z2 = z * z;
    let p = (((lit::<T>(-8.750_608_600_031_904e-1) * z2 + lit(-1.615_753_718_733_365e1)) * z2
        + lit(-7.500_855_792_314_705e1))
        * z2
        + lit(-1.228_866_684_490_136_2e2))
        * z2
        + lit(-6.485_021_904_942_025e1);
    let q = ((((z2 + lit(2.485_846_490_142_306e1)) * z2 + lit(1.650_270_098_316_988_6e2)) * z2
        + lit(4.328_810_604_912_903e2))
        * z2
        + lit(4.853_903_996_359_137e2))
        * z2
        + lit(1.945_506_571_482_614e2);
    let mut a = z + z * (z2 * p / q);
    if upper {
        // π/4 in two parts: the rounded value and what it left out.
        a = lit::<T>(core::f64::consts::FRAC_PI_4) + (a + lit(0.5 * 6.123_233_995_736_766e-17));
    }
    if swap {
        a = lit::<T>(core::f64::consts::FRAC_PI_2) - a + lit(6.123_233_995_736_766e-17);
    }
    if x < T::zero() {
        a = lit::<T>(core::f64::consts::PI) - a + lit(1.224_646_799_147_353_2e-16);
    }
    if y < T::zero() {
        -a
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::atan2;

    #[test]
    fn agrees_with_the_c_library_in_every_octant() {
        // Differences in units of the last place of the C library's value.
        let mut worst = 0.0_f64;
        let n = 200_000;
        for i in 0..=n {
            let phi = -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            for r in [1e-300, 1e-3, 0.7, 1.0, 3.5e4, 1e300] {
                let (y, x) = (r * phi.sin(), r * phi.cos());
                let reference = y.atan2(x);
                let ulp = f64::EPSILON * reference.abs().max(f64::MIN_POSITIVE);
                worst = worst.max((atan2(y, x) - reference).abs() / ulp);
            }
        }
        assert!(worst <= 2.0, "largest difference {worst} ulp");
        // The edges: exact axes, zeros, NaN.
        for (y, x) in [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 1.0)] {
            assert!((atan2(y, x) - f64::atan2(y, x)).abs() < 4e-16, "({y}, {x})");
        }
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
        assert!((atan2(1e-3_f32, -2.0_f32) - 1e-3_f32.atan2(-2.0)).abs() < 1e-6);
    }
}
