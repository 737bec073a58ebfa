//! Generic, allocation-free ODE integrators for `ẏ = f(t, y)` on `nalgebra::SVector<T, N>`,
//! `T` = `f64` or `f32`, usable without `std`.
//!
//! * [`Dopri5`]: the adaptive Dormand–Prince 5(4) pair with Hairer's `dopri5.f` step control,
//!   dense output, events and an optional projection hook — the ode45 / `DOPRI5` class.
//! * [`Rk4`]: the classic fixed-step 4th-order method for real-time loops.
//!
//! Both drive an [`OdeSystem`]. No method allocates: stages, interpolant and event values live
//! in the integrator structs (a counting-allocator test checks it over 10 000 steps).
//!
//! # The method
//!
//! Each step of size `h` from `(t, y)` evaluates the seven stages of the Dormand–Prince
//! tableau ([`tableau`]); the 5th-order result `y₁` is propagated and the embedded 4th-order
//! one only estimates the error `err_i = h Σ e_j k_j,i`. Its scaled norm
//!
//! ```text
//!   ‖err‖ = sqrt( 1/N Σ_i ( err_i / (atol_i + rtol_i · max(|y_i|, |y₁_i|)) )² )
//! ```
//!
//! accepts the step when `≤ 1`. The seventh stage is `f(t + h, y₁)` and serves as the first
//! stage of the next step (FSAL): six evaluations per step.
//!
//! The first step, unless given, comes from Hairer's `HINIT` (an explicit Euler probe; one
//! evaluation). Steps are capped at `h_max` and shortened to land on `t_end`; the step-size
//! controller is the PI controller of `dopri5.f`, documented in [`controller`]. Integration
//! fails with [`IntegrationError::StepSizeTooSmall`] when `0.1 |h| ≤ ε |t|` or `|h| < h_min`.
//!
//! # Projection after each step
//!
//! After every accepted step the integrator calls [`OdeSystem::after_step`], which may move
//! the state back onto its constraint manifold (unit quaternions, the contact point on the
//! surface). If it changes the state, the FSAL stage belongs to the old state, so `f` is
//! re-evaluated at the new one (counted in [`Stats::n_refresh`] and [`Stats::n_eval`]); the
//! dense output and event location of that step use the unprojected solution, which differs
//! by no more than the projection does.
//!
//! # Dense output and sampling
//!
//! [`DenseStep`] is Shampine's 4th-order continuous extension (formula in [`dense`]); it
//! needs no extra evaluations. [`Dopri5::solve_sampled`] and [`Sampler`] sample it at a fixed
//! interval without touching the step sizes.
//!
//! # Events
//!
//! An [`EventSet`] supplies `M` functions `g_i(t, y)` with a [`Direction`] and an
//! [`EventAction`]. Sign changes are detected per step and located on the dense output with
//! the Anderson–Björck method ([`events`] has the algorithm and its tolerance). Non-terminal
//! events come out of [`Dopri5::step`] as [`StopReason::Event`] (and through
//! [`EventSet::on_event`]); a terminal one stops the integrator at the event time.
//!
//! # Example
//!
//! ```
//! use tumbleweed_runtime::integrate::{Dopri5, FnSystem, Options, StopReason};
//! use tumbleweed_runtime::nalgebra::Vector2;
//!
//! // y'' = −y as a first-order system.
//! let system = FnSystem(|_t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>| {
//!     dy[0] = y[1];
//!     dy[1] = -y[0];
//! });
//! let mut solver = Dopri5::new(system, 0.0, Vector2::new(0.0, 1.0), 10.0, Options::new(1e-9, 1e-9))?;
//! let mut samples = 0;
//! let end = solver.solve_sampled(0.5, |t, y| {
//!     assert!((y[0] - t.sin()).abs() < 1e-7);
//!     samples += 1;
//! })?;
//! assert_eq!(end, StopReason::ReachedEnd { t: 10.0 });
//! assert_eq!(samples, 21);
//! # Ok::<(), tumbleweed_runtime::integrate::IntegrationError<f64, core::convert::Infallible, 2>>(())
//! ```

pub mod controller;
pub mod dense;
mod dopri5;
mod error;
pub mod events;
mod options;
mod rk4;
mod sampling;
mod system;
pub mod tableau;

pub use controller::ControllerOptions;
pub use dense::{DenseStep, StepStages};
pub(crate) use dopri5::{same, A16};
pub use dopri5::{Dopri5, ErrorFor, StopReason};
pub use error::IntegrationError;
pub use events::{Crossing, Direction, EventAction, EventHit, EventSet, EventSpec, NoEvents};
pub use options::{Method, Options, Stats};
pub use rk4::Rk4;
pub use sampling::Sampler;
pub use system::{Aux, FnSystem, OdeSystem, MAX_AUX};
