//! Event location on the dense output: exact times, directions, terminal events, several
//! events in one step, and event functions whose state changes at an event.

mod integrator_common;

use core::convert::Infallible;
use core::f64::consts::PI;
use integrator_common::*;
use tumbleweed_runtime::integrate::{
    Crossing, Direction, Dopri5, EventAction, EventHit, EventSet, EventSpec, Options, StopReason,
};
use tumbleweed_runtime::nalgebra::{SVector, Vector1, Vector2};

/// `g₀ = x` on the oscillator (`x = sin t`), with a chosen spec; records every hit.
#[derive(Debug)]
struct SineZeros {
    spec: EventSpec,
    hits: Vec<(f64, Crossing)>,
}

impl EventSet<f64, Oscillator, 2, 1> for SineZeros {
    fn spec(&self, _index: usize) -> EventSpec {
        self.spec
    }
    fn value(
        &mut self,
        _: &Oscillator,
        _: usize,
        _t: f64,
        y: &Vector2<f64>,
    ) -> Result<f64, Infallible> {
        Ok(y[0])
    }
    fn on_event(&mut self, hit: &EventHit<f64, 2>) {
        self.hits.push((hit.t, hit.crossing));
    }
}

fn sine_run(spec: EventSpec, t_end: f64, tol: f64) -> (Vec<StopReason<f64, 2>>, SineZeros) {
    let events = SineZeros {
        spec,
        hits: Vec::new(),
    };
    let mut s = Dopri5::with_events(
        Oscillator,
        events,
        0.0,
        Vector2::new(0.0, 1.0),
        t_end,
        Options::new(tol, tol),
    )
    .unwrap();
    let mut reasons = Vec::new();
    loop {
        let r = s.step().unwrap();
        if !matches!(r, StopReason::Stepped { .. }) {
            reasons.push(r);
        }
        if r.is_finished() {
            break;
        }
    }
    let (_, events) = s.into_parts();
    (reasons, events)
}

/// Zero crossings of `sin t` at `kπ`, to 1e-10, alternating in direction. The initial zero at
/// `t = 0` is not an event (documented behaviour).
#[test]
fn sine_zero_crossings_are_exact() {
    let (reasons, events) = sine_run(EventSpec::report(Direction::Either), 10.0, 1e-12);
    assert_eq!(events.hits.len(), 3, "{:?}", events.hits);
    for (k, &(t, cr)) in events.hits.iter().enumerate() {
        let exact = (k as f64 + 1.0) * PI;
        println!("event {k}: error {:e}", t - exact);
        assert!(
            (t - exact).abs() < 1e-10,
            "event {k}: {t} vs {exact}, error {:e}",
            t - exact
        );
        let expect = if k % 2 == 0 {
            Crossing::Falling
        } else {
            Crossing::Rising
        };
        assert_eq!(cr, expect);
    }
    // Reported through step() too, in the same order, then the end.
    assert_eq!(reasons.len(), 4);
    for (r, &(t, cr)) in reasons.iter().zip(&events.hits) {
        match r {
            StopReason::Event(hit) => {
                assert_eq!((hit.t, hit.crossing, hit.index), (t, cr, 0));
                assert_eq!(hit.action, EventAction::Continue);
                // The event state is the interpolated solution at the event.
                assert!((hit.y[0]).abs() < 1e-10 && (hit.y[1] - t.cos()).abs() < 1e-10);
            }
            other => panic!("expected an event, got {other:?}"),
        }
    }
    assert_eq!(reasons[3], StopReason::ReachedEnd { t: 10.0 });
}

#[test]
fn direction_filters_crossings() {
    let (_, rising) = sine_run(EventSpec::report(Direction::Rising), 10.0, 1e-10);
    assert_eq!(rising.hits.len(), 1);
    assert!((rising.hits[0].0 - 2.0 * PI).abs() < 1e-8);
    let (_, falling) = sine_run(EventSpec::report(Direction::Falling), 10.0, 1e-10);
    let times: Vec<f64> = falling.hits.iter().map(|h| h.0).collect();
    assert_eq!(times.len(), 2);
    assert!((times[0] - PI).abs() < 1e-8 && (times[1] - 3.0 * PI).abs() < 1e-8);
}

/// A terminal event stops the integrator at the event; further calls repeat the reason.
#[test]
fn terminal_event_stops_at_the_event() {
    let (reasons, events) = sine_run(EventSpec::terminal(Direction::Rising), 10.0, 1e-12);
    assert_eq!(events.hits.len(), 1);
    match reasons.as_slice() {
        [StopReason::TerminalEvent(hit)] => {
            assert!((hit.t - 2.0 * PI).abs() < 1e-10, "{}", hit.t);
            assert_eq!(hit.action, EventAction::Stop);
        }
        other => panic!("{other:?}"),
    }
}

/// `y' = −k y` from 1 reaches ½ at `ln 2 / k`; terminal, then resumed to the end without the
/// same event being found again.
#[derive(Debug)]
struct Threshold(f64);

impl EventSet<f64, Decay<f64>, 1, 1> for Threshold {
    fn spec(&self, _: usize) -> EventSpec {
        EventSpec::terminal(Direction::Falling)
    }
    fn value(
        &mut self,
        _: &Decay<f64>,
        _: usize,
        _t: f64,
        y: &Vector1<f64>,
    ) -> Result<f64, Infallible> {
        Ok(y[0] - self.0)
    }
}

#[test]
fn decay_threshold_time_is_exact_and_resume_continues() {
    let k = 3.0;
    let mut s = Dopri5::with_events(
        Decay { k },
        Threshold(0.5),
        0.0,
        Vector1::new(1.0),
        2.0,
        Options::new(1e-12, 1e-14),
    )
    .unwrap();
    let r = s.solve().unwrap();
    let StopReason::TerminalEvent(hit) = r else {
        panic!("{r:?}")
    };
    let exact = 2f64.ln() / k;
    assert!((hit.t - exact).abs() < 1e-10, "error {:e}", hit.t - exact);
    assert_eq!(s.t(), hit.t);
    assert!((s.y()[0] - 0.5).abs() < 1e-10);
    // The derivative was re-evaluated at the event state.
    assert_eq!(*s.derivative(), Vector1::new(-k * s.y()[0]));
    assert_eq!(
        s.step().unwrap(),
        r,
        "a finished integrator repeats its reason"
    );
    s.resume(2.0).unwrap();
    assert_eq!(s.solve().unwrap(), StopReason::ReachedEnd { t: 2.0 });
    assert!((s.y()[0] - (-k * 2.0f64).exp()).abs() < 1e-11);
}

/// Two pure time events inside one (long) step are reported in time order, then the step.
#[derive(Debug)]
struct Times([f64; 3]);

impl EventSet<f64, Decay<f64>, 1, 3> for Times {
    fn spec(&self, _: usize) -> EventSpec {
        EventSpec::report(Direction::Rising)
    }
    fn value(
        &mut self,
        _: &Decay<f64>,
        i: usize,
        t: f64,
        _y: &Vector1<f64>,
    ) -> Result<f64, Infallible> {
        Ok(t - self.0[i])
    }
}

#[test]
fn several_events_in_one_step_come_in_time_order() {
    // Listed out of order on purpose.
    let times = [0.7, 0.3, 0.3000001];
    let mut s = Dopri5::with_events(
        Decay { k: 0.0 },
        Times(times),
        0.0,
        Vector1::new(1.0),
        1.0,
        Options::new(1e-6, 1e-6).with_h_init(1.0),
    )
    .unwrap();
    let mut seen = Vec::new();
    loop {
        match s.step().unwrap() {
            StopReason::Event(hit) => seen.push((hit.index, hit.t)),
            StopReason::ReachedEnd { .. } => break,
            other => panic!("{other:?}"),
        }
    }
    // y' = 0: one step covers [0, 1].
    assert_eq!(s.stats().n_accepted, 1);
    let order: Vec<usize> = seen.iter().map(|e| e.0).collect();
    assert_eq!(order, vec![1, 2, 0]);
    for (i, t) in seen {
        assert!((t - times[i]).abs() <= 1e-12 * 1.0, "event {i}: {t:e}");
    }
}

/// An event set whose second function is armed by the first one's event (like the rover's
/// "at rest for a hold time"): the armed function is examined over the rest of the same step.
#[derive(Debug, Default)]
struct Armed {
    armed_at: Option<f64>,
}

const HOLD: f64 = 0.01;

impl EventSet<f64, Oscillator, 2, 2> for Armed {
    fn spec(&self, i: usize) -> EventSpec {
        if i == 0 {
            EventSpec::report(Direction::Falling)
        } else {
            EventSpec::terminal(Direction::Rising)
        }
    }
    fn value(
        &mut self,
        _: &Oscillator,
        i: usize,
        t: f64,
        y: &SVector<f64, 2>,
    ) -> Result<f64, Infallible> {
        Ok(match (i, self.armed_at) {
            (0, _) => y[0],
            (_, Some(t0)) => t - t0 - HOLD,
            (_, None) => -HOLD,
        })
    }
    fn on_event(&mut self, hit: &EventHit<f64, 2>) {
        if hit.index == 0 {
            self.armed_at = Some(hit.t);
        }
    }
}

#[test]
fn an_event_can_arm_another_in_the_same_step() {
    let mut s = Dopri5::with_events(
        Oscillator,
        Armed::default(),
        0.0,
        Vector2::new(0.0, 1.0),
        10.0,
        Options::new(1e-10, 1e-10),
    )
    .unwrap();
    let mut accepted_at_first = None;
    let end = loop {
        match s.step().unwrap() {
            StopReason::Event(hit) => {
                assert_eq!(hit.index, 0);
                accepted_at_first = Some(s.stats().n_accepted);
            }
            StopReason::Stepped { .. } => {}
            other => break other,
        }
    };
    let StopReason::TerminalEvent(hit) = end else {
        panic!("{end:?}")
    };
    assert_eq!(hit.index, 1);
    assert!(
        (hit.t - (PI + HOLD)).abs() < 1e-9,
        "{:e}",
        hit.t - PI - HOLD
    );
    // With steps of ~0.1 the hold ends in the step of the zero crossing.
    assert_eq!(accepted_at_first, Some(s.stats().n_accepted));
}

/// Event-location work is counted: a snapshot of the cost on the sine problem (catches a
/// change of the root finder or of when event functions are evaluated).
#[test]
fn event_evaluations_are_counted() {
    let events = SineZeros {
        spec: EventSpec::report(Direction::Either),
        hits: Vec::new(),
    };
    let mut s = Dopri5::with_events(
        Oscillator,
        events,
        0.0,
        Vector2::new(0.0, 1.0),
        10.0,
        Options::new(1e-8, 1e-8),
    )
    .unwrap();
    s.solve().unwrap();
    let st = *s.stats();
    println!("{st:?}");
    // One evaluation at t0 and one per step end (101), 7 per located event (3 events).
    assert_eq!(
        (st.n_eval, st.n_accepted, st.n_rejected, st.n_event_eval),
        (2 + 6 * 101, 101, 0, 1 + 101 + 3 * 7)
    );
}
