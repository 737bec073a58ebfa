//! What the surface benches share (`surfaces.rs`, `terrain_kernel.rs`): seeded points, and the
//! best of many short batches — on a shared machine criterion's means include time stolen by
//! other processes, and the best batch is the figure closest to an idle core.

use std::hint::black_box;

use tumbleweed_runtime::nalgebra::Vector3;

/// `n` points in `[lo, hi]` per coordinate, from a fixed seed (splitmix64).
pub fn points(n: usize, lo: [f64; 3], hi: [f64; 3]) -> Vec<Vector3<f64>> {
    let mut s = 0x5eed_u64;
    let mut next = || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| Vector3::from_fn(|i, _| lo[i] + (hi[i] - lo[i]) * next()))
        .collect()
}

/// The best of 2000 batches of `f` over `pts`, in ns per call.
pub fn best_of_batches<R>(f: impl Fn(&Vector3<f64>) -> R, pts: &[Vector3<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..2000 {
        let t = std::time::Instant::now();
        for p in pts {
            black_box(f(black_box(p)));
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / pts.len() as f64);
    }
    best
}
