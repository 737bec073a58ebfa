//! A counting global allocator proves that stepping the crater run allocates nothing: 10,000
//! accepted steps (with projection, events and diagnostics) and zero heap allocations.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::Crater;
use tumbleweed_runtime::{Progress, Simulation, SimulationOptions};

struct Counting;

thread_local! {
    /// Allocations counted in this thread (each test counts its own, so tests running in
    /// parallel cannot see each other's).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Counting is on only in the thread under test: the test harness's own threads may
    /// allocate meanwhile (output capture, timers).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards to the system allocator unchanged and only counts.
#[allow(unsafe_code)] // reason: a global allocator cannot be written without `unsafe`
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let dynamics = common::dynamics(Crater, common::paper_rover::<f64>(), true);
    let y0 = common::crater_initial::<f64>().build(&Crater, 1.0).unwrap();
    // Tight tolerances so that 10,000 steps stay inside a long run; the rest criterion and a
    // region are on so that every event function is evaluated.
    let mut options = SimulationOptions::new(1e-12, 1e-12, 1e6);
    options.rest = Some(tumbleweed_runtime::RestCriterion {
        speed: 1e-9,
        hold: 5.0,
    });
    options.region = Some(tumbleweed_runtime::Region {
        x_min: -100.0,
        x_max: 100.0,
        y_min: -100.0,
        y_max: 100.0,
    });
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    // The counter itself works: a Vec in the counted region is seen.
    COUNTING.with(|c| c.set(true));
    let probe = std::hint::black_box(vec![1u8; 16]);
    COUNTING.with(|c| c.set(false));
    assert!(ALLOCATIONS.with(Cell::get) >= 1 && probe.len() == 16);
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let mut energy = 0.0;
    for _ in 0..10_000 {
        match sim.step().unwrap() {
            Progress::Stepped { .. } => {}
            Progress::Finished(f) => panic!("finished early: {f:?}"),
        }
        energy += sim.dynamics().diagnostics(&sim.state().0).unwrap().energy;
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.with(Cell::get);
    assert!(energy.is_finite());
    assert_eq!(sim.stats().n_accepted, 10_000);
    assert_eq!(after - before, 0, "heap allocations during 10,000 steps");
}

#[test]
fn the_lean_metrics_allocate_nothing() {
    // The crater run as `simulate` integrates it, with every metric fed from every step
    // (quadratures, extremes and their refinement through the dense output, N and μ_req),
    // to its end at 60 s.
    let dynamics = common::dynamics(Crater, common::paper_rover::<f64>(), true);
    let y0 = common::crater_initial::<f64>().build(&Crater, 1.0).unwrap();
    let mut options = SimulationOptions::new(1e-6, 1e-6, 60.0);
    options.rest = Some(tumbleweed_runtime::RestCriterion {
        speed: 1e-9,
        hold: 5.0,
    });
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut metrics = sim.metrics().unwrap();
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let finish = sim.run_observed(&mut metrics);
    let report = metrics.report();
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.with(Cell::get);
    assert!(
        matches!(finish, Ok(tumbleweed_runtime::Finish::ReachedEnd { .. })),
        "{finish:?}"
    );
    assert_eq!(report.steps, sim.stats().n_accepted);
    assert!(
        report.steps > 500 && report.integrals.distance > 100.0,
        "{report:?}"
    );
    assert_eq!(after - before, 0, "heap allocations in a run with metrics");
}
