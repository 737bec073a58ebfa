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
//! integration's cached [`ContactTerms`], or a fresh [`Terms`], the same numbers), and between
//! step ends where the cubic through the last four step ends' values has a new extreme inside
//! the last step (a right-hand side on the dense output there).
//!
//! **Cost** (issue 7's bar: a run with every metric ≤ 1.25× the bare run): per accepted step
//! two interpolated states (one pass over the dense output's coefficients, built in place by
//! the integrator) and their integrands, one pass over the step end's terms for its node,
//! `N`, `μ_req` and `E` (`C_pi = C_ps C_si` applied factor by factor), a pseudo-angle for the
//! swing at each node (one division; the angle itself only for the extremes reported, module
//! `angle`), and cubics only where a bound on them says a new extreme is possible.
//!
//! **Adding a quadrature** is one name in [`integrals!`] and its integrand in [`rates`].

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::{Matrix3, RealField, SVector, Vector3, Vector4};

use crate::dynamics::{ContactTerms, Dynamics, Terms};
use crate::integrate::DenseStep;
use crate::kinematics::{dcm, lit};
use crate::rover::RoverParams;
use crate::state::STATE_LEN;
use crate::surface::Surface;

mod angle;
mod cubic;

use cubic::{Ends, LobattoCubic};

/// Declares [`Integrals`] from its field names.
macro_rules! integrals {
    ($( $(#[$m:meta])* $name:ident ),* $(,)?) => {
        /// The quadrature states of a run (module documentation), or their rates.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Integrals<T> {
            $( $(#[$m])* pub $name: T, )*
        }

        impl<T: RealField + Copy> Integrals<T> {
            /// All zero.
            pub fn zero() -> Self {
                Integrals { $( $name: T::zero(), )* }
            }

            /// `self + w · rate`, componentwise.
            #[inline]
            pub fn add_scaled(&self, w: T, rate: &Self) -> Self {
                Integrals { $( $name: self.$name + w * rate.$name, )* }
            }
        }
    };
}

integrals! {
    /// Energy harvested by the generator, `∫ b_p θ̇² dt` (J).
    harvested,
    /// Energy dissipated by all dampers, generator included (J).
    dissipated,
    /// Work of the aerodynamic force, `∫ f_w·ṙ_s dt` (J).
    wind_work,
    /// Work of the hinge motor, `∫ τ_m θ̇ dt` (J).
    motor_work,
    /// Energy the motor spent driving, `∫ max(τ_m θ̇, 0) dt` (J): its positive work; the
    /// braking part is `motor_spent − motor_work`.
    motor_spent,
    /// Path length of the centre, `∫ ‖ṙ_s‖ dt` (m).
    distance,
}

/// The integrands of [`Integrals`] from the centre's velocity `ṙ_s`, the spin rate
/// `n·ω_i = n_s·ω_s`, `θ̇` and the motor torque `τ_m` acting there.
#[inline]
pub fn rates<T: RealField + Copy, S: Surface<T>>(
    dynamics: &Dynamics<T, S>,
    r_s_dot: &Vector3<T>,
    spin: T,
    theta_dot: T,
    tau_m: T,
) -> Integrals<T> {
    let v2 = r_s_dot.norm_squared();
    let wind = dynamics.environment().drag_force(r_s_dot).dot(r_s_dot);
    rates_from(
        dynamics.rover().params(),
        v2,
        v2.sqrt(),
        spin,
        theta_dot,
        tau_m,
        wind,
    )
}

/// [`rates`] from `‖ṙ_s‖²`, `‖ṙ_s‖` and the wind's power `f_w·ṙ_s`.
#[inline(always)]
fn rates_from<T: RealField + Copy>(
    p: &RoverParams<T>,
    v2: T,
    speed: T,
    spin: T,
    theta_dot: T,
    tau_m: T,
    wind: T,
) -> Integrals<T> {
    let generator = p.b_p * theta_dot * theta_dot;
    let motor = tau_m * theta_dot;
    Integrals {
        harvested: generator,
        dissipated: p.b_r * v2 + p.b_s * spin * spin + generator,
        wind_work: wind,
        motor_work: motor,
        motor_spent: if motor > T::zero() { motor } else { T::zero() },
        distance: speed,
    }
}

/// The terms of the right-hand side at a step end that the metrics read there (frames as
/// in [`Terms`]), from the full [`Terms`] or from the integration's cached [`ContactTerms`]:
/// the same numbers either way, so both give the same metrics, bit for bit. The attitudes
/// are rebuilt from the state.
#[derive(Clone, Copy, Debug)]
pub struct EndTerms<'a, T: RealField + Copy> {
    n: &'a Vector3<T>,
    /// `n_s = C_si n` if the evaluation kept it.
    n_s: Option<&'a Vector3<T>>,
    r_s_dot: &'a Vector3<T>,
    omega_p: &'a Vector3<T>,
    a1: &'a Vector3<T>,
    a3: &'a Vector3<T>,
    force: &'a Vector3<T>,
    f_w: &'a Vector3<T>,
    omega_hat_dot: &'a Vector4<T>,
}

impl<'a, T: RealField + Copy> From<&'a Terms<T>> for EndTerms<'a, T> {
    fn from(k: &'a Terms<T>) -> Self {
        EndTerms {
            n: &k.n,
            n_s: None,
            r_s_dot: &k.r_s_dot,
            omega_p: &k.omega_p,
            a1: &k.a1,
            a3: &k.a3,
            force: &k.force,
            f_w: &k.f_w,
            omega_hat_dot: &k.omega_hat_dot,
        }
    }
}

impl<'a, T: RealField + Copy> From<&'a ContactTerms<T>> for EndTerms<'a, T> {
    fn from(k: &'a ContactTerms<T>) -> Self {
        EndTerms {
            n: &k.n,
            n_s: Some(&k.n_s),
            r_s_dot: &k.r_s_dot,
            omega_p: &k.omega_p,
            a1: &k.a1,
            a3: &k.a3,
            force: &k.force,
            f_w: &k.f_w,
            omega_hat_dot: &k.omega_hat_dot,
        }
    }
}

/// The attitudes at a state: `C_si`, and `C_ps = C2(θ)` as `(c, s) = (1 − 2ε2², 2ηε2)`
/// (the right-hand side's own formulas, so the same numbers).
#[derive(Clone, Copy, Debug)]
struct Attitude<T: RealField + Copy> {
    c_si: Matrix3<T>,
    c: T,
    s: T,
}

impl<T: RealField + Copy> Attitude<T> {
    #[inline(always)]
    fn of(y: &SVector<T, STATE_LEN>) -> Self {
        let two = lit::<T>(2.0);
        let (eps2, eta) = (y[10], y[11]);
        Attitude {
            c_si: dcm(&Vector4::new(y[6], y[7], y[8], y[9])),
            c: T::one() - two * eps2 * eps2,
            s: two * eta * eps2,
        }
    }
    /// `C_ps v`.
    #[inline(always)]
    fn hinge(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.c * v.x - self.s * v.z,
            v.y,
            self.s * v.x + self.c * v.z,
        )
    }
    /// `C_psᵀ v`.
    #[inline(always)]
    fn hinge_back(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.c * v.x + self.s * v.z,
            v.y,
            self.c * v.z - self.s * v.x,
        )
    }
    /// `u = C_pi e3 = C_ps C_si e3`, the pendulum frame's view of the vertical.
    #[inline(always)]
    fn up_p(&self) -> Vector3<T> {
        let m = &self.c_si;
        self.hinge(&Vector3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]))
    }
    /// The swing angle `atan2(u1, u3)` (as [`crate::diagnostics::swing_angle`]) as the
    /// pseudo-angle the metrics track (module `angle`).
    #[inline(always)]
    fn swing(&self) -> T {
        let u = self.up_p();
        angle::pseudo(u.x, u.z)
    }
}

/// `a × c_p`; for an axial rover (`c_p = c e3`) without the products with `c_p`'s zeros
/// (the same numbers for finite values, up to the sign of a zero: module `dynamics::reduced`).
#[inline(always)]
fn cross_cp<T: RealField + Copy, const AXIAL: bool>(
    a: &Vector3<T>,
    c_p: &Vector3<T>,
) -> Vector3<T> {
    if AXIAL {
        Vector3::new(a.y * c_p.z, -(a.x * c_p.z), T::zero())
    } else {
        a.cross(c_p)
    }
}

/// `v·(J v)`; for an axial rover (`J` diagonal) without the products with `J`'s zeros.
#[inline(always)]
fn quadratic<T: RealField + Copy, const AXIAL: bool>(j: &Matrix3<T>, v: &Vector3<T>) -> T {
    if AXIAL {
        v.x * (j[(0, 0)] * v.x) + v.y * (j[(1, 1)] * v.y) + v.z * (j[(2, 2)] * v.z)
    } else {
        v.dot(&(j * v))
    }
}

/// `N`, `μ_req` and `E` at a step end from its terms (the formulas of
/// [`crate::diagnostics`], with `C_pi = C_ps C_si` applied factor by factor), in the axial
/// form or the general one ([`cross_cp`], [`quadratic`]): the contact force
/// `F_c = m r̈_s + C_piᵀ (ω̇_p × c_p + ω_p × (ω_p × c_p)) + m g e3 − F` with
/// `r̈_s = a₁ + r (C_siᵀ ω̇_s) × n`, `N = F_c·n`, `μ_req = ‖F_c − N n‖ / N`.
#[inline(always)]
fn contact_and_energy<T: RealField + Copy, S: Surface<T>, const AXIAL: bool>(
    dynamics: &Dynamics<T, S>,
    y: &SVector<T, STATE_LEN>,
    att: &Attitude<T>,
    k: &EndTerms<'_, T>,
    energy: bool,
) -> (T, T, T) {
    let p = dynamics.rover().params();
    let g = dynamics.environment().g;
    let m = p.m_s + p.m_p;
    let c_si = &att.c_si;
    let w_dot = k.omega_hat_dot.xyz();
    let wp = att.hinge(&w_dot);
    let omega_p_dot = Vector3::new(
        k.a3.x + wp.x,
        k.a3.y + wp.y + k.omega_hat_dot.w,
        k.a3.z + wp.z,
    );
    let rot = cross_cp::<T, AXIAL>(&omega_p_dot, &p.c_p)
        + k.omega_p.cross(&cross_cp::<T, AXIAL>(k.omega_p, &p.c_p));
    let r_s_ddot = k.a1 + c_si.tr_mul(&w_dot).cross(k.n) * p.r;
    let mut f_c = r_s_ddot * m + c_si.tr_mul(&att.hinge_back(&rot)) - k.force;
    f_c.z += m * g;
    let n = f_c.dot(k.n);
    let mu = if n > T::zero() {
        (f_c - k.n * n).norm() / n
    } else {
        // Infinite (overflows): rolling without slip is impossible without contact.
        T::max_value().unwrap_or_else(|| lit(f64::MAX)) * lit(2.0)
    };
    if !energy {
        return (n, mu, T::zero());
    }
    // E = ½ m ‖ṙ_s‖² − (C_pi ṙ_s)·(c_p × ω_p) + ½ ω_sᵀ J_s ω_s + ½ ω_pᵀ J_p ω_p
    //     + m g e3·r_s + g c_p·(C_pi e3).
    let half = lit::<T>(0.5);
    let omega = Vector3::new(y[12], y[13], y[14]);
    let cp_x_wp = -cross_cp::<T, AXIAL>(k.omega_p, &p.c_p);
    let kinetic = half * m * k.r_s_dot.norm_squared()
        - att.hinge(&(c_si * k.r_s_dot)).dot(&cp_x_wp)
        + half * quadratic::<T, AXIAL>(&p.j_s, &omega)
        + half * quadratic::<T, AXIAL>(&p.j_p, k.omega_p);
    let up = att.up_p();
    let cp_up = if AXIAL {
        p.c_p.z * up.z
    } else {
        p.c_p.dot(&up)
    };
    let potential = m * g * y[2] + g * cp_up;
    (n, mu, kinetic + potential)
}

/// The motor torque `τ_m(t, y)` that acts inside the step the metrics are fed: a held torque
/// ([`Held`], the model's own [`Dynamics::motor_torque`] for a passive or hand-driven run), or
/// a control law (any `Fn(t, &y) -> τ_m`, [`crate::Simulation`] passes its controller's).
pub trait MotorTorque<T: RealField + Copy> {
    /// The torque at `(t, y)` inside the step.
    fn at(&self, t: T, y: &SVector<T, STATE_LEN>) -> T;
    /// The torque just after the step's start if it was held over the step (it may have
    /// jumped there, at a control instant); `None` for a law continuous in time, whose value
    /// at the last step end stands.
    fn held(&self) -> Option<T>;
}

/// A torque held constant over the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held<T>(pub T);

impl<T: RealField + Copy> MotorTorque<T> for Held<T> {
    fn at(&self, _t: T, _y: &SVector<T, STATE_LEN>) -> T {
        self.0
    }
    fn held(&self) -> Option<T> {
        Some(self.0)
    }
}

impl<T: RealField + Copy, F: Fn(T, &SVector<T, STATE_LEN>) -> T> MotorTorque<T> for F {
    fn at(&self, t: T, y: &SVector<T, STATE_LEN>) -> T {
        self(t, y)
    }
    fn held(&self) -> Option<T> {
        None
    }
}

/// What the metrics need at one node: the integrands and the tracked quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node<T> {
    t: T,
    rates: Integrals<T>,
    /// `θ̇` (for the motor's rate when the torque jumps at the node).
    theta_dot: T,
    /// `C_si[1,2] = sin β`.
    sin_roll: T,
    /// The swing angle's pseudo-angle (module `angle`), unwrapped.
    swing: T,
    speed: T,
}

impl<T: RealField + Copy> Node<T> {
    /// At an interpolated state (module documentation: the state-only formulas).
    #[inline]
    fn interpolated<S: Surface<T>>(
        dynamics: &Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        last: T,
        tau_m: T,
    ) -> Self {
        let p = dynamics.rover().params();
        let att = Attitude::of(y);
        let omega_i = att.c_si.tr_mul(&Vector3::new(y[12], y[13], y[14]));
        let d = Vector3::new(y[0] - y[3], y[1] - y[4], y[2] - y[5]);
        let r_s_dot = omega_i.cross(&d);
        let spin = omega_i.dot(&d) * dynamics.inv_r();
        let v2 = r_s_dot.norm_squared();
        let speed = v2.sqrt();
        let v_rel = dynamics.environment().wind - r_s_dot;
        let wind = (v_rel * (dynamics.drag_factor() * v_rel.norm())).dot(&r_s_dot);
        let theta_dot = y[15];
        Node {
            t,
            rates: rates_from(p, v2, speed, spin, theta_dot, tau_m, wind),
            theta_dot,
            sin_roll: att.c_si[(1, 2)],
            swing: unwrap(att.swing(), last),
            speed,
        }
    }

    /// At a step end, from the right-hand side's terms there; with `N`, `μ_req` and `E`.
    #[inline]
    fn at_end<S: Surface<T>>(
        dynamics: &Dynamics<T, S>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        k: &EndTerms<'_, T>,
        last: Option<T>,
        tau_m: T,
        axial: bool,
    ) -> (Self, T, T, T) {
        let p = dynamics.rover().params();
        let att = Attitude::of(y);
        let omega = Vector3::new(y[12], y[13], y[14]);
        let n_s = match k.n_s {
            Some(n_s) => *n_s,
            None => att.c_si * k.n,
        };
        let spin = n_s.dot(&omega);
        let v2 = k.r_s_dot.norm_squared();
        let speed = v2.sqrt();
        let wrapped = att.swing();
        let theta_dot = y[15];
        let wind = k.f_w.dot(k.r_s_dot);
        let node = Node {
            t,
            rates: rates_from(p, v2, speed, spin, theta_dot, tau_m, wind),
            theta_dot,
            sin_roll: att.c_si[(1, 2)],
            swing: last.map_or(wrapped, |l| unwrap(wrapped, l)),
            speed,
        };
        let (n, mu, e) = if axial {
            contact_and_energy::<T, S, true>(dynamics, y, &att, k, true)
        } else {
            contact_and_energy::<T, S, false>(dynamics, y, &att, k, true)
        };
        (node, n, mu, e)
    }
}

/// The branch of the pseudo-angle `wrapped` (in (−4, 4], period 8: module `angle`) nearest
/// to `last`.
#[inline]
fn unwrap<T: RealField + Copy>(wrapped: T, last: T) -> T {
    let (half, period) = (lit::<T>(4.0), lit::<T>(8.0));
    // Nearly always the same branch: no rounding then.
    if (last - wrapped).abs() < half {
        return wrapped;
    }
    let turns = ((last - wrapped) / period).round();
    wrapped + turns * period
}

/// The running min and max of a quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Range<T> {
    min: T,
    max: T,
}

impl<T: RealField + Copy> Range<T> {
    fn new(v: T) -> Self {
        Range { min: v, max: v }
    }
    #[inline]
    fn add(&mut self, v: T) {
        // `max`/`min` of RealField propagate NaN inconsistently; compare explicitly.
        if v > self.max {
            self.max = v;
        }
        if v < self.min {
            self.min = v;
        }
    }
}

/// Lobatto nodes inside the unit interval, `(1 ∓ 1/√5)/2`.
fn lobatto<T: RealField + Copy>() -> (T, T) {
    let half = lit::<T>(0.5);
    let a = half - half / lit::<T>(5.0).sqrt();
    (a, T::one() - a)
}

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
}

/// Whether `c_p = c e3` and `J_s`, `J_p` are diagonal, exactly (the right-hand side's own
/// test for its axial form, module `dynamics::reduced`).
fn is_axial<T: RealField + Copy>(p: &RoverParams<T>) -> bool {
    let zero = T::zero();
    let diagonal = |j: &Matrix3<T>| (0..3).all(|a| (0..3).all(|b| a == b || j[(a, b)] == zero));
    p.c_p.x == zero && p.c_p.y == zero && diagonal(&p.j_s) && diagonal(&p.j_p)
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
        let (node, n, mu, e0) = Node::at_end(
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
            max_speed: node.speed,
            min_normal_force: T::max_value().unwrap_or_else(|| lit(f64::MAX)),
            max_mu_req: T::zero(),
            contact_ends: [(t0, T::zero(), T::zero()); 4],
            initial_energy: e0,
            energy: e0,
            max_balance: T::zero(),
            steps: 0,
            cubic: LobattoCubic::new(a, b),
            axial,
        };
        m.contact(dynamics, None, t0, n, mu);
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
    /// read ([`EndTerms`], e.g. the integration's cached [`ContactTerms`]).
    pub fn accept_end<S: Surface<T>, M: MotorTorque<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        t: T,
        y: &SVector<T, STATE_LEN>,
        terms: EndTerms<'_, T>,
        torque: &M,
    ) {
        let mut start = self.end;
        if let Some(tau) = torque.held() {
            // A held torque may have jumped at the step's start: its rate there is the new one.
            let motor = tau * start.theta_dot;
            start.rates.motor_work = motor;
            start.rates.motor_spent = if motor > T::zero() { motor } else { T::zero() };
        }
        self.start_integrals = self.integrals;
        let t0 = start.t;
        let h = t - t0;
        let (a, b) = lobatto::<T>();
        let (ta, tb) = (t0 + a * h, t0 + b * h);
        // The step's own interpolant (not one a terminal event cut short): its fractions,
        // without dividing (`t − t₀` and the interpolant's `h` may differ in the last place).
        let (ya, yb) = if dense.t_start() == t0 && dense.t_end() == t {
            dense.eval_symmetric(a)
        } else {
            dense.eval2(ta, tb)
        };
        let na = Node::interpolated(dynamics, ta, &ya, start.swing, torque.at(ta, &ya));
        let nb = Node::interpolated(dynamics, tb, &yb, na.swing, torque.at(tb, &yb));
        let (end, n, mu, energy) = Node::at_end(
            dynamics,
            t,
            y,
            &terms,
            Some(nb.swing),
            torque.at(t, y),
            self.axial,
        );
        self.integrals = lobatto_sum(
            &self.start_integrals,
            h,
            &start.rates,
            &na.rates,
            &nb.rates,
            &end.rates,
        );
        self.end = end;

        for node in [&na, &nb, &end] {
            self.sin_roll.add(node.sin_roll);
            self.swing.add(node.swing);
            if node.speed > self.max_speed {
                self.max_speed = node.speed;
            }
        }
        let nodes = [&start, &na, &nb, &end];
        if !self.extremes_clear(&nodes) {
            self.refine_extremes(dynamics, dense, &nodes);
        }
        self.start = start;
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

    /// Whether no cubic through the step's four node values of the roll term, the swing or
    /// the speed can reach a new extreme: each quantity's values stay the margins of
    /// [`refine_at`](Self::refine_at) inside its range (most steps), so no cubic is formed.
    #[inline(always)]
    fn extremes_clear(&self, nodes: &[&Node<T>; 4]) -> bool {
        let roll = [
            nodes[0].sin_roll,
            nodes[1].sin_roll,
            nodes[2].sin_roll,
            nodes[3].sin_roll,
        ];
        let swing = [
            nodes[0].swing,
            nodes[1].swing,
            nodes[2].swing,
            nodes[3].swing,
        ];
        let speed = [
            nodes[0].speed,
            nodes[1].speed,
            nodes[2].speed,
            nodes[3].speed,
        ];
        let (hi, _, spread) = spread(&speed);
        well_inside(&roll, &self.sin_roll, lit(1.5))
            && well_inside(&swing, &self.swing, lit(3.0))
            && hi + spread * lit(1.5) <= self.max_speed
    }

    /// The extremes between the nodes of a step that [`extremes_clear`](Self::extremes_clear)
    /// could not rule out ([`refine_at`](Self::refine_at), [`refine`](Self::refine)).
    #[cold]
    #[inline(never)]
    fn refine_extremes<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        nodes: &[&Node<T>; 4],
    ) {
        let refined = self.refine_at(nodes);
        if refined != [[None; 2]; 3] {
            self.refine(dynamics, dense, nodes, &refined);
        }
    }

    /// Extremes between the nodes of a step: where the cubic through the four node values of
    /// a quantity has a critical point inside the step whose value could be a new extreme
    /// (it comes within the spread of the four values of the running one), the dense output
    /// is evaluated there ([`refine`](Self::refine)). These are those points (`θ` in the
    /// step) for the roll term, the swing and the speed.
    #[inline]
    fn refine_at(&self, nodes: &[&Node<T>; 4]) -> [[Option<T>; 2]; 3] {
        let roll = nodes.map(|n| n.sin_roll);
        let swing = nodes.map(|n| n.swing);
        let speed = nodes.map(|n| n.speed);
        let speed_range = Range {
            min: T::min_value().unwrap_or_else(|| lit(f64::MIN)),
            max: self.max_speed,
        };
        // The swing's cubic is the angle's, as the extremes reported are: the pseudo-angle
        // `P` grows 1 to 2 times as fast as the angle, so values 3 spreads of `P` inside its
        // range are 1.5 spreads of the angle inside the angle's, where no cubic is needed.
        let swing = if well_inside(&swing, &self.swing, lit(3.0)) {
            [None, None]
        } else {
            let range = Range {
                min: angle::angle(self.swing.min),
                max: angle::angle(self.swing.max),
            };
            critical_candidates(&self.cubic, &swing.map(angle::angle), &range)
        };
        [
            critical_candidates(&self.cubic, &roll, &self.sin_roll),
            swing,
            critical_candidates(&self.cubic, &speed, &speed_range),
        ]
    }

    /// The dense output at the points of [`refine_at`](Self::refine_at), into the extremes.
    #[cold]
    fn refine<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        nodes: &[&Node<T>; 4],
        at: &[[Option<T>; 2]; 3],
    ) {
        let t0 = nodes[0].t;
        let h = nodes[3].t - t0;
        if !(h > T::zero()) {
            return;
        }
        for (q, at) in at.iter().enumerate() {
            for theta in at.iter().flatten() {
                let t = t0 + *theta * h;
                // The nearest node's swing is the reference for unwrapping.
                let near = if *theta < lit(0.5) {
                    nodes[1].swing
                } else {
                    nodes[2].swing
                };
                // Only the extremes are read here, not the rates: no torque needed.
                let n = Node::interpolated(dynamics, t, &dense.eval(t), near, T::zero());
                match q {
                    0 => self.sin_roll.add(n.sin_roll),
                    1 => self.swing.add(n.swing),
                    _ => {
                        if n.speed > self.max_speed {
                            self.max_speed = n.speed;
                        }
                    }
                }
            }
        }
    }

    /// `N` and `μ_req` at a step end at `t`, and between the last step ends: where the cubic
    /// through the last four step ends' values has a minimum of `N` (maximum of `μ_req`)
    /// inside the last step that would be a new extreme, the state there (dense output) gets
    /// its own right-hand side's terms.
    fn contact<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: Option<&DenseStep<T, STATE_LEN>>,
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
        let ends = self.contact_ends;
        if !(t - ends[2].0 > T::zero()) {
            return;
        }
        if self.contact_may_peak(&ends) {
            self.contact_between(dynamics, dense, &ends);
        }
    }

    /// The cubics through the last four step ends' `N` and `μ_req` (`ends`), when
    /// [`contact_may_peak`](Self::contact_may_peak) says they may reach a new extreme inside
    /// the last step: their critical points there, refined on the dense output.
    #[cold]
    #[inline(never)]
    fn contact_between<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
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
    fn contact_may_peak(&self, ends: &[(T, T, T); 4]) -> bool {
        let [x0, x1, x2, x3] = ends.map(|e| e.0);
        let h = x3 - x2;
        let den = lit::<T>(4.0) * (x1 - x0) * (x2 - x1) * (x3 - x1);
        let num = (x3 - x0) * h * h * lit(1.01);
        let slack = T::default_epsilon() * lit(64.0);
        let (mut lo_n, mut hi_n, mut lo_mu, mut hi_mu) =
            (ends[0].1, ends[0].1, ends[0].2, ends[0].2);
        for e in &ends[1..] {
            lo_n = if e.1 < lo_n { e.1 } else { lo_n };
            hi_n = if e.1 > hi_n { e.1 } else { hi_n };
            lo_mu = if e.2 < lo_mu { e.2 } else { lo_mu };
            hi_mu = if e.2 > hi_mu { e.2 } else { hi_mu };
        }
        // Comparisons that fail on NaN or infinity (μ_req without contact): then the cubics
        // are formed and decide.
        let n_clear = (lo_n - self.min_normal_force) * den
            > ((hi_n - lo_n) * num + slack * (lo_n.abs() + hi_n.abs()) * den);
        let mu_clear = (self.max_mu_req - hi_mu) * den
            > ((hi_mu - lo_mu) * num + slack * (lo_mu.abs() + hi_mu.abs()) * den);
        !(n_clear && mu_clear)
    }

    /// Two steps of parabolic interpolation for the minimum of `sign · N` (`sign = 1`) or
    /// `sign · μ_req` (`sign = −1`) between the step ends `a` and `c` (time, value), from the
    /// first guess `tb`; every state visited (dense output) counts towards the extremes.
    fn minimise_contact<S: Surface<T>>(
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
    fn add_contact(&mut self, n: T, mu: T) {
        if !(n >= self.min_normal_force) {
            self.min_normal_force = n;
        }
        if !(mu <= self.max_mu_req) {
            self.max_mu_req = mu;
        }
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

/// `q0 + h (r0 + 5 ra + 5 rb + r1)/12`.
#[inline]
fn lobatto_sum<T: RealField + Copy>(
    q0: &Integrals<T>,
    h: T,
    r0: &Integrals<T>,
    ra: &Integrals<T>,
    rb: &Integrals<T>,
    r1: &Integrals<T>,
) -> Integrals<T> {
    let w1 = h * lit(1.0 / 12.0);
    let w5 = w1 * lit(5.0);
    q0.add_scaled(w1, r0)
        .add_scaled(w5, ra)
        .add_scaled(w5, rb)
        .add_scaled(w1, r1)
}

/// The critical points inside the step of the cubic through the node values `g` that could
/// be new extremes of `range`: maxima within the values' spread below its max, minima within
/// the spread above its min. No value of that cubic lies further than `(Λ − 1)/2` spreads
/// beyond the node values (`Λ < 2`, the Lebesgue constant of the nodes: the test below), so
/// when the node values stay `1.5` spreads inside the range, no cubic is formed at all.
#[inline]
fn critical_candidates<T: RealField + Copy>(
    nodes: &LobattoCubic<T>,
    g: &[T; 4],
    range: &Range<T>,
) -> [Option<T>; 2] {
    if well_inside(g, range, lit(1.5)) {
        return [None, None];
    }
    let spread = spread(g).2;
    let cubic = nodes.through(g);
    cubic.critical_points().map(|r| {
        r.filter(|&x| {
            let (v, k) = (cubic.at(x), cubic.curvature(x));
            // `!(k > 0)`: a maximum (or an inflection, or NaN); `!(k < 0)`: a minimum.
            (!(k > T::zero()) && !(v + spread <= range.max))
                || (!(k < T::zero()) && !(v - spread >= range.min))
        })
    })
}

/// Largest and smallest of `g`, and their difference. Plain comparisons (`RealField::max`
/// spends instructions on NaN, which only makes the spread NaN here, so that tests on it fail).
#[inline(always)]
fn spread<T: RealField + Copy>(g: &[T; 4]) -> (T, T, T) {
    let (mut hi, mut lo) = (g[0], g[0]);
    for &v in &g[1..] {
        hi = if v > hi { v } else { hi };
        lo = if v < lo { v } else { lo };
    }
    (hi, lo, hi - lo)
}

/// Whether the values `g` stay `margin` spreads inside `range`.
#[inline(always)]
fn well_inside<T: RealField + Copy>(g: &[T; 4], range: &Range<T>, margin: T) -> bool {
    let (hi, lo, spread) = spread(g);
    let reach = spread * margin;
    hi + reach <= range.max && lo - reach >= range.min
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lobatto_integrates_quintics_exactly() {
        let (a, b) = lobatto::<f64>();
        let f = |x: f64| 1.0 + x - 3.0 * x.powi(3) + 6.0 * x.powi(5);
        let exact = 1.0 + 0.5 - 0.75 + 1.0;
        let one = |v: f64| Integrals {
            harvested: v,
            ..Integrals::zero()
        };
        let q = lobatto_sum(
            &Integrals::zero(),
            1.0,
            &one(f(0.0)),
            &one(f(a)),
            &one(f(b)),
            &one(f(1.0)),
        );
        assert!((q.harvested - exact).abs() < 1e-14, "{}", q.harvested);
    }

    /// The bound `critical_candidates` skips by: the Lebesgue function of the Lobatto nodes
    /// (`Σ |L_i|`, the largest factor a cubic through them can reach beyond its values)
    /// stays below 2 on the step.
    #[test]
    fn lobatto_nodes_lebesgue_constant_is_below_two() {
        let (a, b) = lobatto::<f64>();
        let x = [0.0, a, b, 1.0];
        let lebesgue = |t: f64| -> f64 {
            (0..4)
                .map(|i| {
                    (0..4)
                        .filter(|&j| j != i)
                        .map(|j| (t - x[j]) / (x[i] - x[j]))
                        .product::<f64>()
                        .abs()
                })
                .sum()
        };
        let worst = (0..=100_000)
            .map(|k| lebesgue(k as f64 / 1e5))
            .fold(0.0, f64::max);
        assert!(worst < 2.0, "{worst}");
    }

    #[test]
    fn unwrap_picks_the_nearest_branch() {
        assert_eq!(unwrap(-3.5, 3.9), 4.5);
        assert_eq!(unwrap(0.5f64, 0.4), 0.5);
        assert_eq!(unwrap(3.5, -3.9 - 16.0), 3.5 - 24.0);
    }
}
