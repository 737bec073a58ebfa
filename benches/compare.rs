//! The crate's side of `benches/compare.sh` (this crate against the CasADi/SymPy C anchor in
//! `../shared/perf-anchor`, side by side): instruction-count probes for
//! `valgrind --tool=callgrind` and best-of-short-batches timings, on the anchor's own inputs.
//!
//! Each probe is a never-inlined function, so `--toggle-collect='*tw_probe_NAME*'` counts
//! exactly one call of it and nothing of the setup:
//!
//! ```text
//! compare kernel crater|wavefield CALLS          CALLS surface evaluations (f, ∇f, H, as
//!                                               the right-hand side makes them: prepared)
//! compare rhs crater|wavefield PASSES STATES.bin  PASSES passes over the states in the file
//! compare trial crater|wavefield PASSES STATES.bin  the same with `Dynamics::rhs_trial`
//!                                               (a trial stage: no curvature margin)
//! compare run RUNS                              RUNS whole 60 s crater runs at 1e-6
//!                                               (projection and lost-contact event on)
//! compare metrics RUNS                          the same runs with the lean metrics
//!                                               (`Simulation::run_observed`)
//! compare final                                 the 60 s run's end state, counts and
//!                                               residuals as hex bits, and the metrics
//!                                               run's report (a change that keeps the
//!                                               numbers prints the same lines)
//! compare time rhs crater|wavefield STATES.bin   best and median ns per rhs over batches
//! compare time trial crater|wavefield STATES.bin the same for `Dynamics::rhs_trial`
//! compare time kernel crater|wavefield           best and median ns per surface evaluation
//! compare time chain crater STATES.bin           best ns per evaluation in chains of six
//!                                               (five trial stages and one with the margin,
//!                                               each input the last one moved by 1e-9 of its
//!                                               derivative, as `compare-chain.c` times the
//!                                               anchor)
//! compare time run|metrics [RUNS]               best, median and mean ms per run of RUNS
//!                                               (101) runs, bare or with the lean
//!                                               metrics, and its counts
//! compare check crater|wavefield STATES.bin REF.bin
//!                                               max relative difference of our rhs from the
//!                                               anchor's reference values on its states
//! ```
//!
//! The state files are the anchor's (`gen/states_*.bin`: 200 × 16 little-endian `f64` in our
//! state layout), so both sides evaluate the same states. Without arguments (as
//! `cargo test --benches` runs it) every probe runs once.

use std::hint::black_box;
use std::time::Instant;

use tumbleweed::surfaces::{Crater, WaveField};
use tumbleweed_runtime::nalgebra::{SVector, Vector3};
use tumbleweed_runtime::{
    Components, Dynamics, Environment, InitialState, Prepared, Rover, Simulation,
    SimulationOptions, State, Surface, SurfaceEval, STATE_LEN,
};

type Y = SVector<f64, STATE_LEN>;
type CraterProbe = fn(&Dynamics<f64, Crater<f64>>, &Y, &mut Y) -> bool;
type WaveProbe = fn(&Dynamics<f64, WaveField<f64>>, &Y, &mut Y) -> bool;

fn dynamics<S: Surface<f64>>(surface: S) -> Dynamics<f64, S> {
    let rover = Rover::from_components(&Components::paper()).expect("Table 2 is valid");
    Dynamics::new(surface, rover, Environment::paper(1.0)).expect("the paper's environment")
}

/// One right-hand side on the crater.
#[inline(never)]
pub fn tw_probe_rhs_crater(d: &Dynamics<f64, Crater<f64>>, y: &Y, out: &mut Y) -> bool {
    d.rhs(y, out).is_ok()
}

/// One right-hand side on the wavefield.
#[inline(never)]
pub fn tw_probe_rhs_wavefield(d: &Dynamics<f64, WaveField<f64>>, y: &Y, out: &mut Y) -> bool {
    d.rhs(y, out).is_ok()
}

/// One trial-stage right-hand side on the crater (no curvature margin).
#[inline(never)]
pub fn tw_probe_trial_crater(d: &Dynamics<f64, Crater<f64>>, y: &Y, out: &mut Y) -> bool {
    d.rhs_trial(y, out).is_ok()
}

/// One trial-stage right-hand side on the wavefield.
#[inline(never)]
pub fn tw_probe_trial_wavefield(d: &Dynamics<f64, WaveField<f64>>, y: &Y, out: &mut Y) -> bool {
    d.rhs_trial(y, out).is_ok()
}

/// The ten distinct outputs of a kernel (f, ∇f, the six entries of H) summed as the anchor's
/// harness sums them (`harness_surface.c`, `ACC`: a pairwise tree), so both sides count and
/// time the same work around the kernel.
#[inline(always)]
fn outputs_sum(e: &SurfaceEval<f64>) -> f64 {
    let (g, h) = (&e.grad, &e.hessian);
    ((e.f + g.x) + (g.y + g.z))
        + ((h[(0, 0)] + h[(0, 1)]) + (h[(0, 2)] + h[(1, 1)]))
        + (h[(1, 2)] + h[(2, 2)])
}

/// One evaluation of the crater's kernel (f, ∇f, H) as the right-hand side makes it, with
/// its parameter-only values prepared once (`Surface::eval_prepared`; the anchor's kernels
/// have the parameters folded in as literals); returns a sum so nothing is dropped.
#[inline(never)]
pub fn tw_probe_kernel_crater(s: &Crater<f64>, pre: &Prepared<f64>, p: &Vector3<f64>) -> f64 {
    outputs_sum(&s.eval_prepared(pre, p))
}

/// One evaluation of the wavefield's kernel.
#[inline(never)]
pub fn tw_probe_kernel_wavefield(s: &WaveField<f64>, pre: &Prepared<f64>, p: &Vector3<f64>) -> f64 {
    outputs_sum(&s.eval_prepared(pre, p))
}

/// One whole 60 s crater run at 1e-6 with projection and the lost-contact event, as
/// `run/crater_60s_1e-6` in `benches/dynamics.rs` times it; returns (evaluations, steps).
#[inline(never)]
pub fn tw_probe_run_crater(
    d: &Dynamics<f64, Crater<f64>>,
    y0: &State<f64>,
    opts: &SimulationOptions<f64>,
) -> (usize, usize) {
    let mut sim = Simulation::new(*d, *y0, opts).expect("starts");
    sim.run_to_end().expect("runs");
    let s = sim.stats();
    (s.n_eval, s.n_steps)
}

/// The same run with every lean metric computed inside it (`Simulation::run_observed`, as
/// `run/crater_60s_1e-6_metrics` in `benches/dynamics.rs`); returns (evaluations, steps).
#[inline(never)]
pub fn tw_probe_metrics_crater(
    d: &Dynamics<f64, Crater<f64>>,
    y0: &State<f64>,
    opts: &SimulationOptions<f64>,
) -> (usize, usize) {
    let mut sim = Simulation::new(*d, *y0, opts).expect("starts");
    let mut metrics = sim.metrics().expect("starts");
    sim.run_observed(&mut metrics).expect("runs");
    black_box(metrics.report());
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

/// Seeded points on each surface in the anchor's boxes (`harness_surface.c`: crater x, y in
/// [−60, 60], wavefield x in [−5, 110], y in [−10, 10]), for the kernel probes. Both surfaces
/// are height fields `f = z − h(x, y)`, so the point on them is `z = −f(x, y, 0)`.
fn points<S: Surface<f64>>(surface: &S, name: &str) -> Vec<Vector3<f64>> {
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut urand = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    };
    let (x0, dx, y0, dy) = match name {
        "crater" => (-60.0, 120.0, -60.0, 120.0),
        _ => (-5.0, 115.0, -10.0, 20.0),
    };
    (0..256)
        .map(|_| {
            let (x, y) = (x0 + dx * urand(), y0 + dy * urand());
            Vector3::new(x, y, -surface.value(&Vector3::new(x, y, 0.0)))
        })
        .collect()
}

fn crater_run_setup() -> (
    Dynamics<f64, Crater<f64>>,
    State<f64>,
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

/// Best and median of `reps` timings of `batch` (seconds per unit).
fn best_median(reps: usize, mut batch: impl FnMut() -> f64) -> (f64, f64) {
    let mut t: Vec<f64> = (0..reps).map(|_| batch()).collect();
    t.sort_by(f64::total_cmp);
    (t[0], t[reps / 2])
}

fn time_rhs<S: Surface<f64>>(
    name: &str,
    d: &Dynamics<f64, S>,
    probe: fn(&Dynamics<f64, S>, &Y, &mut Y) -> bool,
    ys: &[Y],
) {
    // Batches of 5 passes over the 200 states, as `bench_rhs 5 …` times the anchor.
    let mut out = Y::zeros();
    let (best, median) = best_median(400, || {
        let start = Instant::now();
        for _ in 0..5 {
            for y in ys {
                probe(black_box(d), black_box(y), &mut out);
                black_box(&out);
            }
        }
        start.elapsed().as_secs_f64() / (5 * ys.len()) as f64
    });
    println!(
        "time {name} best_ns {:.1} median_ns {:.1}",
        best * 1e9,
        median * 1e9
    );
}

/// Evaluations as a step makes them: from each state, five trial stages and one with the
/// margin, each input the previous one moved by `1e-9` of its derivative, so no call overlaps
/// the last (`benches/compare-chain.c` times the anchor's right-hand side the same way).
fn time_chain(d: &Dynamics<f64, Crater<f64>>, ys: &[Y]) {
    let mut out = Y::zeros();
    let mut sink = 0.0;
    let (best, _) = best_median(400, || {
        let start = Instant::now();
        for y0 in ys {
            let mut y = *y0;
            for k in 0..6 {
                if k < 5 {
                    tw_probe_trial_crater(black_box(d), &y, &mut out);
                } else {
                    tw_probe_rhs_crater(black_box(d), &y, &mut out);
                }
                y += out * 1e-9;
            }
            sink += y[0];
        }
        start.elapsed().as_secs_f64() / (6 * ys.len()) as f64
    });
    println!(
        "time chain_crater best_ns {:.1} (sum {sink:.6e})",
        best * 1e9
    );
}

type KernelProbe<S> = fn(&S, &Prepared<f64>, &Vector3<f64>) -> f64;

fn time_kernel<S: Surface<f64>>(name: &str, s: &S, probe: KernelProbe<S>) {
    let ps = points(s, name);
    let pre = s.prepare();
    let mut acc = 0.0;
    let (best, median) = best_median(400, || {
        let start = Instant::now();
        for _ in 0..20 {
            for p in &ps {
                acc += probe(black_box(s), black_box(&pre), black_box(p));
            }
        }
        start.elapsed().as_secs_f64() / (20 * ps.len()) as f64
    });
    black_box(acc);
    println!(
        "time kernel_{name} best_ns {:.2} median_ns {:.2}",
        best * 1e9,
        median * 1e9
    );
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let arg = |i: usize| args.get(i).map(String::as_str);
    let num = |i: usize| -> usize {
        arg(i)
            .and_then(|s| s.parse().ok())
            .expect("a count argument")
    };
    let crater = Crater::<f64>::default();
    let wave = WaveField::<f64>::default();
    match (arg(0), arg(1), arg(2)) {
        (Some("kernel"), Some(surf), _) => {
            let (n, mut acc) = (num(2), 0.0);
            let ps = match surf {
                "crater" => points(&crater, surf),
                _ => points(&wave, surf),
            };
            let (pc, pw) = (crater.prepare(), wave.prepare());
            for i in 0..n {
                let p = black_box(&ps[i % ps.len()]);
                acc += match surf {
                    "crater" => tw_probe_kernel_crater(&crater, &pc, p),
                    _ => tw_probe_kernel_wavefield(&wave, &pw, p),
                };
            }
            println!("kernel calls {n} (sum {acc:.3e})");
        }
        (Some(which @ ("rhs" | "trial")), Some(surf), _) => {
            let passes = num(2);
            let ys = read_states(arg(3).expect("STATES.bin"));
            let mut out = Y::zeros();
            let (dc, dw) = (dynamics(crater), dynamics(wave));
            let (pc, pw) = match which {
                "rhs" => (
                    tw_probe_rhs_crater as CraterProbe,
                    tw_probe_rhs_wavefield as WaveProbe,
                ),
                _ => (
                    tw_probe_trial_crater as CraterProbe,
                    tw_probe_trial_wavefield as WaveProbe,
                ),
            };
            let mut ok = 0usize;
            for _ in 0..passes {
                for y in &ys {
                    ok += usize::from(match surf {
                        "crater" => pc(black_box(&dc), black_box(y), &mut out),
                        _ => pw(black_box(&dw), black_box(y), &mut out),
                    });
                    black_box(&out);
                }
            }
            println!("{which} calls {} ({ok} ok)", passes * ys.len());
        }
        (Some("run"), _, _) => {
            let runs = num(1);
            let (d, y0, opts) = crater_run_setup();
            for _ in 0..runs {
                let (evals, steps) = tw_probe_run_crater(black_box(&d), black_box(&y0), &opts);
                println!("run evaluations {evals} steps {steps}");
            }
        }
        (Some("final"), _, _) => {
            // The run's end, bit for bit (to check that a change keeps the numbers): the final
            // time and state as hex bits, the counts, the largest residuals, the projections,
            // and the metrics run's report and final state.
            let (d, y0, opts) = crater_run_setup();
            let mut sim = Simulation::new(d, y0, &opts).expect("starts");
            let finish = sim.run_to_end().expect("runs");
            let bits = |x: f64| format!("{:016x}", x.to_bits());
            println!("final {finish:?} t {}", bits(sim.t()));
            let y: Vec<String> = sim.state().0.iter().map(|&v| bits(v)).collect();
            println!("final y {}", y.join(" "));
            println!("final stats {:?}", sim.stats());
            let r = sim.max_residuals();
            println!(
                "final residuals {} {} {} projections {}",
                bits(r.quaternion),
                bits(r.surface),
                bits(r.offset),
                sim.projections()
            );
            let mut sim = Simulation::new(d, y0, &opts).expect("starts");
            let mut metrics = sim.metrics().expect("starts");
            sim.run_observed(&mut metrics).expect("runs");
            let y: Vec<String> = sim.state().0.iter().map(|&v| bits(v)).collect();
            println!("final metrics y {}", y.join(" "));
            println!("final metrics {:?}", metrics.report());
        }
        (Some("metrics"), _, _) => {
            let runs = num(1);
            let (d, y0, opts) = crater_run_setup();
            for _ in 0..runs {
                let (evals, steps) = tw_probe_metrics_crater(black_box(&d), black_box(&y0), &opts);
                println!("metrics run evaluations {evals} steps {steps}");
            }
        }
        (Some("time"), Some(which @ ("rhs" | "trial")), Some(surf)) => {
            let ys = read_states(arg(3).expect("STATES.bin"));
            let name = format!("{which}_{surf}");
            match (which, surf) {
                ("rhs", "crater") => time_rhs(&name, &dynamics(crater), tw_probe_rhs_crater, &ys),
                ("rhs", _) => time_rhs(&name, &dynamics(wave), tw_probe_rhs_wavefield, &ys),
                (_, "crater") => time_rhs(&name, &dynamics(crater), tw_probe_trial_crater, &ys),
                _ => time_rhs(&name, &dynamics(wave), tw_probe_trial_wavefield, &ys),
            }
        }
        (Some("time"), Some("chain"), _) => {
            let ys = read_states(arg(3).expect("STATES.bin"));
            time_chain(&dynamics(crater), &ys);
        }
        (Some("time"), Some("kernel"), Some(surf)) => match surf {
            "crater" => time_kernel(surf, &crater, tw_probe_kernel_crater),
            _ => time_kernel(surf, &wave, tw_probe_kernel_wavefield),
        },
        (Some("time"), Some(which @ ("run" | "metrics")), _) => {
            let (d, y0, opts) = crater_run_setup();
            let probe = match which {
                "run" => tw_probe_run_crater,
                _ => tw_probe_metrics_crater,
            };
            let reps = arg(2).and_then(|s| s.parse().ok()).unwrap_or(101).max(1);
            let mut counts = (0, 0);
            let mut total = 0.0;
            let (best, median) = best_median(reps, || {
                let start = Instant::now();
                counts = probe(black_box(&d), black_box(&y0), &opts);
                let t = start.elapsed().as_secs_f64();
                total += t;
                t
            });
            println!(
                "time {which} best_ms {:.4} median_ms {:.4} evaluations {} steps {} mean_ms {:.4} runs {reps}",
                best * 1e3,
                median * 1e3,
                counts.0,
                counts.1,
                total / reps as f64 * 1e3
            );
        }
        (Some("check"), Some(surf), _) => {
            let ys = read_states(arg(2).expect("STATES.bin"));
            let refs = read_states(arg(3).expect("REF.bin"));
            let mut worst = 0.0_f64;
            let mut out = Y::zeros();
            let (dc, dw) = (dynamics(crater), dynamics(wave));
            for (y, r) in ys.iter().zip(&refs) {
                match surf {
                    "crater" => dc.rhs(y, &mut out),
                    _ => dw.rhs(y, &mut out),
                }
                .expect("a valid state");
                for i in 0..STATE_LEN {
                    worst = worst.max((out[i] - r[i]).abs() / (1.0 + r[i].abs()));
                }
            }
            println!("check rhs_{surf} max_rel_diff {worst:.2e}");
        }
        (None, _, _) => {
            // Test mode: every probe once, on states of our own.
            let (d, y0, opts) = crater_run_setup();
            let mut out = Y::zeros();
            assert!(tw_probe_rhs_crater(&d, &y0.0, &mut out));
            let yw = InitialState::at_rest(0.0, -1.0)
                .build(&wave, 1.0)
                .expect("on the surface");
            assert!(tw_probe_rhs_wavefield(&dynamics(wave), &yw.0, &mut out));
            assert!(tw_probe_trial_crater(&d, &y0.0, &mut out));
            assert!(tw_probe_trial_wavefield(&dynamics(wave), &yw.0, &mut out));
            assert!(tw_probe_kernel_crater(&crater, &crater.prepare(), &y0.r_w()).is_finite());
            assert!(tw_probe_kernel_wavefield(&wave, &wave.prepare(), &yw.r_w()).is_finite());
            let mut short = opts;
            short.t_end = 1.0;
            let (evals, steps) = tw_probe_run_crater(&d, &y0, &short);
            assert!(evals > steps && steps > 0);
            assert_eq!(tw_probe_metrics_crater(&d, &y0, &short), (evals, steps));
            println!("compare: every probe ran");
        }
        _ => panic!("usage: compare kernel|rhs|run|time|check … (see benches/compare.rs)"),
    }
}
