//! The cubic B-spline basis of the not-a-knot interpolant on the nodes `0, 1, …, n − 1` (in
//! units of the grid spacing).
//!
//! Interpolating at every node with not-a-knot ends means dropping the knots at nodes 1 and
//! `n − 2`: the knots are `t = (0, 0, 0, 0, 2, 3, …, n − 3, n − 1, n − 1, n − 1, n − 1)`
//! (`n + 4` of them, `n` B-splines `B_0 … B_{n−1}`), exactly FITPACK's choice for an
//! interpolating (`s = 0`) cubic. On the knot span `[t_μ, t_{μ+1})` the four B-splines
//! `B_{μ−3} … B_μ` are non-zero; away from the ends (`7 ≤ μ ≤ n − 5`) they are the uniform
//! cubic B-splines, elsewhere Cox–de Boor's recursion gives them.

use nalgebra::RealField;

use crate::kinematics::lit;

/// The four non-zero B-splines on a span and their first and second derivatives (per unit of
/// the normalized coordinate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basis<T> {
    /// `B_{μ−3+a}(u)`, `a = 0..4`.
    pub v: [T; 4],
    /// `B′`.
    pub d1: [T; 4],
    /// `B″`.
    pub d2: [T; 4],
}

/// Knot `t_k` of the not-a-knot knot vector on `n ≥ 4` nodes.
#[inline]
pub const fn knot(n: usize, k: usize) -> usize {
    if k <= 3 {
        0
    } else if k >= n {
        n - 1
    } else {
        k - 2
    }
}

/// The span `μ` (`3 ≤ μ ≤ n − 1`) whose interval `[t_μ, t_{μ+1}]` holds `u`; `u` outside
/// `[0, n − 1]` (or NaN) gets the first or last span, whose polynomial continues smoothly.
#[inline]
pub fn span<T: RealField + Copy>(n: usize, u: T) -> usize {
    // Floored as an f64 (exact for f32 and f64; number types that carry derivatives, such
    // as dual numbers, need not have a floor). `f64::floor` is not in `core`: `as`
    // truncates towards zero, one less below an integer floors it. `max` maps NaN to −1.
    let u: f64 = nalgebra::try_convert::<T, f64>(u).unwrap_or(0.0);
    let u = u.max(-1.0).min(n as f64);
    let truncated = u as isize;
    let cell = if (truncated as f64) > u {
        truncated - 1
    } else {
        truncated
    };
    (cell + 2).clamp(3, n as isize - 1) as usize
}

/// The basis on span `mu` at `u`.
#[inline]
pub fn basis<T: RealField + Copy>(n: usize, mu: usize, u: T) -> Basis<T> {
    if mu >= 7 && mu + 5 <= n {
        uniform(u - lit((mu - 2) as f64))
    } else {
        cox_de_boor(n, mu, u)
    }
}

/// The uniform cubic B-splines at the local coordinate `s ∈ [0, 1)` of their span.
#[inline]
pub fn uniform<T: RealField + Copy>(s: T) -> Basis<T> {
    let sixth: T = lit(1.0 / 6.0);
    let half: T = lit(0.5);
    let one = T::one();
    let two: T = lit(2.0);
    let three: T = lit(3.0);
    let s2 = s * s;
    let s3 = s2 * s;
    let m = one - s;
    Basis {
        v: [
            m * m * m * sixth,
            (three * s3 - lit::<T>(6.0) * s2 + lit(4.0)) * sixth,
            (-three * s3 + three * s2 + three * s + one) * sixth,
            s3 * sixth,
        ],
        d1: [
            -m * m * half,
            (three * s2 - two * two * s) * half,
            (-three * s2 + two * s + one) * half,
            s2 * half,
        ],
        d2: [m, three * s - two, one - three * s, s],
    }
}

/// Cox–de Boor's recursion with derivatives (Piegl & Tiller, *The NURBS Book*, A2.3), for
/// the spans near the ends where the knots are not uniform.
pub fn cox_de_boor<T: RealField + Copy>(n: usize, mu: usize, u: T) -> Basis<T> {
    const P: usize = 3;
    let t = |k: usize| -> T { lit(knot(n, k) as f64) };
    let zero = T::zero();
    let mut ndu = [[zero; 4]; 4];
    let mut left = [zero; 4];
    let mut right = [zero; 4];
    ndu[0][0] = T::one();
    for j in 1..=P {
        left[j] = u - t(mu + 1 - j);
        right[j] = t(mu + j) - u;
        let mut saved = zero;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[zero; 4]; 3];
    for (j, d) in ders[0].iter_mut().enumerate() {
        *d = ndu[j][P];
    }
    for r in 0..=P {
        let (mut s1, mut s2) = (0usize, 1usize);
        let mut a = [[zero; 4]; 2];
        a[0][0] = T::one();
        for k in 1..=2usize {
            let mut d = zero;
            let rk = r as isize - k as isize;
            let pk = P - k;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                P - r
            };
            for j in j1..=j2 {
                let c = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][c];
                d += a[s2][j] * ndu[c][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            core::mem::swap(&mut s1, &mut s2);
        }
    }
    let three: T = lit(3.0);
    let six: T = lit(6.0);
    for d in &mut ders[1] {
        *d *= three;
    }
    for d in &mut ders[2] {
        *d *= six;
    }
    Basis {
        v: ders[0],
        d1: ders[1],
        d2: ders[2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Away from the ends the recursion gives the uniform B-splines.
    #[test]
    fn uniform_path_matches_the_recursion() {
        let n = 20;
        for mu in 7..=n - 5 {
            for k in 0..10 {
                let u = (mu - 2) as f64 + k as f64 / 10.0;
                let a = uniform(u - (mu - 2) as f64);
                let b = cox_de_boor(n, mu, u);
                for i in 0..4 {
                    assert!((a.v[i] - b.v[i]).abs() < 1e-14);
                    assert!((a.d1[i] - b.d1[i]).abs() < 1e-13);
                    assert!((a.d2[i] - b.d2[i]).abs() < 1e-12);
                }
            }
        }
    }

    /// Partition of unity on every span, derivatives summing to zero, and `B′`, `B″` against
    /// central differences.
    #[test]
    fn partition_of_unity_and_derivatives() {
        for n in [4usize, 5, 6, 7, 8, 12] {
            for i in 0..=(n - 1) * 16 {
                let u = i as f64 / 16.0;
                let mu = span(n, u);
                let b = basis(n, mu, u);
                assert!((b.v.iter().sum::<f64>() - 1.0).abs() < 1e-14, "n={n} u={u}");
                assert!(b.d1.iter().sum::<f64>().abs() < 1e-12);
                assert!(b.d2.iter().sum::<f64>().abs() < 1e-11);
                let h = 1e-5;
                let (lo, hi) = (basis(n, mu, u - h), basis(n, mu, u + h));
                for a in 0..4 {
                    assert!(((hi.v[a] - lo.v[a]) / (2.0 * h) - b.d1[a]).abs() < 1e-8);
                    assert!(((hi.d1[a] - lo.d1[a]) / (2.0 * h) - b.d2[a]).abs() < 1e-7);
                }
            }
        }
    }

    #[test]
    fn spans() {
        assert_eq!(span(4, 0.0), 3);
        assert_eq!(span(4, 3.0), 3);
        assert_eq!(span(10, 1.5), 3);
        assert_eq!(span(10, 2.0), 4);
        assert_eq!(span(10, 8.5), 9);
        assert_eq!(span(10, 9.0), 9);
        assert_eq!(span(10, -5.0), 3);
        assert_eq!(span(10, 1e300), 9);
        assert_eq!(span(10, f64::NAN), 3);
    }
}
