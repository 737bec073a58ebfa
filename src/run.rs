//! One run of a resolved scenario on a surface, monomorphized over the surface type: the
//! integration, the samples with their diagnostics, and the energy ledger.
//!
//! The harvested and dissipated energies and the wind's work are integrals of the powers of
//! SPEC.md section 4. They are accumulated with Simpson's rule on a grid `QUADRATURE` times
//! finer than the output samples (the dense output gives the states there without changing
//! the steps), so their error, `O(h⁴)` in that grid, stays well below the integrator's, and
//! `E(t) + dissipated − wind work` checks the exact energy balance.

use crate::output::summary::{Finish as Reason, RunMetrics};
use crate::output::Sample;
use crate::scenario::{Method, Resolved};
use std::time::Instant;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::simulation::{
    Finish, Progress as SimProgress, Region, RestCriterion, RoverSystem,
};
use tumbleweed_runtime::{
    Diagnostics, Dynamics, Residuals, SimError, Simulation, SimulationOptions, State, Surface,
};

/// Sub-intervals per output sample for the energy quadrature (even, for Simpson's rule).
const QUADRATURE: usize = 8;

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    ReachedEnd,
    AtRest {
        t: f64,
    },
    LeftRegion {
        t: f64,
    },
    /// The contact point left the terrain model's grid.
    LeftTerrain {
        t: f64,
    },
    /// The run failed part-way; the samples up to here are kept.
    Failed {
        t: f64,
        message: String,
    },
}

/// Integrator statistics, whatever the method.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StepStats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
    pub projections: usize,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub samples: Vec<Sample>,
    pub ending: Ending,
    /// The time and state where the run ended (the end, the event, or the last good step).
    pub final_state: Option<(f64, State<f64>)>,
    /// Every summary figure of the run.
    pub metrics: RunMetrics,
}

/// Reports progress as the run goes (`t` from 0 to the duration).
pub trait Progress {
    fn update(&mut self, t: f64, duration: f64);
    fn finish(&mut self);
}

/// Runs `scenario` on `surface` from an already built initial state.
pub fn run<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
    progress: &mut dyn Progress,
) -> RunResult {
    let started = Instant::now();
    let mut ledger = Ledger::new(
        &dynamics,
        &initial,
        scenario.integrator.method == Method::Rk4,
    );
    let outcome = match scenario.integrator.method {
        Method::Dopri5 => run_dopri5(dynamics, initial, scenario, &mut ledger, progress),
        Method::Rk4 => run_rk4(dynamics, initial, scenario, &mut ledger, progress),
    };
    progress.finish();
    let (ending, final_state, stats, residuals) = outcome;
    let wall_time_s = started.elapsed().as_secs_f64();
    let metrics = sample_metrics(
        &ledger,
        &ending,
        final_state.as_ref(),
        stats,
        residuals,
        wall_time_s,
    );
    RunResult {
        samples: ledger.samples,
        ending,
        final_state,
        metrics,
    }
}

/// The summary figures from the samples.
fn sample_metrics(
    ledger: &Ledger,
    ending: &Ending,
    final_state: Option<&(f64, State<f64>)>,
    stats: StepStats,
    residuals: Residuals<f64>,
    wall_time_s: f64,
) -> RunMetrics {
    let samples = &ledger.samples;
    let fold = |f: fn(&Sample) -> f64, pick: fn(f64, f64) -> f64, start: f64| {
        samples.iter().map(f).fold(start, pick)
    };
    let distance: f64 = samples
        .windows(2)
        .map(|w| {
            let d: Vec<f64> = (0..3).map(|i| w[1].r_s[i] - w[0].r_s[i]).collect();
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .sum();
    let (finish, time_to_rest, error) = match ending {
        Ending::ReachedEnd => (Reason::ReachedEnd, None, None),
        Ending::AtRest { t } => (Reason::AtRest, Some(*t), None),
        Ending::LeftRegion { .. } => (Reason::LeftRegion, None, None),
        Ending::LeftTerrain { .. } => (Reason::LeftTerrain, None, None),
        Ending::Failed { message, .. } => (Reason::Failed, None, Some(message.clone())),
    };
    let nan = f64::NAN;
    let last = samples.last();
    let (t_end, r_s) = final_state.map_or((nan, [nan; 3]), |(t, s)| {
        let r = s.r_s();
        (*t, [r.x, r.y, r.z])
    });
    let e0 = ledger.e0;
    RunMetrics {
        finish,
        t_end,
        distance,
        final_x: r_s[0],
        final_y: r_s[1],
        final_z: r_s[2],
        time_to_rest,
        max_abs_roll_deg: fold(|s| s.euler_deg[1].abs(), f64::max, 0.0),
        swing_min_deg: fold(|s| s.swing_deg, f64::min, f64::INFINITY),
        swing_max_deg: fold(|s| s.swing_deg, f64::max, f64::NEG_INFINITY),
        max_speed: fold(|s| s.speed, f64::max, 0.0),
        harvested_energy: last.map_or(nan, |l| l.harvested),
        dissipated_energy: last.map_or(nan, |l| l.dissipated),
        wind_work: last.map_or(nan, |l| l.wind_work),
        initial_energy: e0,
        final_energy: last.map_or(nan, |l| l.energy),
        min_normal_force: fold(|s| s.normal_force, f64::min, f64::INFINITY),
        max_mu_req: fold(|s| s.mu_req, f64::max, 0.0),
        energy_balance_residual: ledger.balance_residual,
        energy_balance_relative: ledger.balance_residual / e0.abs().max(f64::MIN_POSITIVE),
        max_quaternion_residual: residuals.quaternion,
        max_surface_residual: residuals.surface,
        max_offset_residual: residuals.offset,
        steps_accepted: stats.accepted as u64,
        steps_rejected: stats.rejected as u64,
        evaluations: stats.evaluations as u64,
        projections: stats.projections as u64,
        wall_time_s,
        error,
    }
}

type Outcome = (Ending, Option<(f64, State<f64>)>, StepStats, Residuals<f64>);

fn run_dopri5<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
    ledger: &mut Ledger,
    progress: &mut dyn Progress,
) -> Outcome {
    let mut options = SimulationOptions::new(
        scenario.integrator.rtol,
        scenario.integrator.atol,
        scenario.duration,
    );
    options.max_steps = usize::try_from(scenario.integrator.max_steps).unwrap_or(usize::MAX);
    options.rest = (scenario.stop.at_rest_speed > 0.0).then_some(RestCriterion {
        speed: scenario.stop.at_rest_speed,
        hold: scenario.stop.at_rest_hold,
    });
    options.region = scenario
        .stop
        .region
        .map(|[x_min, x_max, y_min, y_max]| Region {
            x_min,
            x_max,
            y_min,
            y_max,
        });
    let mut sim = match Simulation::new(dynamics, initial, &options) {
        Ok(sim) => sim,
        Err(e) => return (failed(&e), None, StepStats::default(), Residuals::default()),
    };
    // Record on the quadrature grid t_k = k dt through the dense output of each step.
    let dt = scenario.integrator.sample / QUADRATURE as f64;
    ledger.record(sim.dynamics(), 0.0, &initial);
    let mut k = 1usize;
    let result = loop {
        let (t_reached, finish) = match sim.step() {
            Ok(SimProgress::Stepped { t }) => (t, None),
            Ok(SimProgress::Finished(f)) => (f.t(), Some(f)),
            Err(e) => break Err(e),
        };
        // Grid points up to the step's end; the last one snaps onto the end time.
        while (k as f64) * dt <= t_reached + 1e-9 * dt {
            let t_k = ((k as f64) * dt).min(t_reached);
            let state = if t_k >= sim.t() {
                Some(sim.state())
            } else {
                sim.interpolate(t_k)
            };
            match state {
                Some(state) => ledger.record(sim.dynamics(), t_k, &state),
                None => break,
            }
            k += 1;
        }
        progress.update(t_reached, scenario.duration);
        if ledger.failure.is_some() {
            break Ok(Finish::ReachedEnd { t: t_reached });
        }
        if let Some(f) = finish {
            break Ok(f);
        }
    };
    let stats = sim.stats();
    let step_stats = StepStats {
        accepted: stats.n_accepted,
        rejected: stats.n_rejected,
        evaluations: stats.n_eval,
        projections: sim.projections(),
    };
    let residuals = sim.max_residuals();
    let ending = match result {
        Ok(Finish::ReachedEnd { .. }) => Ending::ReachedEnd,
        Ok(Finish::AtRest { t }) => Ending::AtRest { t },
        Ok(Finish::LeftRegion { t, .. }) => Ending::LeftRegion { t },
        Ok(Finish::LeftTerrain { t, .. }) => Ending::LeftTerrain { t },
        Err(e) => failed(&e),
    };
    let ending = ledger.failure.clone().unwrap_or(ending);
    (ending, Some((sim.t(), sim.state())), step_stats, residuals)
}

fn run_rk4<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
    ledger: &mut Ledger,
    progress: &mut dyn Progress,
) -> Outcome {
    use tumbleweed_runtime::integrate::Rk4;
    let system = RoverSystem::new(dynamics, true, scenario.integrator.atol * 0.1);
    // The step divides the quadrature interval, so samples fall on steps.
    let dt = scenario.integrator.sample / QUADRATURE as f64;
    let per_dt = (dt / scenario.integrator.step).ceil().max(1.0);
    let h = dt / per_dt;
    let mut rk4 = match Rk4::new(system, 0.0, initial.0, h) {
        Ok(rk4) => rk4,
        Err(e) => {
            return (
                Ending::Failed {
                    t: 0.0,
                    message: e.to_string(),
                },
                None,
                StepStats::default(),
                Residuals::default(),
            )
        }
    };
    ledger.record(rk4.system().dynamics(), 0.0, &initial);
    let n = (scenario.duration / dt).round() as usize;
    let mut ending = Ending::ReachedEnd;
    for k in 1..=n {
        let t_k = k as f64 * dt;
        if let Err(e) = rk4.integrate_to(t_k, |_, _| {}) {
            ending = Ending::Failed {
                t: rk4.t(),
                message: e.to_string(),
            };
            break;
        }
        let state = State(*rk4.y());
        progress.update(t_k, scenario.duration);
        ledger.record(rk4.system().dynamics(), t_k, &state);
        let domain = rk4.system().dynamics().surface().domain();
        if domain.is_some_and(|d| !(d.margin(state.r_w().x, state.r_w().y) >= 0.0)) {
            ending = Ending::LeftTerrain { t: t_k };
            break;
        }
        if let Some(failure) = &ledger.failure {
            ending = failure.clone();
            break;
        }
    }
    let stats = rk4.stats();
    let step_stats = StepStats {
        accepted: stats.n_accepted,
        rejected: 0,
        evaluations: stats.n_eval,
        projections: rk4.system().projections(),
    };
    let residuals = rk4.system().max_residuals();
    (
        ending,
        Some((rk4.t(), State(*rk4.y()))),
        step_stats,
        residuals,
    )
}

fn failed(e: &SimError<f64>) -> Ending {
    let t = match e {
        SimError::LostContact { t, .. }
        | SimError::Dynamics { t, .. }
        | SimError::StepSizeTooSmall { t, .. }
        | SimError::NonFinite { t, .. }
        | SimError::TooManySteps { t, .. } => *t,
        SimError::InvalidInput { .. } => 0.0,
    };
    let mut message = e.to_string();
    let state = match e {
        SimError::LostContact { state, .. }
        | SimError::Dynamics { state, .. }
        | SimError::StepSizeTooSmall { state, .. }
        | SimError::NonFinite { state, .. }
        | SimError::TooManySteps { state, .. } => Some(state),
        SimError::InvalidInput { .. } => None,
    };
    if let Some(s) = state {
        let (r_s, w) = (s.r_s(), s.omega_s());
        message.push_str(&format!(
            " (state: r_s = ({:.6}, {:.6}, {:.6}) m, ω_s = ({:.6}, {:.6}, {:.6}) rad/s, θ̇ = {:.6} rad/s)",
            r_s.x, r_s.y, r_s.z, w.x, w.y, w.z, s.theta_dot()
        ));
    }
    Ending::Failed { t, message }
}

/// The samples and the energy integrals, fed with states on the quadrature grid.
struct Ledger {
    every: usize,
    count: usize,
    samples: Vec<Sample>,
    /// Powers at the last two grid points, for Simpson's rule over pairs of intervals.
    last: Vec<(f64, Powers)>,
    harvested: f64,
    dissipated: f64,
    wind_work: f64,
    e0: f64,
    balance_residual: f64,
    unwrap_swing: Unwrap,
    unwrap_hinge: Unwrap,
    failure: Option<Ending>,
    check_contact: bool,
}

#[derive(Debug, Clone, Copy, Default)]
struct Powers {
    generator: f64,
    dissipated: f64,
    wind: f64,
}

impl Ledger {
    /// `check_contact`: stop when the normal force is not positive at a grid point (for RK4,
    /// which has no event location; Dormand–Prince locates that event exactly).
    fn new<S: Surface<f64>>(
        dynamics: &Dynamics<f64, S>,
        initial: &State<f64>,
        check_contact: bool,
    ) -> Ledger {
        let e0 = dynamics.energy(&initial.0).unwrap_or(f64::NAN);
        Ledger {
            every: QUADRATURE,
            count: 0,
            samples: Vec::new(),
            last: Vec::with_capacity(3),
            harvested: 0.0,
            dissipated: 0.0,
            wind_work: 0.0,
            e0,
            balance_residual: 0.0,
            unwrap_swing: Unwrap::default(),
            unwrap_hinge: Unwrap::default(),
            failure: None,
            check_contact,
        }
    }

    fn record<S: Surface<f64>>(&mut self, dynamics: &Dynamics<f64, S>, t: f64, state: &State<f64>) {
        if self.failure.is_some() {
            return;
        }
        let d: Diagnostics<f64> = match dynamics.diagnostics(&state.0) {
            Ok(d) => d,
            Err(e) => {
                self.failure = Some(Ending::Failed {
                    t,
                    message: format!("at t = {t}: {e}"),
                });
                return;
            }
        };
        if self.check_contact && (d.normal_force.is_nan() || d.normal_force <= 0.0) {
            let r_w = state.r_w();
            self.failure = Some(Ending::Failed {
                t,
                message: format!(
                    "lost contact at t = {t}: the normal force reached zero with the contact point \
                     at ({}, {}, {})",
                    r_w.x, r_w.y, r_w.z
                ),
            });
            return;
        }
        let powers = Powers {
            generator: d.power_generator,
            dissipated: d.power_rolling + d.power_spin + d.power_generator,
            wind: d.power_wind,
        };
        // Simpson's rule over each pair of grid intervals. Samples fall on every
        // `QUADRATURE`-th (even) grid point, where each pair is complete; a run that stops
        // between samples ends with its last sample.
        self.last.push((t, powers));
        if self.last.len() == 3 {
            let (t0, p0) = self.last[0];
            let (_, p1) = self.last[1];
            let (t2, p2) = self.last[2];
            let h = (t2 - t0) / 6.0;
            self.harvested += h * (p0.generator + 4.0 * p1.generator + p2.generator);
            self.dissipated += h * (p0.dissipated + 4.0 * p1.dissipated + p2.dissipated);
            self.wind_work += h * (p0.wind + 4.0 * p1.wind + p2.wind);
            self.last.drain(..2);
        }
        let swing = self.unwrap_swing.next(d.swing_angle);
        let hinge = self.unwrap_hinge.next(d.hinge_angle);
        let on_sample = self.count % self.every == 0;
        self.count += 1;
        if !on_sample {
            return;
        }
        // At a sample the Simpson pair is complete (samples fall on even grid points).
        let balance = d.energy + self.dissipated - self.wind_work - self.e0;
        self.balance_residual = self.balance_residual.max(balance.abs());
        let (r_s, r_w, q_si, q_ps, w) = (
            state.r_s(),
            state.r_w(),
            state.q_si(),
            state.q_ps(),
            state.omega_s(),
        );
        let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
        self.samples.push(Sample {
            t,
            r_s: arr(r_s),
            r_w: arr(r_w),
            q_si: [q_si[0], q_si[1], q_si[2], q_si[3]],
            q_ps: [q_ps[0], q_ps[1]],
            omega_s: arr(w),
            theta_dot: state.theta_dot(),
            euler_deg: [
                d.euler.x.to_degrees(),
                d.euler.y.to_degrees(),
                d.euler.z.to_degrees(),
            ],
            swing_deg: swing.to_degrees(),
            hinge_deg: hinge.to_degrees(),
            speed: d.speed,
            energy: d.energy,
            harvested: self.harvested,
            dissipated: self.dissipated,
            wind_work: self.wind_work,
            normal_force: d.normal_force,
            mu_req: d.mu_required.unwrap_or(f64::INFINITY),
            a: arr(d.lateral_a),
            b: arr(d.lateral_b),
        });
    }
}

/// Unwraps an angle in (−π, π] into a continuous one, assuming it moves less than π between
/// calls (the quadrature grid is fine enough for the rates of these rovers).
#[derive(Debug, Clone, Copy, Default)]
struct Unwrap {
    last: Option<(f64, f64)>,
}

impl Unwrap {
    fn next(&mut self, wrapped: f64) -> f64 {
        let value = match self.last {
            None => wrapped,
            Some((last_wrapped, last)) => {
                let mut delta = wrapped - last_wrapped;
                while delta > std::f64::consts::PI {
                    delta -= 2.0 * std::f64::consts::PI;
                }
                while delta < -std::f64::consts::PI {
                    delta += 2.0 * std::f64::consts::PI;
                }
                last + delta
            }
        };
        self.last = Some((wrapped, value));
        value
    }
}

#[cfg(test)]
mod tests {
    use super::Unwrap;
    use std::f64::consts::PI;

    #[test]
    fn unwrap_follows_full_turns() {
        let mut u = Unwrap::default();
        let mut out = 0.0;
        for k in 0..=400 {
            let angle = k as f64 * 0.05; // 20 rad: more than three turns
            let wrapped = (angle + PI).rem_euclid(2.0 * PI) - PI;
            out = u.next(wrapped);
        }
        assert!((out - 20.0).abs() < 1e-12, "{out}");
    }
}
