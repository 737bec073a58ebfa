//! The lean metrics (`tumbleweed_runtime::metrics`) on the paper's crater run: they leave the
//! steps unchanged, their quadratures and extremes agree with references taken from the dense
//! output at 1 ms, and the energy balance closes with them.

mod common;

use common::Crater;
use tumbleweed_runtime::{
    Dynamics, Metrics, Progress, Report, Simulation, SimulationOptions, State,
};

const DURATION: f64 = 60.0;

fn crater() -> (Dynamics<f64, Crater>, State<f64>, SimulationOptions<f64>) {
    let dynamics = common::dynamics(Crater, common::paper_rover::<f64>(), true);
    let y0 = common::crater_initial::<f64>().build(&Crater, 1.0).unwrap();
    (dynamics, y0, SimulationOptions::new(1e-6, 1e-6, DURATION))
}

fn with_metrics() -> (Simulation<f64, Crater>, Report<f64>) {
    let (dynamics, y0, options) = crater();
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut metrics: Metrics<f64> = sim.metrics().unwrap();
    sim.run_observed(&mut metrics).unwrap();
    (sim, metrics.report())
}

#[test]
fn metrics_leave_the_steps_unchanged() {
    let (dynamics, y0, options) = crater();
    let mut bare = Simulation::new(dynamics, y0, &options).unwrap();
    bare.run_to_end().unwrap();
    let (observed, report) = with_metrics();
    assert_eq!(bare.stats(), observed.stats());
    assert_eq!(bare.state(), observed.state(), "bit for bit");
    assert_eq!(report.steps, observed.stats().n_accepted);
}

/// The metrics take the terms at each step end from the integration's FSAL cache (the last
/// stage, or the refresh after a projection): fed instead with a fresh evaluation of the
/// terms at every step end, they give the same report, bit for bit.
#[test]
fn cached_step_end_terms_equal_fresh_evaluations() {
    let (dynamics, y0, options) = crater();
    let (observed, report) = with_metrics();
    assert!(
        observed.projections() > 0,
        "the run exercises the projection path"
    );
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut fresh = Metrics::new(&dynamics, 0.0, &y0.0, &dynamics.terms(&y0.0).unwrap());
    loop {
        let progress = sim.step().unwrap();
        let y = sim.state().0;
        let t = sim.t();
        let dense = sim.dense_output().unwrap();
        fresh.accept(&dynamics, &dense, t, &y, &dynamics.terms(&y).unwrap());
        if let Progress::Finished(_) = progress {
            break;
        }
    }
    assert_eq!(fresh.report(), report);
}

/// References from the dense output every 1 ms: composite Simpson for the integrals, the
/// largest and smallest sample for the extremes.
struct Reference {
    harvested: f64,
    dissipated: f64,
    wind_work: f64,
    distance: f64,
    max_abs_roll: f64,
    swing: (f64, f64),
    max_speed: f64,
    min_n: f64,
    max_mu: f64,
}

fn reference() -> Reference {
    let (dynamics, y0, options) = crater();
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let dt = 1e-3;
    let mut rows: Vec<[f64; 4]> = Vec::new();
    let mut r = Reference {
        harvested: 0.0,
        dissipated: 0.0,
        wind_work: 0.0,
        distance: 0.0,
        max_abs_roll: 0.0,
        swing: (f64::INFINITY, f64::NEG_INFINITY),
        max_speed: 0.0,
        min_n: f64::INFINITY,
        max_mu: 0.0,
    };
    let mut last_swing: Option<f64> = None;
    sim.run(dt, |_, s| {
        let d = dynamics.diagnostics(&s.0).unwrap();
        rows.push([
            d.power_generator,
            d.power_rolling + d.power_spin + d.power_generator,
            d.power_wind,
            d.speed,
        ]);
        r.max_abs_roll = r.max_abs_roll.max(d.euler.y.abs());
        let two_pi = std::f64::consts::TAU;
        let swing = match last_swing {
            None => d.swing_angle,
            Some(l) => d.swing_angle + ((l - d.swing_angle) / two_pi).round() * two_pi,
        };
        last_swing = Some(swing);
        r.swing = (r.swing.0.min(swing), r.swing.1.max(swing));
        r.max_speed = r.max_speed.max(d.speed);
        r.min_n = r.min_n.min(d.normal_force);
        r.max_mu = r.max_mu.max(d.mu_required.unwrap());
    })
    .unwrap();
    assert_eq!(rows.len(), 60_001);
    let simpson = |k: usize| {
        let n = rows.len() - 1;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * rows[i][k]
            })
            .sum::<f64>()
            * dt
            / 3.0
    };
    r.harvested = simpson(0);
    r.dissipated = simpson(1);
    r.wind_work = simpson(2);
    r.distance = simpson(3);
    r
}

fn close(name: &str, ours: f64, reference: f64, rel: f64) {
    let err = (ours - reference).abs() / reference.abs();
    eprintln!("{name:12} metrics {ours:.9}  reference {reference:.9}  relative {err:.1e}");
    assert!(
        err <= rel,
        "{name}: {ours} vs {reference} ({err:.1e} > {rel:.0e})"
    );
}

#[test]
fn quadratures_and_extremes_match_a_fine_dense_reference() {
    let (_, m) = with_metrics();
    let r = reference();
    // Both sides integrate the same interpolant; what differs is the quadrature (Lobatto per
    // step against Simpson at 1 ms, each far below 1e-9) and the integrands between step ends
    // (the state-only formulas here against the model's own terms there), which differ by the
    // interpolated state's distance from the constraint manifold.
    let i = &m.integrals;
    close("harvested", i.harvested, r.harvested, 1e-7);
    close("dissipated", i.dissipated, r.dissipated, 1e-7);
    close("distance", i.distance, r.distance, 1e-7);
    // The wind work is a small difference of large terms (−1.5 J here): an absolute bound.
    assert!(
        (i.wind_work - r.wind_work).abs() < 1e-5,
        "{} vs {}",
        i.wind_work,
        r.wind_work
    );
    // Sampling at 1 ms misses a peak by at most ½ (ω Δt/2)² of its amplitude, ω ≲ 10 rad/s:
    // ≈ 1e-5. The metrics find peaks between nodes at the cubic's extremum instead.
    close("max |roll|", m.max_abs_roll, r.max_abs_roll, 2e-5);
    close("swing min", m.swing_min, r.swing.0, 2e-5);
    close("swing max", m.swing_max, r.swing.1, 2e-5);
    close("max speed", m.max_speed, r.max_speed, 2e-5);
    close("min N", m.min_normal_force, r.min_n, 2e-5);
    close("max mu", m.max_mu_req, r.max_mu, 2e-5);
    // And they are never less extreme than the samples by more than that.
    assert!(m.max_abs_roll >= r.max_abs_roll * (1.0 - 2e-5));
}

#[test]
fn the_energy_balance_closes_with_the_quadratures() {
    let (_, m) = with_metrics();
    let i = &m.integrals;
    assert!(m.final_energy.is_finite() && i.harvested > 500.0);
    // E(t) + dissipated − wind work − E(0), at every step end: the integrator's error only
    // (SPEC 7; the trajectory test of the same run measures 0.037 J from samples at 0.05 s).
    let relative = m.energy_balance_residual / m.initial_energy.abs();
    eprintln!(
        "energy balance residual {:.3e} J, relative {relative:.2e}",
        m.energy_balance_residual
    );
    assert!(relative < 1e-4, "{relative}");
    let end = m.final_energy + i.dissipated - i.wind_work - i.motor_work - m.initial_energy;
    assert!(end.abs() <= m.energy_balance_residual);
}

#[test]
fn metrics_work_in_single_precision() {
    let dynamics = common::dynamics(Crater, common::paper_rover::<f32>(), true);
    let y0 = common::crater_initial::<f32>().build(&Crater, 1.0).unwrap();
    let options = SimulationOptions::new(1e-4f32, 1e-4, 20.0);
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut metrics: Metrics<f32> = sim.metrics().unwrap();
    sim.run_observed(&mut metrics).unwrap();
    let m32 = metrics.report();
    // f64 at the same tolerances: what differs is the precision alone.
    let (dynamics, y0, _) = crater();
    let options = SimulationOptions::new(1e-4, 1e-4, 20.0);
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut metrics = sim.metrics().unwrap();
    sim.run_observed(&mut metrics).unwrap();
    let m64 = metrics.report();
    let rel = |a: f32, b: f64| (a as f64 - b).abs() / b.abs();
    let (h32, h64) = (m32.integrals.harvested, m64.integrals.harvested);
    let (d32, d64) = (m32.integrals.distance, m64.integrals.distance);
    eprintln!("f32 / f64: harvested {h32} / {h64}, distance {d32} / {d64}");
    assert!(rel(h32, h64) < 1e-5, "{h32} vs {h64}");
    assert!(rel(d32, d64) < 1e-5, "{d32} vs {d64}");
}
