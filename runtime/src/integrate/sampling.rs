//! Output at a fixed interval through the dense output, independent of the steps.

use nalgebra::{RealField, SVector};

use super::dense::DenseStep;

/// Emits samples at `t_k = t0 + k dt` (`k = 0, 1, …`) as an integration passes them.
///
/// `t_k` is computed from `k`, not accumulated, so a run of 6000 samples at `dt = 0.01` has no
/// drift. Used by [`Dopri5::solve_sampled`](super::Dopri5::solve_sampled); step-API users
/// call [`emit`](Self::emit) after every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler<T> {
    t0: T,
    dt: T,
    next: u64,
}

impl<T: RealField + Copy> Sampler<T> {
    /// Samples from `t0` every `dt` (signed: negative for backward integration); `None` if
    /// `dt` is zero or not finite.
    pub fn new(t0: T, dt: T) -> Option<Self> {
        (dt != T::zero() && dt.is_finite() && t0.is_finite()).then_some(Self { t0, dt, next: 0 })
    }

    /// The time of the next sample.
    pub fn next_time(&self) -> T {
        // Sample counts stay far below 2^53, so the conversion is exact.
        self.t0 + self.dt * nalgebra::convert::<f64, T>(self.next as f64)
    }

    /// Emits every sample up to the integrator's time `t` (state `y`), interpolating inside
    /// `dense` (the last accepted step). A sample exactly at `t` gets `y` itself (the state
    /// after `after_step`). With `finished`, a last sample that lies beyond `t` by round-off
    /// only (`t_end = t0 + k dt` in exact arithmetic) is emitted at `t` with `y`.
    pub fn emit<const N: usize>(
        &mut self,
        dense: Option<&DenseStep<T, N>>,
        t: T,
        y: &SVector<T, N>,
        finished: bool,
        on_sample: &mut impl FnMut(T, &SVector<T, N>),
    ) where
        T: RealField + Copy,
    {
        let slack = T::default_epsilon() * nalgebra::convert(16.0);
        loop {
            let tk = self.next_time();
            let ahead = (tk - t) * self.dt.signum();
            if ahead > T::zero() {
                if finished && ahead <= slack * tk.abs().max(self.dt.abs()) {
                    on_sample(t, y);
                    self.next += 1;
                }
                return;
            }
            if tk == t {
                on_sample(t, y);
            } else if let Some(dense) = dense {
                on_sample(tk, &dense.eval(tk));
            } else {
                // No step to interpolate in yet: only the current point can be sampled.
                return;
            }
            self.next += 1;
        }
    }
}
