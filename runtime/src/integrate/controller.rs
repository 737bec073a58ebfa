//! The step-size controller of Hairer's `dopri5.f`: a PI ("Lund-stabilised") controller on the
//! scaled error norm of the embedded pair.
//!
//! With `err_n` the norm of the accepted step `n` (`err ≤ 1` accepts) and
//! `α = 1/5 − 0.75 β` (`1/5 = 1/(q+1)` for the embedded order `q = 4`):
//!
//! ```text
//!   accepted (err_n ≤ 1):  fac   = err_n^α / err_{n−1}^β / safety,  clamped to [1/fac_max, 1/fac_min]
//!                          h_new = h / fac,    err_{n−1} ← max(err_n, 1e−4)
//!   rejected (err > 1):    h_new = h / min(1/fac_min, err^α / safety)    (no integral part)
//! ```
//!
//! After a rejection the next accepted step may not grow (`|h_new| ≤ |h|`), and every proposal
//! is limited to `h_max`; both are applied by the integrator. `err_{n−1}` starts at `1e−4`.
//!
//! Defaults are Hairer's: `safety = 0.9`, `beta = 0.04`, `fac_min = 0.2`, `fac_max = 10`.
//! Hairer's documentation suggests `beta = 0.08` for problems where the step size oscillates;
//! `beta = 0` gives the classical I controller (as ode45 and SciPy's RK45 use).

use nalgebra::RealField;

/// The tunable constants of the PI controller (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerOptions<T> {
    /// Safety factor on the optimal step, in `(0, 1)`. Default 0.9.
    pub safety: T,
    /// Weight of the previous error (the "integral" part), in `[0, 0.2]`. Default 0.04.
    pub beta: T,
    /// Smallest ratio `h_new / h`, in `(0, 1)`. Default 0.2.
    pub fac_min: T,
    /// Largest ratio `h_new / h`, `> 1`. Default 10.
    pub fac_max: T,
}

impl<T: RealField + Copy> Default for ControllerOptions<T> {
    fn default() -> Self {
        Self {
            safety: nalgebra::convert(0.9),
            beta: nalgebra::convert(0.04),
            fac_min: nalgebra::convert(0.2),
            fac_max: nalgebra::convert(10.0),
        }
    }
}

impl<T: RealField + Copy> ControllerOptions<T> {
    /// Checks the ranges given in the field documentation.
    pub fn validate(&self) -> Result<(), (&'static str, &'static str)> {
        let zero = T::zero();
        let one = T::one();
        if !(self.safety > zero && self.safety < one) {
            return Err(("controller.safety", "must be in (0, 1)"));
        }
        if !(self.beta >= zero && self.beta <= nalgebra::convert(0.2)) {
            return Err(("controller.beta", "must be in [0, 0.2]"));
        }
        if !(self.fac_min > zero && self.fac_min < one) {
            return Err(("controller.fac_min", "must be in (0, 1)"));
        }
        if !(self.fac_max > one && self.fac_max.is_finite()) {
            return Err(("controller.fac_max", "must be finite and > 1"));
        }
        Ok(())
    }
}

/// The controller's state: its options, the exponent `α` and (the logarithm of) the last
/// accepted error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiController<T> {
    options: ControllerOptions<T>,
    alpha: T,
    /// `ln err_{n−1}`, and the logarithm of its floor.
    ln_err_old: T,
    ln_err_floor: T,
    /// The bounds of the step's divisor, `1/fac_min` and `1/fac_max` (computed once).
    fac_hi: T,
    fac_lo: T,
}

impl<T: RealField + Copy> PiController<T> {
    /// Smallest `err_{n−1}` kept, so that one very accurate step does not blow up the next one.
    fn err_floor() -> T {
        nalgebra::convert(1e-4)
    }

    /// A controller with the given (validated) options, as at the start of an integration.
    pub fn new(options: ControllerOptions<T>) -> Self {
        let alpha = nalgebra::convert::<f64, T>(0.2) - options.beta * nalgebra::convert(0.75);
        Self {
            options,
            alpha,
            ln_err_old: Self::err_floor().ln(),
            ln_err_floor: Self::err_floor().ln(),
            fac_hi: T::one() / options.fac_min,
            fac_lo: T::one() / options.fac_max,
        }
    }

    /// The options it was built with.
    pub fn options(&self) -> &ControllerOptions<T> {
        &self.options
    }

    /// Step `h` was accepted with error norm `err ≤ 1`: returns the next step (same sign as
    /// `h`, before the `h_max` and no-growth-after-rejection limits) and remembers `err`.
    pub fn accept(&mut self, h: T, err: T) -> T {
        let o = &self.options;
        // err^α / err_old^β = exp(α ln err − β ln err_old): one logarithm and one exponential
        // instead of two powers (ln err_old is kept from the last accepted step).
        // `err ∈ [0, 1]` (so `ln err ∈ [−∞, 0]` and `fac ∈ [0, ∞)`, no NaN): the clamps are
        // plain comparisons, which give what `min`/`max` give without their NaN handling.
        let ln_err = err.ln();
        let fac = (self.alpha * ln_err - o.beta * self.ln_err_old).exp() / o.safety;
        let (hi, lo) = (self.fac_hi, self.fac_lo);
        let fac = if fac > hi { hi } else { fac };
        let fac = if fac < lo { lo } else { fac };
        self.ln_err_old = if ln_err > self.ln_err_floor {
            ln_err
        } else {
            self.ln_err_floor
        };
        h / fac
    }

    /// Step `h` was rejected with error norm `err > 1`: returns the smaller step to retry with.
    pub fn reject(&self, h: T, err: T) -> T {
        let o = &self.options;
        let fac11 = err.powf(self.alpha);
        h / self.fac_hi.min(fac11 / o.safety)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_is_limited_by_fac_max() {
        let mut c = PiController::new(ControllerOptions::<f64>::default());
        assert_eq!(c.accept(1.0, 0.0), 10.0);
    }

    #[test]
    fn rejection_shrinks_by_at_most_fac_min() {
        let c = PiController::new(ControllerOptions::<f64>::default());
        assert!((c.reject(1.0, 1e12) - 0.2).abs() < 1e-15);
        let h = c.reject(1.0, 2.0);
        let expect = 0.9 / 2f64.powf(0.2 - 0.75 * 0.04);
        assert!((h - expect).abs() < 1e-15, "{h} vs {expect}");
    }

    /// Hand computation of Hairer's formula: first step from `err_old = 1e-4`.
    #[test]
    fn first_accepted_step_matches_hairer() {
        let mut c = PiController::new(ControllerOptions::<f64>::default());
        let err = 0.5f64;
        let alpha = 0.2 - 0.75 * 0.04;
        let fac = err.powf(alpha) / 1e-4f64.powf(0.04) / 0.9;
        assert!((c.accept(0.1, err) - 0.1 / fac).abs() < 1e-16);
        // The second step uses err_old = 0.5.
        let fac2 = 0.25f64.powf(alpha) / 0.5f64.powf(0.04) / 0.9;
        assert!((c.accept(0.1, 0.25) - 0.1 / fac2).abs() < 1e-16);
    }

    #[test]
    fn options_are_validated() {
        let bad = ControllerOptions {
            safety: 1.5,
            ..ControllerOptions::<f64>::default()
        };
        assert_eq!(bad.validate().unwrap_err().0, "controller.safety");
        assert!(ControllerOptions::<f32>::default().validate().is_ok());
    }
}
