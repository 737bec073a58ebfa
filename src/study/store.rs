//! The rows of a study on disk.
//!
//! Runs are written as **chunks**: `DIR/parts/<hash>/runs-<first>-<end>.csv`, one CSV file per
//! range of consecutive runs (`end` exclusive), each written whole (to a temporary name, then
//! renamed), so a study killed at any moment leaves only complete chunks. `DIR/study.json`
//! says which study the directory holds. The results files, made from the chunks or streamed
//! beside them, are [`super::results`]'s.

use super::{Columns, Study};
use crate::output::row::Kind;
use crate::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `DIR/study.json`: which study a directory holds.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Meta {
    pub name: String,
    /// The study's hash, 16 hex digits.
    pub hash: String,
    pub runs: u64,
    pub columns: Vec<String>,
    /// `float`, `int` or `text`, per column.
    pub kinds: Vec<String>,
    /// How many columns after `run` are factors.
    pub factors: usize,
    /// Per factor: its number of levels, when it is a list of values.
    pub levels: Vec<Option<u64>>,
    pub design: super::design::Kind,
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Float => "float",
        Kind::Int => "int",
        Kind::Text => "text",
    }
}

impl Meta {
    pub fn of(study: &Study) -> Meta {
        let Columns { names, kinds } = study.columns();
        Meta {
            name: study.name.clone(),
            hash: format!("{:016x}", study.hash),
            runs: study.design.runs(),
            columns: names,
            kinds: kinds.into_iter().map(|k| kind_name(k).to_owned()).collect(),
            factors: study.factors.len(),
            levels: study.factors.iter().map(|f| f.dist.levels()).collect(),
            design: study.design.kind,
        }
    }

    pub fn kinds(&self) -> Vec<Kind> {
        self.kinds
            .iter()
            .map(|k| match k.as_str() {
                "int" => Kind::Int,
                "text" => Kind::Text,
                _ => Kind::Float,
            })
            .collect()
    }

    /// Reads `DIR/study.json`.
    pub fn read(dir: &Path) -> Result<Meta, String> {
        let path = dir.join("study.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{}: {e} (is this a study's output directory?)",
                path.display()
            )
        })?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// A study's output directory, opened for writing chunks.
#[derive(Debug, Clone)]
pub struct Store {
    pub dir: PathBuf,
    pub meta: Meta,
}

/// A chunk: runs `first..end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Chunk {
    pub first: u64,
    pub end: u64,
}

impl Chunk {
    pub(super) fn file_name(self) -> String {
        format!("runs-{:010}-{:010}.csv", self.first, self.end)
    }

    fn parse(name: &str) -> Option<Chunk> {
        let rest = name.strip_prefix("runs-")?.strip_suffix(".csv")?;
        let (a, b) = rest.split_once('-')?;
        let chunk = Chunk {
            first: a.parse().ok()?,
            end: b.parse().ok()?,
        };
        (chunk.first < chunk.end).then_some(chunk)
    }
}

impl Store {
    /// Opens (creating) `dir` for `study`: refuses a directory that holds another study, and
    /// finds out now, before any run, whether it can be written.
    pub fn open(dir: &Path, study: &Study) -> Result<Store, String> {
        let meta = Meta::of(study);
        let parts = dir.join("parts").join(&meta.hash);
        std::fs::create_dir_all(&parts).map_err(|e| {
            format!(
                "cannot create the output directory {}: {e}",
                parts.display()
            )
        })?;
        let meta_path = dir.join("study.json");
        if meta_path.exists() {
            let old = Meta::read(dir)?;
            if old.hash != meta.hash {
                return Err(format!(
                    "{} holds another study (hash {}, this one is {}): choose another --out",
                    dir.display(),
                    old.hash,
                    meta.hash
                ));
            }
        } else {
            let text =
                serde_json::to_string_pretty(&meta).expect("the study's metadata serialises");
            write_atomic(&meta_path, |f| f.write_all(text.as_bytes()))
                .map_err(|e| e.to_string())?;
        }
        let probe = parts.join(format!(".probe{}", std::process::id()));
        std::fs::write(&probe, b"")
            .and_then(|_| std::fs::remove_file(&probe))
            .map_err(|e| format!("cannot write in {}: {e}", parts.display()))?;
        Ok(Store {
            dir: dir.to_owned(),
            meta,
        })
    }

    fn parts(&self) -> PathBuf {
        self.dir.join("parts").join(&self.meta.hash)
    }

    /// The chunks on disk, sorted.
    pub fn chunks(&self) -> Result<Vec<Chunk>, String> {
        chunks_in(&self.parts())
    }

    /// Writes the rows of runs `first..first + rows.len()` (each row's cells as text).
    pub fn write_chunk<R: AsRef<[String]>>(&self, first: u64, rows: &[R]) -> Result<(), String> {
        let chunk = Chunk {
            first,
            end: first + rows.len() as u64,
        };
        let path = self.parts().join(chunk.file_name());
        write_atomic(&path, |f| {
            let mut w = csv::Writer::from_writer(f);
            w.write_record(&self.meta.columns)?;
            for row in rows {
                w.write_record(row.as_ref())?;
            }
            w.flush()?;
            Ok(())
        })
        .map_err(|e| e.to_string())
    }
}

pub(super) fn chunks_in(parts: &Path) -> Result<Vec<Chunk>, String> {
    let mut chunks = Vec::new();
    let entries = match std::fs::read_dir(parts) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(chunks),
        Err(e) => return Err(format!("cannot list {}: {e}", parts.display())),
    };
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot list {}: {e}", parts.display()))?;
        if let Some(c) = Chunk::parse(&entry.file_name().to_string_lossy()) {
            chunks.push(c);
        }
    }
    chunks.sort();
    Ok(chunks)
}

/// The runs of `range` not in `chunks` (sorted), as ranges.
pub fn missing(range: (u64, u64), chunks: &[Chunk]) -> Vec<(u64, u64)> {
    let mut out = Vec::new();
    let mut at = range.0;
    for c in chunks {
        if c.end <= at || c.first >= range.1 {
            continue;
        }
        if c.first > at {
            out.push((at, c.first.min(range.1)));
        }
        at = at.max(c.end);
    }
    if at < range.1 {
        out.push((at, range.1));
    }
    out
}

pub(super) fn ranges_text(ranges: &[(u64, u64)]) -> String {
    let shown: Vec<String> = ranges
        .iter()
        .take(10)
        .map(|&(a, b)| {
            if b == a + 1 {
                format!("{a}")
            } else {
                format!("{a}–{}", b - 1)
            }
        })
        .collect();
    let more = if ranges.len() > 10 {
        format!(" and {} more ranges", ranges.len() - 10)
    } else {
        String::new()
    };
    format!("{}{more}", shown.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_ranges_are_the_gaps() {
        let c = |first, end| Chunk { first, end };
        assert_eq!(
            missing((0, 10), &[c(2, 4), c(4, 6), c(8, 9)]),
            [(0, 2), (6, 8), (9, 10)]
        );
        assert_eq!(missing((3, 5), &[c(0, 10)]), []);
        assert_eq!(Chunk::parse(&c(12, 40).file_name()), Some(c(12, 40)));
        assert_eq!(Chunk::parse("runs-5-5.csv"), None);
    }
}
