//! One run of a resolved scenario on a surface, monomorphized over the surface type: the
//! integration with the lean metrics of `tumbleweed_runtime::metrics` computed inside it, and,
//! for `simulate`, the output samples.
//!
//! Every summary figure ([`RunMetrics`]) comes from the metrics, which are fed with the
//! integrator's accepted steps; the samples are read off the same steps' dense output at the
//! sample times and change nothing else. So a run's figures do not depend on
//! `integrator.sample`, and [`run_lean`] (no samples: studies, sweeps) and [`run`] (samples:
//! `simulate`) give the same figures. The energy columns of the samples are the quadrature
//! states interpolated to the sample times ([`Metrics::integrals_at`](tumbleweed_runtime::metrics::Metrics::integrals_at)).

use crate::output::summary::{Finish as Reason, RunMetrics};
use crate::output::Sample;
use crate::scenario::{Method, Resolved};
use std::time::Instant;
use tumbleweed_runtime::control::{ControlLoop, Controller};
use tumbleweed_runtime::integrate::{DenseStep, Method as Stepping, Sampler};
use tumbleweed_runtime::metrics::Report;
use tumbleweed_runtime::nalgebra::{SVector, Vector3};
use tumbleweed_runtime::simulation::{Finish, Progress as SimProgress, Region, RestCriterion};
use tumbleweed_runtime::{
    Diagnostics, Dynamics, Integrals, Residuals, SimError, Simulation, SimulationOptions, State,
    Surface, STATE_LEN,
};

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
    /// The normal force reached zero: the rover would leave the ground, where the model no
    /// longer holds. The metrics and samples up to the event are kept.
    LostContact {
        t: f64,
        message: String,
    },
    /// The run failed part-way; the metrics and samples up to here are kept.
    Failed {
        t: f64,
        message: String,
    },
}

impl Ending {
    /// The time and message of a run that did not finish normally (lost contact or a
    /// failure).
    pub fn failure(&self) -> Option<(f64, &str)> {
        match self {
            Ending::LostContact { t, message } | Ending::Failed { t, message } => {
                Some((*t, message))
            }
            _ => None,
        }
    }
}

/// Integrator statistics, whatever the method.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
    pub projections: usize,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The output samples (empty for [`run_lean`]).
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

/// No progress reporting.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn update(&mut self, _t: f64, _duration: f64) {}
    fn finish(&mut self) {}
}

/// Runs `scenario` on `surface` from an already built initial state, with output samples
/// every `integrator.sample` seconds.
pub fn run<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
    progress: &mut dyn Progress,
) -> RunResult {
    let mut recorder = Recorder::new(scenario.integrator.sample);
    let mut result = drive(dynamics, initial, scenario, Some(&mut recorder), progress);
    result.samples = recorder.samples;
    result
}

/// Runs `scenario` without output samples: only the metrics (the per-run path of studies).
pub fn run_lean<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
) -> RunResult {
    drive(dynamics, initial, scenario, None, &mut Silent)
}

/// Where a run is when it stops.
struct Stopped {
    ending: Ending,
    final_state: Option<(f64, State<f64>)>,
    stats: StepStats,
    residuals: Residuals<f64>,
    report: Option<Report<f64>>,
}

fn drive<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
    recorder: Option<&mut Recorder>,
    progress: &mut dyn Progress,
) -> RunResult {
    let started = Instant::now();
    let stopped = integrate(dynamics, initial, scenario, recorder, progress);
    progress.finish();
    let wall_time_s = started.elapsed().as_secs_f64();
    let metrics = run_metrics(&stopped, wall_time_s);
    RunResult {
        samples: Vec::new(),
        ending: stopped.ending,
        final_state: stopped.final_state,
        metrics,
    }
}

/// The simulation options of `scenario`: its method, tolerances, step limit and stop rules.
fn options(scenario: &Resolved) -> SimulationOptions<f64> {
    let mut options = SimulationOptions::new(
        scenario.integrator.rtol,
        scenario.integrator.atol,
        scenario.duration,
    );
    options.method = match scenario.integrator.method {
        Method::Dopri5 => Stepping::Dopri5,
        Method::Rk4 => Stepping::Rk4 {
            step: scenario.integrator.step,
        },
    };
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
    options
}

/// The run, either method: step by step through [`Simulation`], feeding the metrics and the
/// recorder with every accepted step, until the end, a stop rule or a failure.
fn integrate<S: Surface<f64>>(
    dynamics: Dynamics<f64, S>,
    initial: State<f64>,
    scenario: &Resolved,
    recorder: Option<&mut Recorder>,
    progress: &mut dyn Progress,
) -> Stopped {
    let options = options(scenario);
    match &scenario.control {
        None => observe(
            Simulation::new(dynamics, initial, &options),
            initial,
            scenario,
            recorder,
            progress,
        ),
        Some(c) => {
            let control = ControlLoop::new(c.controller(), c.limits(), c.rate());
            observe(
                Simulation::with_control(dynamics, initial, &options, control),
                initial,
                scenario,
                recorder,
                progress,
            )
        }
    }
}

/// The run loop, for a passive rover or one with a controller on the hinge.
fn observe<S: Surface<f64>, C: Controller<f64>>(
    sim: Result<Simulation<f64, S, C>, SimError<f64>>,
    initial: State<f64>,
    scenario: &Resolved,
    mut recorder: Option<&mut Recorder>,
    progress: &mut dyn Progress,
) -> Stopped {
    let not_started = |e: &SimError<f64>| Stopped {
        ending: failed(e),
        final_state: None,
        stats: StepStats::default(),
        residuals: Residuals::default(),
        report: None,
    };
    let mut sim = match sim {
        Ok(sim) => sim,
        Err(e) => return not_started(&e),
    };
    let mut metrics = match sim.metrics() {
        Ok(m) => m,
        Err(e) => return not_started(&e),
    };
    if let Some(r) = recorder.as_deref_mut() {
        let tau0 = sim.motor_torque_at(0.0, &initial).unwrap_or(f64::NAN);
        r.emit(
            sim.dynamics(),
            &|_, _| (*metrics.integrals(), tau0),
            None,
            0.0,
            &initial.0,
            false,
        );
    }
    // Without samples (studies, sweeps: `run_lean`, whose progress is `Silent`) the run goes
    // to its end in one call: no per-step result to hand back and match.
    let lean = recorder.is_none();
    let result = loop {
        if lean {
            break sim.run_observed(&mut metrics).map(SimProgress::Finished);
        }
        let step = sim.step_observed(&mut metrics);
        let (t, finished) = match &step {
            Ok(SimProgress::Stepped { t }) => (*t, false),
            Ok(SimProgress::Finished(f)) => (f.t(), true),
            // Lost contact: the event is the run's last state; sample up to it.
            Err(SimError::LostContact { t, .. }) => (*t, false),
            Err(_) => break step,
        };
        if let Some(r) = recorder.as_deref_mut() {
            let dense = sim.dense_output();
            let at = |tk: f64, yk: &SVector<f64, STATE_LEN>| {
                let integrals = match &dense {
                    Some(d) => sim.integrals_at(&metrics, d, tk),
                    None => *metrics.integrals(),
                };
                let tau = sim.motor_torque_at(tk, &State(*yk)).unwrap_or(f64::NAN);
                (integrals, tau)
            };
            r.emit(
                sim.dynamics(),
                &at,
                dense.as_ref(),
                t,
                &sim.state().0,
                finished,
            );
        }
        progress.update(t, scenario.duration);
        if finished || step.is_err() {
            break step;
        }
    };
    // A terminal event (at rest, left the region or the terrain, lost contact) between two
    // sample times: its state is the trajectory's last row.
    // (A run that reaches its duration keeps the sample grid: its end is in the summary.)
    let terminal = matches!(
        result,
        Ok(SimProgress::Finished(
            Finish::AtRest { .. } | Finish::LeftRegion { .. } | Finish::LeftTerrain { .. }
        )) | Err(SimError::LostContact { .. })
    );
    if let (true, Some(r)) = (terminal, recorder) {
        let (t, y) = (sim.t(), sim.state());
        let tau = sim.motor_torque_at(t, &y).unwrap_or(f64::NAN);
        r.close(sim.dynamics(), t, &y, metrics.integrals(), tau);
    }
    let stats = sim.stats();
    let stats = StepStats {
        accepted: stats.n_accepted,
        rejected: stats.n_rejected,
        evaluations: stats.n_eval,
        projections: sim.projections(),
    };
    let ending = match result {
        Ok(SimProgress::Finished(Finish::AtRest { t })) => Ending::AtRest { t },
        Ok(SimProgress::Finished(Finish::LeftRegion { t, .. })) => Ending::LeftRegion { t },
        Ok(SimProgress::Finished(Finish::LeftTerrain { t, .. })) => Ending::LeftTerrain { t },
        Ok(_) => Ending::ReachedEnd,
        Err(e) => failed(&e),
    };
    Stopped {
        ending,
        final_state: Some((sim.t(), sim.state())),
        stats,
        residuals: sim.max_residuals(),
        report: Some(metrics.report()),
    }
}

/// The ending of a run that stopped with `e`: lost contact, or a failure, with the time and
/// the state in the message.
fn failed(e: &SimError<f64>) -> Ending {
    let t = e.t();
    // The model's own failure without the runtime's "at t = …" prefix: the program's
    // message leads with the time already.
    let mut message = match e {
        SimError::Dynamics { source, .. } => source.to_string(),
        _ => e.to_string(),
    };
    if let Some(s) = e.state() {
        let (r_s, w) = (s.r_s(), s.omega_s());
        // Six decimals, never "-0.000000"; scientific notation for huge values (a spin of
        // 1e308 rad/s is not 309 digits).
        let f = |x: f64| {
            if x.abs() >= 1e9 {
                format!("{x:.6e}")
            } else {
                crate::output::fixed(x, 6)
            }
        };
        message.push_str(&format!(
            " (state: r_s = ({}, {}, {}) m, ω_s = ({}, {}, {}) rad/s, θ̇ = {} rad/s)",
            f(r_s.x),
            f(r_s.y),
            f(r_s.z),
            f(w.x),
            f(w.y),
            f(w.z),
            f(s.theta_dot())
        ));
    }
    if matches!(e, SimError::LostContact { .. }) {
        Ending::LostContact { t, message }
    } else {
        Ending::Failed { t, message }
    }
}

/// The summary figures of a stopped run.
fn run_metrics(s: &Stopped, wall_time_s: f64) -> RunMetrics {
    let (finish, time_to_rest, error) = match &s.ending {
        Ending::ReachedEnd => (Reason::ReachedEnd, None, None),
        Ending::AtRest { t } => (Reason::AtRest, Some(*t), None),
        Ending::LeftRegion { .. } => (Reason::LeftRegion, None, None),
        Ending::LeftTerrain { .. } => (Reason::LeftTerrain, None, None),
        Ending::LostContact { message, .. } => (Reason::LostContact, None, Some(message.clone())),
        Ending::Failed { message, .. } => (Reason::Failed, None, Some(message.clone())),
    };
    let mut m = RunMetrics::not_run(String::new());
    m.finish = finish;
    m.time_to_rest = time_to_rest;
    m.error = error;
    m.wall_time_s = wall_time_s;
    if let Some((t, state)) = &s.final_state {
        let r = state.r_s();
        (m.t_end, m.final_x, m.final_y, m.final_z) = (*t, r.x, r.y, r.z);
    }
    if let Some(r) = &s.report {
        let i = &r.integrals;
        m.distance = i.distance;
        m.harvested_energy = i.harvested;
        m.dissipated_energy = i.dissipated;
        m.wind_work = i.wind_work;
        m.motor_work = i.motor_work;
        m.motor_energy_spent = i.motor_spent;
        m.max_abs_roll_deg = r.max_abs_roll.to_degrees();
        m.swing_min_deg = r.swing_min.to_degrees();
        m.swing_max_deg = r.swing_max.to_degrees();
        m.max_speed = r.max_speed;
        m.initial_energy = r.initial_energy;
        m.final_energy = r.final_energy;
        m.min_normal_force = r.min_normal_force;
        m.max_mu_req = r.max_mu_req;
        m.energy_balance_residual = r.energy_balance_residual;
        m.energy_balance_relative =
            r.energy_balance_residual / r.initial_energy.abs().max(f64::MIN_POSITIVE);
    }
    m.max_quaternion_residual = s.residuals.quaternion;
    m.max_surface_residual = s.residuals.surface;
    m.max_offset_residual = s.residuals.offset;
    m.steps_accepted = s.stats.accepted as u64;
    m.steps_rejected = s.stats.rejected as u64;
    m.evaluations = s.stats.evaluations as u64;
    m.projections = s.stats.projections as u64;
    m
}

/// The output samples: the state at every sample time from the dense output, its
/// diagnostics, and the quadrature states there.
struct Recorder {
    sampler: Sampler<f64>,
    samples: Vec<Sample>,
    swing: Unwrap,
    hinge: Unwrap,
}

/// The quadrature states and the motor torque at `(t, y)` inside a step.
type StateAt<'a> = dyn Fn(f64, &SVector<f64, STATE_LEN>) -> (Integrals<f64>, f64) + 'a;

impl Recorder {
    fn new(every: f64) -> Self {
        Recorder {
            // `integrator.sample` is checked positive and finite when the scenario resolves.
            sampler: Sampler::new(0.0, every).expect("the sample interval is positive and finite"),
            samples: Vec::new(),
            swing: Unwrap::default(),
            hinge: Unwrap::default(),
        }
    }

    /// Every sample up to `t` (state `y`) inside the step `dense`; `at(t, y)` gives the
    /// quadrature states and the motor torque there.
    fn emit<S: Surface<f64>>(
        &mut self,
        dynamics: &Dynamics<f64, S>,
        at: &StateAt,
        dense: Option<&DenseStep<f64, STATE_LEN>>,
        t: f64,
        y: &SVector<f64, STATE_LEN>,
        finished: bool,
    ) {
        let Recorder {
            sampler,
            samples,
            swing,
            hinge,
        } = self;
        sampler.emit(dense, t, y, finished, &mut |tk, yk| {
            let (integrals, tau) = at(tk, yk);
            samples.push(sample(
                dynamics,
                tk,
                &State(*yk),
                &integrals,
                tau,
                swing,
                hinge,
            ));
        });
    }
}

impl Recorder {
    /// Ends the trajectory at the run's last state `(t, y)` (quadrature states `integrals`,
    /// motor torque `tau` there) unless the last sample is already at `t`: a run that stops
    /// between sample times still shows where it stopped.
    fn close<S: Surface<f64>>(
        &mut self,
        dynamics: &Dynamics<f64, S>,
        t: f64,
        y: &State<f64>,
        integrals: &Integrals<f64>,
        tau: f64,
    ) {
        if self.samples.last().is_some_and(|last| last.t >= t) {
            return;
        }
        let Recorder {
            samples,
            swing,
            hinge,
            ..
        } = self;
        samples.push(sample(dynamics, t, y, integrals, tau, swing, hinge));
    }
}

/// One output sample; diagnostics that cannot be evaluated there are NaN.
fn sample<S: Surface<f64>>(
    dynamics: &Dynamics<f64, S>,
    t: f64,
    state: &State<f64>,
    integrals: &Integrals<f64>,
    motor_torque: f64,
    swing: &mut Unwrap,
    hinge: &mut Unwrap,
) -> Sample {
    let nan = f64::NAN;
    let nan3 = Vector3::new(nan, nan, nan);
    let d: Option<Diagnostics<f64>> = dynamics.diagnostics(&state.0).ok();
    let (r_s, r_w, q_si, q_ps, w) = (
        state.r_s(),
        state.r_w(),
        state.q_si(),
        state.q_ps(),
        state.omega_s(),
    );
    let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
    let euler = d.map_or(nan3, |d| d.euler);
    Sample {
        t,
        r_s: arr(r_s),
        r_w: arr(r_w),
        q_si: [q_si[0], q_si[1], q_si[2], q_si[3]],
        q_ps: [q_ps[0], q_ps[1]],
        omega_s: arr(w),
        theta_dot: state.theta_dot(),
        euler_deg: [
            euler.x.to_degrees(),
            euler.y.to_degrees(),
            euler.z.to_degrees(),
        ],
        swing_deg: d.map_or(nan, |d| swing.next(d.swing_angle)).to_degrees(),
        hinge_deg: d.map_or(nan, |d| hinge.next(d.hinge_angle)).to_degrees(),
        speed: d.map_or(nan, |d| d.speed),
        energy: d.map_or(nan, |d| d.energy),
        harvested: integrals.harvested,
        dissipated: integrals.dissipated,
        wind_work: integrals.wind_work,
        motor_torque,
        motor_work: integrals.motor_work,
        normal_force: d.map_or(nan, |d| d.normal_force),
        mu_req: d.map_or(nan, |d| d.mu_required.unwrap_or(f64::INFINITY)),
        a: arr(d.map_or(nan3, |d| d.lateral_a)),
        b: arr(d.map_or(nan3, |d| d.lateral_b)),
    }
}

/// Unwraps an angle in (−π, π] into a continuous one, assuming it moves less than π between
/// samples.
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
