//! The tumbleweed runtime: the reduced equations of motion of a spherical pendulum robot
//! rolling without slip on an implicit surface `f(x, y, z) = 0` (see `SPEC.md`), its
//! integrators and its diagnostics.
//!
//! The crate is `#![no_std]` without the default `std` feature; enable `libm` then.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod control;
pub mod diagnostics;
pub mod dynamics;
pub mod environment;
pub mod integrate;
pub mod kinematics;
pub mod metrics;
pub mod projection;
pub mod rover;
pub mod simulation;
pub mod state;
pub mod surface;
pub mod terrain;

/// Re-exported so that generated surfaces and users name the same nalgebra.
pub use nalgebra;

pub use diagnostics::{Diagnostics, Residuals};
pub use dynamics::{ContactTerms, Dynamics, DynamicsError, Terms};
pub use environment::Environment;
pub use metrics::{Integrals, Metrics, Report};
pub use rover::{Components, ParamError, Rover, RoverParams};
pub use simulation::{
    Compact, ContactLoss, Finish, Progress, Region, RestCriterion, RoverSystem, SimError,
    Simulation, SimulationOptions,
};
pub use state::{InitialState, State, StateError, STATE_LEN};
pub use surface::{Domain, Prepared, Surface, SurfaceEval, SurfaceParams, PREPARED_LEN};
