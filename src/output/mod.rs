//! What a run writes: the trajectory (CSV), the summary (JSON) and, through [`crate::plot`],
//! the figures, into an [`OutputDir`] that describes exactly one run. Every file is written
//! whole or not at all ([`write_atomic`]). Also the program's other output layer: stdout, whose
//! reader may go away ([`is_broken_pipe`]), and numbers as people read them ([`fixed`]).

mod atomic;
mod dir;
pub mod row;
pub mod summary;
mod trajectory;

pub use atomic::{clear_stale, write_atomic, AtomicFile};
pub use dir::{OutputDir, OutputDirError};
pub use trajectory::{write_csv, Sample, COLUMNS};

use std::path::PathBuf;

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// Whether `error`, or any error behind it, is a write to a closed pipe (`tumbleweed … |
/// head`): the reader has all it wanted, so the program ends quietly rather than reporting it.
pub fn is_broken_pipe(error: &(dyn std::error::Error + 'static)) -> bool {
    let mut next = Some(error);
    while let Some(e) = next {
        if e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        {
            return true;
        }
        next = e.source();
    }
    false
}

/// `x` with `decimals` decimals, never "-0.000": a value that rounds to zero prints as zero.
pub fn fixed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

/// `x` without a negative zero (`-0.0` becomes `0.0`), for files people and programs read.
pub fn unsigned_zero(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_negative_zero_in_fixed_notation() {
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.0, 0), "0");
        assert_eq!(fixed(-0.0006, 3), "-0.001");
        assert_eq!(fixed(f64::NAN, 3), "NaN");
        assert_eq!(format!("{}", unsigned_zero(-0.0)), "0");
    }

    #[test]
    fn broken_pipes_are_found_behind_other_errors() {
        let pipe = std::io::Error::from(std::io::ErrorKind::BrokenPipe);
        let wrapped = WriteError {
            path: "x".into(),
            source: pipe,
        };
        assert!(is_broken_pipe(&wrapped));
        assert!(!is_broken_pipe(&std::io::Error::other("disk full")));
    }
}
