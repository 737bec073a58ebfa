//! The bicubic spline `h(x, y) = Σ_ab c_ab B_a(x / dx) B_b(y / dy)`: one coefficient per grid
//! node (the basis of [`super::basis`]), evaluated in O(1) from the cell lookup and the 4 × 4
//! coefficients around it.

use nalgebra::RealField;

use core::any::Any;

use super::basis::cell_basis;
use super::interior;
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
    /// More than [`MAX_NODES`] nodes along an axis (the cell lookup's integers are 32-bit).
    #[error("the grid is {nx} × {ny}: at most 2³¹ − 1 nodes along an axis")]
    TooLarge {
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
    },
    /// A spacing is not a positive finite number.
    #[error("the grid spacing must be positive and finite")]
    BadSpacing,
}

/// `1.5 · 2⁵²`: a sum with it rounds to a whole number, held in its low bits (the cell
/// lookup).
pub(super) const ROUND: f64 = 6_755_399_441_055_744.0;

/// The most nodes a spline has along an axis, `2³¹ − 1` (far beyond any elevation model:
/// 4 such rows of `f64` are 64 GB).
pub const MAX_NODES: usize = (1 << 31) - 1;

/// The interpolating bicubic spline with not-a-knot ends on an `nx × ny` grid with spacings
/// `dx`, `dy`: node `(i, j)` at `(i·dx, j·dy)`. The coefficients `c[j·nx + i]` (row `j` from
/// the south, column `i` from the west) are borrowed through `C: AsRef<[T]>` — a `&[T]` (an
/// embedded build can put them in flash), a `Vec<T>` or an `Arc<[T]>`.
#[derive(Clone, Copy, Debug)]
pub struct BicubicSpline<T, C> {
    /// Nodes along x and y, at most [`MAX_NODES`]: as 32-bit numbers, so that the compiler
    /// sees that the window's indices cannot overflow (and drops their checks).
    nx: u32,
    ny: u32,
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
        if nx.max(ny) > MAX_NODES {
            return Err(GridError::TooLarge { nx, ny });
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
            nx: nx as u32,
            ny: ny as u32,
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
        (self.nx as usize, self.ny as usize)
    }
    /// Spacings `dx`, `dy`.
    pub fn spacing(&self) -> (T, T) {
        (self.dx, self.dy)
    }
    /// The largest x and y of the grid, `((nx − 1) dx, (ny − 1) dy)`; the smallest are 0.
    pub fn extent(&self) -> (T, T) {
        (
            self.dx * lit(f64::from(self.nx - 1)),
            self.dy * lit(f64::from(self.ny - 1)),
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

    /// The cell along an axis at `u` (node units) and the local coordinate in it: `u`
    /// clamped to the grid's cells `[0, n − 2]` (`last_cell`; NaN gives 0), and of that
    /// `c` the cell `k = round(c − 1/2)` — `⌊c⌋`, or `c − 1` when `c` is a whole number,
    /// where the two cells meet and give the same spline (C²) — so off the grid the
    /// boundary cell's polynomial continues; the local coordinate is `u − k`.
    ///
    /// The rounding is the sum `(c − 1/2) + 1.5·2⁵²`, whose low 32 bits are `k` (its ulp is
    /// 1; `n < 2³¹` by [`BicubicSpline::new`]), and `k` as a number is that sum minus
    /// `1.5·2⁵²`: a few instructions, where a conversion to an integer and back checks for
    /// overflow and NaN. (In `f64`: `core` has no `floor`, and number types that carry
    /// derivatives, such as dual numbers, need not have one.)
    #[inline(always)]
    fn cell(last_cell: T, u: T) -> (usize, T) {
        // `max`/`min` of a NaN give the other operand.
        let c: f64 = nalgebra::try_convert(u.max(T::zero()).min(last_cell)).unwrap_or(0.0);
        let sum = (c - 0.5) + ROUND;
        let k = sum.to_bits() as u32;
        (k as usize, u - lit::<T>(sum - ROUND))
    }

    /// The cells and local coordinates at `(x, y)`.
    #[inline(always)]
    fn cells(&self, x: T, y: T) -> ((usize, T), (usize, T)) {
        (
            Self::cell(self.last_cell[0], x * self.inv[0]),
            Self::cell(self.last_cell[1], y * self.inv[1]),
        )
    }

    /// The 4 × 4 coefficients whose first column is `a0` and first row `b0`, by rows, or
    /// `None` if they are not all there (never, for a cell of the grid: [`BicubicSpline::new`]
    /// checked the length). One bounds check, on the window of `3 nx + 4` coefficients from
    /// the first: `nx` is a 32-bit number, so the compiler sees that the rows lie in it.
    #[inline(always)]
    fn row_refs(&self, a0: usize, b0: usize) -> Option<[&[T; 4]; 4]> {
        let nx = self.nx as usize;
        let start = b0 * nx + a0;
        let w = self.coefficients.as_ref().get(start..start + 3 * nx + 4)?;
        let row = |b: usize| w[b * nx..].first_chunk::<4>();
        Some([row(0)?, row(1)?, row(2)?, row(3)?])
    }

    /// The rows of [`BicubicSpline::row_refs`], copied.
    #[inline(always)]
    fn rows(&self, a0: usize, b0: usize) -> [[T; 4]; 4] {
        self.row_refs(a0, b0)
            .expect("the cell's window is on the grid, whose length new() checked")
            .map(|r| *r)
    }

    /// The cell `(i, j)` and local coordinates `(s, t)` at `(x, y)` (for the tests that
    /// compare [`BicubicSpline::eval_scaled`] with [`BicubicSpline::eval_cell`]).
    pub fn locate(&self, x: T, y: T) -> (usize, T, usize, T) {
        let ((i, s), (j, t)) = self.cells(x, y);
        (i, s, j, t)
    }

    /// `h`, `∇h` and the Hessian of `h` at `(x, y)`. Off the grid the polynomial of the
    /// nearest boundary cell continues (smoothly, for the integrator's trial stages); a run
    /// stops at the grid's edge.
    #[inline(always)]
    pub fn eval(&self, x: T, y: T) -> HeightEval<T> {
        self.eval_scaled(x, y, &self.factors)
    }

    /// `k·h` and its derivatives at `(x, y)`, given `factors = self.factors(k)`: in `f64` on
    /// the cells away from the ends of both axes by `interior`'s two-wide vectors, otherwise
    /// by [`BicubicSpline::eval_cell`].
    #[inline(always)]
    pub fn eval_scaled(&self, x: T, y: T, factors: &[T; 6]) -> HeightEval<T> {
        if let Some(e) = self.interior_f64(x, y, factors) {
            return e;
        }
        let ((i, s), (j, t)) = self.cells(x, y);
        self.eval_cell(i, s, j, t, factors)
    }

    /// [`interior`]'s cell lookup and kernel when `T` is `f64` and `(x, y)` is in a cell away
    /// from the ends of both axes, else `None`. The type tests are `TypeId` comparisons of the
    /// monomorphized code, decided at compile time: for `f32` or dual numbers this is `None`
    /// and vanishes.
    #[inline(always)]
    fn interior_f64(&self, x: T, y: T, factors: &[T; 6]) -> Option<HeightEval<T>> {
        fn f64s<T: 'static, const N: usize>(v: &[T; N]) -> Option<&[f64; N]> {
            (v as &dyn Any).downcast_ref::<[f64; N]>()
        }
        let (&[x, y], inv, last) = (f64s(&[x, y])?, f64s(&self.inv)?, f64s(&self.last_cell)?);
        let ([i, j], st) = interior::cells([x, y], inv, last);
        // 1 ≤ i ≤ nx − 3 and 1 ≤ j ≤ ny − 3, each in one comparison.
        let (nx, ny) = (self.nx as usize, self.ny as usize);
        if !(i.wrapping_sub(1) < nx - 3 && j.wrapping_sub(1) < ny - 3) {
            return None;
        }
        let [r0, r1, r2, r3] = self.row_refs(i - 1, j - 1)?;
        let rows = [f64s(r0)?, f64s(r1)?, f64s(r2)?, f64s(r3)?];
        let e = interior::eval(rows, st, f64s(factors)?);
        (&e as &dyn Any).downcast_ref::<HeightEval<T>>().copied()
    }

    /// `k·h` and its derivatives on the cell `(i, j)` at `(s, t)`, for any number type and
    /// cell: the basis of each axis (folded at the ends), the window combined along y
    /// (`along_y`), then six dot products along x.
    #[inline(always)]
    pub fn eval_cell(&self, i: usize, s: T, j: usize, t: T, factors: &[T; 6]) -> HeightEval<T> {
        let (a0, bx) = cell_basis(self.nx as usize, i, s);
        let (b0, by) = cell_basis(self.ny as usize, j, t);
        let w = along_y(&self.rows(a0, b0), &by);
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
        let ((i, s), (j, t)) = self.cells(x, y);
        let (a0, bx) = cell_basis(self.nx as usize, i, s);
        let (b0, by) = cell_basis(self.ny as usize, j, t);
        let [r0, r1, r2, r3] = self.rows(a0, b0);
        let v = &by.v;
        let w: [T; 4] = core::array::from_fn(|a| {
            let d = [r0[a] - r1[a], r2[a] - r1[a], r3[a] - r1[a]];
            (d[0] * v[0] + d[1] * v[2]) + (d[2] * v[3] + r1[a])
        });
        dot(&w, &bx.v)
    }
}

/// The window `r` (rows `b = 0 … 3`, columns `a`) combined along y with the weights `by`:
/// `w_a = Σ_b r_ba V_b`, `w′_a = Σ_b r_ba V′_b`, `w″_a = Σ_b r_ba V″_b`. The weights sum to 1,
/// 0 and 0 (constants are reproduced), so row 1 enters through the other rows' differences
/// `δ_b = r_b − r_1`: `w = (δ_0 V_0 + δ_2 V_2) + (δ_3 V_3 + r_1)`, `w′ = (δ_0 V′_0 + δ_2 V′_2) +
/// δ_3 V′_3`, likewise `w″` — nine products per column instead of twelve.
/// [`interior`]'s kernel sums in the same order.
#[inline(always)]
fn along_y<T: RealField + Copy>(r: &[[T; 4]; 4], by: &super::basis::Basis<T>) -> [[T; 4]; 3] {
    let diff = |b: usize| -> [T; 4] { core::array::from_fn(|a| r[b][a] - r[1][a]) };
    let d = [diff(0), diff(2), diff(3)];
    let (v, d1, d2) = (&by.v, &by.d1, &by.d2);
    [
        core::array::from_fn(|a| (d[0][a] * v[0] + d[1][a] * v[2]) + (d[2][a] * v[3] + r[1][a])),
        core::array::from_fn(|a| (d[0][a] * d1[0] + d[1][a] * d1[2]) + d[2][a] * d1[3]),
        core::array::from_fn(|a| (d[0][a] * d2[0] + d[1][a] * d2[2]) + d[2][a] * d2[3]),
    ]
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

#[inline(always)]
fn dot<T: RealField + Copy>(a: &[T; 4], b: &[T; 4]) -> T {
    // Lanes (0, 1) and (2, 3) side by side: the pairing two-wide vector units take.
    (a[0] * b[0] + a[2] * b[2]) + (a[1] * b[1] + a[3] * b[3])
}
