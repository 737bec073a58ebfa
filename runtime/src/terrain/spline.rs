//! The bicubic spline `h(x, y) = Σ_ab c_ab B_a(x / dx) B_b(y / dy)`: one B-spline coefficient
//! per grid node, evaluated in O(1) from the cell lookup and the 4 × 4 coefficients around it.

use nalgebra::RealField;

use super::basis::{cox_de_boor, span, Basis};
use super::cells::{
    eval_cell, eval_uniform, first_index, is_uniform, table_index, CELLS, TABLE_MIN_NODES,
};
use crate::kinematics::lit;

/// `h` and its first and second derivatives at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightEval<T> {
    /// `h(x, y)`.
    pub h: T,
    /// `∂h/∂x`.
    pub hx: T,
    /// `∂h/∂y`.
    pub hy: T,
    /// `∂²h/∂x²`.
    pub hxx: T,
    /// `∂²h/∂x∂y`.
    pub hxy: T,
    /// `∂²h/∂y²`.
    pub hyy: T,
}

/// Why a spline cannot be made from the numbers given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GridError {
    /// Fewer than 4 nodes along an axis (a cubic needs 4).
    #[error("the grid is {nx} × {ny}: a bicubic spline needs at least 4 × 4 nodes")]
    TooSmall {
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
    },
    /// The coefficients are not `nx · ny` numbers.
    #[error("{len} coefficients for a {nx} × {ny} grid")]
    WrongLength {
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
        /// Numbers given.
        len: usize,
    },
    /// A spacing is not a positive finite number.
    #[error("the grid spacing must be positive and finite")]
    BadSpacing,
}

/// The interpolating bicubic spline with not-a-knot ends on an `nx × ny` grid with spacings
/// `dx`, `dy`: node `(i, j)` at `(i·dx, j·dy)`. The coefficients `c[j·nx + i]` (row `j` from
/// the south, column `i` from the west) are borrowed through `C: AsRef<[T]>` — a `&[T]` (an
/// embedded build can put them in flash), a `Vec<T>` or an `Arc<[T]>`.
#[derive(Clone, Copy, Debug)]
pub struct BicubicSpline<T, C> {
    nx: usize,
    ny: usize,
    dx: T,
    dy: T,
    /// `1/dx`, `1/dy`: metres to node units.
    inv: [T; 2],
    /// The last cell along x and y, `n − 2`, as a number (the cell lookup's clamp).
    last_cell: [T; 2],
    /// `[1, 1/dx, 1/dy, 1/dx², 1/(dx dy), 1/dy²]`: derivatives per node spacing to per metre.
    factors: [T; 6],
    coefficients: C,
}

impl<T: RealField + Copy, C: AsRef<[T]>> BicubicSpline<T, C> {
    /// A spline from its B-spline coefficients (see `fit` for computing them from heights).
    pub fn new(nx: usize, ny: usize, dx: T, dy: T, coefficients: C) -> Result<Self, GridError> {
        if nx < 4 || ny < 4 {
            return Err(GridError::TooSmall { nx, ny });
        }
        let len = coefficients.as_ref().len();
        if Some(len) != nx.checked_mul(ny) {
            return Err(GridError::WrongLength { nx, ny, len });
        }
        let finite = |d: T| d > T::zero() && d < T::max_value().unwrap_or(d + d);
        if !(finite(dx) && finite(dy)) {
            return Err(GridError::BadSpacing);
        }
        Ok(BicubicSpline {
            nx,
            ny,
            dx,
            dy,
            inv: [T::one() / dx, T::one() / dy],
            last_cell: [lit((nx - 2) as f64), lit((ny - 2) as f64)],
            factors: derivative_factors(dx, dy, T::one()),
            coefficients,
        })
    }

    /// Nodes along x and y.
    pub fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }
    /// Spacings `dx`, `dy`.
    pub fn spacing(&self) -> (T, T) {
        (self.dx, self.dy)
    }
    /// The largest x and y of the grid, `((nx − 1) dx, (ny − 1) dy)`; the smallest are 0.
    pub fn extent(&self) -> (T, T) {
        (
            self.dx * lit((self.nx - 1) as f64),
            self.dy * lit((self.ny - 1) as f64),
        )
    }
    /// Whether `(x, y)` is on the grid (boundary included).
    pub fn contains(&self, x: T, y: T) -> bool {
        let (xm, ym) = self.extent();
        x >= T::zero() && x <= xm && y >= T::zero() && y <= ym
    }
    /// The coefficients.
    pub fn coefficients(&self) -> &[T] {
        self.coefficients.as_ref()
    }

    /// The first of the four non-zero B-splines along an axis of `n` nodes at `u` (node
    /// units) and their values and derivatives per node spacing. The cell is `⌊u⌋` clamped to
    /// the grid's cells (NaN gives cell 0), so off the grid the boundary cell's polynomial
    /// continues.
    #[inline(always)]
    fn axis(n: usize, last_cell: T, u: T) -> (usize, Basis<T>) {
        if n < TABLE_MIN_NODES {
            return small_axis(n, u);
        }
        // `max`/`min` of a NaN give the other operand; the clamped u is in [0, n − 2], where
        // `as` truncates to ⌊u⌋.
        let clamped: f64 = nalgebra::try_convert(u.max(T::zero()).min(last_cell)).unwrap_or(0.0);
        let i = clamped as i64;
        let s = u - lit::<T>(i as f64);
        let i = i as usize;
        if is_uniform(n, i) {
            (i - 1, eval_uniform(s))
        } else {
            (first_index(n, i), eval_cell(&CELLS[table_index(n, i)], s))
        }
    }

    /// The 4 × 4 coefficients around `(x, y)` combined along y — for each of the 4 columns
    /// `Σ_b c_ab B_b(v)`, `Σ_b c_ab B′_b(v)` and `Σ_b c_ab B″_b(v)` — and the x basis.
    #[inline(always)]
    fn columns(&self, x: T, y: T) -> ([[T; 4]; 3], Basis<T>) {
        let (a0, bx) = Self::axis(self.nx, self.last_cell[0], x * self.inv[0]);
        let (b0, by) = Self::axis(self.ny, self.last_cell[1], y * self.inv[1]);
        let (r0, r1, r2, r3) = self.rows(a0, b0);
        let zero = T::zero();
        let mut w = [[zero; 4]; 3];
        for a in 0..4 {
            let (c0, c1, c2, c3) = (r0[a], r1[a], r2[a], r3[a]);
            w[0][a] = (c0 * by.v[0] + c1 * by.v[1]) + (c2 * by.v[2] + c3 * by.v[3]);
            w[1][a] = (c0 * by.d1[0] + c1 * by.d1[1]) + (c2 * by.d1[2] + c3 * by.d1[3]);
            w[2][a] = (c0 * by.d2[0] + c1 * by.d2[1]) + (c2 * by.d2[2] + c3 * by.d2[3]);
        }
        (w, bx)
    }

    /// The 4 × 4 coefficients whose first column is `a0` and first row `b0`.
    #[inline(always)]
    fn rows(&self, a0: usize, b0: usize) -> ([T; 4], [T; 4], [T; 4], [T; 4]) {
        let nx = self.nx;
        let start = b0 * nx + a0;
        let window = &self.coefficients.as_ref()[start..start + 3 * nx + 4];
        let row = |b: usize| -> [T; 4] {
            let r = &window[b * nx..][..4];
            [r[0], r[1], r[2], r[3]]
        };
        (row(0), row(1), row(2), row(3))
    }

    /// `h`, `∇h` and the Hessian of `h` at `(x, y)`. Off the grid the polynomial of the
    /// nearest boundary cell continues (smoothly, for the integrator's trial stages); a run
    /// stops at the grid's edge.
    #[inline(always)]
    pub fn eval(&self, x: T, y: T) -> HeightEval<T> {
        self.eval_scaled(x, y, &self.factors)
    }

    /// `k·h` and its derivatives at `(x, y)`, given `factors = self.factors(k)`.
    #[inline(always)]
    pub fn eval_scaled(&self, x: T, y: T, factors: &[T; 6]) -> HeightEval<T> {
        let (w, bx) = self.columns(x, y);
        HeightEval {
            h: dot(&w[0], &bx.v) * factors[0],
            hx: dot(&w[0], &bx.d1) * factors[1],
            hy: dot(&w[1], &bx.v) * factors[2],
            hxx: dot(&w[0], &bx.d2) * factors[3],
            hxy: dot(&w[1], &bx.d1) * factors[4],
            hyy: dot(&w[2], &bx.v) * factors[5],
        }
    }

    /// `h(x, y)` alone.
    #[inline]
    pub fn value(&self, x: T, y: T) -> T {
        let (a0, bx) = Self::axis(self.nx, self.last_cell[0], x * self.inv[0]);
        let (b0, by) = Self::axis(self.ny, self.last_cell[1], y * self.inv[1]);
        let (r0, r1, r2, r3) = self.rows(a0, b0);
        let w = core::array::from_fn(|a| {
            (r0[a] * by.v[0] + r1[a] * by.v[1]) + (r2[a] * by.v[2] + r3[a] * by.v[3])
        });
        dot(&w, &bx.v)
    }
}

impl<T: RealField + Copy, C> BicubicSpline<T, C> {
    /// `[k, k/dx, k/dy, k/dx², k/(dx dy), k/dy²]`: what [`BicubicSpline::eval_scaled`]
    /// multiplies `h, h_x, h_y, h_xx, h_xy, h_yy` by to give them times `k` (a surface
    /// `z − s·h` takes `k = −s`, so that scaling costs nothing per evaluation).
    pub fn factors(&self, k: T) -> [T; 6] {
        derivative_factors(self.dx, self.dy, k)
    }
}

fn derivative_factors<T: RealField + Copy>(dx: T, dy: T, k: T) -> [T; 6] {
    [
        k,
        k / dx,
        k / dy,
        k / (dx * dx),
        k / (dx * dy),
        k / (dy * dy),
    ]
}

/// [`BicubicSpline::axis`] for an axis of fewer than [`TABLE_MIN_NODES`] nodes: Cox–de
/// Boor's recursion on the span.
#[cold]
#[inline(never)]
fn small_axis<T: RealField + Copy>(n: usize, u: T) -> (usize, Basis<T>) {
    let mu = span(n, u);
    (mu - 3, cox_de_boor(n, mu, u))
}

#[inline(always)]
fn dot<T: RealField + Copy>(a: &[T; 4], b: &[T; 4]) -> T {
    // Lanes (0, 1) and (2, 3) side by side: the pairing two-wide vector units take.
    (a[0] * b[0] + a[2] * b[2]) + (a[1] * b[1] + a[3] * b[3])
}
