//! The not-a-knot cubic B-spline basis as polynomials per grid cell, computed at compile
//! time: on cell `[i, i + 1]` (node units) with local coordinate `s = u − i`, the four
//! non-zero B-splines `B_{a0} … B_{a0+3}` (`a0 = clamp(i − 1, 0, n − 4)`) are cubics in `s`.
//! Away from the ends (`5 ≤ i ≤ n − 7`) they are the uniform cubic B-splines; the five cells
//! at each end have their own cubics, and these do not depend on `n` once `n ≥`
//! [`TABLE_MIN_NODES`] (the knots within reach of an end cell are the same for every such
//! `n`). So eleven tables cover every cell of every grid that large: evaluating the basis is a
//! table lookup and Horner's rule, with no division and no recursion.

use nalgebra::RealField;

use super::basis::{knot, Basis};
use crate::kinematics::lit;

/// Grids with at least this many nodes along an axis evaluate that axis from [`CELLS`];
/// smaller ones use Cox–de Boor's recursion.
pub const TABLE_MIN_NODES: usize = 11;

/// Cells with their own polynomials at each end of an axis.
const END_CELLS: usize = 5;

/// The grid the tables are computed on (any `n ≥ TABLE_MIN_NODES` gives the same tables).
const N0: usize = 32;

/// The basis on one cell as polynomials in `s`: `v[k][a]` is the coefficient of `s^k` in
/// `B_{a0+a}`, `d1` and `d2` those of `B′` and `B″` (per node spacing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellPolynomials {
    /// `B`, powers 0…3 of `s`.
    pub v: [[f64; 4]; 4],
    /// `B′`, powers 0…2.
    pub d1: [[f64; 4]; 3],
    /// `B″`, powers 0…1.
    pub d2: [[f64; 4]; 2],
}

/// The tables: the five cells at the start (`i = 0 … 4`), the uniform cells, and the five at
/// the end (`i = n − 6 … n − 2`), in that order; [`table_index`] picks one.
pub const CELLS: [CellPolynomials; 2 * END_CELLS + 1] = tables();

/// Which of [`CELLS`] holds cell `i` of an axis of `n ≥ TABLE_MIN_NODES` nodes.
#[inline(always)]
pub fn table_index(n: usize, i: usize) -> usize {
    let from_end = n - 2 - i;
    if i < END_CELLS {
        i
    } else if from_end < END_CELLS {
        2 * END_CELLS - from_end
    } else {
        END_CELLS
    }
}

/// Whether cell `i` of an axis of `n ≥ TABLE_MIN_NODES` nodes is uniform (`5 ≤ i ≤ n − 7`),
/// in one comparison.
#[inline(always)]
pub fn is_uniform(n: usize, i: usize) -> bool {
    i.wrapping_sub(END_CELLS) < n - (2 * END_CELLS + 1)
}

/// The index of the first of the four B-splines non-zero on cell `i`.
#[inline(always)]
pub fn first_index(n: usize, i: usize) -> usize {
    i.saturating_sub(1).min(n - 4)
}

/// The basis from a cell's polynomials at `s`, by Horner's rule (four B-splines at once).
#[inline(always)]
pub fn eval_cell<T: RealField + Copy>(p: &CellPolynomials, s: T) -> Basis<T> {
    let c = |q: &[f64; 4]| -> [T; 4] { [lit(q[0]), lit(q[1]), lit(q[2]), lit(q[3])] };
    // a·s + b, lane by lane.
    let step = |a: [T; 4], b: &[f64; 4]| -> [T; 4] {
        let b = c(b);
        [
            a[0] * s + b[0],
            a[1] * s + b[1],
            a[2] * s + b[2],
            a[3] * s + b[3],
        ]
    };
    Basis {
        v: step(step(step(c(&p.v[3]), &p.v[2]), &p.v[1]), &p.v[0]),
        d1: step(step(c(&p.d1[2]), &p.d1[1]), &p.d1[0]),
        d2: step(c(&p.d2[1]), &p.d2[0]),
    }
}

/// The uniform cubic B-splines at `s ∈ [0, 1]` with few operations: the outer two in closed
/// form, `B_1` from its polynomial and `B_2` from the sums (`Σ B = 1`, `Σ B′ = Σ B″ = 0`).
#[inline(always)]
pub fn eval_uniform<T: RealField + Copy>(s: T) -> Basis<T> {
    let one = T::one();
    let half: T = lit(0.5);
    let two: T = lit(2.0);
    let three: T = lit(3.0);
    let m = one - s;
    let (s2, m2) = (s * s, m * m);
    let (hs2, hm2) = (half * s2, half * m2);
    let (v0, v3) = (hm2 * m * lit(1.0 / 3.0), hs2 * s * lit(1.0 / 3.0));
    // B_1 = s³/2 − s² + 2/3, B_1′ = 3s²/2 − 2s, B_1″ = 3s − 2.
    let v1 = (half * s - one) * s2 + lit(2.0 / 3.0);
    let d1 = (three * hs2) - two * s;
    let dd1 = three * s - two;
    Basis {
        v: [v0, v1, one - (v0 + v1 + v3), v3],
        d1: [-hm2, d1, hm2 - d1 - hs2, hs2],
        d2: [m, dd1, -(m + dd1 + s), s],
    }
}

const fn tables() -> [CellPolynomials; 2 * END_CELLS + 1] {
    let mut t = [cell_polynomials(N0, N0 / 2); 2 * END_CELLS + 1];
    let mut k = 0;
    while k < END_CELLS {
        t[k] = cell_polynomials(N0, k);
        t[2 * END_CELLS - k] = cell_polynomials(N0, N0 - 2 - k);
        k += 1;
    }
    t
}

/// The B-splines non-zero on cell `c` of an `n`-node axis (`n ≤ N0`) as polynomials in `s`,
/// by Cox–de Boor's recursion on polynomials: `B_{k,0} = 1` on the knot span holding the
/// cell, and `B_{k,p} = (u − t_k)/(t_{k+p} − t_k) B_{k,p−1} + (t_{k+p+1} − u)/(t_{k+p+1} −
/// t_{k+1}) B_{k+1,p−1}` with `u = c + s`.
const fn cell_polynomials(n: usize, c: usize) -> CellPolynomials {
    let mut b = [[0.0f64; 4]; N0 + 4];
    let mut k = 0;
    while k + 1 < n + 4 {
        if knot(n, k) <= c && c < knot(n, k + 1) {
            b[k][0] = 1.0;
        }
        k += 1;
    }
    let mut p = 1;
    while p <= 3 {
        let mut k = 0;
        // In place: the new B_{k,p} reads the old B_{k,p−1} and B_{k+1,p−1}.
        while k + p + 1 < n + 4 {
            let mut out = [0.0f64; 4];
            let (t0, t1) = (knot(n, k), knot(n, k + p));
            if t1 > t0 {
                let d = (t1 - t0) as f64;
                out = add_linear(out, b[k], (c as f64 - t0 as f64) / d, 1.0 / d);
            }
            let (t0, t1) = (knot(n, k + 1), knot(n, k + p + 1));
            if t1 > t0 {
                let d = (t1 - t0) as f64;
                out = add_linear(out, b[k + 1], (t1 as f64 - c as f64) / d, -1.0 / d);
            }
            b[k] = out;
            k += 1;
        }
        p += 1;
    }
    let a0 = if c == 0 {
        0
    } else if c - 1 > n - 4 {
        n - 4
    } else {
        c - 1
    };
    let mut cp = CellPolynomials {
        v: [[0.0; 4]; 4],
        d1: [[0.0; 4]; 3],
        d2: [[0.0; 4]; 2],
    };
    let mut a = 0;
    while a < 4 {
        let q = b[a0 + a];
        let mut k = 0;
        while k < 4 {
            cp.v[k][a] = q[k];
            k += 1;
        }
        cp.d1[0][a] = q[1];
        cp.d1[1][a] = 2.0 * q[2];
        cp.d1[2][a] = 3.0 * q[3];
        cp.d2[0][a] = 2.0 * q[2];
        cp.d2[1][a] = 6.0 * q[3];
        a += 1;
    }
    cp
}

/// `acc + (α + β s) · q` for polynomials by power of `s` (the product stays cubic: `q` is of
/// degree `p − 1 ≤ 2`).
const fn add_linear(mut acc: [f64; 4], q: [f64; 4], alpha: f64, beta: f64) -> [f64; 4] {
    let mut j = 0;
    while j < 4 {
        acc[j] += alpha * q[j];
        if j > 0 {
            acc[j] += beta * q[j - 1];
        }
        j += 1;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::basis::{cox_de_boor, span, uniform};

    /// Every cell of every axis from 11 to 40 nodes: the tables give what Cox–de Boor's
    /// recursion gives, at the cell's ends and inside, with the same first index.
    #[test]
    fn tables_match_the_recursion() {
        for n in TABLE_MIN_NODES..=40 {
            for i in 0..n - 1 {
                for q in 0..=8 {
                    let s = q as f64 / 8.0;
                    let u = i as f64 + s;
                    // The recursion's span for the cell (its right end belongs to the cell).
                    let mu = span(n, i as f64 + 0.5);
                    let want = cox_de_boor(n, mu, u);
                    let got = eval_cell(&CELLS[table_index(n, i)], s);
                    assert_eq!(is_uniform(n, i), table_index(n, i) == END_CELLS);
                    assert_eq!(first_index(n, i), mu - 3, "n = {n}, cell {i}");
                    for a in 0..4 {
                        assert!((got.v[a] - want.v[a]).abs() < 1e-14, "n={n} i={i} s={s}");
                        assert!((got.d1[a] - want.d1[a]).abs() < 1e-13, "n={n} i={i} s={s}");
                        assert!((got.d2[a] - want.d2[a]).abs() < 1e-12, "n={n} i={i} s={s}");
                    }
                }
            }
        }
    }

    /// The middle table and the short form are the uniform cubic B-spline basis.
    #[test]
    fn middle_table_is_uniform() {
        for q in 0..=16 {
            let s = q as f64 / 16.0;
            let b = uniform(s);
            for a in [eval_cell(&CELLS[END_CELLS], s), eval_uniform(s)] {
                for k in 0..4 {
                    assert!((a.v[k] - b.v[k]).abs() < 1e-15, "s = {s}");
                    assert!((a.d1[k] - b.d1[k]).abs() < 1e-15, "s = {s}");
                    assert!((a.d2[k] - b.d2[k]).abs() < 1e-15, "s = {s}");
                }
            }
        }
    }
}
