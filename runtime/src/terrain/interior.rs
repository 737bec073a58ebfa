//! The spline's kernel in `f64` on the cells away from the grid's ends, where the basis is
//! the uniform cubic B-splines on both axes (every cell but the first and last of each
//! axis), in two-wide vectors ([`wide::f64x2`]: SSE2 on x86-64, NEON on AArch64, plain
//! pairs elsewhere). The same arithmetic, in the same order, as
//! [`super::BicubicSpline::eval_cell`]'s general path (which every other number type — f32,
//! dual numbers — and the end cells take), so the two agree bit for bit; about two thirds of
//! its instructions.
//!
//! The order of work, with the 4 × 4 window `c_ab` (column `a`, row `b`) held as rows of two
//! pairs `(c_0b, c_1b), (c_2b, c_3b)`:
//! 1. the y basis `V_b, V′_b, V″_b` at `t`, each number in both lanes, and the window combined
//!    along y: `w_a = Σ_b c_ab V_b`, `w′_a = Σ_b c_ab V′_b`, `w″_a = Σ_b c_ab V″_b`, two
//!    columns per vector, row by row (few values live: SSE2 has 16 registers);
//! 2. the x basis at `s` as pairs `(B_0, B_1), (B_2, B_3)` from `A = (1 − s, s)`: the outer
//!    B-splines are `A³/6` and the inner ones `(A/2 − 1) A² + 2/3` (the same polynomial at `s`
//!    and at `1 − s`), so one vector expression per pair with constants per lane;
//! 3. the six outputs `Σ_a w_a B_a` … as lane products, summed across lanes two outputs at
//!    a time, times the derivative factors.

use wide::f64x2;

use super::spline::{HeightEval, ROUND};

/// The cells `(i, j)` and local coordinates `(s, t)` at `(x, y)`, both axes at once: the
/// arithmetic of the general path's cell lookup (`BicubicSpline::cell`), lane by lane — node
/// units `u = x / dx`, clamped to `[0, last]`, rounded as `(c − 1/2) + 1.5·2⁵²` (its low 32
/// bits are the cell), and `u` minus the cell. `fast_max` is SSE2's `maxpd`, which gives
/// its second operand (0) for a NaN, as the scalar `max` does.
#[inline(always)]
pub(crate) fn cells(p: [f64; 2], inv: &[f64; 2], last: &[f64; 2]) -> ([usize; 2], f64x2) {
    let u = f64x2::new(p) * f64x2::new(*inv);
    let c = u.fast_max(f64x2::ZERO).fast_min(f64x2::new(*last));
    let sum = (c - f64x2::HALF) + f64x2::splat(ROUND);
    let st = u - (sum - f64x2::splat(ROUND));
    let [a, b] = sum.to_array();
    (
        [a.to_bits() as u32 as usize, b.to_bits() as u32 as usize],
        st,
    )
}

/// `(a, b)`.
#[inline(always)]
fn pair(a: f64, b: f64) -> f64x2 {
    f64x2::new([a, b])
}

/// `(a.0 + a.1, b.0 + b.1)`: two lane sums at once.
#[inline(always)]
fn sums(a: f64x2, b: f64x2) -> f64x2 {
    let (a, b) = (a.to_array(), b.to_array());
    pair(a[0], b[0]) + pair(a[1], b[1])
}

/// Four numbers as two pairs, `[(0, 1), (2, 3)]`.
type Four = [f64x2; 2];

/// `Σ_a w_a b_a` of two fours, still in lanes: `(w_0 b_0 + w_2 b_2, w_1 b_1 + w_3 b_3)` (the
/// pairing of [`super::spline`]'s `dot`).
#[inline(always)]
fn lanes_dot(w: &Four, b: &Four) -> f64x2 {
    w[0] * b[0] + w[1] * b[1]
}

/// Per-lane constants of [`x_basis`]: `(lane 0, lane 1)`.
const fn lanes(a: f64, b: f64) -> f64x2 {
    f64x2::new([a, b])
}

/// The x basis at `s` as pairs: `[v, v′, v″]`, each `[(B_0, B_1), (B_2, B_3)]`
/// ([`super::basis::eval_uniform`]'s numbers, lane by lane). The outer B-splines' lanes add
/// −0 where the inner ones add a constant: exact (`x + (−0) = x` for every `x`, ±0
/// included), and a constant with no all-zero lane is one operand in memory, where one
/// with a `+0` lane is built from scalars (three instructions).
#[inline(always)]
fn x_basis(s: f64) -> [Four; 3] {
    const V01: [f64x2; 3] = [
        lanes(1.0 / 6.0, 0.5),
        lanes(-0.0, -1.0),
        lanes(-0.0, 2.0 / 3.0),
    ];
    const V23: [f64x2; 3] = [
        lanes(0.5, 1.0 / 6.0),
        lanes(-1.0, -0.0),
        lanes(2.0 / 3.0, -0.0),
    ];
    const D01: [f64x2; 2] = [lanes(-0.5, 1.5), lanes(-0.0, -2.0)];
    const D23: [f64x2; 2] = [lanes(-1.5, 0.5), lanes(2.0, -0.0)];
    const E01: [f64x2; 2] = [lanes(1.0, 3.0), lanes(-0.0, -2.0)];
    const E23: [f64x2; 2] = [lanes(3.0, 1.0), lanes(-2.0, -0.0)];
    let a = pair(1.0 - s, s);
    let a2 = a * a;
    let v = [
        (a * V01[0] + V01[1]) * a2 + V01[2],
        (a * V23[0] + V23[1]) * a2 + V23[2],
    ];
    let d1 = [(a * D01[0] + D01[1]) * a, (a * D23[0] + D23[1]) * a];
    let d2 = [a * E01[0] + E01[1], a * E23[0] + E23[1]];
    [v, d1, d2]
}

/// The window combined along y (the differences form of [`super::spline`]'s `along_y`, in
/// the same order): `r1` is row 1 as two pairs, `d[k]` the differences `r_b − r_1` of rows 0,
/// 2, 3, and `y[k]` those rows' weights of one kind, each in both lanes; `base` adds row 1
/// (the values, whose weights sum to 1) or nothing (the derivatives, whose weights sum to 0).
#[inline(always)]
fn along_y(d: &[Four; 3], y: [f64x2; 3], base: Option<&Four>) -> Four {
    let mut w = [
        (d[0][0] * y[0] + d[1][0] * y[1]),
        (d[0][1] * y[0] + d[1][1] * y[1]),
    ];
    let mut tail = [d[2][0] * y[2], d[2][1] * y[2]];
    if let Some(r1) = base {
        tail = [tail[0] + r1[0], tail[1] + r1[1]];
    }
    w = [w[0] + tail[0], w[1] + tail[1]];
    w
}

/// Four numbers as two pairs.
#[inline(always)]
fn four(r: &[f64; 4]) -> Four {
    [pair(r[0], r[1]), pair(r[2], r[3])]
}

/// `a − b`, pair by pair.
#[inline(always)]
fn minus(a: &Four, b: &Four) -> Four {
    [a[0] - b[0], a[1] - b[1]]
}

/// `h` and its derivatives per node spacing, times `factors` (see
/// [`super::BicubicSpline::factors`]), at `(s, t)` in a uniform cell whose 4 × 4 window of
/// coefficients is `rows` (`rows[b][a]`: column `a`, row `b`).
#[inline(always)]
pub(crate) fn eval(rows: [&[f64; 4]; 4], st: f64x2, factors: &[f64; 6]) -> HeightEval<f64> {
    let [s, t] = st.to_array();
    let c = f64x2::splat;
    // The y basis of rows 0, 2 and 3, as eval_uniform computes it (row 1's is implied).
    let m = 1.0 - t;
    let (t2, m2) = (t * t, m * m);
    let yv = [
        c(m * (1.0 / 6.0) * m2),
        c((m * 0.5 - 1.0) * m2 + 2.0 / 3.0),
        c(t * (1.0 / 6.0) * t2),
    ];
    let yd = [c(m * -0.5 * m), c((m * -1.5 + 2.0) * m), c(t * 0.5 * t)];
    let ye = [c(m), c(m * 3.0 - 2.0), c(t)];
    let r1 = four(rows[1]);
    let d = [
        minus(&four(rows[0]), &r1),
        minus(&four(rows[2]), &r1),
        minus(&four(rows[3]), &r1),
    ];
    let (wv, wd, we) = (
        along_y(&d, yv, Some(&r1)),
        along_y(&d, yd, None),
        along_y(&d, ye, None),
    );
    let [xv, xd, xe] = x_basis(s);
    let f = factors;
    let h_hx = sums(lanes_dot(&wv, &xv), lanes_dot(&wv, &xd)) * pair(f[0], f[1]);
    let hy_hxx = sums(lanes_dot(&wd, &xv), lanes_dot(&wv, &xe)) * pair(f[2], f[3]);
    let hxy_hyy = sums(lanes_dot(&wd, &xd), lanes_dot(&we, &xv)) * pair(f[4], f[5]);
    let ([h, hx], [hy, hxx], [hxy, hyy]) = (h_hx.to_array(), hy_hxx.to_array(), hxy_hyy.to_array());
    HeightEval {
        h,
        hx,
        hy,
        hxx,
        hxy,
        hyy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::basis::eval_uniform;

    /// The pairs of the x basis are the one-axis basis, bit for bit.
    #[test]
    fn x_pairs_match_the_one_axis_basis() {
        for q in 0..=16 {
            let s = q as f64 / 16.0;
            let x = x_basis(s);
            let b = eval_uniform(s);
            for (k, want) in [b.v, b.d1, b.d2].iter().enumerate() {
                let (a, c) = (x[k][0].to_array(), x[k][1].to_array());
                assert_eq!(&[a[0], a[1], c[0], c[1]], want, "s = {s}, kind {k}");
            }
        }
    }
}
