//! The step the metrics are fed, as they read it ([`Interpolant`]): its span and the
//! interpolated states at the two interior Lobatto nodes on every step, and the whole
//! interpolant only on the steps whose extremes need points between the nodes (a few per
//! cent of them): from a built [`DenseStep`], or from the integrator's stages in place
//! ([`StepStages`]), which then builds no interpolant on most steps.

use nalgebra::{RealField, SVector};

use crate::integrate::{DenseStep, StepStages};
use crate::state::STATE_LEN;

/// An accepted step's interpolant as the metrics read it (module documentation). Both
/// implementations give the same numbers, bit for bit.
pub trait Interpolant<T: RealField + Copy> {
    /// Start of the step.
    fn t_start(&self) -> T;
    /// End of the step.
    fn t_end(&self) -> T;
    /// The states at the fractions `a` and `1 − a` of the step
    /// ([`DenseStep::eval_symmetric`]).
    fn eval_symmetric(&self, a: T) -> (SVector<T, STATE_LEN>, SVector<T, STATE_LEN>);
    /// The interpolant itself, by value (it is `Copy`; asked for only on the few steps that
    /// refine an extreme, so the copy from a built [`DenseStep`] costs nothing that matters,
    /// and the crate needs no allocator for a `Cow`).
    fn dense(&self) -> DenseStep<T, STATE_LEN>;
}

impl<T: RealField + Copy> Interpolant<T> for DenseStep<T, STATE_LEN> {
    #[inline]
    fn t_start(&self) -> T {
        DenseStep::t_start(self)
    }
    #[inline]
    fn t_end(&self) -> T {
        DenseStep::t_end(self)
    }
    #[inline]
    fn eval_symmetric(&self, a: T) -> (SVector<T, STATE_LEN>, SVector<T, STATE_LEN>) {
        DenseStep::eval_symmetric(self, a)
    }
    fn dense(&self) -> DenseStep<T, STATE_LEN> {
        *self
    }
}

impl<T: RealField + Copy> Interpolant<T> for StepStages<'_, T, STATE_LEN> {
    #[inline]
    fn t_start(&self) -> T {
        StepStages::t_start(self)
    }
    #[inline]
    fn t_end(&self) -> T {
        StepStages::t_end(self)
    }
    #[inline]
    fn eval_symmetric(&self, a: T) -> (SVector<T, STATE_LEN>, SVector<T, STATE_LEN>) {
        StepStages::eval_symmetric(self, a)
    }
    #[cold]
    #[inline(never)]
    fn dense(&self) -> DenseStep<T, STATE_LEN> {
        StepStages::dense(self)
    }
}
