//! A study's results: `DIR/results.csv` and `DIR/results.parquet`, one row per run in run
//! order (Parquet row groups of [`ROW_GROUP`] rows), each written whole.
//!
//! They are written in one of two ways, with the same bytes. [`assemble`] checks that the
//! chunks on disk cover every run exactly once and streams them into the results: after a
//! resumed study, a merge of shards, or a study whose rows could not be streamed. A fresh,
//! unsharded study streams its rows into [`Results`] as they come in, in run order, beside
//! its chunks (`exec`), so the results are done when the last run is, instead of being read
//! back from the chunks afterwards (≈ 4 µs a row on one core while the other one idles: 26 ms
//! at the end of a 6720-run study with every metric).

use super::store::{chunks_in, missing, ranges_text, Meta};
use crate::output::row::Kind;
use crate::output::AtomicFile;
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Rows per Parquet row group (and the most rows held in memory while writing them).
pub const ROW_GROUP: usize = 65_536;

/// What [`assemble`] or [`Results::finish`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Assembled {
    pub rows: u64,
    pub csv: PathBuf,
    pub parquet: PathBuf,
}

/// `results.csv` and `results.parquet` being written, a row at a time in run order, under
/// temporary names until [`Results::finish`] (dropped unfinished, neither appears).
pub struct Results {
    csv: csv::Writer<AtomicFile>,
    parquet: ParquetRows<AtomicFile>,
    dir: PathBuf,
    rows: u64,
}

impl std::fmt::Debug for Results {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Results")
            .field("dir", &self.dir)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

/// A failure to write the results in `dir`.
fn cannot_write(dir: &Path, e: impl std::fmt::Display) -> String {
    format!("cannot write the results in {}: {e}", dir.display())
}

impl Results {
    /// Starts the results of the study `meta` in `dir` (the header of the CSV).
    pub fn create(dir: &Path, meta: &Meta) -> Result<Results, String> {
        let csv_file = AtomicFile::create(&dir.join("results.csv")).map_err(|e| e.to_string())?;
        let pq_file =
            AtomicFile::create(&dir.join("results.parquet")).map_err(|e| e.to_string())?;
        let mut csv = csv::Writer::from_writer(csv_file);
        csv.write_record(&meta.columns)
            .map_err(|e| cannot_write(dir, e))?;
        let parquet = ParquetRows::new(pq_file, &meta.columns, &meta.kinds())
            .map_err(|e| cannot_write(dir, e))?;
        Ok(Results {
            csv,
            parquet,
            dir: dir.to_owned(),
            rows: 0,
        })
    }

    /// Appends the next run's row (its cells as text, one per column).
    pub fn push<'c>(&mut self, cells: impl Iterator<Item = &'c str> + Clone) -> Result<(), String> {
        self.csv
            .write_record(cells.clone())
            .map_err(|e| cannot_write(&self.dir, e))?;
        self.parquet
            .push(cells)
            .map_err(|e| cannot_write(&self.dir, e))?;
        self.rows += 1;
        Ok(())
    }

    /// Rows so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes the last row group and the Parquet footer, and puts both files in place (the
    /// Parquet file first).
    pub fn finish(self) -> Result<Assembled, String> {
        let dir = self.dir;
        let pq_file = self.parquet.finish().map_err(|e| cannot_write(&dir, e))?;
        pq_file.commit().map_err(|e| e.to_string())?;
        let csv_file = self
            .csv
            .into_inner()
            .map_err(|e| cannot_write(&dir, e.error()))?;
        csv_file.commit().map_err(|e| e.to_string())?;
        Ok(Assembled {
            rows: self.rows,
            csv: dir.join("results.csv"),
            parquet: dir.join("results.parquet"),
        })
    }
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

    let mut results = Results::create(dir, &meta)?;
    for c in &chunks {
        let path = parts.join(c.file_name());
        let unreadable = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let mut reader = csv::Reader::from_path(&path).map_err(|e| unreadable(&e))?;
        let before = results.rows();
        for record in reader.records() {
            let record = record.map_err(|e| unreadable(&e))?;
            if record.len() != meta.columns.len() {
                return Err(unreadable(&format!("a row with {} cells", record.len())));
            }
            results.push(record.iter())?;
        }
        let n = results.rows() - before;
        if n != c.end - c.first {
            return Err(unreadable(&format!(
                "{n} rows for {} runs",
                c.end - c.first
            )));
        }
    }
    results.finish()
}

/// Buffers rows column by column and writes them as Parquet row groups.
struct ParquetRows<W: Write + Send> {
    writer: SerializedFileWriter<W>,
    kinds: Vec<Kind>,
    floats: Vec<(Vec<f64>, Vec<i16>)>,
    ints: Vec<(Vec<i64>, Vec<i16>)>,
    texts: Vec<(Vec<ByteArray>, Vec<i16>)>,
    /// Per column: its index in its kind's buffer.
    slot: Vec<usize>,
    buffered: usize,
}

impl<W: Write + Send> ParquetRows<W> {
    fn new(file: W, names: &[String], kinds: &[Kind]) -> parquet::errors::Result<Self> {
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

    fn push<'c>(&mut self, cells: impl Iterator<Item = &'c str>) -> Result<(), String> {
        for (i, cell) in cells.enumerate() {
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

    /// Writes the last row group and the footer; the file.
    fn finish(mut self) -> parquet::errors::Result<W> {
        self.flush()?;
        self.writer.into_inner()
    }
}
