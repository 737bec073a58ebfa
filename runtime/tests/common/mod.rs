//! Hand-written analytic test surfaces (SPEC sections 7 and 8) with their exact gradients and
//! Hessians typed by hand, and the paper's rover and scenarios. The terrain compiler generates
//! the same surfaces; these stay as the independent reference.
#![allow(dead_code)] // reason: each test binary uses a different subset

use tumbleweed_runtime::nalgebra::{self, Matrix3, RealField, Vector3};
use tumbleweed_runtime::{
    Components, Dynamics, Environment, InitialState, Rover, Surface, SurfaceEval,
};

fn c<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// `f = z + exp(1.5 (1 − (x/30)² − (y/30)²))`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Crater;

impl Crater {
    /// The height `z = −exp(…)` of the surface above `(x, y)`.
    pub fn height(x: f64, y: f64) -> f64 {
        -(1.5 * (1.0 - (x / 30.0).powi(2) - (y / 30.0).powi(2))).exp()
    }
}

impl<T: RealField + Copy> Surface<T> for Crater {
    // The crater takes the right-hand side's height-field form (as the generated one does);
    // the wavefield here keeps the general form, so the tests on both surfaces cover both.
    const HEIGHT_FIELD: bool = true;

    fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T> {
        let (x, y) = (p.x, p.y);
        let k = c::<T>(1.0 / 900.0);
        let e = (c::<T>(1.5) * (T::one() - (x * x + y * y) * k)).exp();
        // ∂E/∂x = −E x/300, ∂²E/∂x² = E (x²/300² − 1/300), ∂²E/∂x∂y = E x y/300².
        let a = c::<T>(1.0 / 300.0);
        let a2 = a * a;
        SurfaceEval {
            f: p.z + e,
            grad: Vector3::new(-e * x * a, -e * y * a, T::one()),
            hessian: Matrix3::new(
                e * (x * x * a2 - a),
                e * x * y * a2,
                T::zero(),
                e * x * y * a2,
                e * (y * y * a2 - a),
                T::zero(),
                T::zero(),
                T::zero(),
                T::zero(),
            ),
        }
    }
    fn value(&self, p: &Vector3<T>) -> T {
        let k = c::<T>(1.0 / 900.0);
        p.z + (c::<T>(1.5) * (T::one() - (p.x * p.x + p.y * p.y) * k)).exp()
    }
}

/// `f = z − (1 − h1) g1 − (h1 − h2) g2`, `g1 = (40 − x)/3`, `g2 = ¼ (sin(x/2) + sin 2y)`,
/// `h1 = ½(1 + tanh((x − 40)/8))`, `h2 = ½(1 + tanh((x − 80)/8))`.
#[derive(Clone, Copy, Debug, Default)]
pub struct WaveField;

/// `(F, F_x, F_y, F_xx, F_xy, F_yy)` of the height `F(x, y)`, `f = z − F`.
fn wave_height<T: RealField + Copy>(x: T, y: T) -> [T; 6] {
    let eighth = c::<T>(0.125);
    let quarter = c::<T>(0.25);
    let half = c::<T>(0.5);
    let two = c::<T>(2.0);
    let g1 = (c::<T>(40.0) - x) / c::<T>(3.0);
    let g1x = c::<T>(-1.0 / 3.0);
    let (sx, cx) = (x * half).sin_cos();
    let (s2y, c2y) = (y * two).sin_cos();
    let g2 = quarter * (sx + s2y);
    let g2x = eighth * cx;
    let g2y = half * c2y;
    let g2xx = -c::<T>(1.0 / 16.0) * sx;
    let g2yy = -s2y;
    // h = ½(1 + tanh u), u = (x − x0)/8: h' = sech² u / 16, h'' = −sech² u tanh u / 64.
    let blend = |x0: f64| {
        let t = ((x - c::<T>(x0)) * eighth).tanh();
        let sech2 = T::one() - t * t;
        (
            half * (T::one() + t),
            sech2 * c::<T>(1.0 / 16.0),
            -sech2 * t * c::<T>(1.0 / 64.0),
        )
    };
    let (h1, h1d, h1dd) = blend(40.0);
    let (h2, h2d, h2dd) = blend(80.0);
    let w = h1 - h2;
    let wd = h1d - h2d;
    let wdd = h1dd - h2dd;
    let f = (T::one() - h1) * g1 + w * g2;
    let fx = -h1d * g1 + (T::one() - h1) * g1x + wd * g2 + w * g2x;
    let fy = w * g2y;
    let fxx = -h1dd * g1 - two * h1d * g1x + wdd * g2 + two * wd * g2x + w * g2xx;
    let fxy = wd * g2y;
    let fyy = w * g2yy;
    [f, fx, fy, fxx, fxy, fyy]
}

impl WaveField {
    /// The height of the surface above `(x, y)`.
    pub fn height(x: f64, y: f64) -> f64 {
        wave_height(x, y)[0]
    }
}

impl<T: RealField + Copy> Surface<T> for WaveField {
    fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T> {
        let [h, hx, hy, hxx, hxy, hyy] = wave_height(p.x, p.y);
        let z = T::zero();
        SurfaceEval {
            f: p.z - h,
            grad: Vector3::new(-hx, -hy, T::one()),
            hessian: Matrix3::new(-hxx, -hxy, z, -hxy, -hyy, z, z, z, z),
        }
    }
    fn value(&self, p: &Vector3<T>) -> T {
        p.z - wave_height(p.x, p.y)[0]
    }
}

/// The incline `f = z + x tan φ` (downhill towards +x).
#[derive(Clone, Copy, Debug)]
pub struct Incline {
    pub tan_phi: f64,
}

impl<T: RealField + Copy> Surface<T> for Incline {
    fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T> {
        let t = c::<T>(self.tan_phi);
        SurfaceEval {
            f: p.z + p.x * t,
            grad: Vector3::new(t, T::zero(), T::one()),
            hessian: Matrix3::zeros(),
        }
    }
    fn value(&self, p: &Vector3<T>) -> T {
        p.z + p.x * c::<T>(self.tan_phi)
    }
}

/// The paper's rover (Table 2).
pub fn paper_rover<T: RealField + Copy>() -> Rover<T> {
    Rover::from_components(&Components::paper()).expect("Table 2 is valid")
}

/// The paper's rover without damping.
pub fn undamped_rover<T: RealField + Copy>() -> Rover<T> {
    let mut p = *paper_rover::<T>().params();
    p.b_r = T::zero();
    p.b_s = T::zero();
    p.b_p = T::zero();
    Rover::new(p).expect("valid")
}

/// A rover without the paper's symmetry: the pendulum's first moment off its axis and both
/// second moments with off-diagonal entries (the right-hand side's general form; the paper's
/// rover takes the axial one).
pub fn general_rover<T: RealField + Copy>() -> Rover<T> {
    let mut p = *paper_rover::<T>().params();
    p.c_p = Vector3::new(c(0.4), c(-0.3), p.c_p.z);
    p.j_s[(0, 1)] = c(0.3);
    p.j_s[(1, 0)] = c(0.3);
    p.j_s[(1, 2)] = c(-0.2);
    p.j_s[(2, 1)] = c(-0.2);
    p.j_p[(0, 2)] = c(0.05);
    p.j_p[(2, 0)] = c(0.05);
    p.j_p[(0, 1)] = c(-0.25);
    p.j_p[(1, 0)] = c(-0.25);
    Rover::new(p).expect("still positive definite")
}

/// The paper's environment, or vacuum (no drag at all) when `air` is false.
pub fn environment<T: RealField + Copy>(air: bool) -> Environment<T> {
    if air {
        Environment::paper(T::one())
    } else {
        Environment::vacuum(c(9.81))
    }
}

/// Crater initial conditions (SPEC 7): contact (−40, 40), ω_s = (0, 7, 0).
pub fn crater_initial<T: RealField + Copy>() -> InitialState<T> {
    InitialState::at_rest(c(-40.0), c(40.0)).with_omega_s(Vector3::new(
        T::zero(),
        c(7.0),
        T::zero(),
    ))
}

/// Wavefield initial conditions (SPEC 7): contact (0, −1), at rest.
pub fn wavefield_initial<T: RealField + Copy>() -> InitialState<T> {
    InitialState::at_rest(T::zero(), c(-1.0))
}

/// A rover on a surface.
pub fn dynamics<T: RealField + Copy, S: Surface<T>>(
    surface: S,
    rover: Rover<T>,
    air: bool,
) -> Dynamics<T, S> {
    Dynamics::new(surface, rover, environment(air)).expect("valid environment")
}

/// A tiny deterministic generator (xorshift64*), uniform in [lo, hi).
#[derive(Debug)]
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        lo + (hi - lo) * (v as f64 / (1u64 << 53) as f64)
    }
}
