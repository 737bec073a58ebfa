//! The fixed-step side of the integrator: one classic RK4 step ([`Method::Rk4`]) in place of
//! an adaptive Dormand–Prince one. The step lands on the grid `t_grid + n·step` (or on
//! `t_end`) and fills the same fields an accepted adaptive step does — the previous and new
//! states, `k₁ = f(t, y)` in `k[0]` and `f(t + h, y₁)` in `k[6]` — so that projection, the
//! dense output, events, sampling and the statistics all work unchanged.
//!
//! [`Method::Rk4`]: crate::integrate::Method::Rk4

use nalgebra::{RealField, SVector};

use super::{eval, is_finite, At, Dopri5, ErrorFor, Fsal};
use crate::integrate::error::IntegrationError;
use crate::integrate::events::EventSet;
use crate::integrate::system::{Aux, OdeSystem};
use crate::integrate::tableau::rk4 as tab;

impl<T, S, E, const N: usize, const M: usize> Dopri5<T, S, N, E, M>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
    E: EventSet<T, S, N, M>,
{
    /// One RK4 step to the next grid point (or to `t_end`); returns whether it reached
    /// `t_end`. Four evaluations: `k₂, k₃, k₄` and `f(t + h, y₁)`, the next step's `k₁`.
    pub(super) fn advance_rk4(&mut self, step: T) -> Result<bool, ErrorFor<T, S, N>> {
        if self.stats.n_steps >= self.options.max_steps {
            return Err(IntegrationError::TooManySteps {
                t: self.t,
                max_steps: self.options.max_steps,
                y: self.y.0,
            });
        }
        let (t, y) = (self.t, self.y.0);
        let tenth: T = nalgebra::convert(0.1);
        if tenth * step <= t.abs() * T::default_epsilon() {
            return Err(IntegrationError::StepSizeTooSmall { t, h: step, y });
        }
        let (t_new, last) = self.next_grid_time(step);
        let h = t_new - t;
        self.stats.n_steps += 1;

        let half: T = nalgebra::convert(tab::C[1]);
        let th = t + h * half;
        let nonfinite = IntegrationError::NonFinite { t, h, y };
        let mut k2 = SVector::zeros();
        let mut k3 = SVector::zeros();
        let mut k4 = SVector::zeros();
        let k1 = *self.f_now();
        // The auxiliary states through the same stages (all 0 when the system has none).
        let z = self.z;
        let (zk1, mut zk2, mut zk3, mut zk4) = (self.fz, Aux::zeros(), Aux::zeros(), Aux::zeros());
        let aux = S::AUX > 0;
        let y2 = y + k1 * (h * half);
        let z2 = if aux { z + zk1 * (h * half) } else { z };
        eval(
            At::Trial,
            &mut self.system,
            &mut self.stats,
            th,
            &y2,
            &mut k2,
            Some((&z2, &mut zk2)),
        )?;
        if !is_finite(&k2) {
            return Err(nonfinite);
        }
        let y3 = y + k2 * (h * half);
        let z3 = if aux { z + zk2 * (h * half) } else { z };
        eval(
            At::Trial,
            &mut self.system,
            &mut self.stats,
            th,
            &y3,
            &mut k3,
            Some((&z3, &mut zk3)),
        )?;
        if !is_finite(&k3) {
            return Err(nonfinite);
        }
        let y4 = y + k3 * h;
        let z4 = if aux { z + zk3 * h } else { z };
        eval(
            At::Trial,
            &mut self.system,
            &mut self.stats,
            t_new,
            &y4,
            &mut k4,
            Some((&z4, &mut zk4)),
        )?;
        if !is_finite(&k4) {
            return Err(nonfinite);
        }
        let b0: T = nalgebra::convert(tab::B[0]);
        let b1: T = nalgebra::convert(tab::B[1]);
        // Summed as `Rk4` does, so that both give the same states bit for bit.
        let y_new = y + (k1 * b0 + k2 * b1 + k3 * b1 + k4 * b0) * h;
        if !is_finite(&y_new) {
            return Err(nonfinite);
        }
        let z_new = if aux {
            z + (zk1 * b0 + zk2 * b1 + zk3 * b1 + zk4 * b0) * h
        } else {
            z
        };
        let mut f_new = SVector::zeros();
        let mut fz_new = Aux::zeros();
        eval(
            At::Endpoint,
            &mut self.system,
            &mut self.stats,
            t_new,
            &y_new,
            &mut f_new,
            Some((&z_new, &mut fz_new)),
        )?;
        if !is_finite(&f_new) {
            return Err(nonfinite);
        }
        if aux {
            // RK4's interpolant is the cubic Hermite one (`d = 0`): it needs only the ends.
            self.kz[0] = zk1;
            self.kz[6] = fz_new;
            self.z_old = z;
            self.z_raw = z_new;
            self.z = z_new;
            self.fz = fz_new;
        }
        self.k.0[0] = k1;
        self.k.0[6] = f_new;
        self.t_old = t;
        self.h_last = h;
        self.y_old.0 = y;
        self.y_raw.0 = y_new;
        self.f.0 = f_new;
        self.fsal = Fsal::F;
        self.t = t_new;
        self.y.0 = y_new;
        self.dense_built = false;
        self.stats.n_accepted += 1;
        self.h = self.dir * step;
        Ok(last)
    }

    /// The end of the next fixed step from the current time: the first grid point
    /// `t_grid + n·step` more than `step/1000` ahead, or `t_end` (then `true`) if that lies
    /// within `step/1000` of it or beyond. Grid times are computed from `n`, never
    /// accumulated.
    fn next_grid_time(&self, step: T) -> (T, bool) {
        let merge: T = nalgebra::convert(1e-3);
        let h = self.dir * step;
        let ahead = |tn: T| self.dir * (tn - self.t) > merge * step;
        let mut n = ((self.t - self.t_grid) / h).floor();
        let mut t_next = self.t_grid + h * n;
        while !ahead(t_next) {
            n += T::one();
            t_next = self.t_grid + h * n;
        }
        if self.dir * (self.t_end - t_next) <= merge * step {
            (self.t_end, true)
        } else {
            (t_next, false)
        }
    }
}
