//! Test support shared by the workspace's crates: a counting allocator, the skip rule
//! ([`skip`]) for tests that need an outside program or service, and a seeded uniform stream
//! ([`uniform`]) for randomised tests that must repeat exactly.
//!
//! [`Counting`] is a global allocator that counts per thread, and only inside [`counted`] /
//! [`allocations`], so tests running in parallel and the harness's own threads (output
//! capture, timers) cannot add to a test's count. A test binary installs it with
//! `#[global_allocator] static GLOBAL: tumbleweed_testkit::Counting = tumbleweed_testkit::Counting;`
//! and asserts `allocations(|| hot_path()) == 0`. A test should also check that the counter
//! sees an allocation it makes on purpose, so that a zero cannot come from a counter that is
//! not installed.

mod skip;

pub use skip::{say_skipped, services_required, skip, REQUIRE_SERVICES};

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Forwards to the system allocator and counts allocations and reallocations.
#[derive(Debug)]
pub struct Counting;

thread_local! {
    /// Allocations counted in this thread.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Counting is on only in the thread under test, only inside [`allocations`].
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards to the system allocator unchanged and only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// `f`'s result and the allocations it made in this thread.
pub fn counted<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    (r, ALLOCATIONS.with(Cell::get) - before)
}

/// Allocations made by `f` in this thread.
pub fn allocations(f: impl FnOnce()) -> usize {
    counted(f).1
}

/// Uniform numbers in `[0, 1)` from xorshift64 (shifts 13, 7, 17) seeded with `seed` (not
/// zero): the same sequence on every machine, for randomised tests without a generator crate.
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    assert_ne!(seed, 0, "xorshift stays at zero from a zero seed");
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_repeats_and_stays_in_the_unit_interval() {
        let (mut a, mut b) = (uniform(7), uniform(7));
        let xs: Vec<f64> = (0..10_000).map(|_| a()).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        assert!(xs.iter().all(|&x| x == b()));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    #[test]
    fn counts_this_threads_allocations_only_while_counting() {
        assert_eq!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))), 1);
        let (v, n) = counted(|| {
            let mut v = std::hint::black_box(Vec::<u64>::with_capacity(1));
            v.extend([1, 2, 3]); // a reallocation
            v
        });
        assert_eq!((v.len(), n), (3, 2));
        assert_eq!(
            allocations(|| assert_eq!(std::hint::black_box(2) + 2, 4)),
            0
        );
        // Another thread's allocations are not counted: a thread that allocates 100 times
        // costs this thread what an idle one does (the spawn's own bookkeeping).
        let spawn = |allocs: usize| {
            allocations(|| {
                std::thread::scope(|s| {
                    s.spawn(move || {
                        (0..allocs).for_each(|_| drop(std::hint::black_box(vec![0u8; 64])))
                    });
                });
            })
        };
        assert_eq!(spawn(100), spawn(0));
    }
}
