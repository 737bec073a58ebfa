//! The coefficients of the interpolating spline from the heights at the nodes: the tensor
//! product of 1-D not-a-knot interpolations, solved line by line (first along x for every row,
//! then along y for every column), in place, O(n) per line.
//!
//! The 1-D collocation matrix `A_ik = B_k(i)` depends only on the number of nodes (the knots
//! scale with the spacing). It is banded — two diagonals either side, rows 1 and `n − 2`
//! reaching two away — and factored once per axis without pivoting (its pivots stay above
//! 1/3 for every `n` (n = 4: exactly 1/3); checked in the tests).

use super::basis::{basis, span};

/// `A = LU` of the `n × n` collocation matrix, with `L` unit lower and `U` upper, both of
/// bandwidth 2.
#[derive(Clone, Debug)]
pub struct Collocation {
    /// `L[i][i−1]`, `L[i][i−2]`.
    l: Vec<[f64; 2]>,
    /// `1 / U[i][i]`, `U[i][i+1]`, `U[i][i+2]`.
    u: Vec<[f64; 3]>,
}

impl Collocation {
    /// Factors the collocation matrix of the not-a-knot cubic on `n ≥ 4` nodes.
    pub fn new(n: usize) -> Self {
        assert!(n >= 4, "the caller checks n >= 4");
        // Band storage: a[i][2 + k − i] = A[i][k] for |k − i| ≤ 2.
        let mut a = vec![[0.0f64; 5]; n];
        for (i, row) in a.iter_mut().enumerate() {
            let u = i as f64;
            let mu = span(n, u);
            let b = basis(n, mu, u);
            for (q, &value) in b.v.iter().enumerate() {
                let k = mu - 3 + q;
                let off = k as isize - i as isize;
                if off.abs() <= 2 {
                    row[(2 + off) as usize] = value;
                } else {
                    debug_assert!(value.abs() < 1e-15, "outside the band only zeros");
                }
            }
        }
        let mut l = vec![[0.0f64; 2]; n];
        for k in 0..n {
            let pivot = a[k][2];
            for i in k + 1..(k + 3).min(n) {
                let m = a[i][(2 + k) - i] / pivot;
                l[i][i - k - 1] = m;
                for j in k + 1..(k + 3).min(n) {
                    let aij = (2 + j) - i;
                    let akj = (2 + j) - k;
                    a[i][aij] -= m * a[k][akj];
                }
            }
        }
        let u = a.iter().map(|row| [1.0 / row[2], row[3], row[4]]).collect();
        Collocation { l, u }
    }

    /// The pivots `U[i][i]` (for tests).
    pub fn pivots(&self) -> impl Iterator<Item = f64> + '_ {
        self.u.iter().map(|u| 1.0 / u[0])
    }

    /// Solves `A c = b` in place for one contiguous line.
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        for i in 1..n {
            let mut s = b[i] - self.l[i][0] * b[i - 1];
            if i >= 2 {
                s -= self.l[i][1] * b[i - 2];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            if i + 1 < n {
                s -= self.u[i][1] * b[i + 1];
            }
            if i + 2 < n {
                s -= self.u[i][2] * b[i + 2];
            }
            b[i] = s * self.u[i][0];
        }
    }

    /// Solves along the slow axis of a row-major `rows × width` array: every column at once,
    /// operating on whole rows (cache-friendly).
    pub fn solve_columns(&self, data: &mut [f64], width: usize) {
        let n = data.len() / width;
        let row = |i: usize| i * width..(i + 1) * width;
        for i in 1..n {
            let (before, rest) = data.split_at_mut(i * width);
            let cur = &mut rest[..width];
            let l1 = self.l[i][0];
            let p1 = &before[row(i - 1)];
            if i >= 2 {
                let l2 = self.l[i][1];
                let p2 = &before[row(i - 2)];
                for ((c, a), b) in cur.iter_mut().zip(p1).zip(p2) {
                    *c -= l1 * a + l2 * b;
                }
            } else {
                for (c, a) in cur.iter_mut().zip(p1) {
                    *c -= l1 * a;
                }
            }
        }
        for i in (0..n).rev() {
            let (head, tail) = data.split_at_mut((i + 1) * width);
            let cur = &mut head[i * width..];
            let [inv, u1, u2] = self.u[i];
            if i + 2 < n {
                let (n1, n2) = tail.split_at(width);
                for ((c, a), b) in cur.iter_mut().zip(n1).zip(&n2[..width]) {
                    *c = (*c - u1 * a - u2 * b) * inv;
                }
            } else if i + 1 < n {
                for (c, a) in cur.iter_mut().zip(&tail[..width]) {
                    *c = (*c - u1 * a) * inv;
                }
            } else {
                for c in cur.iter_mut() {
                    *c *= inv;
                }
            }
        }
    }
}

/// Turns the heights `values[j·nx + i]` of an `nx × ny` grid (both ≥ 4) into the spline's
/// B-spline coefficients, in place.
pub fn fit_in_place(values: &mut [f64], nx: usize, ny: usize) {
    assert!(
        nx >= 4 && ny >= 4 && values.len() == nx * ny,
        "the caller checks the grid's size"
    );
    let along_x = Collocation::new(nx);
    for row in values.chunks_exact_mut(nx) {
        along_x.solve(row);
    }
    Collocation::new(ny).solve_columns(values, nx);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::BicubicSpline;

    #[test]
    fn pivots_stay_away_from_zero() {
        for n in 4..60 {
            let c = Collocation::new(n);
            assert!(c.pivots().all(|p| p > 0.33), "n = {n}");
        }
    }

    /// The spline interpolates: at every node it gives the height back.
    #[test]
    fn interpolates_the_nodes() {
        for (nx, ny) in [(4, 4), (5, 7), (9, 4), (13, 11)] {
            let heights: Vec<f64> = (0..nx * ny)
                .map(|k| ((k * 7919) % 101) as f64 / 10.0 - 5.0)
                .collect();
            let mut c = heights.clone();
            fit_in_place(&mut c, nx, ny);
            let s = BicubicSpline::new(nx, ny, 0.5, 2.0, c).unwrap();
            for j in 0..ny {
                for i in 0..nx {
                    let h = s.value(i as f64 * 0.5, j as f64 * 2.0);
                    assert!(
                        (h - heights[j * nx + i]).abs() < 1e-12,
                        "{nx}×{ny} ({i}, {j})"
                    );
                }
            }
        }
    }

    /// A cubic in x times a cubic in y is reproduced exactly (not-a-knot ends impose nothing
    /// a cubic violates).
    #[test]
    fn reproduces_bicubic_polynomials() {
        let (nx, ny, dx, dy) = (8, 6, 0.7, 1.3);
        let p = |x: f64, y: f64| {
            (1.0 + x - 0.3 * x * x + 0.05 * x.powi(3)) * (2.0 - y + 0.1 * y.powi(3))
        };
        let mut c: Vec<f64> = (0..nx * ny)
            .map(|k| p((k % nx) as f64 * dx, (k / nx) as f64 * dy))
            .collect();
        fit_in_place(&mut c, nx, ny);
        let s = BicubicSpline::new(nx, ny, dx, dy, c).unwrap();
        for k in 0..200 {
            let x = (k as f64 * 0.618).fract() * 7.0 * dx;
            let y = (k as f64 * 0.414).fract() * 5.0 * dy;
            assert!((s.value(x, y) - p(x, y)).abs() < 1e-12);
        }
    }
}
