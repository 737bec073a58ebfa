//! The swing angle as the metrics track it at every node: a **pseudo-angle** — a strictly
//! increasing function of `atan2(y, x)` on the circle that costs one division and no
//! transcendental — with the angle itself taken only for the extremes, when they are reported.
//!
//! `P(y, x)` folds the point into the first octant as `atan2` does and keeps the folded
//! tangent `t = min(|x|, |y|) / max(|x|, |y|)` in place of its arctangent: `P = t` on
//! `[0, π/4]`, `2 − |x|/|y|` on `[π/4, π/2]`, `4 − P(y, −x)` on `[π/2, π]`, and `−P(−y, x)`
//! below the axis, so `P` runs over `(−4, 4]` as the angle runs over `(−π, π]` (period 8 for
//! unwrapping, against 2π). It is continuous with a continuous first derivative, so a
//! peak of the angle between nodes is a peak of `P` at the same time.

use nalgebra::RealField;

use crate::kinematics::lit;

/// `P(y, x)` (module documentation); `0` at the origin, as `atan2(0, 0)`.
#[inline(always)]
pub(super) fn pseudo<T: RealField + Copy>(y: T, x: T) -> T {
    let (ax, ay) = (x.abs(), y.abs());
    let two = lit::<T>(2.0);
    let first = if ay > ax {
        two - ax / ay
    } else if ax > T::zero() {
        ay / ax
    } else {
        // The origin (or NaN, which the comparisons above pass through to here).
        return if x == T::zero() { T::zero() } else { x + y };
    };
    let half = if x < T::zero() {
        two + two - first
    } else {
        first
    };
    if y < T::zero() {
        -half
    } else {
        half
    }
}

/// The angle (rad) of an unwrapped pseudo-angle `p` (`P + 8 k` ↦ `atan2 + 2π k`).
pub(super) fn angle<T: RealField + Copy>(p: T) -> T {
    let eight = lit::<T>(8.0);
    let turns = (p / eight).round();
    let wrapped = p - turns * eight;
    let (q, negative) = (wrapped.abs(), wrapped < T::zero());
    let (two, one) = (lit::<T>(2.0), T::one());
    let (folded, left) = if q > two {
        (two + two - q, true)
    } else {
        (q, false)
    };
    let (y, x) = if folded > one {
        (one, two - folded)
    } else {
        (folded, one)
    };
    let a = y.atan2(if left { -x } else { x });
    (if negative { -a } else { a }) + turns * T::two_pi()
}

#[cfg(test)]
mod tests {
    use super::{angle, pseudo};

    #[test]
    fn increases_with_the_angle_and_maps_back_to_it() {
        let n = 200_000;
        let mut last = f64::NEG_INFINITY;
        for i in 0..=n {
            let phi = -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            for r in [1e-300, 1e-3, 1.0, 3.5e4] {
                let (y, x) = (r * phi.sin(), r * phi.cos());
                let p = pseudo(y, x);
                let back = angle(p);
                assert!((back - y.atan2(x)).abs() < 4e-15, "{phi}: {back}");
                for turns in [-3.0, 2.0] {
                    let unwrapped = angle(p + 8.0 * turns);
                    let expect = y.atan2(x) + turns * std::f64::consts::TAU;
                    assert!((unwrapped - expect).abs() < 1e-14, "{phi} {turns}");
                }
                if r == 1.0 && i > 0 && i < n {
                    assert!(p > last, "not increasing at {phi}");
                    last = p;
                }
            }
        }
        assert_eq!(pseudo(0.0, 0.0), 0.0);
        assert_eq!(pseudo(0.0, -1.0), 4.0);
        assert_eq!(pseudo(1.0, 0.0), 2.0);
        assert!(pseudo(f64::NAN, 1.0).is_nan() && pseudo(1.0, f64::NAN).is_nan());
        assert!((angle(pseudo(1e-3_f32, -2.0_f32)) - 1e-3_f32.atan2(-2.0)).abs() < 1e-6);
    }
}
