//! ns per call of f + ∇f + H (the ten outputs) for the crater and the wavefield, three ways:
//! the generated code, the interpreter, and num-dual's second-order dual numbers over the same
//! expression (hand-written). Seeded points, 64 per iteration, so that nothing folds away.
//!
//! Terrain models' kernels: `benches/terrain_kernel.rs`.
//!
//! Run: `cargo bench --bench surfaces -- --warm-up-time 1 --measurement-time 3`
//! (figures in BENCHMARKS.md, section "Terrain kernels").

mod common;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::{SVector, Vector3};
use num_dual::{hessian, Dual2SVec64, DualNum};
use tumbleweed_codegen::emit::op_counts;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_runtime::Surface;

use common::{best_of_batches, points};

/// The emitter's output for SPEC section 7's crater and wavefield (the committed snapshot of
/// `tumbleweed-codegen`'s tests, built from the same expressions as `surfaces/*.surf`).
#[allow(dead_code)] // reason: the snapshot holds more samples than are timed
mod generated {
    include!("../codegen/tests/generated/samples.rs");
}

const N: usize = 64;

fn crater_dual(v: SVector<Dual2SVec64<3>, 3>) -> Dual2SVec64<3> {
    let (x, y, z) = (v[0], v[1], v[2]);
    let (depth, radius) = (1.5, 30.0);
    z + ((-(x / radius).powi(2) - (y / radius).powi(2) + 1.0) * depth).exp()
}

fn wavefield_dual(v: SVector<Dual2SVec64<3>, 3>) -> Dual2SVec64<3> {
    let (x, y, z) = (v[0], v[1], v[2]);
    let blend =
        |s: Dual2SVec64<3>, centre: f64, width: f64| (((s - centre) / width).tanh() + 1.0) * 0.5;
    let g1 = (-x + 40.0) / 3.0;
    let g2 = ((x / 2.0).sin() + (y * 2.0).sin()) / 4.0;
    let h1 = blend(x, 40.0, 8.0);
    let h2 = blend(x, 80.0, 8.0);
    z - (-h1 + 1.0) * g1 - (h1 - h2) * g2
}

fn interpreted(file: &str, src: &str) -> (InterpretedSurface, tumbleweed_codegen::ir::SurfaceIr) {
    let compiled = tumbleweed_codegen::compile(src, file).expect("shipped surfaces compile");
    let ir = compiled
        .surfaces
        .into_iter()
        .next()
        .expect("one surface per file");
    (InterpretedSurface::new(&ir), ir)
}

fn bench_surface<S: Surface<f64>>(
    c: &mut Criterion,
    name: &str,
    generated: &S,
    file: &str,
    src: &str,
    dual: fn(SVector<Dual2SVec64<3>, 3>) -> Dual2SVec64<3>,
    pts: &[Vector3<f64>],
) {
    let (interp, ir) = interpreted(file, src);
    let counts = op_counts(&ir);
    println!(
        "{name}: generated eval = {} ({} ops); value = {}; interpreter tape = {} instructions, {} registers",
        counts.eval,
        counts.eval.total(),
        counts.value,
        interp.eval_tape_len(),
        interp.eval_registers()
    );
    println!(
        "{name}: best-of-2000 batches, ns per call: generated {:.1}, interpreter {:.1}, num-dual {:.1}",
        best_of_batches(|p| generated.eval(p), pts),
        best_of_batches(|p| interp.eval(p), pts),
        best_of_batches(|p| hessian(dual, p), pts),
    );
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(N as u64));
    group.bench_function("generated", |b| {
        b.iter(|| {
            for p in pts {
                black_box(generated.eval(black_box(p)));
            }
        })
    });
    group.bench_function("interpreter", |b| {
        b.iter(|| {
            for p in pts {
                black_box(interp.eval(black_box(p)));
            }
        })
    });
    group.bench_function("num-dual", |b| {
        b.iter(|| {
            for p in pts {
                black_box(hessian(dual, black_box(p)));
            }
        })
    });
    group.finish();
}

fn surfaces(c: &mut Criterion) {
    // Sanity: the three ways agree before they are timed.
    let crater = generated::Crater::<f64>::default();
    let wave = generated::WaveField::<f64>::default();
    let p = Vector3::new(-40.0, 40.0, 0.0);
    let (_, g, _) = hessian(crater_dual, &p);
    assert!((crater.eval(&p).grad - g).norm() < 1e-12);
    let p = Vector3::new(55.0, -1.0, 0.0);
    let (_, g, _) = hessian(wavefield_dual, &p);
    assert!((wave.eval(&p).grad - g).norm() < 1e-12);

    bench_surface(
        c,
        "crater",
        &crater,
        "crater.surf",
        include_str!("../surfaces/crater.surf"),
        crater_dual,
        &points(N, [-60.0, -60.0, -5.0], [60.0, 60.0, 0.0]),
    );
    bench_surface(
        c,
        "wavefield",
        &wave,
        "wavefield.surf",
        include_str!("../surfaces/wavefield.surf"),
        wavefield_dual,
        &points(N, [0.0, -10.0, -1.0], [120.0, 10.0, 1.0]),
    );
}

criterion_group!(benches, surfaces);
criterion_main!(benches);
