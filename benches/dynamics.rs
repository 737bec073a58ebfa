//! The rover dynamics on the generated surfaces (`tumbleweed::surfaces`): ns per evaluation of
//! the right-hand side of Eq. 28 on the crater and the wavefield, and the whole 60 s crater
//! scenario of SPEC section 7 at rtol = atol = 1e-6 (Dormand–Prince with projection and the
//! lost-contact event, as the command line runs it), bare and with the lean metrics.
//!
//! Run: `cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 3`
//! (figures in BENCHMARKS.md, section "Dynamics"). Besides criterion's statistics each case
//! prints the best of many batches, which is what an idle core does when the machine is
//! shared.

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use tumbleweed::surfaces::{Crater, WaveField};
use tumbleweed_runtime::nalgebra::{SVector, Vector3};
use tumbleweed_runtime::{
    Components, Dynamics, Environment, InitialState, Rover, Simulation, SimulationOptions, State,
    Surface, STATE_LEN,
};

/// Consecutive states of the paper's run on `surface`, one every 0.05 s from `t0`, so that
/// the timed evaluations see realistic, varying inputs.
fn states<S: Surface<f64> + Copy>(
    surface: S,
    initial: InitialState<f64>,
    t0: f64,
) -> (Dynamics<f64, S>, Vec<SVector<f64, STATE_LEN>>) {
    let rover = Rover::from_components(&Components::paper()).expect("Table 2 is valid");
    let dynamics = Dynamics::new(surface, rover, Environment::paper(1.0)).expect("valid");
    let y0 = initial.build(&surface, 1.0).expect("on the surface");
    let mut sim = Simulation::new(dynamics, y0, &SimulationOptions::new(1e-8, 1e-8, t0 + 3.2))
        .expect("starts");
    let mut out = Vec::new();
    sim.run(0.05, |t, s: &State<f64>| {
        if t >= t0 {
            out.push(s.0);
        }
    })
    .expect("runs");
    (dynamics, out)
}

fn rhs<S: Surface<f64> + Copy>(
    c: &mut Criterion,
    name: &str,
    surface: S,
    initial: InitialState<f64>,
    t0: f64,
) {
    let (dynamics, ys) = states(surface, initial, t0);
    let n = ys.len();
    let mut dydt = SVector::zeros();
    let batch = 20_000;
    let best = (0..200)
        .map(|_| {
            let start = Instant::now();
            for i in 0..batch {
                dynamics
                    .rhs(black_box(&ys[i % n]), &mut dydt)
                    .expect("valid state");
                black_box(&dydt);
            }
            start.elapsed().as_secs_f64() / batch as f64
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "{name}: best of 200 batches of {batch}: {:.1} ns per evaluation",
        best * 1e9
    );
    c.bench_function(name, |b| {
        let mut dydt = SVector::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % n;
            dynamics
                .rhs(black_box(&ys[i]), &mut dydt)
                .expect("valid state");
            black_box(&dydt);
        })
    });
}

fn crater_initial() -> InitialState<f64> {
    InitialState::at_rest(-40.0, 40.0).with_omega_s(Vector3::new(0.0, 7.0, 0.0))
}

fn benches(c: &mut Criterion) {
    // Crater from its start (rolling in), wavefield from 8 s (in the wave field).
    rhs(c, "rhs/crater", Crater::default(), crater_initial(), 0.0);
    rhs(
        c,
        "rhs/wavefield",
        WaveField::default(),
        InitialState::at_rest(0.0, -1.0),
        8.0,
    );

    let surface = Crater::<f64>::default();
    let rover = Rover::from_components(&Components::paper()).expect("Table 2 is valid");
    let dynamics = Dynamics::new(surface, rover, Environment::paper(1.0)).expect("valid");
    let y0 = crater_initial()
        .build(&surface, 1.0)
        .expect("on the surface");
    let options = SimulationOptions::new(1e-6, 1e-6, 60.0);
    let mut plain = options;
    plain.lost_contact = false;
    plain.projection = false;
    for (name, opts) in [
        ("run/crater_60s_1e-6", options),
        ("run/crater_60s_1e-6_no_events_no_projection", plain),
    ] {
        let mut probe = Simulation::new(dynamics, y0, &opts).expect("starts");
        probe.run_to_end().expect("runs");
        let s = probe.stats();
        println!(
            "{name}: {} steps ({} accepted, {} rejected), {} evaluations ({} after projections), {} event evaluations",
            s.n_steps, s.n_accepted, s.n_rejected, s.n_eval, s.n_refresh, s.n_event_eval
        );
        let best = (0..300)
            .map(|_| {
                let start = Instant::now();
                let mut sim = Simulation::new(dynamics, black_box(y0), &opts).expect("starts");
                black_box(sim.run_to_end().expect("runs"));
                start.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        println!("{name}: best of 300 runs: {:.3} ms", best * 1e3);
        c.bench_function(name, |b| {
            b.iter(|| {
                let mut sim = Simulation::new(dynamics, black_box(y0), &opts).expect("starts");
                black_box(sim.run_to_end().expect("runs"));
            })
        });
    }
    lean_runs(c, dynamics, y0, options);
}

/// The same crater run with every summary metric computed inside it (issue 7's lean path):
/// `Simulation::run_observed` with `Metrics` (the same options as `run/crater_60s_1e-6`), and
/// `tumbleweed::run::run_lean` from the built-in `crater` scenario (what a study runs per
/// point: its options add the at-rest event, and it builds the `RunMetrics` row). Prints the
/// best-of-300 ratios to the bare run, measured here side by side.
fn lean_runs(
    c: &mut Criterion,
    dynamics: Dynamics<f64, Crater<f64>>,
    y0: State<f64>,
    options: SimulationOptions<f64>,
) {
    let loaded = tumbleweed::scenario::load("crater", &[]).expect("built-in");
    let scenario = tumbleweed::scenario::resolve(&loaded).expect("valid");
    let bare = || {
        let mut sim = Simulation::new(dynamics, black_box(y0), &options).expect("starts");
        black_box(sim.run_to_end().expect("runs"));
    };
    let metrics = || {
        let mut sim = Simulation::new(dynamics, black_box(y0), &options).expect("starts");
        let mut m = sim.metrics().expect("starts");
        black_box(sim.run_observed(&mut m).expect("runs"));
        black_box(m.report());
    };
    let lean = || {
        black_box(tumbleweed::run::run_lean(
            dynamics,
            black_box(y0),
            &scenario,
        ));
    };
    let best = |f: &dyn Fn()| {
        (0..300)
            .map(|_| {
                let start = Instant::now();
                f();
                start.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    // Interleaved, so that a change in the machine's load hits all three alike.
    let (mut b, mut m, mut l) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        b = b.min(best(&bare));
        m = m.min(best(&metrics));
        l = l.min(best(&lean));
    }
    println!(
        "crater 60 s, best of 900 runs: bare {:.3} ms, with metrics {:.3} ms ({:.3}x), run_lean {:.3} ms ({:.3}x)",
        b * 1e3,
        m * 1e3,
        m / b,
        l * 1e3,
        l / b
    );
    c.bench_function("run/crater_60s_1e-6_metrics", |bench| bench.iter(metrics));
    c.bench_function("run/crater_60s_1e-6_run_lean", |bench| bench.iter(lean));
}

criterion_group!(dynamics, benches);
criterion_main!(dynamics);
