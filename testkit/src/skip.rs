//! The skip rule for tests that need something outside Rust (gcc, GDAL, Slurm, Chromium,
//! ffmpeg, `/proc`): on a machine without it the test says plainly that it skipped and passes —
//! unless `TUMBLEWEED_REQUIRE_SERVICES=1` (set by `.ci/run`, where everything is installed),
//! which makes a skip a failure.
//!
//! The line is written to the process's standard error directly, not through `eprintln!`: the
//! test harness captures `eprintln!` of a passing test and throws it away, so a plain
//! `cargo test` would never show a skip.

use std::io::Write;

/// The variable that turns a skip into a failure.
pub const REQUIRE_SERVICES: &str = "TUMBLEWEED_REQUIRE_SERVICES";

/// Whether `TUMBLEWEED_REQUIRE_SERVICES=1`: every outside service must be there.
pub fn services_required() -> bool {
    std::env::var(REQUIRE_SERVICES).as_deref() == Ok("1")
}

/// Writes `SKIPPED: test: why` to standard error past the harness's output capture, so that
/// `cargo test` shows it beside the test's `ok`. Does not check [`services_required`]: for a
/// test that decides itself what a missing service means there (see [`skip`] for the rule).
pub fn say_skipped(test: &str, why: &str) {
    // Best effort: a test cannot do more than try to tell.
    let _ = writeln!(std::io::stderr().lock(), "SKIPPED: {test}: {why}");
}

/// `test` cannot run here because of `why`: says so (see [`say_skipped`]) — or fails it with
/// that reason when [`services_required`].
#[track_caller]
pub fn skip(test: &str, why: &str) {
    if services_required() {
        panic!("{test}: {why} ({REQUIRE_SERVICES}=1)");
    }
    say_skipped(test, why);
}
