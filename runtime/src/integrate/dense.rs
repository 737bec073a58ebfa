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
        let mut dense = Self::placeholder();
        dense.rebuild(t0, h, y0, y1, k, d);
        dense
    }

    /// An interpolant of nothing (zero step, zero coefficients), to be
    /// [`rebuild`](Self::rebuild) in place.
    pub(crate) fn placeholder() -> Self {
        Self {
            t0: T::zero(),
            h: T::zero(),
            r: [SVector::zeros(); 5],
        }
    }

    /// [`new`](Self::new) in place (the integrator keeps one interpolant and refills it,
    /// which spares copying its coefficients).
    #[inline]
    pub(crate) fn rebuild(
        &mut self,
        t0: T,
        h: T,
        y0: &SVector<T, N>,
        y1: &SVector<T, N>,
        k: &[SVector<T, N>; 7],
        d: &[T; 7],
    ) {
        self.t0 = t0;
        self.h = h;
        // One pass over the components (the formulas of the module documentation, in
        // their order, so the same numbers as vector arithmetic would give).
        let r = &mut self.r;
        for i in 0..N {
            let (k0, k6) = (k[0][i], k[6][i]);
            let r2 = y1[i] - y0[i];
            let r3 = k0 * h - r2;
            r[0][i] = y0[i];
            r[1][i] = r2;
            r[2][i] = r3;
            r[3][i] = r2 - k6 * h - r3;
            r[4][i] = h
                * (d[0] * k0
                    + d[2] * k[2][i]
                    + d[3] * k[3][i]
                    + d[4] * k[4][i]
                    + d[5] * k[5][i]
                    + d[6] * k6);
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

    /// [`eval`](Self::eval) at two times in one pass over the coefficients (the same
    /// numbers as two calls).
    #[inline]
    pub fn eval2(&self, ta: T, tb: T) -> (SVector<T, N>, SVector<T, N>) {
        self.eval_fractions((ta - self.t0) / self.h, (tb - self.t0) / self.h)
    }

    /// The interpolated states at the fractions `θa`, `θb` of the step (`t = t_start + θ h`),
    /// in one pass over the coefficients.
    #[inline]
    pub fn eval_fractions(&self, a: T, b: T) -> (SVector<T, N>, SVector<T, N>) {
        let (a1, b1) = (T::one() - a, T::one() - b);
        let r = &self.r;
        let (mut ya, mut yb) = (SVector::<T, N>::zeros(), SVector::<T, N>::zeros());
        for i in 0..N {
            let (r0, r1, r2, r3, r4) = (r[0][i], r[1][i], r[2][i], r[3][i], r[4][i]);
            ya[i] = r0 + a * (r1 + a1 * (r2 + a * (r3 + a1 * r4)));
            yb[i] = r0 + b * (r1 + b1 * (r2 + b * (r3 + b1 * r4)));
        }
        (ya, yb)
    }

    /// The interpolated states at the fractions `θ = a` and `θ = 1 − a` of the step (the
    /// metrics' Lobatto nodes), sharing what the two have in common. With `θ(1 − θ) = c₂`
    /// the same at both, the interpolant is `y(θ) = s + θ u` with `s = r₁ + c₂ r₃ + c₂² r₅`
    /// and `u = r₂ + c₂ r₄`: ten operations per component for both states, against sixteen
    /// for [`eval_fractions`](Self::eval_fractions) (whose numbers these equal up to rounding).
    #[inline]
    pub fn eval_symmetric(&self, a: T) -> (SVector<T, N>, SVector<T, N>) {
        let c2 = a * (T::one() - a);
        let c4 = c2 * c2;
        let r = &self.r;
        let (mut ya, mut yb) = (SVector::<T, N>::zeros(), SVector::<T, N>::zeros());
        for i in 0..N {
            let s = r[0][i] + c2 * r[2][i] + c4 * r[4][i];
            let u = r[1][i] + c2 * r[3][i];
            let au = a * u;
            ya[i] = s + au;
            yb[i] = (s + u) - au;
        }
        (ya, yb)
    }
}

/// The stages of one accepted step, read in place (the integrator's own storage,
/// [`Dopri5::last_step`](super::Dopri5::last_step)): what its [`DenseStep`] is built from,
/// for an observer that needs the interpolant at two symmetric fractions of every step and
/// the whole interpolant only now and then. [`eval_symmetric`](Self::eval_symmetric)
/// takes the coefficients of the module documentation in registers instead of storing them,
/// with the same operations in the same order as `DenseStep::rebuild` followed by
/// [`DenseStep::eval_symmetric`]: the same numbers, bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct StepStages<'a, T, const N: usize> {
    t0: T,
    h: T,
    y0: &'a SVector<T, N>,
    y1: &'a SVector<T, N>,
    k: &'a [SVector<T, N>; 7],
    d: [T; 7],
}

impl<'a, T: RealField + Copy, const N: usize> StepStages<'a, T, N> {
    /// The step `(t0, y0) → (t0 + h, y1)` with stages `k` (`k[6] = f(t0 + h, y1)`) and
    /// Shampine's `d` coefficients (as [`DenseStep::new`]).
    pub fn new(
        t0: T,
        h: T,
        y0: &'a SVector<T, N>,
        y1: &'a SVector<T, N>,
        k: &'a [SVector<T, N>; 7],
        d: [T; 7],
    ) -> Self {
        StepStages {
            t0,
            h,
            y0,
            y1,
            k,
            d,
        }
    }

    /// Start of the step.
    pub fn t_start(&self) -> T {
        self.t0
    }

    /// End of the step, `t_start + h` (as [`DenseStep::t_end`]).
    pub fn t_end(&self) -> T {
        self.t0 + self.h
    }

    /// The step's interpolant.
    pub fn dense(&self) -> DenseStep<T, N> {
        DenseStep::new(self.t0, self.h, self.y0, self.y1, self.k, &self.d)
    }

    /// [`DenseStep::eval_symmetric`] of [`dense`](Self::dense), without storing the
    /// interpolant's coefficients (the same numbers, bit for bit).
    #[inline]
    pub fn eval_symmetric(&self, a: T) -> (SVector<T, N>, SVector<T, N>) {
        let c2 = a * (T::one() - a);
        let c4 = c2 * c2;
        let (h, d, k, y0, y1) = (self.h, &self.d, self.k, self.y0, self.y1);
        let (mut ya, mut yb) = (SVector::<T, N>::zeros(), SVector::<T, N>::zeros());
        for i in 0..N {
            // `DenseStep::rebuild`'s coefficients…
            let (k0, k6) = (k[0][i], k[6][i]);
            let r2 = y1[i] - y0[i];
            let r3 = k0 * h - r2;
            let r4 = r2 - k6 * h - r3;
            let r5 = h
                * (d[0] * k0
                    + d[2] * k[2][i]
                    + d[3] * k[3][i]
                    + d[4] * k[4][i]
                    + d[5] * k[5][i]
                    + d[6] * k6);
            // …and `DenseStep::eval_symmetric` on them.
            let s = y0[i] + c2 * r3 + c4 * r5;
            let u = r2 + c2 * r4;
            let au = a * u;
            ya[i] = s + au;
            yb[i] = (s + u) - au;
        }
        (ya, yb)
    }
}

#[cfg(test)]
mod tests {
    use super::DenseStep;
    use nalgebra::SVector;

    #[test]
    fn two_points_at_once_equal_two_evaluations() {
        let v = |s: f64| SVector::<f64, 3>::from_fn(|i, _| (s + i as f64).sin());
        let k = [v(1.0), v(2.0), v(3.0), v(4.0), v(5.0), v(6.0), v(7.0)];
        let d = [0.3, 0.0, -1.1, 0.7, 0.2, -0.4, 0.9];
        let dense = DenseStep::new(0.5, 0.25, &v(0.1), &v(0.2), &k, &d);
        let (ta, tb) = (0.5 + 0.25 * 0.276, 0.5 + 0.25 * 0.724);
        assert_eq!(dense.eval2(ta, tb), (dense.eval(ta), dense.eval(tb)));
        // Fractions whose times are exact in binary: the same numbers again.
        let (ya, yb) = dense.eval_fractions(0.25, 0.75);
        assert_eq!((ya, yb), (dense.eval(0.5625), dense.eval(0.6875)));
        assert_eq!(dense.eval(0.5), v(0.1));
    }

    #[test]
    fn stages_evaluate_as_their_interpolant_bit_for_bit() {
        let v = |s: f64| SVector::<f64, 3>::from_fn(|i, _| (s + i as f64).sin());
        let k = [v(1.0), v(2.0), v(3.0), v(4.0), v(5.0), v(6.0), v(7.0)];
        let d = [0.3, 0.0, -1.1, 0.7, 0.2, -0.4, 0.9];
        let (y0, y1) = (v(0.1), v(0.2));
        let stages = super::StepStages::new(0.5, 0.25, &y0, &y1, &k, d);
        let dense = DenseStep::new(0.5, 0.25, &y0, &y1, &k, &d);
        assert_eq!(stages.dense(), dense);
        assert_eq!(
            (stages.t_start(), stages.t_end()),
            (dense.t_start(), dense.t_end())
        );
        for a in [0.0, 0.1, 0.276_393_202_250_021, 0.5] {
            assert_eq!(stages.eval_symmetric(a), dense.eval_symmetric(a), "{a}");
        }
    }

    #[test]
    fn symmetric_fractions_equal_the_general_evaluation_to_rounding() {
        let v = |s: f64| SVector::<f64, 3>::from_fn(|i, _| (s + i as f64).sin());
        let k = [v(1.0), v(2.0), v(3.0), v(4.0), v(5.0), v(6.0), v(7.0)];
        let d = [0.3, 0.0, -1.1, 0.7, 0.2, -0.4, 0.9];
        let dense = DenseStep::new(0.5, 0.25, &v(0.1), &v(0.2), &k, &d);
        for a in [0.0, 0.1, 0.276_393_202_250_021, 0.5] {
            let (ya, yb) = dense.eval_symmetric(a);
            let (ea, eb) = dense.eval_fractions(a, 1.0 - a);
            assert!((ya - ea).amax() < 1e-15 && (yb - eb).amax() < 1e-15, "{a}");
        }
        assert_eq!(dense.eval_symmetric(0.0).0, v(0.1));
    }
}
