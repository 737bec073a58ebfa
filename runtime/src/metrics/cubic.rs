//! The cubic through four values of a quantity, for its extremes between them: the
//! derivative `p'(x) = A x² + B x + C` and its roots in `(0, 1)`. Two node sets: a step's
//! Lobatto nodes `0, a, b, 1` (fixed, so `(A, B, C)` is a constant matrix times the values,
//! [`LobattoCubic`]), and the last four step ends (any increasing `x`, by divided differences
//! whose reciprocals are shared between the quantities, [`Ends`]).

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::RealField;

use crate::kinematics::lit;

/// `p'(x) = A x² + B x + C` of a cubic on `(0, 1)`, with `p(0) = g0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Cubic<T> {
    pub a: T,
    pub b: T,
    pub c: T,
    pub g0: T,
}

impl<T: RealField + Copy> Cubic<T> {
    /// `p(x) = g0 + C x + B x²/2 + A x³/3`.
    #[inline]
    pub fn at(&self, x: T) -> T {
        self.g0 + x * (self.c + x * (self.b * lit(0.5) + x * self.a / lit(3.0)))
    }

    /// `p''(x)`: negative at a maximum, positive at a minimum.
    #[inline]
    pub fn curvature(&self, x: T) -> T {
        lit::<T>(2.0) * self.a * x + self.b
    }

    /// The critical points of `p` in `(0, 1)`. Most steps have none, which two sign tests
    /// show before any root is taken: `p'` keeps one sign at both ends and its vertex lies
    /// outside `(0, 1)`.
    #[inline]
    pub fn critical_points(&self) -> [Option<T>; 2] {
        let (a, b, c) = (self.a, self.b, self.c);
        let end = a + b + c;
        let two: T = lit(2.0);
        if c * end > T::zero() && !(-b * a > T::zero() && b.abs() < two * a.abs()) {
            return [None, None];
        }
        let inside = |r: T| (r > T::zero() && r < T::one()).then_some(r);
        let scale = a.abs().max(b.abs()).max(c.abs());
        if !(scale > T::zero()) {
            return [None, None];
        }
        if a.abs() <= T::default_epsilon() * lit(1e3) * scale {
            // A quadratic (or linear) cubic: one critical point at most.
            return [if b != T::zero() { inside(-c / b) } else { None }, None];
        }
        let disc = b * b - lit::<T>(4.0) * a * c;
        if !(disc >= T::zero()) {
            return [None, None];
        }
        let sq = disc.sqrt();
        // The stable pair of roots.
        let q = -(b + if b >= T::zero() { sq } else { -sq }) / two;
        let r1 = q / a;
        let r2 = if q != T::zero() { c / q } else { r1 };
        [inside(r1), if r2 != r1 { inside(r2) } else { None }]
    }
}

/// The cubic through values at a step's Lobatto nodes `0, a, b, 1`: row `k` of `m` gives
/// `(A, B, C)[k]` as a combination of the four values (the Lagrange basis differentiated);
/// row `k` of `bernstein` gives the cubic's inner Bernstein coefficient `β_{k+1}`
/// ([`bernstein`](Self::bernstein)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LobattoCubic<T> {
    m: [[T; 4]; 3],
    bernstein: [[T; 4]; 2],
}

impl<T: RealField + Copy> LobattoCubic<T> {
    /// For the nodes `0, a, b, 1`.
    pub fn new(a: T, b: T) -> Self {
        let x = [T::zero(), a, b, T::one()];
        let mut m = [[T::zero(); 4]; 3];
        for i in 0..4 {
            // L_i = Π_{j≠i} (x − x_j) / D_i = (x³ − s1 x² + s2 x − s3) / D_i.
            let o: [T; 3] = core::array::from_fn(|k| x[if k < i { k } else { k + 1 }]);
            let s1 = o[0] + o[1] + o[2];
            let s2 = o[0] * o[1] + o[0] * o[2] + o[1] * o[2];
            let d = (x[i] - o[0]) * (x[i] - o[1]) * (x[i] - o[2]);
            m[0][i] = lit::<T>(3.0) / d;
            m[1][i] = lit::<T>(-2.0) * s1 / d;
            m[2][i] = s2 / d;
        }
        // p(x) = Σ β_k B_k(x), B = ((1−x)³, 3x(1−x)², 3x²(1−x), x³): β₀ = g₀, β₃ = g₃, and
        // the interior nodes give two equations for β₁, β₂ (Cramer's rule).
        let three = lit::<T>(3.0);
        let basis = |x: T| {
            let u = T::one() - x;
            [u * u * u, three * x * u * u, three * x * x * u, x * x * x]
        };
        let (ba, bb) = (basis(a), basis(b));
        let det = ba[1] * bb[2] - ba[2] * bb[1];
        let bernstein = [
            [
                (ba[2] * bb[0] - bb[2] * ba[0]) / det,
                bb[2] / det,
                -ba[2] / det,
                (ba[2] * bb[3] - bb[2] * ba[3]) / det,
            ],
            [
                (bb[1] * ba[0] - ba[1] * bb[0]) / det,
                -bb[1] / det,
                ba[1] / det,
                (bb[1] * ba[3] - ba[1] * bb[3]) / det,
            ],
        ];
        LobattoCubic { m, bernstein }
    }

    /// The inner Bernstein coefficients `β₁, β₂` of the cubic through `g` at the nodes:
    /// `p(x) = g₀ (1−x)³ + 3 β₁ x(1−x)² + 3 β₂ x²(1−x) + g₃ x³`. On `[0, 1]` the cubic lies
    /// within the hull of `g₀, β₁, β₂, g₃` and its derivative
    /// `p' = 3 (d₀ (1−x)² + 2 d₁ x(1−x) + d₂ x²)`, `d = (β₁ − g₀, β₂ − β₁, g₃ − β₂)`, within
    /// that of `3 d` (Bernstein weights are non-negative and sum to one).
    #[inline]
    pub fn bernstein(&self, g: &[T; 4]) -> [T; 2] {
        let row = |r: &[T; 4]| r[0] * g[0] + r[1] * g[1] + r[2] * g[2] + r[3] * g[3];
        [row(&self.bernstein[0]), row(&self.bernstein[1])]
    }

    /// Row `k` gives [`bernstein`](Self::bernstein)'s `d_k` (`β₁ − g₀`, `β₂ − β₁`,
    /// `g₃ − β₂`) as a combination of the differences `g₁ − g₀, g₂ − g₀, g₃ − g₀` (each row of
    /// the Bernstein map sums to one, so the `d_k` do not see `g₀`).
    pub fn slope_rows(&self) -> [[T; 3]; 3] {
        let [w1, w2] = self.bernstein;
        let one = T::one();
        [
            [w1[1], w1[2], w1[3]],
            [w2[1] - w1[1], w2[2] - w1[2], w2[3] - w1[3]],
            [-w2[1], -w2[2], one - w2[3]],
        ]
    }

    /// The cubic through `g` at the nodes.
    #[inline]
    pub fn through(&self, g: &[T; 4]) -> Cubic<T> {
        let row = |r: &[T; 4]| r[0] * g[0] + r[1] * g[1] + r[2] * g[2] + r[3] * g[3];
        Cubic {
            a: row(&self.m[0]),
            b: row(&self.m[1]),
            c: row(&self.m[2]),
            g0: g[0],
        }
    }
}

/// Cubics through values at four increasing `x` (Newton's divided differences), in the
/// coordinate `θ = (x − x₂)/(x₃ − x₂)` of the last interval; the reciprocals of the node
/// differences are taken once for every quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Ends<T> {
    x: [T; 4],
    /// `1/(x1−x0), 1/(x2−x1), 1/(x3−x2), 1/(x2−x0), 1/(x3−x1), 1/(x3−x0)`.
    inv: [T; 6],
}

impl<T: RealField + Copy> Ends<T> {
    /// For `x = [x0, x1, 0, 1]` (`x0 < x1 < 0`), the last interval's own coordinate.
    #[inline]
    pub fn last_interval(x0: T, x1: T) -> Self {
        let one = T::one();
        Ends {
            x: [x0, x1, T::zero(), one],
            inv: [
                one / (x1 - x0),
                -one / x1,
                one,
                -one / x0,
                one / (one - x1),
                one / (one - x0),
            ],
        }
    }

    /// The cubic through `g`, as a [`Cubic`] on the last interval (`g0` is `g[2]`), from
    /// Newton's form `p = g0 + d1 (x−x0) + d2 (x−x0)(x−x1) + d3 (x−x0)(x−x1)(x−x2)`.
    #[inline]
    pub fn through(&self, g: &[T; 4]) -> Cubic<T> {
        let (x, v) = (&self.x, &self.inv);
        let d01 = (g[1] - g[0]) * v[0];
        let d12 = (g[2] - g[1]) * v[1];
        let d23 = (g[3] - g[2]) * v[2];
        let d012 = (d12 - d01) * v[3];
        let d123 = (d23 - d12) * v[4];
        let d3 = (d123 - d012) * v[5];
        let (x0, x1, x2) = (x[0], x[1], x[2]);
        let two: T = lit(2.0);
        Cubic {
            a: lit::<T>(3.0) * d3,
            b: two * d012 - two * d3 * (x0 + x1 + x2),
            c: d01 - d012 * (x0 + x1) + d3 * (x0 * x1 + x0 * x2 + x1 * x2),
            g0: g[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(r: [Option<f64>; 2]) -> Vec<f64> {
        let mut v: Vec<f64> = r.into_iter().flatten().collect();
        v.sort_by(f64::total_cmp);
        v
    }

    /// The Bernstein form through the Lobatto nodes is the cubic `through` gives.
    #[test]
    fn bernstein_coefficients_give_the_same_cubic() {
        let (a, b) = (0.276_393_202_250_021, 0.723_606_797_749_979);
        let lob = LobattoCubic::new(a, b);
        let x = [0.0, a, b, 1.0];
        for (k, f) in [
            (|v: f64| 1.0 + 0.0 * v) as fn(f64) -> f64,
            |v| 2.0 * v - 1.0,
            |v| (v - 0.4) * (v - 0.4),
            |v| 3.0 * v.powi(3) - 2.0 * v * v + 0.5,
        ]
        .iter()
        .enumerate()
        {
            let g = x.map(f);
            let [b1, b2] = lob.bernstein(&g);
            let cubic = lob.through(&g);
            for i in 0..=100 {
                let t = f64::from(i) / 100.0;
                let u = 1.0 - t;
                let p = g[0] * u * u * u
                    + 3.0 * b1 * t * u * u
                    + 3.0 * b2 * t * t * u
                    + g[3] * t * t * t;
                assert!(
                    (p - cubic.at(t)).abs() < 1e-13 && (p - f(t)).abs() < 1e-13,
                    "{k} {t}"
                );
            }
        }
    }

    #[test]
    fn critical_points_of_cubics_through_lobatto_nodes_and_step_ends() {
        let (a, b) = (0.276_393_202_250_021, 0.723_606_797_749_979);
        let lob = LobattoCubic::new(a, b);
        let x = [0.0, a, b, 1.0];
        // −(x − 0.4)²: one critical point at 0.4, a maximum; the value there is 0.
        let c = lob.through(&x.map(|v: f64| -(v - 0.4) * (v - 0.4)));
        let r = sorted(c.critical_points());
        assert!(r.len() == 1 && (r[0] - 0.4).abs() < 1e-12, "{r:?}");
        assert!(c.curvature(r[0]) < 0.0 && c.at(r[0]).abs() < 1e-12);
        // (x − 0.25)³ − 0.1 x: critical points 0.25 ± sqrt(0.1/3).
        let g = |v: f64| (v - 0.25).powi(3) - 0.1 * v;
        let s = (0.1f64 / 3.0).sqrt();
        let r = sorted(lob.through(&x.map(g)).critical_points());
        assert!(
            r.len() == 2 && (r[0] - (0.25 - s)).abs() < 1e-12 && (r[1] - (0.25 + s)).abs() < 1e-12,
            "{r:?}"
        );
        // Monotone, and a vertex inside with no real root: none.
        let monotone = lob.through(&x.map(|v: f64| v * v * v + v));
        assert!(sorted(monotone.critical_points()).is_empty());
        let no_root = lob.through(&x.map(|v: f64| (v - 0.5).powi(3) + 0.01 * v));
        assert!(sorted(no_root.critical_points()).is_empty());
        // A cubic through unevenly spaced step ends, in the last interval's θ: of
        // (x − 1)³ − 0.1 x's critical points 1 ∓ sqrt(0.1/3), the maximum lies inside.
        let ends = [-1.7, -0.4, 0.0, 1.0];
        let g = |v: f64| (v - 1.0).powi(3) - 0.1 * v;
        let c = Ends::last_interval(-1.7, -0.4).through(&ends.map(g));
        let r = sorted(c.critical_points());
        assert!(r.len() == 1 && (r[0] - (1.0 - s)).abs() < 1e-12, "{r:?}");
        assert!((c.at(0.6) - g(0.6)).abs() < 1e-12 && c.curvature(r[0]) < 0.0);
    }
}
