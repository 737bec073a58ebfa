//! The adaptive Dormand–Prince step: the six new stages and the 5th-order solution, the
//! error norm of the embedded pair, the step-size decision (accept or retry), and the
//! projection of the accepted end state by the system's `after_step`.

use nalgebra::{RealField, SVector};

use super::eval::{eval, is_finite, is_nan, same, At};
use super::{Dopri5, ErrorFor, Fsal};
use crate::integrate::error::IntegrationError;
use crate::integrate::events::EventSet;
use crate::integrate::system::{Aux, OdeSystem, MAX_AUX};
use crate::integrate::tableau::{A, C, E};

impl<T, S, E, const N: usize, const M: usize> Dopri5<T, S, N, E, M>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
    E: EventSet<T, S, N, M>,
{
    /// Takes one accepted step (retrying rejected ones); returns whether it reached `t_end`.
    pub(super) fn advance(&mut self) -> Result<bool, ErrorFor<T, S, N>> {
        let eps = T::default_epsilon();
        let tenth: T = nalgebra::convert(0.1);
        let stretch: T = nalgebra::convert(1.01);
        loop {
            if self.stats.n_steps >= self.options.max_steps {
                return Err(IntegrationError::TooManySteps {
                    t: self.t,
                    max_steps: self.options.max_steps,
                    y: self.y.0,
                });
            }
            let mut h = self.h;
            if tenth * h.abs() <= self.t.abs() * eps || h == T::zero() {
                return Err(IntegrationError::StepSizeTooSmall {
                    t: self.t,
                    h,
                    y: self.y.0,
                });
            }
            let mut last = false;
            if self.dir * (self.t + stretch * h - self.t_end) > T::zero() {
                h = self.t_end - self.t;
                last = true;
            }
            if !last && h.abs() < self.options.h_min {
                return Err(IntegrationError::StepSizeTooSmall {
                    t: self.t,
                    h,
                    y: self.y.0,
                });
            }
            self.stats.n_steps += 1;
            let t_new = if last { self.t_end } else { self.t + h };
            // The 5th-order solution is left in `y_raw` (the end state before `after_step`).
            let z_new = self.stages(h, t_new)?;
            let err = self.error_norm(h, &self.y_raw.0, &z_new);
            if err <= T::one() {
                let mut h_new = self.controller.accept(h, err);
                if h_new.abs() > self.h_max {
                    h_new = self.dir * self.h_max;
                }
                if self.rejected {
                    h_new = self.dir * h_new.abs().min(h.abs());
                }
                self.rejected = false;
                self.t_old = self.t;
                self.h_last = h;
                self.y_old.0 = self.y.0;
                self.fsal = Fsal::K6;
                if S::AUX > 0 {
                    self.z_old = self.z;
                    self.z_raw = z_new;
                    self.z = z_new;
                    self.fz = self.kz[6];
                }
                self.t = t_new;
                self.y.0 = self.y_raw.0;
                self.dense_built = false;
                self.stats.n_accepted += 1;
                self.h = h_new;
                return Ok(last);
            }
            // A NaN norm (only possible with a zero tolerance scale) shrinks the step most.
            self.h = if is_nan(err) {
                h * self.options.controller.fac_min
            } else {
                self.controller.reject(h, err)
            };
            self.rejected = true;
            self.stats.n_rejected += 1;
        }
    }

    /// The six new stages of a step of size `h` from `(t, y)` (and of the auxiliary states
    /// from `z`); leaves the 5th-order `y₁` in `y_raw` (written in place: no 16-component
    /// result to move out and back) and returns `z₁` (`0` without auxiliary states).
    #[inline(always)]
    fn stages(&mut self, h: T, t_new: T) -> Result<Aux<T>, ErrorFor<T, S, N>> {
        let t = self.t;
        match self.fsal {
            Fsal::F => self.k.0[0] = self.f.0,
            Fsal::K6 => self.k.0[0] = self.k.0[6],
            Fsal::K0 => {}
        }
        self.fsal = Fsal::K0;
        if S::AUX > 0 {
            self.kz[0] = self.fz;
        }
        // Stage s (0-based) uses the first s stages; the count is a constant in each call so
        // that the sums unroll and vectorise over the components.
        macro_rules! stage {
            ($s:literal) => {{
                let yt;
                stage!($s, At::Trial, yt)
            }};
            ($s:literal, $at:expr, $yt:expr) => {{
                // A trial state built from finite stages can only overflow, which the next
                // derivative then shows; the 5th-order result is checked on its own below.
                $yt = trial_state::<T, N, $s>(&self.y.0, h, &A[$s], &self.k.0);
                let zt = if S::AUX > 0 {
                    trial_state::<T, MAX_AUX, $s>(&self.z, h, &A[$s], &self.kz)
                } else {
                    Aux::zeros()
                };
                let ts = if $s >= 5 {
                    t_new
                } else {
                    t + nalgebra::convert::<f64, T>(C[$s]) * h
                };
                eval(
                    $at,
                    &mut self.system,
                    &mut self.stats,
                    ts,
                    &$yt,
                    &mut self.k.0[$s],
                    Some((&zt, &mut self.kz[$s])),
                )?;
                if !is_finite(&self.k.0[$s]) {
                    return Err(IntegrationError::NonFinite { t, h, y: self.y.0 });
                }
                zt
            }};
        }
        stage!(1);
        stage!(2);
        stage!(3);
        stage!(4);
        stage!(5);
        // Row 7 of `a` is `b`, so the last trial state is the 5th-order solution.
        let z_new = stage!(6, At::Endpoint, self.y_raw.0);
        if !is_finite(&self.y_raw.0) {
            return Err(IntegrationError::NonFinite { t, h, y: self.y.0 });
        }
        Ok(z_new)
    }

    /// `sqrt(1/N Σ (h Σ e_j k_j,i / sk_i)²)`, `sk_i = atol_i + rtol_i max(|y_i|, |y₁_i|)`,
    /// summed over the `N` states and then the `A` ([`OdeSystem::AUX`]) auxiliary states
    /// with their own tolerances, so that a controller's memory is held to the same
    /// accuracy. The divisor stays `N`: the auxiliary states can only tighten the control of
    /// `y`, never dilute its mean (with `N + A` the steps grew, and the continuous motor's
    /// energy residual rose from 4.1e-5 to 5.6e-5 J; with `N` it fell to 3.5e-5 J).
    ///
    /// The quotients of the states are formed component-wise first (independent, so they
    /// vectorise), then summed in index order. `y` and `y₁` are finite here, so a plain
    /// comparison is the maximum (`max`'s NaN handling would cost five instructions a
    /// component); written `a > b ? a : b`, it is the processor's `max` instruction (for
    /// `a = b` both are the same number: absolute values have no `−0`).
    fn error_norm(&self, h: T, y_new: &SVector<T, N>, z_new: &Aux<T>) -> T {
        let o = &self.options;
        let mut q = [T::zero(); N];
        #[allow(clippy::needless_range_loop)] // reason: five arrays indexed alike
        for i in 0..N {
            let est = h * self.error_estimate(&self.k.0, i);
            let (a, b) = (self.y.0[i].abs(), y_new[i].abs());
            let sk = o.atol[i] + o.rtol[i] * if a > b { a } else { b };
            q[i] = est / sk;
        }
        let mut sum = T::zero();
        for qi in q {
            sum += qi * qi;
        }
        for i in 0..S::AUX {
            let (a, b) = (self.z[i].abs(), z_new[i].abs());
            let sk = o.aux_atol[i] + o.aux_rtol[i] * if a > b { a } else { b };
            let qi = h * self.error_estimate(&self.kz, i) / sk;
            sum += qi * qi;
        }
        (sum / nalgebra::convert(N as f64)).sqrt()
    }

    /// `Σ e_j k_j,i`, the difference of the 5th- and 4th-order solutions in component `i`
    /// per unit step (`e₂ = 0`).
    #[inline(always)]
    fn error_estimate<const L: usize>(&self, k: &[SVector<T, L>; 7], i: usize) -> T {
        let e = |j: usize| -> T { nalgebra::convert(E[j]) };
        e(0) * k[0][i]
            + e(2) * k[2][i]
            + e(3) * k[3][i]
            + e(4) * k[4][i]
            + e(5) * k[5][i]
            + e(6) * k[6][i]
    }

    /// Passes the new state through `after_step` and refreshes `f` if it changed.
    pub(super) fn project(&mut self) -> Result<(), ErrorFor<T, S, N>> {
        let t = self.t;
        // The step left `y == y_raw`; `after_step` works on `y` in place (no copy out and
        // back), and `y_raw` is what it is restored to if anything fails.
        let kept = match self.system.after_step_kept(t, &mut self.y.0) {
            Ok(kept) => kept,
            Err(source) => {
                self.y.0 = self.y_raw.0;
                return Err(IntegrationError::System {
                    t,
                    y: self.y_raw.0,
                    source,
                });
            }
        };
        // A system that says it left `y` alone saves the comparison.
        self.projected = !kept && !same(&self.y.0, &self.y_raw.0);
        if self.projected {
            let y = self.y.0;
            self.y.0 = self.y_raw.0;
            self.set_state(y)?;
        }
        Ok(())
    }

    /// Makes `y` the current state at the current time and evaluates `f` there.
    pub(super) fn set_state(&mut self, y: SVector<T, N>) -> Result<(), ErrorFor<T, S, N>> {
        let t = self.t;
        if !is_finite(&y) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.y.0 = y;
        let mut f = SVector::zeros();
        let z = self.z;
        eval(
            At::Endpoint,
            &mut self.system,
            &mut self.stats,
            t,
            &y,
            &mut f,
            Some((&z, &mut self.fz)),
        )?;
        self.stats.n_refresh += 1;
        if !is_finite(&f) {
            return Err(IntegrationError::NonFinite { t, h: T::zero(), y });
        }
        self.f.0 = f;
        self.fsal = Fsal::F;
        Ok(())
    }
}

/// `y + h Σ_{j<S} a_j k_j`, summed in the order of `dopri5.f`. The coefficients are the
/// tableau's `f64` constants converted here (for `f64` the conversion is the identity and the
/// products take them as constants: no loads and shuffles of a runtime copy).
#[inline(always)]
fn trial_state<T: RealField + Copy, const N: usize, const S: usize>(
    y: &SVector<T, N>,
    h: T,
    a: &[f64; 6],
    k: &[SVector<T, N>; 7],
) -> SVector<T, N> {
    let a = |j: usize| -> T { nalgebra::convert(a[j]) };
    let mut out = *y;
    for i in 0..N {
        let mut acc = a(0) * k[0][i];
        #[allow(clippy::needless_range_loop)] // reason: `j` picks both a coefficient and a stage
        for j in 1..S {
            acc += a(j) * k[j][i];
        }
        out[i] = y[i] + h * acc;
    }
    out
}
