//! One counted right-hand-side evaluation, and the branch-free vector tests the integrators
//! make on its results (finite, unchanged).

use nalgebra::{RealField, SVector};

use super::ErrorFor;
use crate::integrate::error::IntegrationError;
use crate::integrate::options::Stats;
use crate::integrate::system::{Aux, OdeSystem};

/// `x` is NaN (`RealField` has no `is_nan`).
#[inline]
#[allow(clippy::eq_op)] // reason: NaN is the only value that differs from itself
pub(crate) fn is_nan<T: PartialEq>(x: T) -> bool {
    x != x
}

/// Whether every component is finite.
///
/// First the plain sum `Σ v_i` (two lanes, even and odd components, joined at the end): `∞`
/// and NaN survive any sum (`∞ + x = ∞` for finite `x`, `∞ − ∞` is NaN), so a finite sum
/// proves every component finite, in one addition per pair of components — the common
/// answer, at a third of the exact test's instructions. A non-finite sum can also come from
/// finite components too large to add up (`|v_i|` near `f64::MAX / N`); then
/// [`is_finite_exact`] decides, so the answer is always exact.
#[inline]
#[allow(clippy::eq_op)] // reason: `s − s` is 0 for a finite `s` and NaN otherwise
pub(crate) fn is_finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    let (mut even, mut odd) = (T::zero(), T::zero());
    for i in 0..N / 2 {
        even += v[2 * i];
        odd += v[2 * i + 1];
    }
    if N % 2 == 1 {
        even += v[N - 1];
    }
    let sum = even + odd;
    sum - sum == T::zero() || is_finite_exact(v)
}

/// The exact test behind [`is_finite`]: `Σ (v_i − v_i)` is `0` exactly when every `v_i` is
/// finite (`∞ − ∞` and `NaN − NaN` are NaN, which the sum keeps, in any order). Branch-free,
/// in two lanes like the fast test (an early-exit `iter().all` took a sixth of a step's
/// instructions). Out of line: it only runs for a non-finite or huge vector.
#[cold]
#[inline(never)]
#[allow(clippy::eq_op)] // reason: `v − v` is 0 for a finite `v` and NaN otherwise
pub(crate) fn is_finite_exact<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    let (mut even, mut odd) = (T::zero(), T::zero());
    for i in 0..N / 2 {
        even += v[2 * i] - v[2 * i];
        odd += v[2 * i + 1] - v[2 * i + 1];
    }
    if N % 2 == 1 {
        even += v[N - 1] - v[N - 1];
    }
    even + odd == T::zero()
}

/// `a == b` component by component, without early exit: the comparisons are combined with
/// `&`, which vectorises (the answer is nearly always "equal", so an early exit would only
/// add a branch per component).
#[inline]
pub(crate) fn same<T: RealField + Copy, const N: usize>(
    a: &SVector<T, N>,
    b: &SVector<T, N>,
) -> bool {
    let mut same = true;
    for i in 0..N {
        same &= a[i] == b[i];
    }
    same
}

/// Which right-hand side of the system an evaluation calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum At {
    /// A trial state (the inner stages, the first-step estimate, RK4's stages):
    /// [`OdeSystem::rhs`].
    Trial,
    /// A state the integration continues from if it is accepted: the last (FSAL) stage of a
    /// step, and the current state after a restart, a projection or a refresh:
    /// [`OdeSystem::rhs_last_stage`], whose terms the system may keep for its checks there.
    Endpoint,
}

/// One counted right-hand-side evaluation at `(t, y)` (`at` picks the system's method), with
/// the system's error wrapped. With `aux = Some((z, ż))` and a system with auxiliary states,
/// `z` goes to the system before and `ż` comes out after; a non-finite `ż` makes `out`
/// non-finite, which every caller checks. For a system without them (`OdeSystem::AUX = 0`)
/// `aux` is never touched.
#[inline]
pub(crate) fn eval<T, S, const N: usize>(
    at: At,
    system: &mut S,
    stats: &mut Stats,
    t: T,
    y: &SVector<T, N>,
    out: &mut SVector<T, N>,
    aux: Option<(&Aux<T>, &mut Aux<T>)>,
) -> Result<(), ErrorFor<T, S, N>>
where
    T: RealField + Copy,
    S: OdeSystem<T, N>,
{
    let aux = if S::AUX > 0 { aux } else { None };
    if let Some((z, _)) = &aux {
        system.set_aux(z);
    }
    stats.n_eval += 1;
    match at {
        At::Trial => system.rhs(t, y, out),
        At::Endpoint => system.rhs_last_stage(t, y, out),
    }
    .map_err(|source| IntegrationError::System { t, y: *y, source })?;
    if let Some((_, dz)) = aux {
        *dz = system.aux_rate();
        if !is_finite(dz) {
            out[0] = T::zero() / T::zero();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast sum and the exact test agree: huge finite components (whose sum overflows)
    /// are finite, any `±∞` or NaN is not, in every position of an even and an odd length.
    #[test]
    fn is_finite_is_exact() {
        fn check<const N: usize>() {
            let base = SVector::<f64, N>::from_fn(|i, _| i as f64 - 3.5);
            assert!(is_finite(&base));
            assert!(is_finite(&SVector::<f64, N>::repeat(f64::MAX)));
            for i in 0..N {
                for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                    let mut v = base;
                    v[i] = bad;
                    assert!(!is_finite(&v), "N = {N}, v[{i}] = {bad}");
                    let mut w = SVector::<f64, N>::repeat(-f64::MAX);
                    w[i] = bad;
                    assert!(!is_finite(&w), "N = {N}, v[{i}] = {bad} among −MAX");
                }
            }
        }
        check::<16>();
        check::<7>();
        check::<1>();
    }
}
