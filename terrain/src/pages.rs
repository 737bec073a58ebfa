//! Large grids in huge pages.
//!
//! A spline evaluation reads a 4 × 4 window of coefficients whose four rows lie a whole grid
//! row apart (32 KB for 4000 columns in `f64`), so points spread over a large grid touch a
//! new 4 KiB page for almost every row: the processor's translation cache (a few thousand
//! pages) misses, and on a 4000 × 4000 grid that cost about a third of the kernel's time
//! (criterion mean 18.4 → 13.6 µs per 256 points with transparent huge pages switched on
//! system-wide, side by side; see BENCHMARKS.md, "Terrain models"). With 2 MiB pages the
//! same grid spans 64 pages.
//!
//! Linux backs memory with huge pages only where asked (`madvise` is the default setting of
//! `/sys/kernel/mm/transparent_hugepage/enabled`), and memory that is already written stays
//! in small pages until `khugepaged` gets round to it (minutes). [`advise_huge_pages`] asks
//! for both at once: `MADV_HUGEPAGE` for the range, then `MADV_COLLAPSE` (Linux 6.1), which
//! moves the written pages into huge ones now. Both are advice: on an older kernel, with huge
//! pages switched off, or on another system, nothing happens and nothing fails.

/// A huge page's size on x86-64 and AArch64 with 4 KiB pages; smaller buffers are left alone.
const HUGE_PAGE: usize = 2 << 20;

/// Asks the kernel to keep `buffer` in huge pages (see the module's doc); the contents are
/// unchanged. Does nothing for buffers under 2 MiB or off Linux. Returns whether the kernel
/// moved the buffer's pages into huge ones (`MADV_COLLAPSE` succeeded).
pub fn advise_huge_pages(buffer: &mut [f64]) -> bool {
    let bytes = std::mem::size_of_val(buffer);
    bytes >= HUGE_PAGE && linux::advise(buffer.as_mut_ptr().cast(), bytes)
}

#[cfg(target_os = "linux")]
mod linux {
    /// `MADV_COLLAPSE` (Linux 6.1; not in the `libc` crate's list yet).
    const MADV_COLLAPSE: libc::c_int = 25;

    /// The advice for the whole pages inside `[start, start + bytes)`.
    #[allow(unsafe_code)] // reason: madvise has no safe wrapper; the range is our own buffer
    pub(super) fn advise(start: *mut u8, bytes: usize) -> bool {
        // SAFETY: sysconf has no preconditions.
        let page = usize::try_from(unsafe { libc::sysconf(libc::_SC_PAGESIZE) }).unwrap_or(4096);
        let first = (start as usize).next_multiple_of(page);
        let end = (start as usize + bytes) / page * page;
        if end <= first {
            return false;
        }
        let mut collapsed = false;
        for advice in [libc::MADV_HUGEPAGE, MADV_COLLAPSE] {
            // SAFETY: [first, end) lies inside the caller's live, exclusively borrowed buffer
            // and is page-aligned; these two advices change how the pages are backed, never
            // their contents, and a failure (an old kernel, huge pages off) only returns an
            // error: it is advice.
            collapsed =
                unsafe { libc::madvise(first as *mut libc::c_void, end - first, advice) } == 0;
        }
        collapsed
    }
}

#[cfg(not(target_os = "linux"))]
mod linux {
    pub(super) fn advise(_start: *mut u8, _bytes: usize) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The advice leaves the contents as they were, for small, odd-sized and large buffers,
    /// and on Linux with huge pages available the large buffer ends in huge pages.
    #[test]
    fn advice_keeps_the_contents() {
        for n in [0, 1, 1000, (3 << 20) / 8 + 3, 8 << 20] {
            let mut v: Vec<f64> = (0..n).map(|i| i as f64 * 0.5 - 7.0).collect();
            let _ = advise_huge_pages(&mut v);
            assert!(
                v.iter()
                    .enumerate()
                    .all(|(i, &x)| x == i as f64 * 0.5 - 7.0),
                "{n}"
            );
        }
    }

    /// Where the kernel says it collapsed a 16 MiB buffer, `/proc/self/smaps` shows huge pages
    /// in its mapping (an old kernel, or huge pages switched off: says so and checks nothing).
    #[cfg(target_os = "linux")]
    #[test]
    fn collapsed_buffers_are_in_huge_pages() {
        let mut v = vec![1.5f64; 2 << 20];
        if !advise_huge_pages(&mut v) {
            return tumbleweed_testkit::say_skipped(
                "collapsed_buffers_are_in_huge_pages",
                "this kernel does not collapse pages (MADV_COLLAPSE: Linux 6.1, huge pages on)",
            );
        }
        // The middle: advice splits the mapping, and the first, partial page stays outside.
        let at = v.as_ptr() as usize + std::mem::size_of_val(v.as_slice()) / 2;
        let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
        let mut inside = false;
        let mut huge_kb = None;
        for line in smaps.lines() {
            if let Some((range, _)) = line.split_once(' ') {
                if let Some((a, b)) = range.split_once('-') {
                    if let (Ok(a), Ok(b)) =
                        (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16))
                    {
                        inside = a <= at && at < b;
                        continue;
                    }
                }
            }
            if inside {
                if let Some(kb) = line.strip_prefix("AnonHugePages:") {
                    huge_kb = kb.trim().trim_end_matches(" kB").parse::<u64>().ok();
                }
            }
        }
        let huge_kb = huge_kb.expect("the buffer's mapping is in /proc/self/smaps");
        assert!(
            huge_kb >= 8 << 10,
            "only {huge_kb} kB of the 16 MiB buffer in huge pages"
        );
        assert!(v.iter().all(|&x| x == 1.5));
    }
}
