//! A counting global allocator proves that stepping allocates nothing: 10 000 Dopri5 steps
//! with events, dense output and sampling, and 10 000 RK4 steps.
//!
//! Only allocations made by the test's own thread while counting is switched on are counted,
//! so the test harness's threads do not interfere.

mod integrator_common;

use core::convert::Infallible;

use integrator_common::*;
use tumbleweed_runtime::integrate::{
    Direction, Dopri5, EventSet, EventSpec, Options, Rk4, Sampler, StopReason,
};
use tumbleweed_runtime::nalgebra::{Vector2, Vector4};
use tumbleweed_testkit::{counted, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Crossings of the x axis by the Arenstorf orbit (reported) — events on a real problem.
#[derive(Debug)]
struct AxisCrossings(usize);

impl EventSet<f64, Arenstorf, 4, 1> for AxisCrossings {
    fn spec(&self, _: usize) -> EventSpec {
        EventSpec::report(Direction::Either)
    }
    fn value(
        &mut self,
        _: &Arenstorf,
        _: usize,
        _: f64,
        y: &Vector4<f64>,
    ) -> Result<f64, Infallible> {
        Ok(y[1])
    }
}

#[test]
fn stepping_does_not_allocate() {
    // The counter works: a Vec allocates.
    let (_, n) = counted(|| std::hint::black_box(vec![1u8; 16]));
    assert!(n >= 1);

    // One Arenstorf orbit with events and sampling; h_max forces more than 10 000 steps.
    let t_end = ARENSTORF_T_END;
    let mut s = Dopri5::with_events(
        Arenstorf,
        AxisCrossings(0),
        0.0,
        ARENSTORF_Y0.into(),
        t_end,
        Options::new(1e-9, 1e-9).with_h_max(1.5e-3),
    )
    .unwrap();
    let mut sampler = Sampler::new(0.0, 0.01).unwrap();
    // Sign changes of y between samples, as an independent count of the axis crossings.
    let mut sign_changes = 0;
    let mut last_y: Option<f64> = None;
    let ((), allocations) = counted(|| {
        let mut on_sample = |_t: f64, y: &Vector4<f64>| {
            if let Some(prev) = last_y {
                if (prev < 0.0) != (y[1] < 0.0) && prev != 0.0 {
                    sign_changes += 1;
                }
            }
            last_y = Some(y[1]);
        };
        loop {
            let r = s.step().unwrap();
            if let StopReason::Event(_) = r {
                s.events_mut().0 += 1;
                continue;
            }
            let (t, y) = (s.t(), *s.y());
            let dense = s.dense_output().copied();
            sampler.emit(dense.as_ref(), t, &y, r.is_finished(), &mut on_sample);
            if r.is_finished() {
                break;
            }
        }
    });
    let st = *s.stats();
    println!("{st:?}, {} axis crossings", s.events().0);
    assert!(st.n_accepted >= 10_000, "{st:?}");
    assert!(s.events().0 > 0);
    assert_eq!(
        s.events().0,
        sign_changes,
        "events vs sign changes of the samples"
    );
    assert_eq!(allocations, 0, "allocations during {} steps", st.n_accepted);

    // The convenience driver with a sampling closure: 10 000+ steps again.
    let mut s = Dopri5::with_events(
        Arenstorf,
        AxisCrossings(0),
        0.0,
        ARENSTORF_Y0.into(),
        t_end,
        Options::new(1e-9, 1e-9).with_h_max(1.5e-3),
    )
    .unwrap();
    let mut samples = 0usize;
    let (end, allocations) = counted(|| s.solve_sampled(0.01, |_, _| samples += 1).unwrap());
    assert_eq!(end, StopReason::ReachedEnd { t: t_end });
    assert_eq!(samples, (t_end / 0.01) as usize + 1);
    assert_eq!(allocations, 0, "allocations in solve_sampled");

    // RK4, 10 000 steps.
    let mut r = Rk4::new(Oscillator, 0.0f64, Vector2::new(0.0, 1.0), 1e-3).unwrap();
    let ((), allocations) = counted(|| {
        for _ in 0..10_000 {
            r.step().unwrap();
        }
    });
    assert_eq!(allocations, 0);
    assert!((r.t() - 10.0).abs() < 1e-12);
}
