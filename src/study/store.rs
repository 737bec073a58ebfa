//! The rows of a study on disk.
//!
//! Runs are written as **chunks**: `DIR/parts/<hash>/runs-<first>-<end>.csv`, one CSV file per
//! range of consecutive runs (`end` exclusive), each written whole (to a temporary name, then
//! renamed), so a study killed at any moment leaves only complete chunks. `DIR/study.json`
//! says which study the directory holds. [`assemble`] checks that the chunks cover every run
//! exactly once and streams them, in run order, into `DIR/results.csv` and
//! `DIR/results.parquet` (row groups of [`ROW_GROUP`] rows). A single-machine study, a resumed
//! one and a merge of shards all end in the same [`assemble`], so their results are the same
//! bytes.

use super::{Columns, Study};
use crate::output::row::Kind;
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Rows per Parquet row group (and the most rows held in memory while assembling).
pub const ROW_GROUP: usize = 65_536;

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

/// Writes `path` whole: to a temporary file beside it, then renamed over it.
pub fn write_whole(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp{}",
        path.extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        write(&mut f)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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
    fn file_name(self) -> String {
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
            write_whole(&meta_path, |f| f.write_all(text.as_bytes()))
                .map_err(|e| format!("cannot write {}: {e}", meta_path.display()))?;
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
    pub fn write_chunk(&self, first: u64, rows: &[Vec<String>]) -> Result<(), String> {
        let chunk = Chunk {
            first,
            end: first + rows.len() as u64,
        };
        let path = self.parts().join(chunk.file_name());
        write_whole(&path, |f| {
            let mut w = csv::Writer::from_writer(std::io::BufWriter::new(f));
            w.write_record(&self.meta.columns)?;
            for row in rows {
                w.write_record(row)?;
            }
            w.flush()?;
            Ok(())
        })
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

fn chunks_in(parts: &Path) -> Result<Vec<Chunk>, String> {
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

fn ranges_text(ranges: &[(u64, u64)]) -> String {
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

/// What [`assemble`] wrote.
#[derive(Debug, Clone)]
pub struct Assembled {
    pub rows: u64,
    pub csv: PathBuf,
    pub parquet: PathBuf,
}

/// Checks that the chunks in `dir` cover every run of its study once, and writes
/// `results.csv` and `results.parquet` from them, in run order.
pub fn assemble(dir: &Path) -> Result<Assembled, String> {
    let meta = Meta::read(dir)?;
    let parts_root = dir.join("parts");
    if let Ok(entries) = std::fs::read_dir(&parts_root) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name != meta.hash && !chunks_in(&e.path())?.is_empty() {
                return Err(format!(
                    "{} holds parts of another study (hash {name}; this study, in study.json, \
                     is {}): remove them or merge them in their own directory",
                    parts_root.display(),
                    meta.hash
                ));
            }
        }
    }
    let parts = parts_root.join(&meta.hash);
    let chunks = chunks_in(&parts)?;
    let mut duplicates = Vec::new();
    let mut reach = 0u64;
    for c in &chunks {
        if c.first < reach {
            duplicates.push((c.first, reach.min(c.end)));
        }
        reach = reach.max(c.end);
    }
    if !duplicates.is_empty() {
        return Err(format!(
            "runs written twice: {} (in {}; remove the extra parts)",
            ranges_text(&duplicates),
            parts.display()
        ));
    }
    let gaps = missing((0, meta.runs), &chunks);
    if !gaps.is_empty() {
        let n: u64 = gaps.iter().map(|(a, b)| b - a).sum();
        return Err(format!(
            "{n} of {} runs are missing: {} (run the missing shards, or `study run --resume`)",
            meta.runs,
            ranges_text(&gaps)
        ));
    }
    if let Some(c) = chunks.last().filter(|c| c.end > meta.runs) {
        return Err(format!(
            "{}: runs past the study's {} runs",
            c.file_name(),
            meta.runs
        ));
    }

    let csv_path = dir.join("results.csv");
    let parquet_path = dir.join("results.parquet");
    let kinds = meta.kinds();
    let mut rows = 0u64;
    write_whole(&csv_path, |csv_file| {
        write_whole(&parquet_path, |pq_file| {
            let mut csv = csv::Writer::from_writer(std::io::BufWriter::new(&mut *csv_file));
            csv.write_record(&meta.columns)?;
            let mut pq = ParquetRows::new(pq_file, &meta.columns, &kinds).map_err(io)?;
            for c in &chunks {
                let path = parts.join(c.file_name());
                let mut reader = csv::Reader::from_path(&path)?;
                let mut n = 0u64;
                for record in reader.records() {
                    let record = record?;
                    if record.len() != meta.columns.len() {
                        return Err(io(format!(
                            "{}: a row with {} cells",
                            path.display(),
                            record.len()
                        )));
                    }
                    csv.write_record(&record)?;
                    pq.push(&record).map_err(io)?;
                    n += 1;
                }
                if n != c.end - c.first {
                    return Err(io(format!(
                        "{}: {n} rows for {} runs",
                        path.display(),
                        c.end - c.first
                    )));
                }
                rows += n;
            }
            csv.flush()?;
            pq.close().map_err(io)
        })
    })
    .map_err(|e| format!("cannot write the results in {}: {e}", dir.display()))?;
    Ok(Assembled {
        rows,
        csv: csv_path,
        parquet: parquet_path,
    })
}

fn io(e: impl ToString) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Buffers rows column by column and writes them as Parquet row groups.
struct ParquetRows<'a> {
    writer: SerializedFileWriter<&'a mut std::fs::File>,
    kinds: Vec<Kind>,
    floats: Vec<(Vec<f64>, Vec<i16>)>,
    ints: Vec<(Vec<i64>, Vec<i16>)>,
    texts: Vec<(Vec<ByteArray>, Vec<i16>)>,
    /// Per column: its index in its kind's buffer.
    slot: Vec<usize>,
    buffered: usize,
}

impl<'a> ParquetRows<'a> {
    fn new(
        file: &'a mut std::fs::File,
        names: &[String],
        kinds: &[Kind],
    ) -> parquet::errors::Result<Self> {
        let mut fields = Vec::new();
        let mut slot = Vec::new();
        let (mut nf, mut ni, mut nt) = (0, 0, 0);
        for (i, (name, kind)) in names.iter().zip(kinds).enumerate() {
            let (physical, logical) = match kind {
                Kind::Float => (Physical::DOUBLE, None),
                Kind::Int => (Physical::INT64, None),
                Kind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            };
            let repetition = if i == 0 {
                Repetition::REQUIRED
            } else {
                Repetition::OPTIONAL
            };
            fields.push(Arc::new(
                Type::primitive_type_builder(name, physical)
                    .with_repetition(repetition)
                    .with_logical_type(logical)
                    .build()?,
            ));
            let counter = match kind {
                Kind::Float => &mut nf,
                Kind::Int => &mut ni,
                Kind::Text => &mut nt,
            };
            slot.push(*counter);
            *counter += 1;
        }
        let schema = Arc::new(
            Type::group_type_builder("schema")
                .with_fields(fields)
                .build()?,
        );
        let props = Arc::new(
            WriterProperties::builder()
                .set_created_by(format!("tumbleweed {}", env!("CARGO_PKG_VERSION")))
                .build(),
        );
        Ok(ParquetRows {
            writer: SerializedFileWriter::new(file, schema, props)?,
            kinds: kinds.to_vec(),
            floats: vec![Default::default(); nf],
            ints: vec![Default::default(); ni],
            texts: vec![Default::default(); nt],
            slot,
            buffered: 0,
        })
    }

    fn push(&mut self, record: &csv::StringRecord) -> Result<(), String> {
        for (i, cell) in record.iter().enumerate() {
            let s = self.slot[i];
            let present = !cell.is_empty();
            match self.kinds[i] {
                Kind::Float => {
                    let (values, levels) = &mut self.floats[s];
                    if present {
                        values.push(
                            cell.parse()
                                .map_err(|_| format!("`{cell}` is not a number"))?,
                        );
                    }
                    levels.push(present as i16);
                }
                Kind::Int => {
                    let (values, levels) = &mut self.ints[s];
                    if present {
                        values.push(
                            cell.parse()
                                .map_err(|_| format!("`{cell}` is not a count"))?,
                        );
                    }
                    levels.push(present as i16);
                }
                Kind::Text => {
                    let (values, levels) = &mut self.texts[s];
                    if present {
                        values.push(ByteArray::from(cell.as_bytes().to_vec()));
                    }
                    levels.push(present as i16);
                }
            }
        }
        self.buffered += 1;
        if self.buffered == ROW_GROUP {
            self.flush().map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    fn flush(&mut self) -> parquet::errors::Result<()> {
        if self.buffered == 0 {
            return Ok(());
        }
        let mut group = self.writer.next_row_group()?;
        let mut i = 0;
        while let Some(mut column) = group.next_column()? {
            let s = self.slot[i];
            // The `run` column is required: no definition levels.
            fn levels(i: usize, l: &[i16]) -> Option<&[i16]> {
                (i != 0).then_some(l)
            }
            match column.untyped() {
                ColumnWriter::DoubleColumnWriter(w) => {
                    let (v, l) = &self.floats[s];
                    w.write_batch(v, levels(i, l), None)?;
                }
                ColumnWriter::Int64ColumnWriter(w) => {
                    let (v, l) = &self.ints[s];
                    w.write_batch(v, levels(i, l), None)?;
                }
                ColumnWriter::ByteArrayColumnWriter(w) => {
                    let (v, l) = &self.texts[s];
                    w.write_batch(v, levels(i, l), None)?;
                }
                _ => unreachable!("the schema has only these physical types"),
            }
            column.close()?;
            i += 1;
        }
        group.close()?;
        for (v, l) in &mut self.floats {
            v.clear();
            l.clear();
        }
        for (v, l) in &mut self.ints {
            v.clear();
            l.clear();
        }
        for (v, l) in &mut self.texts {
            v.clear();
            l.clear();
        }
        self.buffered = 0;
        Ok(())
    }

    fn close(mut self) -> parquet::errors::Result<()> {
        self.flush()?;
        self.writer.close()?;
        Ok(())
    }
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
