//! Analytic test problems shared by the integrator tests.
#![allow(dead_code)] // reason: each test file uses a different subset of the problems

use core::convert::Infallible;
use tumbleweed_runtime::integrate::OdeSystem;
use tumbleweed_runtime::nalgebra::{RealField, SVector, Vector1, Vector2, Vector4};

/// `y'' = −y`, `y = (x, v)`; from `(0, 1)` the solution is `(sin t, cos t)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Oscillator;

impl<T: RealField + Copy> OdeSystem<T, 2> for Oscillator {
    type Error = Infallible;
    fn rhs(&mut self, _t: T, y: &Vector2<T>, dy: &mut Vector2<T>) -> Result<(), Infallible> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

/// `y' = −k y`; `y = y0 e^{−k t}`.
#[derive(Clone, Copy, Debug)]
pub struct Decay<T> {
    pub k: T,
}

impl<T: RealField + Copy> OdeSystem<T, 1> for Decay<T> {
    type Error = Infallible;
    fn rhs(&mut self, _t: T, y: &Vector1<T>, dy: &mut Vector1<T>) -> Result<(), Infallible> {
        dy[0] = -self.k * y[0];
        Ok(())
    }
}

/// `y' = y²`, `y(0) = 1`: `y = 1/(1 − t)` blows up at `t = 1`.
#[derive(Clone, Copy, Debug, Default)]
pub struct BlowUp;

impl OdeSystem<f64, 1> for BlowUp {
    type Error = Infallible;
    fn rhs(&mut self, _t: f64, y: &Vector1<f64>, dy: &mut Vector1<f64>) -> Result<(), Infallible> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

/// The restricted three-body problem of Hairer, Nørsett & Wanner I, II.0 (Arenstorf orbit).
#[derive(Clone, Copy, Debug, Default)]
pub struct Arenstorf;

pub const ARENSTORF_MU: f64 = 0.012277471;
#[allow(clippy::excessive_precision)] // reason: the digits as published by Hairer
pub const ARENSTORF_T_END: f64 = 17.0652165601579625588917206249;
#[allow(clippy::excessive_precision)] // reason: the digits as published by Hairer
pub const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];

impl OdeSystem<f64, 4> for Arenstorf {
    type Error = Infallible;
    fn rhs(&mut self, _t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) -> Result<(), Infallible> {
        let amu = ARENSTORF_MU;
        let amup = 1.0 - amu;
        dy[0] = y[2];
        dy[1] = y[3];
        let r1 = (y[0] + amu).powi(2) + y[1] * y[1];
        let r1 = r1 * r1.sqrt();
        let r2 = (y[0] - amup).powi(2) + y[1] * y[1];
        let r2 = r2 * r2.sqrt();
        dy[2] = y[0] + 2.0 * y[3] - amup * (y[0] + amu) / r1 - amu * (y[0] - amup) / r2;
        dy[3] = y[1] - 2.0 * y[2] - amup * y[1] / r1 - amu * y[1] / r2;
        Ok(())
    }
}

/// The two-body (Kepler) problem with `μ = 1`, `y = (x, y, vx, vy)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Kepler;

impl OdeSystem<f64, 4> for Kepler {
    type Error = Infallible;
    fn rhs(&mut self, _t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) -> Result<(), Infallible> {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -y[0] / r3;
        dy[3] = -y[1] / r3;
        Ok(())
    }
}

/// The largest absolute difference of two vectors.
pub fn max_abs_diff<T: RealField + Copy, const N: usize>(
    a: &SVector<T, N>,
    b: &SVector<T, N>,
) -> T {
    (a - b).abs().max()
}

/// Eight uncoupled oscillators `x_i'' = −(i+1) x_i`: 16 states (the rover's dimension) with
/// a right-hand side of ~30 flops, so that timing it measures the integrator's own overhead.
#[derive(Clone, Copy, Debug, Default)]
pub struct Oscillators16;

impl OdeSystem<f64, 16> for Oscillators16 {
    type Error = Infallible;
    fn rhs(
        &mut self,
        _t: f64,
        y: &SVector<f64, 16>,
        dy: &mut SVector<f64, 16>,
    ) -> Result<(), Infallible> {
        for i in 0..8 {
            let w2 = (1 + i) as f64;
            dy[2 * i] = y[2 * i + 1];
            dy[2 * i + 1] = -w2 * y[2 * i];
        }
        Ok(())
    }
}

/// The initial state of [`Oscillators16`]: every `x_i = 0`, `x_i' = 1`.
pub fn oscillators16_y0() -> SVector<f64, 16> {
    SVector::from_fn(|i, _| if i % 2 == 0 { 0.0 } else { 1.0 })
}
