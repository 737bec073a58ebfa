//! Helpers shared by the program's integration tests: the program's runner, its output as
//! text, exit checks, temporary folders, `summary.json` read into the program's type, the
//! skip rule for tests that need an outside service (the workspace's, from `tumbleweed-testkit`),
//! and a GeoTIFF writer.
//!
//! Each test binary compiles this module and uses a part of it.
#![allow(dead_code)] // reason: each test binary uses a different subset of the helpers

mod tif;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tumbleweed::output::summary::Summary;

#[allow(unused_imports)] // reason: only the terrain-model tests write GeoTIFFs
pub use tif::write_tif;

/// The program, run from the package root.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tumbleweed"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// `tumbleweed ARGS…`, waited for.
pub fn tumbleweed(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

pub fn stdout(out: &Output) -> String {
    text(&out.stdout)
}

pub fn stderr(out: &Output) -> String {
    text(&out.stderr)
}

/// Exit code `code` and no panic.
#[track_caller]
pub fn assert_exit(out: &Output, code: i32) {
    assert_eq!(
        out.status.code(),
        Some(code),
        "exit code\n--- stdout\n{}\n--- stderr\n{}",
        stdout(out),
        stderr(out)
    );
    assert!(!stderr(out).contains("panicked"), "{}", stderr(out));
}

/// `summary.json` in `dir`, read into the program's own type (so every field is there and typed).
pub fn read_summary(dir: &Path) -> Summary {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("summary.json: {e}\n{text}"))
}

/// Reads a trajectory.csv: the header and the rows as numbers (every row has every column).
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or_else(|_| panic!("number: {v}")))
                .collect()
        })
        .collect();
    for row in &rows {
        assert_eq!(row.len(), header.len(), "every row has every column");
    }
    (header, rows)
}

#[allow(unused_imports)] // reason: only the tests that need an outside service skip
pub use tumbleweed_testkit::skip;

/// A fresh, empty folder under the system's temp dir, named after the test binary and `name`.
fn fresh(name: &str) -> PathBuf {
    let crate_name = env!("CARGO_CRATE_NAME");
    let dir = std::env::temp_dir().join(format!(
        "tumbleweed-{crate_name}-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A fresh, empty folder (see [`TempDir`] for one that is removed afterwards).
pub fn temp(name: &str) -> PathBuf {
    fresh(name)
}

/// A fresh, empty folder, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        TempDir(fresh(name))
    }
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
    /// Writes `text` to `name` inside the folder and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.path(name);
        std::fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
