//! The bicubic spline `h(x, y) = Σ_ab c_ab B_a(x / dx) B_b(y / dy)`: one B-spline coefficient
//! per grid node, evaluated in O(1) from the cell lookup and the 4 × 4 coefficients around it.

use nalgebra::RealField;

use super::basis::{basis, span, Basis};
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
    inv_dx: T,
    inv_dy: T,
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
            inv_dx: T::one() / dx,
            inv_dy: T::one() / dy,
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

    #[inline]
    fn locate(&self, x: T, y: T) -> (usize, usize, T, T) {
        let u = x * self.inv_dx;
        let v = y * self.inv_dy;
        (span(self.nx, u), span(self.ny, v), u, v)
    }

    /// `h`, `∇h` and the Hessian of `h` at `(x, y)`. Off the grid the polynomial of the
    /// nearest boundary cell continues (smoothly, for the integrator's trial stages); a run
    /// stops at the grid's edge.
    #[inline]
    pub fn eval(&self, x: T, y: T) -> HeightEval<T> {
        let (mu, nu, u, v) = self.locate(x, y);
        let bx = basis(self.nx, mu, u);
        let by = basis(self.ny, nu, v);
        let c = self.coefficients.as_ref();
        let zero = T::zero();
        // Along x first: for each of the 4 rows, the row's value and x-derivatives.
        let (mut r, mut rx, mut rxx) = ([zero; 4], [zero; 4], [zero; 4]);
        for b in 0..4 {
            let start = (nu - 3 + b) * self.nx + mu - 3;
            let row = &c[start..start + 4];
            r[b] = dot(row, &bx.v);
            rx[b] = dot(row, &bx.d1);
            rxx[b] = dot(row, &bx.d2);
        }
        let (ix, iy) = (self.inv_dx, self.inv_dy);
        HeightEval {
            h: dot4(&r, &by.v),
            hx: dot4(&rx, &by.v) * ix,
            hy: dot4(&r, &by.d1) * iy,
            hxx: dot4(&rxx, &by.v) * ix * ix,
            hxy: dot4(&rx, &by.d1) * ix * iy,
            hyy: dot4(&r, &by.d2) * iy * iy,
        }
    }

    /// `h(x, y)` alone.
    #[inline]
    pub fn value(&self, x: T, y: T) -> T {
        let (mu, nu, u, v) = self.locate(x, y);
        let bx: Basis<T> = basis(self.nx, mu, u);
        let by: Basis<T> = basis(self.ny, nu, v);
        let c = self.coefficients.as_ref();
        let mut h = T::zero();
        for b in 0..4 {
            let start = (nu - 3 + b) * self.nx + mu - 3;
            h += dot(&c[start..start + 4], &bx.v) * by.v[b];
        }
        h
    }
}

#[inline(always)]
fn dot<T: RealField + Copy>(a: &[T], b: &[T; 4]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

#[inline(always)]
fn dot4<T: RealField + Copy>(a: &[T; 4], b: &[T; 4]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}
