//! ns per call of f + ∇f + H (the ten outputs) for the crater and the wavefield, three ways:
//! the generated code, the interpreter, and num-dual's second-order dual numbers over the same
//! expression (hand-written). Seeded points, 64 per iteration, so that nothing folds away.
//!
//! Also terrain models (`terrain` group): the spline's f + ∇f + H beside the generated crater.
//!
//! Run: `cargo bench --bench surfaces -- --warm-up-time 1 --measurement-time 3`
//! (figures in BENCHMARKS.md, section "Terrain kernels").

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::{SVector, Vector3};
use num_dual::{hessian, Dual2SVec64, DualNum};
use tumbleweed_codegen::emit::op_counts;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_runtime::Surface;

/// The emitter's output for SPEC section 7's crater and wavefield (the committed snapshot of
/// `tumbleweed-codegen`'s tests, built from the same expressions as `surfaces/*.surf`).
#[allow(dead_code)] // reason: the snapshot holds more samples than are timed
mod generated {
    include!("../codegen/tests/generated/samples.rs");
}

const N: usize = 64;

/// `N` points in `[lo, hi]` per coordinate, from a fixed seed (splitmix64).
fn points(lo: [f64; 3], hi: [f64; 3]) -> Vec<Vector3<f64>> {
    let mut s = 0x5eed_u64;
    let mut next = || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..N)
        .map(|_| Vector3::from_fn(|i, _| lo[i] + (hi[i] - lo[i]) * next()))
        .collect()
}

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
    // Criterion reports means, which on a shared machine include time stolen by other
    // processes; the best of many short batches is the figure closest to an idle core.
    let best = |f: &dyn Fn(&Vector3<f64>)| {
        let mut best = f64::INFINITY;
        for _ in 0..2000 {
            let t = std::time::Instant::now();
            for p in pts {
                f(black_box(p));
            }
            best = best.min(t.elapsed().as_secs_f64() * 1e9 / N as f64);
        }
        best
    };
    println!(
        "{name}: best-of-2000 batches, ns per call: generated {:.1}, interpreter {:.1}, num-dual {:.1}",
        best(&|p| {
            black_box(generated.eval(p));
        }),
        best(&|p| {
            black_box(interp.eval(p));
        }),
        best(&|p| {
            black_box(hessian(dual, p));
        }),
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
        &points([-60.0, -60.0, -5.0], [60.0, 60.0, 0.0]),
    );
    bench_surface(
        c,
        "wavefield",
        &wave,
        "wavefield.surf",
        include_str!("../surfaces/wavefield.surf"),
        wavefield_dual,
        &points([0.0, -10.0, -1.0], [120.0, 10.0, 1.0]),
    );
}

/// A terrain model of `nx × ny` nodes at 1 m of rough synthetic heights (no structure a cache
/// could exploit beyond the grid's own layout).
fn synthetic(nx: usize, ny: usize) -> tumbleweed::terrain::TerrainModel {
    let mut s = 0x7e55_u64;
    let heights = (0..nx * ny)
        .map(|k| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (i, j) = ((k % nx) as f64, (k / nx) as f64);
            (i / 40.0).sin() * (j / 30.0).cos() * 5.0
                + ((s >> 40) as f64 / (1u64 << 24) as f64) * 0.1
        })
        .collect();
    let dem = tumbleweed::terrain::dem::Dem {
        source: format!("synthetic {nx}×{ny}"),
        nx,
        ny,
        heights,
        spacing: [1.0, 1.0],
        origin: [0.0, 0.0],
        crs: tumbleweed::terrain::dem::Crs::None,
    };
    tumbleweed::terrain::model::build(dem, &Default::default()).expect("a valid grid")
}

/// f + ∇f + H of terrain models (the shipped Jacksboro DEM, 403 × 344, and a synthetic
/// 4000 × 4000, 128 MB of coefficients) side by side with the generated crater kernel, in one
/// run (issue 8 asks for the terrain model within 2× the crater).
fn terrain(c: &mut Criterion) {
    let crater = generated::Crater::<f64>::default();
    let jacksboro = tumbleweed::terrain::load("jacksboro", &Default::default())
        .expect("the shipped model loads");
    let big = synthetic(4000, 4000);
    let [jx, jy] = jacksboro.info.extent;
    let crater_pts = points([-60.0, -60.0, -5.0], [60.0, 60.0, 0.0]);
    let jacksboro_pts = points([0.0, 0.0, 200.0], [jx, jy, 1100.0]);
    let big_pts = points([0.0, 0.0, -5.0], [3999.0, 3999.0, 5.0]);
    let best = |f: &dyn Fn(&Vector3<f64>), pts: &[Vector3<f64>]| {
        let mut best = f64::INFINITY;
        for _ in 0..2000 {
            let t = std::time::Instant::now();
            for p in pts {
                f(black_box(p));
            }
            best = best.min(t.elapsed().as_secs_f64() * 1e9 / N as f64);
        }
        best
    };
    let (tc, tj, tb) = (
        best(
            &|p| {
                black_box(crater.eval(p));
            },
            &crater_pts,
        ),
        best(
            &|p| {
                black_box(jacksboro.surface.eval(p));
            },
            &jacksboro_pts,
        ),
        best(
            &|p| {
                black_box(big.surface.eval(p));
            },
            &big_pts,
        ),
    );
    println!(
        "terrain: best-of-2000 batches, ns per f+∇f+H: crater (generated) {tc:.1}, jacksboro spline {tj:.1} ({:.2}× crater), 4000×4000 spline {tb:.1} ({:.2}× crater)",
        tj / tc,
        tb / tc
    );
    let mut group = c.benchmark_group("terrain");
    group.throughput(Throughput::Elements(N as u64));
    group.bench_function("crater generated", |b| {
        b.iter(|| {
            for p in &crater_pts {
                black_box(crater.eval(black_box(p)));
            }
        })
    });
    group.bench_function("jacksboro spline", |b| {
        b.iter(|| {
            for p in &jacksboro_pts {
                black_box(jacksboro.surface.eval(black_box(p)));
            }
        })
    });
    group.bench_function("4000x4000 spline", |b| {
        b.iter(|| {
            for p in &big_pts {
                black_box(big.surface.eval(black_box(p)));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, surfaces, terrain);
criterion_main!(benches);
