//! Terrain models: an elevation grid as an exact C² surface `f = z − s·h(x, y)`, `h` the
//! interpolating bicubic spline with not-a-knot ends (the tensor product of 1-D not-a-knot
//! cubic interpolants — what SciPy's `RectBivariateSpline(x, y, h, kx=3, ky=3, s=0)`
//! computes).
//!
//! Coordinates: x east, y north, metres, from the centre of the south-west pixel; node
//! `(i, j)` — column `i` from the west, row `j` from the south — at `(i·dx, j·dy)`. The
//! spline stores one B-spline coefficient per node and evaluates `h`, `∇h` and the Hessian in
//! O(1) without allocating. The surface is defined on the grid only: [`Surface::domain`] is
//! the grid, and a run stops when the contact point leaves it ("left the terrain").
//!
//! ```
//! use tumbleweed_runtime::nalgebra::Vector3;
//! use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, HeightField};
//! use tumbleweed_runtime::Surface;
//!
//! // A 6 × 5 grid of heights at 2 m spacing, a plane tilted towards +x: h = 0.1 x.
//! let (nx, ny) = (6, 5);
//! let mut c: Vec<f64> = (0..nx * ny).map(|k| 0.1 * 2.0 * (k % nx) as f64).collect();
//! fit_in_place(&mut c, nx, ny);
//! let ground = HeightField::new(BicubicSpline::new(nx, ny, 2.0, 2.0, c).unwrap(), 1.0);
//! let e = ground.eval(&Vector3::new(3.3, 4.1, 0.0));
//! assert!((e.f + 0.33).abs() < 1e-12 && (e.grad.x + 0.1).abs() < 1e-12);
//! ```

mod basis;
#[cfg(feature = "std")]
mod fit;
mod interior;
mod spline;

pub use basis::{cell_basis, eval_uniform, fold_end, fold_start, Basis};
#[cfg(feature = "std")]
pub use fit::{fit_in_place, Collocation};
pub use spline::{BicubicSpline, GridError, HeightEval, MAX_NODES};

/// Spline coefficients shared between copies of a surface (a run, its plots, the grids of a
/// terrain expression): cloning is a reference count, not a copy of the grid.
#[cfg(feature = "std")]
#[derive(Debug, Clone)]
pub struct SharedCoefficients(pub std::sync::Arc<std::vec::Vec<f64>>);

#[cfg(feature = "std")]
impl AsRef<[f64]> for SharedCoefficients {
    fn as_ref(&self) -> &[f64] {
        self.0.as_slice()
    }
}

/// A spline whose coefficients are shared ([`SharedCoefficients`]): what the program loads
/// from an elevation file and what `grid` terms of terrain expressions evaluate.
#[cfg(feature = "std")]
pub type SharedSpline = BicubicSpline<f64, SharedCoefficients>;

use nalgebra::{Matrix3, RealField, Vector3};

use crate::surface::{Domain, Surface, SurfaceEval, SurfaceParams};

/// Where a grid of extent `(x_max, y_max)` lies in the x–y plane when it is evaluated at
/// `u = u0 + du·x` east and `v = v0 + dv·y` north (a `grid` term of a terrain expression,
/// `dem(x - 100, y)`): `x ∈ [−u0/du, (x_max − u0)/du]`, likewise for `y`, each side sorted.
/// A zero or non-finite slope gives the empty box, which every start is outside of.
pub fn grid_domain<T: RealField + Copy>(extent: (T, T), u0: T, du: T, v0: T, dv: T) -> Domain<T> {
    let side = |max: T, c0: T, slope: T| {
        let (a, b) = ((-c0) / slope, (max - c0) / slope);
        if a.is_finite() && b.is_finite() {
            // `+ 0` turns a −0 (from −0/du) into 0, for the messages that print the box.
            (a.min(b) + T::zero(), a.max(b) + T::zero())
        } else {
            (T::one(), T::zero())
        }
    };
    let (x_min, x_max) = side(extent.0, u0, du);
    let (y_min, y_max) = side(extent.1, v0, dv);
    Domain {
        x_min,
        x_max,
        y_min,
        y_max,
    }
}

/// The terrain model as a surface: `f = z − s·h(x, y)` with the vertical scale `s` (the
/// parameter `relief`, 1 by default).
#[derive(Clone, Copy, Debug)]
pub struct HeightField<T, C> {
    spline: BicubicSpline<T, C>,
    relief: T,
    /// `spline.factors(−relief)`: the spline's outputs come out as those of `−s·h`.
    factors: [T; 6],
}

impl<T: RealField + Copy, C: AsRef<[T]>> HeightField<T, C> {
    /// `f = z − relief · h(x, y)`.
    pub fn new(spline: BicubicSpline<T, C>, relief: T) -> Self {
        let factors = spline.factors(-relief);
        HeightField {
            spline,
            relief,
            factors,
        }
    }
    /// The spline `h`.
    pub fn spline(&self) -> &BicubicSpline<T, C> {
        &self.spline
    }
    /// The vertical scale `s`.
    pub fn relief(&self) -> T {
        self.relief
    }
}

impl<T: RealField + Copy, C: AsRef<[T]>> Surface<T> for HeightField<T, C> {
    /// `f = z − s·h(x, y)`: `∂f/∂z = 1` and the Hessian's third row and column are zero
    /// (`eval` writes them so), so the right-hand side takes its height-field form.
    const HEIGHT_FIELD: bool = true;

    // Always: LLVM does not inline this ~300-instruction kernel on its own, and a call returns
    // the outputs through memory; the small generated kernels are inlined anyway.
    #[inline(always)]
    fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T> {
        // The outputs of −s·h.
        let e = self.spline.eval_scaled(p.x, p.y, &self.factors);
        let zero = T::zero();
        SurfaceEval {
            f: p.z + e.h,
            grad: Vector3::new(e.hx, e.hy, T::one()),
            hessian: Matrix3::new(e.hxx, e.hxy, zero, e.hxy, e.hyy, zero, zero, zero, zero),
        }
    }

    #[inline]
    fn value(&self, p: &Vector3<T>) -> T {
        p.z - self.relief * self.spline.value(p.x, p.y)
    }

    fn domain(&self) -> Option<Domain<T>> {
        let (x_max, y_max) = self.spline.extent();
        Some(Domain {
            x_min: T::zero(),
            x_max,
            y_min: T::zero(),
            y_max,
        })
    }
}

impl<T: RealField + Copy, C> SurfaceParams for HeightField<T, C> {
    fn surface_name(&self) -> &str {
        "Terrain"
    }
    fn param_count(&self) -> usize {
        1
    }
    fn param_name(&self, index: usize) -> &str {
        match index {
            0 => "relief",
            _ => panic!("HeightField has one parameter, not {}", index + 1),
        }
    }
    fn param_value(&self, _index: usize) -> f64 {
        nalgebra::try_convert(self.relief).unwrap_or(f64::NAN)
    }
    fn set_param_value(&mut self, _index: usize, value: f64) {
        self.relief = nalgebra::convert(value);
        self.factors = self.spline.factors(-self.relief);
    }
}
