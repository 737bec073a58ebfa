//! Dense output: the 4th-order continuous extension of Dormand–Prince 5(4) (Shampine 1986,
//! Hairer's `CONTD5`), which evaluates the solution anywhere inside an accepted step without
//! extra right-hand-side evaluations and without influencing the step sizes.
//!
//! For the step from `(t₀, y₀)` to `(t₀ + h, y₁)` with stages `k₁ … k₇` (`k₇ = f(t₀ + h, y₁)`)
//! and `θ = (t − t₀)/h`:
//!
//! ```text
//!   r₁ = y₀,   r₂ = y₁ − y₀,   r₃ = h k₁ − r₂,   r₄ = r₂ − h k₇ − r₃,
//!   r₅ = h (d₁ k₁ + d₃ k₃ + d₄ k₄ + d₅ k₅ + d₆ k₆ + d₇ k₇)
//!   y(t) ≈ r₁ + θ (r₂ + (1−θ) (r₃ + θ (r₄ + (1−θ) r₅)))
//! ```
//!
//! The polynomial matches `y₀`, `y₁`, `k₁` and `k₇` at the ends (so it is C¹ across steps) and
//! its error is `O(h⁵)` inside the step, one order below the step's own `O(h⁶)` local error.

use nalgebra::{RealField, SVector};

/// The interpolant of one accepted step (see the module documentation); `Copy`, so it may be
/// kept after the integrator has moved on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseStep<T, const N: usize> {
    t0: T,
    h: T,
    r: [SVector<T, N>; 5],
}

impl<T: RealField + Copy, const N: usize> DenseStep<T, N> {
    /// Builds the interpolant of the step `(t0, y0) → (t0 + h, y1)` from its seven stages
    /// (`k[6] = f(t0 + h, y1)`) and Shampine's `d` coefficients converted to `T`.
    pub fn new(
        t0: T,
        h: T,
        y0: &SVector<T, N>,
        y1: &SVector<T, N>,
        k: &[SVector<T, N>; 7],
        d: &[T; 7],
    ) -> Self {
        let r2 = y1 - y0;
        let r3 = k[0] * h - r2;
        let r4 = r2 - k[6] * h - r3;
        let mut r5 = SVector::<T, N>::zeros();
        for i in 0..N {
            r5[i] = h
                * (d[0] * k[0][i]
                    + d[2] * k[2][i]
                    + d[3] * k[3][i]
                    + d[4] * k[4][i]
                    + d[5] * k[5][i]
                    + d[6] * k[6][i]);
        }
        Self {
            t0,
            h,
            r: [*y0, r2, r3, r4, r5],
        }
    }

    /// Start of the step.
    pub fn t_start(&self) -> T {
        self.t0
    }

    /// End of the step, `t_start + h`.
    pub fn t_end(&self) -> T {
        self.t0 + self.h
    }

    /// The signed step size.
    pub fn h(&self) -> T {
        self.h
    }

    /// Whether `t` lies in the closed step interval (for either direction of integration).
    pub fn contains(&self, t: T) -> bool {
        let theta = (t - self.t0) / self.h;
        theta >= T::zero() && theta <= T::one()
    }

    /// The interpolated state at `t`. Meant for `t` inside the step; outside it the same
    /// polynomial is extrapolated (no panic, but no accuracy guarantee either).
    #[inline]
    pub fn eval(&self, t: T) -> SVector<T, N> {
        let theta = (t - self.t0) / self.h;
        let theta1 = T::one() - theta;
        let r = &self.r;
        let mut y = SVector::<T, N>::zeros();
        for i in 0..N {
            y[i] = r[0][i]
                + theta * (r[1][i] + theta1 * (r[2][i] + theta * (r[3][i] + theta1 * r[4][i])));
        }
        y
    }
}
