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

use super::cubic::LobattoCubic;
use super::extremes::{spread, spread_inside, Range};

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

/// Whether the angles of pseudo-angles stay 1.5 of their spreads inside the angles of
/// `range` (the test `critical_candidates` starts with), from the pseudo-angles' [`spread`]
/// `p` alone.
/// The angle is `A(P)` with `A' = 1/(1 + s²)`, `s` the distance from `P` to the nearest
/// even number (`A = atan P` on `[0, 1]`, `π/2 − atan(2 − P)` on `[1, 2]`, and so on), so
/// on an interval `A'` lies between `1/(1 + s_max²)` and `1/(1 + s_min²)` (`s_max = 1`
/// with an odd number inside, `s_min = 0` with an even one, else `s` at an end). So the
/// angles' gap to the range's end is at least `G/(1 + s²_max)` (`G` the pseudo-angles'
/// gap, `s_max` on it) and their spread at most `W/(1 + s²_min)` (`W` the pseudo-angles'
/// spread, `s_min` on it); the test asks for the gap to hold 1.5 spreads and a margin `δ`
/// far above the rounding of the angles, without dividing:
/// `G (1 + s²_min) ≥ (1 + s²_max)(1.5 W + 2δ)`. The cheap bound `G ≥ 3 W` (`1/2 ≤ A' ≤ 1`)
/// comes first.
#[inline]
pub(super) fn well_inside<T: RealField + Copy>(p: &(T, T, T), range: &Range<T>) -> bool {
    if spread_inside(p, range, lit(3.0)) {
        return true;
    }
    let &(hi, lo, w) = p;
    let (gap_hi, gap_lo) = (range.max - hi, lo - range.min);
    // Within `|P| < 1/(16 ε)` (far more turns than any run makes) `nearest_even` rounds
    // exactly; NaN fails here too. The range holds the values `p`.
    let limit = lit::<T>(0.0625) / T::default_epsilon();
    if !(range.max.abs() < limit && range.min.abs() < limit) {
        return false;
    }
    let one = T::one();
    let s = s_min(lo, hi);
    let spread_factor = one + s * s;
    let delta = T::default_epsilon() * lit(256.0) * (range.max.abs() + range.min.abs() + lit(8.0));
    let reach = lit::<T>(1.5) * w + lit::<T>(2.0) * delta;
    let fits = |a: T, b: T, gap: T| {
        let s = s_max(a, b);
        gap * spread_factor >= (one + s * s) * reach
    };
    fits(hi, range.max, gap_hi) && fits(range.min, lo, gap_lo)
}

/// Whether the cubic through the angles of the pseudo-angles `p` at a step's Lobatto nodes is
/// monotone as [`ruled_out`](super::extremes::ruled_out) tests it (its Bernstein slopes
/// `d_k`, [`LobattoCubic::slope_rows`], all beyond its margin on one side of zero), from the
/// pseudo-angles alone. With `A'` between `m` and `M` on the values' interval
/// ([`well_inside`]), `A(p_i) − A(p_0) = A'(ξ_i)(p_i − p_0)`, so each term `c_ki (A_i − A_0)`
/// of `d_k` lies between `m` and `M` times `c_ki (p_i − p_0)`: bounds on every `d_k` (scaled
/// by `(1 + s²_min)(1 + s²_max)`, without dividing). The margin `2²⁰ ε (max |p| + 1)` covers
/// that of the angles' own test (`|A| ≤ |P|`) and their rounding.
#[inline]
pub(super) fn monotone<T: RealField + Copy>(nodes: &LobattoCubic<T>, p: &[T; 4]) -> bool {
    let (hi, lo, _) = spread(p);
    let limit = lit::<T>(0.0625) / T::default_epsilon();
    if !(hi.abs() < limit && lo.abs() < limit) {
        return false;
    }
    let one = T::one();
    let (s_lo, s_hi) = (s_min(lo, hi), s_max(lo, hi));
    // A' scaled by (1 + s_lo²)(1 + s_hi²): between `small` and `large`.
    let (small, large) = (one + s_lo * s_lo, one + s_hi * s_hi);
    let size = if hi.abs() > lo.abs() {
        hi.abs()
    } else {
        lo.abs()
    };
    let tau = (size + one) * T::default_epsilon() * lit(4_194_304.0);
    let delta = [p[1] - p[0], p[2] - p[0], p[3] - p[0]];
    let (mut rising, mut falling) = (true, true);
    for row in &nodes.slope_rows() {
        let (mut low, mut high) = (T::zero(), T::zero());
        for (c, d) in row.iter().zip(&delta) {
            let x = *c * *d;
            let (a, b) = (x * small, x * large);
            if x >= T::zero() {
                low += a;
                high += b;
            } else {
                low += b;
                high += a;
            }
        }
        rising = rising && low > tau;
        falling = falling && high < -tau;
    }
    rising || falling
}

/// The even number nearest to `x` (`|x| < 1/(16 ε)`): `2 round(x/2)`, rounded by adding and
/// taking away `1.5/ε` (to nearest, without a library call).
#[inline(always)]
fn nearest_even<T: RealField + Copy>(x: T) -> T {
    let magic = lit::<T>(1.5) / T::default_epsilon();
    let two = lit::<T>(2.0);
    ((x / two + magic) - magic) * two
}

/// The distance from `x` to the nearest even number, in `[0, 1]`.
#[inline(always)]
fn to_even<T: RealField + Copy>(x: T) -> T {
    (x - nearest_even(x)).abs()
}

/// The least distance to an even number on `[a, b]`: `0` with one inside, else at an end.
#[inline(always)]
fn s_min<T: RealField + Copy>(a: T, b: T) -> T {
    let two = lit::<T>(2.0);
    let e = nearest_even(a);
    let e = if e < a { e + two } else { e };
    let (sa, sb) = (to_even(a), to_even(b));
    if e <= b {
        T::zero()
    } else if sa < sb {
        sa
    } else {
        sb
    }
}

/// The largest distance to an even number on `[a, b]`: `1` with an odd number inside, else
/// at an end.
#[inline(always)]
fn s_max<T: RealField + Copy>(a: T, b: T) -> T {
    let (one, two) = (T::one(), lit::<T>(2.0));
    let o = nearest_even(a - one) + one;
    let o = if o < a { o + two } else { o };
    let (sa, sb) = (to_even(a), to_even(b));
    if o <= b {
        one
    } else if sa > sb {
        sa
    } else {
        sb
    }
}

#[cfg(test)]
mod tests {
    use super::super::extremes::spread;
    use super::super::extremes::{well_inside as values_well_inside, Range};
    use super::{angle, pseudo, s_max, s_min, well_inside};

    /// `monotone` on pseudo-angles implies the angles' own monotone test, over random
    /// swings (smooth, through a turn, across octants and turns).
    #[test]
    fn pseudo_angles_monotone_imply_the_angles_are() {
        use super::super::cubic::LobattoCubic;
        use super::super::extremes::{ruled_out, spread};
        use super::monotone;
        use crate::metrics::integrals::lobatto;
        let (a, b) = lobatto::<f64>();
        let nodes = LobattoCubic::new(a, b);
        let x = [0.0, a, b, 1.0];
        let mut next = tumbleweed_testkit::uniform(0x2545_f491_4f6c_dd1d_u64);
        let (mut passed, mut total) = (0, 0);
        for _ in 0..400_000 {
            let centre = 16.0 * next() - 8.0 + if next() < 0.1 { -800.0 } else { 0.0 };
            let w = 10f64.powf(-9.0 * next());
            let (c1, c2) = (next() - 0.5, next() - 0.5);
            let p = x.map(|t: f64| centre + w * (t + c1 * t * t + c2 * t * t * t));
            total += 1;
            if monotone(&nodes, &p) {
                passed += 1;
                // The angles' test with a range that its hull test cannot pass.
                let g = p.map(angle);
                let hi = g.iter().copied().fold(f64::MIN, f64::max);
                let lo = g.iter().copied().fold(f64::MAX, f64::min);
                let range = Range { min: lo, max: hi };
                assert!(ruled_out(&nodes, &g, &spread(&g), &range), "{p:?}");
            }
        }
        assert!(passed > total / 2, "{passed} of {total}");
    }

    /// `well_inside` on pseudo-angles implies the angles' own test, over random swings.
    #[test]
    fn pseudo_angles_well_inside_imply_the_angles_are() {
        let mut next = tumbleweed_testkit::uniform(0x9e37_79b9_7f4a_7c15_u64);
        let (mut passed, mut tight, mut total) = (0, 0, 0);
        for _ in 0..400_000 {
            let centre = 16.0 * next() - 8.0 + if next() < 0.1 { 800.0 } else { 0.0 };
            let w = 10f64.powf(-1.0 - 9.0 * next());
            let p = [0.0, 0.3, 0.7, 1.0]
                .map(|t: f64| centre + w * ((t - next() * 0.5) * (1.0 + next())));
            let hi = p.iter().copied().fold(f64::MIN, f64::max);
            let lo = p.iter().copied().fold(f64::MAX, f64::min);
            let s = hi - lo;
            let range = Range {
                min: lo - s * 4.0 * next(),
                max: hi + s * 4.0 * next(),
            };
            total += 1;
            if well_inside(&spread(&p), &range) {
                passed += 1;
                tight += usize::from(!values_well_inside(&p, &range, 3.0));
                let angles = Range {
                    min: angle(range.min),
                    max: angle(range.max),
                };
                assert!(
                    values_well_inside(&p.map(angle), &angles, 1.5),
                    "{p:?} {range:?}"
                );
            }
        }
        assert!(
            passed > total / 4 && tight > total / 20,
            "{passed}, {tight} of {total}"
        );
        assert_eq!(
            (s_min(0.5, 0.7), s_min(1.5, 2.5), s_min(-3.5, -3.0)),
            (0.5, 0.0, 0.5)
        );
        assert_eq!(
            (s_max(0.25, 0.5), s_max(0.5, 1.5), s_max(-1.75, -1.5)),
            (0.5, 1.0, 0.5)
        );
    }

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
