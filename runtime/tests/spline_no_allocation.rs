//! A counting global allocator (per thread, like `no_allocation.rs`) proves that the terrain
//! spline's hot path allocates nothing: `h`, `∇h` and the Hessian at 100,000 points (inside,
//! on the non-uniform end spans, and off the grid), the terrain model's `eval`/`value`, and
//! 2,000 integration steps of the paper's rover on a sampled crater.

mod common;

use tumbleweed_testkit::{allocations, Counting};

use common::{Crater, Rng};
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, HeightField};
use tumbleweed_runtime::{InitialState, Progress, Simulation, SimulationOptions, Surface};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The crater of SPEC 7 sampled at 1 m over [−120, 120]², its centre at (120, 120).
fn crater_model() -> HeightField<f64, Vec<f64>> {
    let (nx, ny) = (241, 241);
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| Crater::height((k % nx) as f64 - 120.0, (k / nx) as f64 - 120.0))
        .collect();
    fit_in_place(&mut c, nx, ny);
    HeightField::new(BicubicSpline::new(nx, ny, 1.0, 1.0, c).unwrap(), 1.0)
}

#[test]
fn the_counter_sees_an_allocation() {
    let n = allocations(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert!(n >= 1);
}

#[test]
fn spline_evaluation_allocates_nothing() {
    let terrain = crater_model();
    let spline = terrain.spline();
    let mut rng = Rng(0x5eed);
    // Inside, near the ends (the Cox–de Boor spans), and a little off the grid.
    let points: Vec<(f64, f64)> = (0..100_000)
        .map(|k| match k % 4 {
            0 => (rng.uniform(0.0, 3.0), rng.uniform(0.0, 240.0)),
            1 => (rng.uniform(237.0, 240.0), rng.uniform(237.0, 240.0)),
            2 => (rng.uniform(-2.0, 242.0), rng.uniform(-2.0, 242.0)),
            _ => (rng.uniform(0.0, 240.0), rng.uniform(0.0, 240.0)),
        })
        .collect();
    let mut sum = 0.0;
    let n = allocations(|| {
        for &(x, y) in &points {
            let e = spline.eval(x, y);
            sum += e.h + e.hx + e.hy + e.hxx + e.hxy + e.hyy + spline.value(x, y);
            let p = Vector3::new(x, y, 0.5);
            let s = terrain.eval(&p);
            sum += s.f + s.grad.x + s.hessian[(1, 1)] + terrain.value(&p);
        }
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "allocations during 100,000 spline evaluations");
}

#[test]
fn steps_on_a_terrain_model_allocate_nothing() {
    let terrain = crater_model();
    let surface = &terrain;
    let dynamics = common::dynamics(surface, common::paper_rover::<f64>(), true);
    let initial =
        InitialState::at_rest(80.0, 160.0).with_omega_s(common::crater_initial::<f64>().omega_s);
    let y0 = initial.build(&surface, 1.0).unwrap();
    let options = SimulationOptions::new(1e-10, 1e-10, 1e6);
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let n = allocations(|| {
        for _ in 0..2_000 {
            match sim.step().unwrap() {
                Progress::Stepped { .. } => {}
                Progress::Finished(f) => panic!("finished early: {f:?}"),
            }
        }
    });
    assert_eq!(sim.stats().n_accepted, 2_000);
    assert_eq!(
        n, 0,
        "heap allocations during 2,000 steps on a terrain model"
    );
}
