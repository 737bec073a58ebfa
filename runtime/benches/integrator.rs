//! Cost of the integrator itself: the Arenstorf orbit (Hairer's test problem) and a cheap
//! 16-state system (the rover's dimension) whose right-hand side costs almost nothing, so that
//! the time per step is the driver's overhead (stages, error norm, controller, FSAL).
//!
//! `cargo bench -p tumbleweed-runtime --bench integrator -- --warm-up-time 1 --measurement-time 3`

use core::convert::Infallible;
use core::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/integrator_common/mod.rs"]
mod integrator_common;

use integrator_common::{
    oscillators16_y0 as y16, Arenstorf, Oscillators16, ARENSTORF_T_END, ARENSTORF_Y0,
};
use tumbleweed_runtime::integrate::{Direction, Dopri5, EventSet, EventSpec, Options, Rk4};
use tumbleweed_runtime::nalgebra::{SVector, Vector4};

#[derive(Debug)]
struct OneEvent;

impl EventSet<f64, Oscillators16, 16, 1> for OneEvent {
    fn spec(&self, _: usize) -> EventSpec {
        EventSpec::report(Direction::Either)
    }
    fn value(
        &mut self,
        _: &Oscillators16,
        _: usize,
        _: f64,
        y: &SVector<f64, 16>,
    ) -> Result<f64, Infallible> {
        Ok(y[0])
    }
}

fn benches(c: &mut Criterion) {
    let t_end = ARENSTORF_T_END;
    let y0 = Vector4::from(ARENSTORF_Y0);
    c.bench_function("dopri5 Arenstorf rtol=atol=1e-7 (240 steps)", |b| {
        b.iter(|| {
            let mut s = Dopri5::new(
                Arenstorf,
                0.0,
                black_box(y0),
                t_end,
                Options::new(1e-7, 1e-7),
            )
            .expect("valid options");
            s.solve().expect("Arenstorf integrates");
            black_box(*s.y())
        })
    });

    let opts = Options::new(1e-6, 1e-6);
    let steps = {
        let mut s = Dopri5::new(Oscillators16, 0.0, y16(), 60.0, opts).expect("valid options");
        s.solve().expect("integrates");
        s.stats().n_accepted
    };
    c.bench_function(
        &format!("dopri5 16 oscillators 60 s at 1e-6 ({steps} steps)"),
        |b| {
            b.iter(|| {
                let mut s = Dopri5::new(Oscillators16, 0.0, black_box(y16()), 60.0, opts)
                    .expect("valid options");
                s.solve().expect("integrates");
                black_box(*s.y())
            })
        },
    );
    c.bench_function("dopri5 16 oscillators, one event, sampled at 0.01 s", |b| {
        b.iter(|| {
            let mut s =
                Dopri5::with_events(Oscillators16, OneEvent, 0.0, black_box(y16()), 60.0, opts)
                    .expect("valid options");
            let mut sum = 0.0;
            s.solve_sampled(0.01, |_, y| sum += y[0])
                .expect("integrates");
            black_box(sum)
        })
    });
    c.bench_function("rk4 16 oscillators, 1000 steps", |b| {
        b.iter(|| {
            let mut r = Rk4::new(Oscillators16, 0.0, black_box(y16()), 1e-3).expect("valid step");
            for _ in 0..1000 {
                r.step().expect("finite");
            }
            black_box(*r.y())
        })
    });
}

criterion_group!(integrator, benches);
criterion_main!(integrator);
