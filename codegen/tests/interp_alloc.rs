//! The interpreter's `eval` and `value` do not allocate: a counting global allocator sees no
//! allocation across many calls (the register file lives on the stack). Only the test's own
//! thread is counted: the harness's threads (output capture, timers) may allocate meanwhile,
//! and did on a loaded machine.
#![allow(unsafe_code)] // reason: a `GlobalAlloc` impl is `unsafe`; it only counts and forwards

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations counted in this thread (each test counts its own, so tests running in
    /// parallel cannot see each other's).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Counting is on only in the thread under test.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards every call unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[path = "common/samples.rs"]
mod samples;

use nalgebra::Vector3;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_runtime::Surface;

#[test]
fn eval_and_value_do_not_allocate() {
    let surfaces: Vec<InterpretedSurface> = samples::samples()
        .iter()
        .map(InterpretedSurface::new)
        .collect();
    let p = Vector3::new(1.3, -0.7, 0.2); // inside every sample's domain
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let mut sum = 0.0;
    for s in &surfaces {
        for _ in 0..100 {
            let e = s.eval(&p);
            sum += e.f + e.grad.x + e.hessian[(0, 0)] + s.value(&p);
        }
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.with(Cell::get);
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "allocations during eval/value");
}

/// With a grid term too: the spline's six outputs land in the tape's registers.
#[test]
fn grid_terms_do_not_allocate() {
    use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, SharedCoefficients};
    let (nx, ny) = (30, 20);
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| ((k % nx) as f64 * 0.3).sin() + (k / nx) as f64 * 0.05)
        .collect();
    fit_in_place(&mut c, nx, ny);
    let spline =
        BicubicSpline::new(nx, ny, 1.0, 1.0, SharedCoefficients(std::sync::Arc::new(c))).unwrap();
    let src =
        "surface G { grid dem = \"g.tif\"; param s = 0.5; f = z - s * dem(x - 1, y) - exp(-x^2); }";
    let ir = &tumbleweed_codegen::compile(src, "g.surf").unwrap().surfaces[0];
    let s = InterpretedSurface::with_grids(ir, vec![spline]);
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let mut sum = 0.0;
    for k in 0..1000 {
        let p = Vector3::new(1.5 + f64::from(k % 25), 0.3 + f64::from(k % 18), 0.1);
        let e = s.eval(&p);
        sum += e.f + e.grad.x + e.hessian[(0, 1)] + s.value(&p);
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.with(Cell::get);
    assert!(sum.is_finite());
    assert_eq!(
        after - before,
        0,
        "allocations during eval/value with a grid"
    );
}
