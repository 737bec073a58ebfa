//! A counting global allocator proves that stepping the crater run allocates nothing: 10,000
//! accepted steps (with projection, events and diagnostics) and zero heap allocations.

mod common;

use common::Crater;
use tumbleweed_runtime::{Progress, Simulation, SimulationOptions};
use tumbleweed_testkit::{allocations, Counting};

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
    let probe = allocations(|| assert_eq!(std::hint::black_box(vec![1u8; 16]).len(), 16));
    assert!(probe >= 1, "the counter missed a Vec");
    let mut energy = 0.0;
    let counted = allocations(|| {
        for _ in 0..10_000 {
            match sim.step().unwrap() {
                Progress::Stepped { .. } => {}
                Progress::Finished(f) => panic!("finished early: {f:?}"),
            }
            energy += sim.dynamics().diagnostics(&sim.state().0).unwrap().energy;
        }
    });
    assert!(energy.is_finite());
    assert_eq!(sim.stats().n_accepted, 10_000);
    assert_eq!(counted, 0, "heap allocations during 10,000 steps");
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
    let mut outcome = None;
    let counted =
        allocations(|| outcome = Some((sim.run_observed(&mut metrics), metrics.report())));
    let (finish, report) = outcome.expect("the closure ran");
    assert!(
        matches!(finish, Ok(tumbleweed_runtime::Finish::ReachedEnd { .. })),
        "{finish:?}"
    );
    assert_eq!(report.steps, sim.stats().n_accepted);
    assert!(
        report.steps > 500 && report.integrals.distance > 100.0,
        "{report:?}"
    );
    assert_eq!(counted, 0, "heap allocations in a run with metrics");
}
