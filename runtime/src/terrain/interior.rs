//! The spline's kernel in `f64` on the cells away from the grid's ends, where the basis is
//! the uniform cubic B-splines on both axes (every cell but the first and last of each
//! axis), in two-wide vectors ([`wide::f64x2`]: SSE2 on x86-64, NEON on AArch64, plain
//! pairs elsewhere). The same arithmetic as [`super::BicubicSpline::eval_scaled`]'s general
//! path, which every other number type (f32, dual numbers) and the end cells take; about
//! half its instructions.
//!
//! The order of work:
//! 1. the uniform basis of both axes at once, lanes (x, y): `v`, `v′`, `v″` at `(s, t)`,
//!    the closed form of [`super::basis::eval_uniform`];
//! 2. each of the four rows of the 4 × 4 window dotted with each x basis, lanes
//!    (columns 0, 1) and (2, 3), and the rows summed pairwise into lanes (rows 0, 1) and
//!    (2, 3), giving `p_b = Σ_a c_ab B_a(s)` and likewise with `B′` and `B″`;
//! 3. the six outputs as dots of those with the y basis.

use wide::f64x2;

use super::spline::HeightEval;

/// `(a.0, b.0)`.
#[inline(always)]
fn lo(a: f64x2, b: f64x2) -> f64x2 {
    f64x2::new([a.as_array_ref()[0], b.as_array_ref()[0]])
}

/// `(a.1, b.1)`.
#[inline(always)]
fn hi(a: f64x2, b: f64x2) -> f64x2 {
    f64x2::new([a.as_array_ref()[1], b.as_array_ref()[1]])
}

/// Four numbers as two pairs, `[(0, 1), (2, 3)]`.
type Four = [f64x2; 2];

/// `Σ a_k b_k` of two fours.
#[inline(always)]
fn dot(a: &Four, b: &Four) -> f64 {
    (a[0] * b[0] + a[1] * b[1]).reduce_add()
}

/// The uniform cubic B-splines and their first and second derivatives at `s` (x) and `t`
/// (y), both at once: `(x, y)`, each `[v, v′, v″]`.
#[inline(always)]
fn uniform_both(s: f64, t: f64) -> ([Four; 3], [Four; 3]) {
    let st = f64x2::new([s, t]);
    let c = f64x2::splat;
    let (one, half, two, three) = (c(1.0), c(0.5), c(2.0), c(3.0));
    let m = one - st;
    let (s2, m2) = (st * st, m * m);
    let (hs2, hm2) = (half * s2, half * m2);
    let third = c(1.0 / 3.0);
    let (v0, v3) = (hm2 * m * third, hs2 * st * third);
    let v1 = (half * st - one) * s2 + c(2.0 / 3.0);
    let v2 = one - (v0 + v1 + v3);
    let e1 = three * hs2 - two * st;
    let (e0, e2, e3) = (-hm2, hm2 - e1 - hs2, hs2);
    let g1 = three * st - two;
    let (g0, g2, g3) = (m, -(m + g1 + st), st);
    let x = [
        [lo(v0, v1), lo(v2, v3)],
        [lo(e0, e1), lo(e2, e3)],
        [lo(g0, g1), lo(g2, g3)],
    ];
    let y = [
        [hi(v0, v1), hi(v2, v3)],
        [hi(e0, e1), hi(e2, e3)],
        [hi(g0, g1), hi(g2, g3)],
    ];
    (x, y)
}

/// `h` and its derivatives per node spacing, times `factors` (see
/// [`super::BicubicSpline::factors`]), at `(s, t)` in a uniform cell whose 4 × 4 window of
/// coefficients is `rows` (`rows[b][a]`: column `a`, row `b`).
#[inline(always)]
pub(crate) fn eval(rows: [&[f64; 4]; 4], s: f64, t: f64, factors: &[f64; 6]) -> HeightEval<f64> {
    let (bx, by) = uniform_both(s, t);
    let r: [Four; 4] = rows.map(|r| [f64x2::new([r[0], r[1]]), f64x2::new([r[2], r[3]])]);
    // Each row dotted with one x basis; rows (0, 1) and (2, 3) each summed into a pair.
    let along_x = |b: &Four| -> Four {
        let q: [f64x2; 4] = core::array::from_fn(|k| r[k][0] * b[0] + r[k][1] * b[1]);
        [
            lo(q[0], q[1]) + hi(q[0], q[1]),
            lo(q[2], q[3]) + hi(q[2], q[3]),
        ]
    };
    let (pv, p1, p2) = (along_x(&bx[0]), along_x(&bx[1]), along_x(&bx[2]));
    HeightEval {
        h: dot(&pv, &by[0]) * factors[0],
        hx: dot(&p1, &by[0]) * factors[1],
        hy: dot(&pv, &by[1]) * factors[2],
        hxx: dot(&p2, &by[0]) * factors[3],
        hxy: dot(&p1, &by[1]) * factors[4],
        hyy: dot(&pv, &by[2]) * factors[5],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::basis::eval_uniform;

    /// Both lanes of the two-axis closed form are the one-axis basis, bit for bit.
    #[test]
    fn both_axes_match_the_one_axis_basis() {
        for q in 0..=16 {
            let (s, t) = (q as f64 / 16.0, 1.0 - q as f64 / 23.0);
            let (x, y) = uniform_both(s, t);
            for (four, u) in [(x, s), (y, t)] {
                let b = eval_uniform(u);
                for (k, want) in [b.v, b.d1, b.d2].iter().enumerate() {
                    let (a, c) = (four[k][0].to_array(), four[k][1].to_array());
                    assert_eq!(&[a[0], a[1], c[0], c[1]], want, "u = {u}, kind {k}");
                }
            }
        }
    }
}
