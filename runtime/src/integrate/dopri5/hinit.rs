//! Hairer's automatic choice of the first step.

use nalgebra::{RealField, SVector};

use super::{eval, is_finite, At, Dopri5, ErrorFor};
use crate::integrate::error::IntegrationError;
use crate::integrate::events::EventSet;
use crate::integrate::system::OdeSystem;

impl<T, S, E, const N: usize, const M: usize> Dopri5<T, S, N, E, M>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
    E: EventSet<T, S, N, M>,
{
    /// Hairer's `HINIT`: an explicit Euler step of size `h₀ = 0.01 ‖y₀‖/‖f₀‖` estimates the
    /// second derivative, and `h = min(100 h₀, (0.01 / max(‖f₀‖, ‖y''‖))^(1/5), h_max)`, all
    /// norms weighted by `atol + rtol |y₀|` (sums of squares, as in `dopri5.f`).
    pub(super) fn initial_step(&mut self) -> Result<T, ErrorFor<T, S, N>> {
        let cv = |x: f64| -> T { nalgebra::convert(x) };
        let (t, y, f0) = (self.t, self.y.0, *self.f_now());
        let mut dnf = T::zero();
        let mut dny = T::zero();
        for i in 0..N {
            let sk = self.options.atol[i] + self.options.rtol[i] * y[i].abs();
            dnf += (f0[i] / sk) * (f0[i] / sk);
            dny += (y[i] / sk) * (y[i] / sk);
        }
        let mut h = if dnf <= cv(1e-10) || dny <= cv(1e-10) {
            cv(1e-6)
        } else {
            (dny / dnf).sqrt() * cv(0.01)
        };
        h = h.min(self.h_max);
        let h_signed = self.dir * h;
        let y1 = y + f0 * h_signed;
        let mut f1 = SVector::zeros();
        // The auxiliary states stay at z₀ in this probe (it only sizes the first step).
        let (z, mut dz) = (self.z, self.fz);
        eval(
            At::Trial,
            &mut self.system,
            &mut self.stats,
            t + h_signed,
            &y1,
            &mut f1,
            Some((&z, &mut dz)),
        )?;
        if !is_finite(&f1) {
            return Err(IntegrationError::NonFinite { t, h: h_signed, y });
        }
        let mut der2 = T::zero();
        for i in 0..N {
            let sk = self.options.atol[i] + self.options.rtol[i] * y[i].abs();
            let d = (f1[i] - f0[i]) / sk;
            der2 += d * d;
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= cv(1e-15) {
            cv(1e-6).max(h * cv(1e-3))
        } else {
            (cv(0.01) / der12).powf(cv(0.2))
        };
        Ok(self.dir * (h * cv(100.0)).min(h1).min(self.h_max))
    }
}
