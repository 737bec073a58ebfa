//! The lean metrics of a run, computed inside the integration: an observer fed with every
//! accepted step (its end time and state, the [`Terms`] of the right-hand side there, and the
//! step's dense output), allocation-free and generic over `f32`/`f64`.
//!
//! **Quadrature states** ([`Integrals`]): harvested energy `∫ b_p θ̇²`, dissipated energy
//! `∫ (b_r ‖ṙ_s‖² + b_s (n_s·ω_s)² + b_p θ̇²)`, wind work `∫ f_w·ṙ_s`, motor work `∫ τ_m θ̇`
//! and distance `∫ ‖ṙ_s‖` (SPEC section 4). They are integrated step by step with the ODE:
//! over each accepted step `[t₀, t₁]`, 4-point Gauss–Lobatto on the step's dense output
//! (nodes `θ = 0, (1 ∓ 1/√5)/2, 1`, weights `1/12, 5/12, 5/12, 1/12`; exact for degree 5).
//! The end nodes are the step ends themselves (the integrand there comes from the `Terms` the
//! integrator already evaluated), so a step costs two interpolations and two cheap integrand
//! evaluations. The quadratures take **no part in error control**: the rover's steps are
//! bit-for-bit those of a bare run. Their error per step is that of the interpolant,
//! `O(h⁶)` after integration (the Lobatto rule's own is `O(h⁷)`), the same order as the
//! step's local error, so `E(t) + dissipated − wind work − motor work − E(0)` measures the
//! integrator's error and not the quadrature's. Between step ends the integrands use the
//! interpolated state alone (`ṙ_s = ω_i × (r_s − r_w)`, `n = (r_s − r_w)/r`), which equals the
//! model's values on the constraint manifold the projection keeps the state on.
//!
//! **Extremes**: min/max of the roll term `C_si[1,2] = sin β`, of the pendulum's swing angle
//! (unwrapped), and the largest speed, at every Lobatto node; where the cubic through a step's
//! four node values has an extremum inside the step that could be a new extreme (within the
//! four values' spread of the running one), the dense output is evaluated there too, so a
//! peak between nodes is found to interpolation accuracy. The normal force `N`, the friction
//! `μ_req` it needs and the energy balance need the accelerations `ω̂̇`: they are taken at
//! every step end, where the last stage (FSAL) already holds them ([`EndTerms`]: the
//! integration's cached [`ContactTerms`](crate::dynamics::ContactTerms), or a fresh
//! [`Terms`], the same numbers), and between step ends where the cubic through the last four
//! step ends' values has a new extreme inside the last step (a right-hand side on the dense
//! output there). The parts: `integrals` (the quadratures and their rule), `node` (one node's
//! integrands and tracked values), `pair` (both interior nodes at once), `interp` (the step's
//! interpolant as the metrics read it: a built [`DenseStep`] or the integrator's stages in
//! place), `step_end` (`N`, `μ_req`, `E` from the step end's terms), `extremes` and `contact`
//! (the extremes between nodes and between step ends), `torque`.
//!
//! **Cost** (issue 7's bar: a run with every metric ≤ 1.25× the bare run): per accepted step
//! two interpolated states (one pass over the integrator's stages, the interpolant's
//! coefficients kept in registers: no interpolant is built unless an extreme between nodes
//! needs it) and their integrands in one two-lane pass (module `pair`), one pass over the
//! step end's terms for its node,
//! `N`, `μ_req` and `E` (`C_pi = C_ps C_si` applied factor by factor), a pseudo-angle for the
//! swing at each node (one division; the angle itself only for the extremes reported, module
//! `angle`), and cubics only where a bound on them says a new extreme is possible.
//!
//! **Adding a quadrature** is one name in the `integrals!` list of module `integrals` and its
//! integrand in [`rates`].

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{RealField, SVector};

use crate::dynamics::{Dynamics, Terms};
use crate::integrate::DenseStep;
use crate::kinematics::lit;
use crate::state::STATE_LEN;
use crate::surface::Surface;

mod angle;
mod contact;
mod cubic;
mod extremes;
mod integrals;
mod interp;
mod node;
mod pair;
mod step_end;
mod torque;

pub use integrals::{rates, Integrals};
pub use interp::Interpolant;
pub use step_end::EndTerms;
pub use torque::{Held, MotorTorque};

use cubic::LobattoCubic;
use extremes::{spread, Range};
use integrals::{lobatto, lobatto_sum};
use node::Node;
use step_end::is_axial;

/// The metrics of a run so far (module documentation). `Copy`; never allocates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics<T: RealField + Copy> {
    /// The quadrature states at the last step end, and at the start of that step.
    integrals: Integrals<T>,
    start_integrals: Integrals<T>,
    /// The last step end's node, and the start of that step.
    end: Node<T>,
    start: Node<T>,
    sin_roll: Range<T>,
    swing: Range<T>,
    max_speed: T,
    min_normal_force: T,
    max_mu_req: T,
    /// `(t, N, μ_req)` at the last four step ends, oldest first (for locating `N`'s minima
    /// and `μ_req`'s maxima between them).
    contact_ends: [(T, T, T); 4],
    initial_energy: T,
    energy: T,
    max_balance: T,
    steps: usize,
    /// The cubic through a step's four nodes.
    cubic: LobattoCubic<T>,
    /// Whether the rover is axial ([`is_axial`]): the step ends' `N`, `μ_req` and `E` then
    /// take the axial form.
    axial: bool,
    /// The swing's range (pseudo-angles) last converted to angles, and those angles.
    swing_angle_cache: (Range<T>, Range<T>),
}

/// A finished run's metrics, in the units of the summary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report<T> {
    /// The quadrature states at the end.
    pub integrals: Integrals<T>,
    /// Largest `|β|` (rad).
    pub max_abs_roll: T,
    /// Smallest and largest swing angle (rad, unwrapped from its value at the start).
    pub swing_min: T,
    pub swing_max: T,
    /// Largest `‖ṙ_s‖` (m/s).
    pub max_speed: T,
    /// Smallest normal force `N` (N) at the step ends.
    pub min_normal_force: T,
    /// Largest `μ_req` at the step ends; infinite if `N ≤ 0` was seen.
    pub max_mu_req: T,
    /// `E` at the start and at the last step end (J).
    pub initial_energy: T,
    pub final_energy: T,
    /// Largest `|E(t) + dissipated − wind work − motor work − E(0)|` at the step ends (J).
    pub energy_balance_residual: T,
    /// Steps observed.
    pub steps: usize,
}

impl<T: RealField + Copy> Metrics<T> {
    /// Starts at `(t0, y0)` where the right-hand side gave `terms`.
    pub fn new<S: Surface<T>>(
        dynamics: &Dynamics<T, S>,
        t0: T,
        y0: &SVector<T, STATE_LEN>,
        terms: &Terms<T>,
    ) -> Self {
        Self::start(dynamics, t0, y0, terms.into())
    }

    /// As [`new`](Self::new), from the terms of the right-hand side at `y0` that the metrics
    /// read ([`EndTerms`]).
    pub fn start<S: Surface<T>>(
        dynamics: &Dynamics<T, S>,
        t0: T,
        y0: &SVector<T, STATE_LEN>,
        terms: EndTerms<'_, T>,
    ) -> Self {
        let axial = is_axial(dynamics.rover().params());
        let mut node = Node::placeholder(t0);
        let (n, mu, e0) = Node::at_end(
            &mut node,
            dynamics,
            t0,
            y0,
            &terms,
            None,
            dynamics.motor_torque(),
            axial,
        );
        let (a, b) = lobatto::<T>();
        let mut m = Metrics {
            integrals: Integrals::zero(),
            start_integrals: Integrals::zero(),
            end: node,
            start: node,
            sin_roll: Range::new(node.sin_roll),
            swing: Range::new(node.swing),
            max_speed: node.rates.distance,
            min_normal_force: T::max_value().unwrap_or_else(|| lit(f64::MAX)),
            max_mu_req: T::zero(),
            contact_ends: [(t0, T::zero(), T::zero()); 4],
            initial_energy: e0,
            energy: e0,
            max_balance: T::zero(),
            steps: 0,
            cubic: LobattoCubic::new(a, b),
            axial,
            swing_angle_cache: (Range::new(node.swing), Range::new(angle::angle(node.swing))),
        };
        m.contact::<S, DenseStep<T, STATE_LEN>>(dynamics, None, t0, n, mu);
        m
    }

    /// Feeds one accepted step ending at `(t, y)` (after projection), where the right-hand
    /// side gave `terms`; `dense` is the step's interpolant, which starts at the previous
    /// step end (it may reach beyond `t` when a terminal event cut the step short).
    pub fn accept<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        terms: &Terms<T>,
    ) {
        let held = Held(dynamics.motor_torque());
        self.accept_end(dynamics, dense, t, y, terms.into(), &held);
    }

    /// As [`accept`](Self::accept), with the motor torque that acted over the step given by
    /// `torque` (a controller's law, or the torque it held).
    pub fn accept_driven<S: Surface<T>, M: MotorTorque<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        terms: &Terms<T>,
        torque: &M,
    ) {
        self.accept_end(dynamics, dense, t, y, terms.into(), torque);
    }

    /// As [`accept_driven`](Self::accept_driven), from the terms at `y` that the metrics
    /// read ([`EndTerms`], e.g. the integration's cached
    /// [`ContactTerms`](crate::dynamics::ContactTerms)), and the step's interpolant as a
    /// [`DenseStep`] or as the integrator's stages in place
    /// ([`StepStages`](crate::integrate::StepStages), [`Interpolant`]: the same numbers;
    /// from the stages, the interpolant is built only on the few steps that need it).
    pub fn accept_end<S: Surface<T>, M: MotorTorque<T>, I: Interpolant<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &I,
        t: T,
        y: &SVector<T, STATE_LEN>,
        terms: EndTerms<'_, T>,
        torque: &M,
    ) {
        // The last step end is this step's start (copied in place, no temporary).
        self.start = self.end;
        if let Some(tau) = torque.held() {
            // A held torque may have jumped at the step's start: its rate there is the new one.
            let start = &mut self.start;
            let motor = tau * start.theta_dot;
            start.rates.motor_work = motor;
            start.rates.motor_spent = if motor > T::zero() { motor } else { T::zero() };
        }
        self.start_integrals = self.integrals;
        let t0 = self.start.t;
        let h = t - t0;
        let (a, b) = lobatto::<T>();
        let (ta, tb) = (t0 + a * h, t0 + b * h);
        // The step's own interpolant (not one a terminal event cut short): its fractions,
        // without dividing (`t − t₀` and the interpolant's `h` may differ in the last place).
        let (ya, yb) = if dense.t_start() == t0 && dense.t_end() == t {
            dense.eval_symmetric(a)
        } else {
            dense.dense().eval2(ta, tb)
        };
        // Both interior nodes in one pass (module `pair`: `Node::interpolated`'s numbers).
        let model = pair::Model {
            p: dynamics.rover().params(),
            wind: dynamics.environment().wind,
            drag: dynamics.drag_factor(),
            inv_r: dynamics.inv_r(),
        };
        let tau = [torque.at(ta, &ya), torque.at(tb, &yb)];
        let pr = pair::pair(&model, [&ya, &yb], tau);
        let swing_a = pr.swing(0, self.start.swing);
        let swing_b = pr.swing(1, swing_a);
        let (n, mu, energy) = Node::at_end(
            &mut self.end,
            dynamics,
            t,
            y,
            &terms,
            Some(swing_b),
            torque.at(t, y),
            self.axial,
        );
        self.integrals = lobatto_sum(
            &self.start_integrals,
            h,
            &self.start.rates,
            &pr.rates(0),
            &pr.rates(1),
            &self.end.rates,
        );

        // The tracked values at the four nodes (the interior ones from the pair's lanes).
        let (start, end) = (&self.start, &self.end);
        let roll = [start.sin_roll, pr.sin_roll[0], pr.sin_roll[1], end.sin_roll];
        let swing = [start.swing, swing_a, swing_b, end.swing];
        let speed = [
            start.rates.distance,
            pr.speed[0],
            pr.speed[1],
            end.rates.distance,
        ];
        // Each value's largest and smallest, into the ranges (the start's value is in them
        // already: as adding the other three one by one) and for the test on the step.
        let spreads = [spread(&roll), spread(&swing), spread(&speed)];
        self.sin_roll.include(&spreads[0]);
        self.swing.include(&spreads[1]);
        if spreads[2].0 > self.max_speed {
            self.max_speed = spreads[2].0;
        }
        if !self.extremes_clear(&spreads) {
            self.refine_extremes(dynamics, dense, &[roll, swing, speed], &spreads);
        }
        self.contact(dynamics, Some(dense), t, n, mu);
        self.energy = energy;
        let i = &self.integrals;
        let balance =
            (self.energy + i.dissipated - i.wind_work - i.motor_work - self.initial_energy).abs();
        if !(balance <= self.max_balance) {
            self.max_balance = balance;
        }
        self.steps += 1;
    }

    /// The quadrature states at `t` inside the last accepted step (through its dense output;
    /// for output samples). At or after the step's end: the states there.
    pub fn integrals_at<S: Surface<T>>(
        &self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        t: T,
    ) -> Integrals<T> {
        self.integrals_at_driven(dynamics, dense, t, &Held(dynamics.motor_torque()))
    }

    /// As [`integrals_at`](Self::integrals_at), with the step's motor torque `torque`.
    pub fn integrals_at_driven<S: Surface<T>, M: MotorTorque<T>>(
        &self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        t: T,
        torque: &M,
    ) -> Integrals<T> {
        let t0 = self.start.t;
        if t >= self.end.t || self.steps == 0 {
            return self.integrals;
        }
        if t <= t0 {
            return self.start_integrals;
        }
        let h = t - t0;
        let (a, b) = lobatto::<T>();
        let (ta, tb) = (t0 + a * h, t0 + b * h);
        let (ya, yb, y) = (dense.eval(ta), dense.eval(tb), dense.eval(t));
        let na = Node::interpolated(dynamics, ta, &ya, self.start.swing, torque.at(ta, &ya));
        let nb = Node::interpolated(dynamics, tb, &yb, na.swing, torque.at(tb, &yb));
        let end = Node::interpolated(dynamics, t, &y, nb.swing, torque.at(t, &y));
        lobatto_sum(
            &self.start_integrals,
            h,
            &self.start.rates,
            &na.rates,
            &nb.rates,
            &end.rates,
        )
    }

    /// The quadrature states at the last step end.
    pub fn integrals(&self) -> &Integrals<T> {
        &self.integrals
    }

    /// The time of the last step end.
    pub fn t(&self) -> T {
        self.end.t
    }

    /// The metrics so far.
    pub fn report(&self) -> Report<T> {
        let one = T::one();
        let roll = self
            .sin_roll
            .max
            .abs()
            .max(self.sin_roll.min.abs())
            .min(one);
        Report {
            integrals: self.integrals,
            max_abs_roll: roll.asin(),
            swing_min: angle::angle(self.swing.min),
            swing_max: angle::angle(self.swing.max),
            max_speed: self.max_speed,
            min_normal_force: self.min_normal_force,
            max_mu_req: self.max_mu_req,
            initial_energy: self.initial_energy,
            final_energy: self.energy,
            energy_balance_residual: self.max_balance,
            steps: self.steps,
        }
    }
}
