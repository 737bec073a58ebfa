//! The basis of the not-a-knot cubic interpolant on the nodes `0, 1, …, n − 1` (in units of
//! the grid spacing), as uniform cubic B-splines.
//!
//! Every cubic spline with knots at the nodes is `Σ_k d_k U_k(u)`, `U_k` the uniform cubic
//! B-spline centred on node `k` (`k = −1 … n`). Not-a-knot ends drop the knots at nodes 1 and
//! `n − 2`: the third derivative does not jump there, which in these coefficients is a zero
//! fourth difference, `d_{−1} = 4d_0 − 6d_1 + 4d_2 − d_3` and `d_n = 4d_{n−1} − 6d_{n−2} +
//! 4d_{n−3} − d_{n−4}`. So the `n` coefficients `d_0 … d_{n−1}`, one per node, hold the
//! spline (the same function as FITPACK's B-spline form of SciPy's `RectBivariateSpline`, in
//! a basis that is uniform on every cell), and on cell `[i, i + 1]` with `s = u − i` it is
//! `Σ_a d_{a0+a} b_a(s)`, `a0 = clamp(i − 1, 0, n − 4)`: the uniform basis in the cells
//! between, and the end cells' basis folded with the fourth difference ([`fold_start`],
//! [`fold_end`]). Evaluating it is a closed form, with no table and no recursion.

use nalgebra::RealField;

use crate::kinematics::lit;

/// The four B-spline weights of a cell and their first and second derivatives (per node
/// spacing): `v[a]` multiplies `d_{a0+a}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basis<T> {
    /// The weights.
    pub v: [T; 4],
    /// Their first derivatives.
    pub d1: [T; 4],
    /// Their second derivatives.
    pub d2: [T; 4],
}

impl<T: RealField + Copy> Basis<T> {
    /// The same linear map on the weights and on both derivatives.
    #[inline(always)]
    fn map(self, f: impl Fn([T; 4]) -> [T; 4]) -> Self {
        Basis {
            v: f(self.v),
            d1: f(self.d1),
            d2: f(self.d2),
        }
    }
}

/// The uniform cubic B-splines `U_{i−1} … U_{i+2}` on a cell at `s ∈ [0, 1]`, `m = 1 − s`:
///
/// ```text
/// v  = [m³/6,  (s/2 − 1) s² + 2/3,  (m/2 − 1) m² + 2/3,  s³/6]
/// v′ = [−m²/2, (3s/2 − 2) s,        (2 − 3m/2) m,        s²/2]
/// v″ = [m,     3s − 2,              3m − 2,              s]
/// ```
///
/// (the middle two are one polynomial at `s` and at `m`: `U_{i+1}(s) = U_i(1 − s)`). Each
/// entry is computed in the order the two-wide kernel (`interior`) computes it, so
/// the two give the same numbers bit for bit.
#[inline(always)]
pub fn eval_uniform<T: RealField + Copy>(s: T) -> Basis<T> {
    let one = T::one();
    let (half, sixth): (T, T) = (lit(0.5), lit(1.0 / 6.0));
    let (two, three, two_thirds): (T, T, T) = (lit(2.0), lit(3.0), lit(2.0 / 3.0));
    let m = one - s;
    let (s2, m2) = (s * s, m * m);
    Basis {
        v: [
            m * sixth * m2,
            (s * half - one) * s2 + two_thirds,
            (m * half - one) * m2 + two_thirds,
            s * sixth * s2,
        ],
        d1: [
            m * lit(-0.5) * m,
            (s * lit(1.5) - two) * s,
            (m * lit(-1.5) + two) * m,
            s * half * s,
        ],
        d2: [m, s * three - two, m * three - two, s],
    }
}

/// Cell 0's weights on `d_0 … d_3` from the uniform ones on `d_{−1} … d_2`, with `d_{−1} =
/// 4d_0 − 6d_1 + 4d_2 − d_3`.
#[inline(always)]
pub fn fold_start<T: RealField + Copy>(b: Basis<T>) -> Basis<T> {
    let (four, six): (T, T) = (lit(4.0), lit(6.0));
    b.map(|x| {
        [
            x[1] + four * x[0],
            x[2] - six * x[0],
            x[3] + four * x[0],
            -x[0],
        ]
    })
}

/// Cell `n − 2`'s weights on `d_{n−4} … d_{n−1}` from the uniform ones on `d_{n−3} … d_n`,
/// with `d_n = 4d_{n−1} − 6d_{n−2} + 4d_{n−3} − d_{n−4}`.
#[inline(always)]
pub fn fold_end<T: RealField + Copy>(b: Basis<T>) -> Basis<T> {
    let (four, six): (T, T) = (lit(4.0), lit(6.0));
    b.map(|x| {
        [
            -x[3],
            x[0] + four * x[3],
            x[1] - six * x[3],
            x[2] + four * x[3],
        ]
    })
}

/// The first of the four coefficients cell `i` of an `n`-node axis (`n ≥ 4`, `i ≤ n − 2`)
/// combines, and their weights at `s`.
#[inline(always)]
pub fn cell_basis<T: RealField + Copy>(n: usize, i: usize, s: T) -> (usize, Basis<T>) {
    let b = eval_uniform(s);
    // 1 ≤ i ≤ n − 3 in one comparison: the uniform cells.
    if i.wrapping_sub(1) < n - 3 {
        (i - 1, b)
    } else if i == 0 {
        (0, fold_start(b))
    } else {
        (n - 4, fold_end(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uniform cubic B-splines from their textbook polynomials.
    fn textbook(s: f64) -> [f64; 4] {
        let m = 1.0 - s;
        [
            m * m * m / 6.0,
            (3.0 * s.powi(3) - 6.0 * s * s + 4.0) / 6.0,
            (-3.0 * s.powi(3) + 3.0 * s * s + 3.0 * s + 1.0) / 6.0,
            s.powi(3) / 6.0,
        ]
    }

    /// Every cell of short and long axes: the weights sum to one and their derivatives to
    /// zero (constants are reproduced), and `B′`, `B″` agree with central differences.
    #[test]
    fn partition_of_unity_and_derivatives() {
        for n in [4usize, 5, 6, 7, 12] {
            for i in 0..n - 1 {
                for q in 0..=8 {
                    let s = q as f64 / 8.0;
                    let (a0, b) = cell_basis(n, i, s);
                    assert!(a0 + 3 < n, "n = {n}, cell {i}");
                    assert!((b.v.iter().sum::<f64>() - 1.0).abs() < 1e-14, "n={n} i={i}");
                    assert!(b.d1.iter().sum::<f64>().abs() < 1e-13);
                    assert!(b.d2.iter().sum::<f64>().abs() < 1e-12);
                    let h = 1e-5;
                    let (lo, hi) = (cell_basis(n, i, s - h).1, cell_basis(n, i, s + h).1);
                    for a in 0..4 {
                        assert!(((hi.v[a] - lo.v[a]) / (2.0 * h) - b.d1[a]).abs() < 1e-8);
                        assert!(((hi.d1[a] - lo.d1[a]) / (2.0 * h) - b.d2[a]).abs() < 1e-7);
                    }
                }
            }
        }
    }

    /// The closed form is the uniform cubic B-spline basis.
    #[test]
    fn closed_form_is_the_uniform_basis() {
        for q in 0..=16 {
            let s = q as f64 / 16.0;
            let b = eval_uniform(s);
            for (got, want) in b.v.iter().zip(textbook(s)) {
                assert!((got - want).abs() < 1e-15, "s = {s}");
            }
        }
    }

    /// Not a knot: with any coefficients, the third derivative does not jump at nodes 1 and
    /// n − 2 (a cubic there spans two cells), and it does jump at the nodes between.
    #[test]
    fn no_knot_at_the_second_and_penultimate_nodes() {
        // U‴ on every cell, by the finite difference of U″ (linear in s).
        let third = |n: usize, i: usize, d: &[f64]| {
            let (a0, b0) = cell_basis(n, i, 0.0);
            let (_, b1) = cell_basis(n, i, 1.0);
            (0..4)
                .map(|a| d[a0 + a] * (b1.d2[a] - b0.d2[a]))
                .sum::<f64>()
        };
        for n in [4usize, 5, 6, 9] {
            let d: Vec<f64> = (0..n)
                .map(|k| ((k * k * 7 + 3 * k) % 13) as f64 - 6.0)
                .collect();
            let jump = |node: usize| third(n, node, &d) - third(n, node - 1, &d);
            assert!(jump(1).abs() < 1e-12, "n = {n}");
            assert!(jump(n - 2).abs() < 1e-12, "n = {n}");
            if n >= 5 {
                assert!(jump(2).abs() > 1e-3, "n = {n}: node 2 is a knot");
            }
        }
    }
}
