//! The coefficients of the interpolating spline from the heights at the nodes: the tensor
//! product of 1-D not-a-knot interpolations, solved line by line (first along x for every row,
//! then along y for every column), in place, O(n) per line.
//!
//! In the basis of [`super::basis`] (uniform B-splines, the ends folded with the not-a-knot
//! conditions) interpolating at node `j` reads `(d_{j−1} + 4d_j + d_{j+1}) / 6 = h_j`, with
//! `d_{−1}` and `d_n` given by the fourth differences; rows 0 and `n − 1` then reach three
//! away, so each is replaced by itself plus row 2 (row `n − 3`): `(8d_0 − 4d_1 + 8d_2) / 6 =
//! h_0 + h_2`. The matrix is then banded — two diagonals either side — and factored once per
//! axis without pivoting (its pivots stay above 1/2 for every `n`; checked in the tests).

/// `A = LU` of the `n × n` collocation matrix (rows 0 and `n − 1` combined as above), with
/// `L` unit lower and `U` upper, both of bandwidth 2.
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
        let sixth = 1.0 / 6.0;
        let mut a = vec![[0.0f64; 5]; n];
        for row in a.iter_mut().take(n - 1).skip(1) {
            *row = [0.0, sixth, 4.0 * sixth, sixth, 0.0];
        }
        a[0] = [0.0, 0.0, 8.0 * sixth, -4.0 * sixth, 8.0 * sixth];
        a[n - 1] = [8.0 * sixth, -4.0 * sixth, 8.0 * sixth, 0.0, 0.0];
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

    /// Solves for the coefficients of one contiguous line of heights, in place.
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        // The combined end rows.
        b[0] += b[2];
        b[n - 1] += b[n - 3];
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
        // The combined end rows.
        for (first, last) in [(0, 2), (n - 1, n - 3)] {
            let (lo, hi) = data.split_at_mut(first.max(last) * width);
            let (target, source) = if first < last {
                (&mut lo[row(first)], &hi[..width])
            } else {
                (&mut hi[..width], &lo[row(last)])
            };
            target.iter_mut().zip(source).for_each(|(t, s)| *t += s);
        }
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
/// coefficients (one per node, in the basis of `basis`), in place.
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
            assert!(c.pivots().all(|p| p > 0.5), "n = {n}");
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
