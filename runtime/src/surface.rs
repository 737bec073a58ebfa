//! The terrain interface: an implicit surface `f(x, y, z) = 0` with its exact first and second
//! derivatives. Implemented by the code the terrain compiler generates and by its interpreter.

use nalgebra::{Matrix3, RealField, Vector3};

/// `f`, `∇f` and the Hessian `H` of a surface at one point (all in the inertial frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceEval<T: RealField + Copy> {
    /// `f(p)`; the surface is its zero set.
    pub f: T,
    /// `∇f(p)`; the unit normal is `n = ∇f / ‖∇f‖`, pointing towards the sphere centre.
    pub grad: Vector3<T>,
    /// `H(p)`, the symmetric matrix of second derivatives of `f`.
    pub hessian: Matrix3<T>,
}

/// An implicit terrain `f(x, y, z) = 0`, twice continuously differentiable.
pub trait Surface<T: RealField + Copy> {
    /// Whether `f = z − h(x, y)` (SPEC section 2's height-field form): `∂f/∂z = 1` and the
    /// Hessian's third row and column are zero everywhere. The right-hand side then leaves
    /// those entries out (they are not read from [`eval`](Self::eval)); the terrain compiler
    /// sets it when the symbolic derivatives are these constants. `false` is always right.
    const HEIGHT_FIELD: bool = false;

    /// `f`, `∇f` and `H` at `p`, in one call (the dynamics evaluates the surface once per
    /// right-hand side).
    fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T>;

    /// `f(p)` alone, for projections and root finding where derivatives are not needed.
    fn value(&self, p: &Vector3<T>) -> T;

    /// The values [`eval`](Self::eval) computes from the surface's parameters alone (a
    /// reciprocal `1/radius`, a product of parameters), computed once, for
    /// [`eval_prepared`](Self::eval_prepared). A surface whose parameters change must be
    /// prepared again. By default none.
    #[inline]
    fn prepare(&self) -> Prepared<T> {
        Prepared::none()
    }

    /// [`eval`](Self::eval) with the parameter-only values taken from `prepared` (from
    /// [`prepare`](Self::prepare) of this surface with its current parameters) instead of
    /// computed again: the same operations on the same numbers, so the same result, bit for
    /// bit. The dynamics prepares its surface once and evaluates it this way. By default
    /// [`eval`](Self::eval).
    #[inline]
    fn eval_prepared(&self, prepared: &Prepared<T>, p: &Vector3<T>) -> SurfaceEval<T> {
        let _ = prepared;
        self.eval(p)
    }

    /// Where in the `x`–`y` plane the surface is defined (a terrain model's grid), or `None`
    /// for everywhere. A run stops when the contact point leaves it ("left the terrain").
    fn domain(&self) -> Option<Domain<T>> {
        None
    }
}

/// How many parameter-only values [`Surface::prepare`] can keep (the terrain compiler hoists
/// at most this many, the others stay in `eval`).
pub const PREPARED_LEN: usize = 4;

/// Parameter-only values of a surface's `eval`, computed once ([`Surface::prepare`]); the
/// entries past the surface's own are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prepared<T>(pub [T; PREPARED_LEN]);

impl<T: RealField + Copy> Prepared<T> {
    /// No values (all zero).
    #[inline]
    pub fn none() -> Self {
        Prepared([T::zero(); PREPARED_LEN])
    }

    /// The first `values` (at most [`PREPARED_LEN`]; more are left out), the rest zero.
    #[inline]
    pub fn new(values: &[T]) -> Self {
        let mut a = [T::zero(); PREPARED_LEN];
        for (a, v) in a.iter_mut().zip(values) {
            *a = *v;
        }
        Prepared(a)
    }
}

/// The box of the `x`–`y` plane a surface is defined on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain<T> {
    /// Smallest x.
    pub x_min: T,
    /// Largest x.
    pub x_max: T,
    /// Smallest y.
    pub y_min: T,
    /// Largest y.
    pub y_max: T,
}

impl<T: RealField + Copy> Domain<T> {
    /// The smallest signed distance from `(x, y)` to the box's sides: positive inside.
    #[inline]
    pub fn margin(&self, x: T, y: T) -> T {
        (x - self.x_min)
            .min(self.x_max - x)
            .min(y - self.y_min)
            .min(self.y_max - y)
    }

    /// Whether `(x, y)` is in the box, sides included (NaN is not).
    #[inline]
    pub fn contains(&self, x: T, y: T) -> bool {
        self.margin(x, y) >= T::zero()
    }

    /// The box both boxes cover (empty — `min > max` — if they do not overlap).
    #[inline]
    pub fn intersect(&self, other: &Domain<T>) -> Domain<T> {
        Domain {
            x_min: self.x_min.max(other.x_min),
            x_max: self.x_max.min(other.x_max),
            y_min: self.y_min.max(other.y_min),
            y_max: self.y_max.min(other.y_max),
        }
    }
}

impl<T: RealField + Copy, S: Surface<T> + ?Sized> Surface<T> for &S {
    const HEIGHT_FIELD: bool = S::HEIGHT_FIELD;
    #[inline]
    fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T> {
        (**self).eval(p)
    }
    #[inline]
    fn value(&self, p: &Vector3<T>) -> T {
        (**self).value(p)
    }
    #[inline]
    fn prepare(&self) -> Prepared<T> {
        (**self).prepare()
    }
    #[inline]
    fn eval_prepared(&self, prepared: &Prepared<T>, p: &Vector3<T>) -> SurfaceEval<T> {
        (**self).eval_prepared(prepared, p)
    }
    fn domain(&self) -> Option<Domain<T>> {
        (**self).domain()
    }
}

/// The named, run-time settable parameters of a surface (the `param`s of a `.surf` file).
///
/// Values cross this interface as `f64` whatever the surface's scalar type is; it is for
/// configuration, not for the hot path.
pub trait SurfaceParams {
    /// The surface's name as written in its `.surf` file (`Crater`, `WaveField`, …).
    fn surface_name(&self) -> &str;
    /// Number of parameters.
    fn param_count(&self) -> usize;
    /// Name of parameter `index` (`index < param_count()`, else the implementation may panic).
    fn param_name(&self, index: usize) -> &str;
    /// Current value of parameter `index`.
    fn param_value(&self, index: usize) -> f64;
    /// Sets parameter `index`.
    fn set_param_value(&mut self, index: usize, value: f64);

    /// Index of the parameter called `name`, if there is one.
    fn param_index(&self, name: &str) -> Option<usize> {
        (0..self.param_count()).find(|&i| self.param_name(i) == name)
    }
}
