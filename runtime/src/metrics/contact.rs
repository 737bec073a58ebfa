//! `N` and `μ_req` at the step ends and between them: where the cubic through the last four
//! step ends' values can reach a new extreme inside the last step, the state there gets its
//! own right-hand side's terms.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::RealField;

use crate::dynamics::Dynamics;
use crate::integrate::DenseStep;
use crate::kinematics::lit;
use crate::state::STATE_LEN;
use crate::surface::Surface;

use super::cubic::Ends;
use super::interp::Interpolant;
use super::step_end::{contact_and_energy, Attitude};
use super::Metrics;

impl<T: RealField + Copy> Metrics<T> {
    /// `N` and `μ_req` at a step end at `t`, and between the last step ends: where the cubic
    /// through the last four step ends' values has a minimum of `N` (maximum of `μ_req`)
    /// inside the last step that would be a new extreme, the state there (dense output) gets
    /// its own right-hand side's terms.
    pub(super) fn contact<S: Surface<T>, I: Interpolant<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: Option<&I>,
        t: T,
        n: T,
        mu: T,
    ) {
        self.add_contact(n, mu);
        self.contact_ends = [
            self.contact_ends[1],
            self.contact_ends[2],
            self.contact_ends[3],
            (t, n, mu),
        ];
        let Some(dense) = dense else { return };
        if self.steps < 3 {
            return;
        }
        if !(t - self.contact_ends[2].0 > T::zero()) {
            return;
        }
        if self.contact_may_peak(&self.contact_ends) {
            let ends = self.contact_ends;
            self.contact_between(dynamics, dense, &ends);
        }
    }

    /// The cubics through the last four step ends' `N` and `μ_req` (`ends`), when
    /// [`contact_may_peak`](Self::contact_may_peak) says they may reach a new extreme inside
    /// the last step: their critical points there, refined on the dense output.
    #[cold]
    #[inline(never)]
    pub(super) fn contact_between<S: Surface<T>, I: Interpolant<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &I,
        ends: &[(T, T, T); 4],
    ) {
        let t = ends[3].0;
        let (t1, h) = (ends[2].0, t - ends[2].0);
        let inv_h = T::one() / h;
        let x = Ends::last_interval((ends[0].0 - t1) * inv_h, (ends[1].0 - t1) * inv_h);
        let g_n = [ends[0].1, ends[1].1, ends[2].1, ends[3].1];
        let g_mu = [ends[0].2, ends[1].2, ends[2].2, ends[3].2];
        let (cubic_n, cubic_mu) = (x.through(&g_n), x.through(&g_mu));
        let (at_n, at_mu) = (cubic_n.critical_points(), cubic_mu.critical_points());
        if at_n == [None, None] && at_mu == [None, None] {
            return;
        }
        // The interpolant, built on the first candidate that needs it.
        let mut built = None;
        for (which, (cubic, at, g)) in [(cubic_n, at_n, g_n), (cubic_mu, at_mu, g_mu)]
            .iter()
            .enumerate()
        {
            for theta in at.iter().flatten() {
                let guess = cubic.at(*theta);
                let better = if which == 0 {
                    guess < self.min_normal_force
                } else {
                    guess > self.max_mu_req
                };
                if better {
                    let sign = if which == 0 { T::one() } else { -T::one() };
                    let a = (t1, sign * g[2]);
                    let c = (t, sign * g[3]);
                    let dense = built.get_or_insert_with(|| dense.dense());
                    self.minimise_contact(dynamics, dense, sign, a, t1 + *theta * h, c);
                }
            }
        }
    }

    /// Whether the cubic through the last four step ends' `N` (or `μ_req`) values can reach
    /// below the smallest `N` (above the largest `μ_req`) seen inside the last step. On the
    /// last interval only the Lagrange basis function of the second end is negative, and
    /// `|L₁(x)| ≤ B = (x₃ − x₀) h² / (4 (x₁ − x₀)(x₂ − x₁)(x₃ − x₁))`, so the cubic stays
    /// within `B` spreads of the four values; the test is made without a division, with a
    /// margin for rounding. Most steps end here, before any cubic is formed.
    #[inline]
    pub(super) fn contact_may_peak(&self, ends: &[(T, T, T); 4]) -> bool {
        let [x0, x1, x2, x3] = ends.map(|e| e.0);
        let h = x3 - x2;
        let den = lit::<T>(4.0) * (x1 - x0) * (x2 - x1) * (x3 - x1);
        let num = (x3 - x0) * h * h * lit(1.01);
        let slack = T::default_epsilon() * lit(64.0);
        // Two lanes, the same operations on `N` and on `−μ_req` (whose smallest is the
        // negated largest `μ_req`: the same numbers as the test on `μ_req` itself, as
        // negation, `a − b = −b + a` and the sum of two magnitudes are exact or commute).
        let lane = |e: &(T, T, T)| [e.1, -e.2];
        let (mut lo, mut hi) = (lane(&ends[0]), lane(&ends[0]));
        for e in &ends[1..] {
            let v = lane(e);
            for l in 0..2 {
                lo[l] = if v[l] < lo[l] { v[l] } else { lo[l] };
                hi[l] = if v[l] > hi[l] { v[l] } else { hi[l] };
            }
        }
        let floor = [self.min_normal_force, -self.max_mu_req];
        // Comparisons that fail on NaN or infinity (μ_req without contact): then the cubics
        // are formed and decide.
        let clear = |l: usize| {
            (lo[l] - floor[l]) * den
                > ((hi[l] - lo[l]) * num + slack * (lo[l].abs() + hi[l].abs()) * den)
        };
        !(clear(0) && clear(1))
    }

    /// Two steps of parabolic interpolation for the minimum of `sign · N` (`sign = 1`) or
    /// `sign · μ_req` (`sign = −1`) between the step ends `a` and `c` (time, value), from the
    /// first guess `tb`; every state visited (dense output) counts towards the extremes.
    pub(super) fn minimise_contact<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        sign: T,
        a: (T, T),
        tb: T,
        c: (T, T),
    ) {
        let value = |m: &mut Self, t: T| -> Option<T> {
            let y = dense.eval(t);
            let k = dynamics.terms(&y).ok()?;
            let (n, mu, _) = contact_and_energy::<T, S, false>(
                dynamics,
                &y,
                &Attitude::of(&y),
                &(&k).into(),
                false,
            );
            m.add_contact(n, mu);
            Some(if sign > T::zero() { n } else { -mu })
        };
        let Some(gb) = value(self, tb) else { return };
        let (mut a, mut b, mut c) = (a, (tb, gb), c);
        let half: T = lit(0.5);
        for _ in 0..2 {
            let (p, q) = ((b.0 - a.0) * (b.1 - c.1), (b.0 - c.0) * (b.1 - a.1));
            let den = p - q;
            if den == T::zero() {
                return;
            }
            let tv = b.0 - half * ((b.0 - a.0) * p - (b.0 - c.0) * q) / den;
            if !(tv > a.0 && tv < c.0) || tv == b.0 {
                return;
            }
            let Some(gv) = value(self, tv) else { return };
            let v = (tv, gv);
            (a, b, c) = match (tv < b.0, gv < b.1) {
                (true, true) => (a, v, b),
                (true, false) => (v, b, c),
                (false, true) => (b, v, c),
                (false, false) => (a, b, v),
            };
        }
    }

    /// Takes `N` and `μ_req` into the extremes.
    pub(super) fn add_contact(&mut self, n: T, mu: T) {
        if !(n >= self.min_normal_force) {
            self.min_normal_force = n;
        }
        if !(mu <= self.max_mu_req) {
            self.max_mu_req = mu;
        }
    }
}
