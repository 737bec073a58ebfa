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
