//! f + ∇f + H of terrain models beside the generated crater kernel, in one run (issue 8 asks
//! for a terrain model within 2× the crater): the shipped Jacksboro DEM (403 × 344, its
//! coefficients in cache) and a synthetic 4000 × 4000 grid (128 MB of coefficients, random
//! points, so mostly cache misses). 256 seeded points per kernel.
//!
//! ```text
//! terrain_kernel                       criterion, then the best of 2000 short batches
//! terrain_kernel probe KERNEL CALLS    CALLS evaluations of KERNEL (crater, jacksboro,
//!                                      synthetic) through a never-inlined probe
//!                                      (`tw_probe_terrain_crater`, `…_spline`), for callgrind
//! ```
//!
//! `sh scripts/terrain-bench.sh` runs both and prints callgrind's instructions per call.
//! Without arguments other than criterion's (as `cargo test --benches` runs it) the criterion
//! part runs.

mod common;

use std::hint::black_box;

use criterion::{Criterion, Throughput};
use tumbleweed::surfaces::Crater;
use tumbleweed::terrain::model::TerrainSurface;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::Surface;

use common::{best_of_batches, points};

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

fn sum(e: &tumbleweed_runtime::SurfaceEval<f64>) -> f64 {
    e.f + e.grad.sum() + e.hessian.sum()
}

/// One evaluation of the generated crater kernel (f, ∇f, H).
#[inline(never)]
pub fn tw_probe_terrain_crater(s: &Crater<f64>, p: &Vector3<f64>) -> f64 {
    sum(&s.eval(p))
}

/// One evaluation of a terrain model (one probe for both models: the compiler would merge
/// two identical ones).
#[inline(never)]
pub fn tw_probe_terrain_spline(s: &TerrainSurface, p: &Vector3<f64>) -> f64 {
    sum(&s.eval(p))
}

const N: usize = 256;

struct Kernels {
    crater: Crater<f64>,
    jacksboro: TerrainSurface,
    synthetic: TerrainSurface,
    crater_pts: Vec<Vector3<f64>>,
    jacksboro_pts: Vec<Vector3<f64>>,
    synthetic_pts: Vec<Vector3<f64>>,
}

/// The three kernels and their points; the synthetic grid is `side × side`.
fn kernels(side: usize) -> Kernels {
    let jacksboro = tumbleweed::terrain::load("jacksboro", &Default::default())
        .expect("the shipped model loads");
    let [jx, jy] = jacksboro.info.extent;
    let big = synthetic(side, side);
    let m = (side - 1) as f64;
    Kernels {
        crater: Crater::<f64>::default(),
        jacksboro: jacksboro.surface,
        synthetic: big.surface,
        crater_pts: points(N, [-60.0, -60.0, -5.0], [60.0, 60.0, 0.0]),
        jacksboro_pts: points(N, [0.0, 0.0, 200.0], [jx, jy, 1100.0]),
        synthetic_pts: points(N, [0.0, 0.0, -5.0], [m, m, 5.0]),
    }
}

/// `calls` evaluations through the probe of `kernel` (for callgrind's `--toggle-collect`).
fn probe(kernel: &str, calls: usize) {
    // The grid's size changes nothing in the instruction count but the cache misses, which
    // callgrind does not count: a 1000 × 1000 grid keeps the run under valgrind short.
    let k = kernels(1000);
    let mut acc = 0.0;
    for i in 0..calls {
        acc += match kernel {
            "crater" => tw_probe_terrain_crater(&k.crater, black_box(&k.crater_pts[i % N])),
            "jacksboro" => {
                tw_probe_terrain_spline(&k.jacksboro, black_box(&k.jacksboro_pts[i % N]))
            }
            "synthetic" => {
                tw_probe_terrain_spline(&k.synthetic, black_box(&k.synthetic_pts[i % N]))
            }
            other => panic!("no kernel {other:?} (crater, jacksboro, synthetic)"),
        };
    }
    println!("{kernel}: {calls} calls (sum {acc:.6e})");
}

fn bench(c: &mut Criterion) {
    let k = kernels(4000);
    // The spline agrees with itself through both paths before it is timed.
    let p = k.synthetic_pts[0];
    assert!((k.synthetic.eval(&p).f - k.synthetic.value(&p)).abs() < 1e-9);
    let mut group = c.benchmark_group("terrain_kernel");
    group.throughput(Throughput::Elements(N as u64));
    // Through the probes, so that criterion, the best batches and callgrind time the same
    // code (one evaluation, its 13 outputs summed).
    group.bench_function("crater generated", |b| {
        b.iter(|| {
            for p in &k.crater_pts {
                black_box(tw_probe_terrain_crater(&k.crater, black_box(p)));
            }
        })
    });
    group.bench_function("jacksboro spline", |b| {
        b.iter(|| {
            for p in &k.jacksboro_pts {
                black_box(tw_probe_terrain_spline(&k.jacksboro, black_box(p)));
            }
        })
    });
    group.bench_function("4000x4000 spline", |b| {
        b.iter(|| {
            for p in &k.synthetic_pts {
                black_box(tw_probe_terrain_spline(&k.synthetic, black_box(p)));
            }
        })
    });
    group.finish();
    let tc = best_of_batches(|p| tw_probe_terrain_crater(&k.crater, p), &k.crater_pts);
    let tj = best_of_batches(
        |p| tw_probe_terrain_spline(&k.jacksboro, p),
        &k.jacksboro_pts,
    );
    let ts = best_of_batches(
        |p| tw_probe_terrain_spline(&k.synthetic, p),
        &k.synthetic_pts,
    );
    println!(
        "terrain_kernel: best-of-2000 batches, ns per f+∇f+H: crater (generated) {tc:.1}, jacksboro spline {tj:.1} ({:.2}× crater), 4000×4000 spline {ts:.1} ({:.2}× crater)",
        tj / tc,
        ts / tc
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("probe") {
        let calls = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
        probe(args.get(1).map(String::as_str).unwrap_or("crater"), calls);
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
