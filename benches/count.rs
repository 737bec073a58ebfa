//! Instruction-count probes for `valgrind --tool=callgrind` (driven by `benches/compare.sh`):
//! each probe is a never-inlined function, so that
//! `--toggle-collect=*tw_probe_*` counts exactly what it does and nothing of the setup.
//!
//! ```text
//! count rhs crater|wavefield PASSES STATES.bin   one rhs per call of tw_probe_rhs_*,
//!                                               PASSES passes over the states in the file
//! count run crater RUNS                          RUNS whole 60 s crater runs at 1e-6
//!                                               (projection and lost-contact event on),
//!                                               one per call of tw_probe_run_crater
//! count check crater|wavefield STATES.bin REF.bin
//!                                               max relative difference of our rhs from the
//!                                               anchor's reference values on its states
//! ```
//!
//! The state files are the anchor's (`/work/shared/perf-anchor/gen/states_*.bin`, 200 × 16
//! little-endian `f64`, our state layout), so both sides count the same inputs. Without
//! arguments (as `cargo test --benches` runs it) it does one short probe of each kind.

use std::hint::black_box;

use tumbleweed::surfaces::{Crater, WaveField};
use tumbleweed_runtime::nalgebra::{SVector, Vector3};
use tumbleweed_runtime::{
    Components, Dynamics, Environment, InitialState, Rover, Simulation, SimulationOptions, Surface,
    STATE_LEN,
};

type Y = SVector<f64, STATE_LEN>;

fn dynamics<S: Surface<f64>>(surface: S) -> Dynamics<f64, S> {
    let rover = Rover::from_components(&Components::paper()).expect("Table 2 is valid");
    Dynamics::new(surface, rover, Environment::paper(1.0)).expect("the paper's environment")
}

/// One right-hand side on the crater (the unit callgrind counts).

#[inline(never)]
pub fn tw_probe_rhs_crater(d: &Dynamics<f64, Crater<f64>>, y: &Y, out: &mut Y) -> bool {
    d.rhs(y, out).is_ok()
}

/// One right-hand side on the wavefield.

#[inline(never)]
pub fn tw_probe_rhs_wavefield(d: &Dynamics<f64, WaveField<f64>>, y: &Y, out: &mut Y) -> bool {
    d.rhs(y, out).is_ok()
}

/// One whole 60 s crater run at 1e-6 with projection and the lost-contact event, as
/// `run/crater_60s_1e-6` in `benches/dynamics.rs` times it; returns the evaluation count.

#[inline(never)]
pub fn tw_probe_run_crater(
    d: &Dynamics<f64, Crater<f64>>,
    y0: &tumbleweed_runtime::State<f64>,
    opts: &SimulationOptions<f64>,
) -> (usize, usize) {
    let mut sim = Simulation::new(*d, *y0, opts).expect("starts");
    sim.run_to_end().expect("runs");
    let s = sim.stats();
    (s.n_eval, s.n_steps)
}

fn read_states(path: &str) -> Vec<Y> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    assert!(
        bytes.len() % (8 * STATE_LEN) == 0,
        "{path}: not a list of 16-double states"
    );
    bytes
        .chunks_exact(8 * STATE_LEN)
        .map(|c| {
            Y::from_fn(|i, _| f64::from_le_bytes(c[8 * i..8 * i + 8].try_into().expect("8 bytes")))
        })
        .collect()
}

fn rhs_passes<S: Surface<f64>>(
    d: &Dynamics<f64, S>,
    probe: fn(&Dynamics<f64, S>, &Y, &mut Y) -> bool,
    ys: &[Y],
    passes: usize,
) {
    let mut out = Y::zeros();
    let mut ok = 0usize;
    for _ in 0..passes {
        for y in ys {
            ok += usize::from(probe(black_box(d), black_box(y), &mut out));
            black_box(&out);
        }
    }
    println!("rhs calls {} ({} ok)", passes * ys.len(), ok);
}

fn check<S: Surface<f64>>(d: &Dynamics<f64, S>, ys: &[Y], refs: &[Y]) {
    let mut worst = 0.0_f64;
    let mut out = Y::zeros();
    for (y, r) in ys.iter().zip(refs) {
        d.rhs(y, &mut out).expect("a valid state");
        for i in 0..STATE_LEN {
            worst = worst.max((out[i] - r[i]).abs() / (1.0 + r[i].abs()));
        }
    }
    println!("max rel diff from the anchor's reference rhs: {worst:.2e}");
}

fn crater_run_setup() -> (
    Dynamics<f64, Crater<f64>>,
    tumbleweed_runtime::State<f64>,
    SimulationOptions<f64>,
) {
    let surface = Crater::<f64>::default();
    let y0 = InitialState::at_rest(-40.0, 40.0)
        .with_omega_s(Vector3::new(0.0, 7.0, 0.0))
        .build(&surface, 1.0)
        .expect("on the surface");
    (
        dynamics(surface),
        y0,
        SimulationOptions::new(1e-6, 1e-6, 60.0),
    )
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let arg = |i: usize| args.get(i).map(String::as_str);
    match (arg(0), arg(1)) {
        (Some("rhs"), Some(surf)) => {
            let passes: usize = arg(2).and_then(|s| s.parse().ok()).expect("PASSES");
            let ys = read_states(arg(3).expect("STATES.bin"));
            match surf {
                "crater" => rhs_passes(
                    &dynamics(Crater::default()),
                    tw_probe_rhs_crater,
                    &ys,
                    passes,
                ),
                "wavefield" => rhs_passes(
                    &dynamics(WaveField::default()),
                    tw_probe_rhs_wavefield,
                    &ys,
                    passes,
                ),
                other => panic!("unknown surface {other}"),
            }
        }
        (Some("run"), Some("crater")) => {
            let runs: usize = arg(2).and_then(|s| s.parse().ok()).expect("RUNS");
            let (d, y0, opts) = crater_run_setup();
            for _ in 0..runs {
                let (evals, steps) = tw_probe_run_crater(black_box(&d), black_box(&y0), &opts);
                println!("run evaluations {evals} steps {steps}");
            }
        }
        (Some("check"), Some(surf)) => {
            let ys = read_states(arg(2).expect("STATES.bin"));
            let refs = read_states(arg(3).expect("REF.bin"));
            match surf {
                "crater" => check(&dynamics(Crater::default()), &ys, &refs),
                "wavefield" => check(&dynamics(WaveField::default()), &ys, &refs),
                other => panic!("unknown surface {other}"),
            }
        }
        (None, _) => {
            // Test mode: every probe once, on states of our own.
            let (d, y0, opts) = crater_run_setup();
            let mut out = Y::zeros();
            assert!(tw_probe_rhs_crater(&d, &y0.0, &mut out));
            let w = WaveField::<f64>::default();
            let yw = InitialState::at_rest(0.0, -1.0)
                .build(&w, 1.0)
                .expect("on the surface");
            assert!(tw_probe_rhs_wavefield(&dynamics(w), &yw.0, &mut out));
            let mut short = opts;
            short.t_end = 1.0;
            let (evals, steps) = tw_probe_run_crater(&d, &y0, &short);
            assert!(evals > steps && steps > 0);
            println!("count: probes ran");
        }
        _ => panic!("usage: count rhs|run|check … (see benches/count.rs)"),
    }
}
