//! The row writer of a running study: finished rows in, chunks on disk and (for a fresh study
//! of all its runs) the results files out.
//!
//! Rows arrive in the order the workers finish them. Runs are cut into aligned **blocks**
//! `[k CHUNK, (k + 1) CHUNK)` (cut to the to-do ranges); a block is written as a chunk as soon
//! as all its runs are in, so a study killed at any moment loses only the runs of incomplete
//! blocks. When streaming, every row also goes into the [`Results`] as soon as the rows of all
//! the runs before it are in. A complete block stays in memory until its rows are in the
//! results too; if more than [`MAX_WAITING`] blocks wait (a run far slower than the others),
//! streaming is given up and the results are assembled from the chunks at the end, so memory
//! stays bounded whatever happens.

use super::results::{Assembled, Results};
use super::store::Store;
use std::collections::BTreeMap;
use std::sync::mpsc;

/// Runs per chunk file (a chunk is written once all its runs are done).
pub const CHUNK: u64 = 4096;

/// The most blocks held in memory for the streamed results (a block's rows wait there until
/// every run before them is in).
pub const MAX_WAITING: usize = 8;

/// A finished run's row: its index and its cells in the study's columns.
pub type Row = (u64, Vec<String>);

/// A block of runs on its way to disk.
#[derive(Debug)]
struct Block {
    /// The block's rows so far, by run.
    rows: Vec<Option<Vec<String>>>,
    /// How many are in.
    n_in: usize,
    /// Written as a chunk already (it waits for the streamed results).
    written: bool,
}

impl Block {
    fn complete(&self) -> bool {
        self.n_in == self.rows.len()
    }
}

/// The blocks not yet done with, and where the streamed results are.
struct Writer<'a> {
    store: &'a Store,
    todo: &'a [(u64, u64)],
    pending: BTreeMap<u64, Block>,
    /// The streamed results; they hold runs `0..rows()`, so the next run they need is
    /// `rows()`.
    results: Option<Results>,
    /// The first failure to write a chunk.
    error: Option<String>,
}

impl Writer<'_> {
    /// Where `run`'s block starts and ends.
    fn block_of(&self, run: u64) -> (u64, u64) {
        let segment = self.todo[self.todo.partition_point(|&(a, _)| a <= run) - 1];
        let start = (run / CHUNK * CHUNK).max(segment.0);
        let end = ((run / CHUNK + 1) * CHUNK).min(segment.1);
        (start, end)
    }

    fn write_chunk(&mut self, first: u64, rows: &[Option<Vec<String>>]) {
        let rows: Vec<&[String]> = rows
            .iter()
            .map(|r| r.as_deref().expect("only runs that are in"))
            .collect();
        if let Err(e) = self.store.write_chunk(first, &rows) {
            self.error.get_or_insert(e);
        }
    }

    fn add(&mut self, run: u64, row: Vec<String>) {
        let (start, end) = self.block_of(run);
        let block = self.pending.entry(start).or_insert_with(|| Block {
            rows: vec![None; (end - start) as usize],
            n_in: 0,
            written: false,
        });
        block.rows[(run - start) as usize] = Some(row);
        block.n_in += 1;
        if block.complete() {
            let block = self.pending.remove(&start).expect("just found");
            self.write_chunk(start, &block.rows);
            if self.results.as_ref().is_some_and(|r| r.rows() < end) {
                // Its rows wait for the runs before them.
                let written = Block {
                    written: true,
                    ..block
                };
                self.pending.insert(start, written);
            }
        }
        self.stream();
    }

    /// Every row from the results' next run on that is in; then the blocks wholly streamed
    /// and written are let go.
    fn stream(&mut self) {
        let Some(results) = &mut self.results else {
            return;
        };
        loop {
            let next = results.rows();
            let start = next / CHUNK * CHUNK;
            let Some(row) = self
                .pending
                .get(&start)
                .and_then(|b| b.rows.get((next - start) as usize)?.as_ref())
            else {
                break;
            };
            if results.push(row.iter().map(String::as_str)).is_err() {
                // Assembled from the chunks at the end instead (which names the error).
                self.give_up_streaming();
                return;
            }
        }
        let next = results.rows();
        self.pending
            .retain(|&start, b| !(b.written && start + b.rows.len() as u64 <= next));
        if self.pending.len() > MAX_WAITING {
            self.give_up_streaming();
        }
    }

    fn give_up_streaming(&mut self) {
        self.results = None;
        self.pending.retain(|_, b| !b.written);
    }

    /// At the end (all done, or stopped): what is left as chunks of consecutive finished runs;
    /// the results if they hold every run.
    fn finish(mut self) -> Result<Option<Assembled>, String> {
        let incomplete = self.pending.values().any(|b| !b.complete());
        for (start, block) in std::mem::take(&mut self.pending) {
            if block.written {
                continue;
            }
            let mut i = 0;
            while i < block.rows.len() {
                if block.rows[i].is_none() {
                    i += 1;
                    continue;
                }
                let j = (i..block.rows.len())
                    .find(|&j| block.rows[j].is_none())
                    .unwrap_or(block.rows.len());
                self.write_chunk(start + i as u64, &block.rows[i..j]);
                i = j;
            }
        }
        if let Some(e) = self.error {
            return Err(e);
        }
        let runs = self.todo.last().map_or(0, |&(_, end)| end);
        match self.results {
            Some(results) if !incomplete && results.rows() == runs => Ok(results.finish().ok()),
            _ => Ok(None),
        }
    }
}

/// Receives finished rows (module documentation) until every sender is gone, and writes
/// them in chunks. With `results` (a fresh study of all the runs: one to-do range from 0) the
/// rows also stream into them; they are returned when they hold every run. A failure to
/// write them only means that they are assembled from the chunks afterwards.
pub fn write_rows(
    store: &Store,
    todo: &[(u64, u64)],
    rx: mpsc::Receiver<Vec<Row>>,
    results: Option<Results>,
) -> Result<Option<Assembled>, String> {
    let mut writer = Writer {
        store,
        todo,
        pending: BTreeMap::new(),
        results,
        error: None,
    };
    for (run, row) in rx.into_iter().flatten() {
        writer.add(run, row);
    }
    writer.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::design;
    use crate::study::results::assemble;
    use crate::study::store::Meta;

    /// A study directory of `runs` runs with three columns, without a study.
    fn study_dir(dir: &std::path::Path, runs: u64) -> Store {
        let meta = Meta {
            name: "t".into(),
            hash: "0123456789abcdef".into(),
            runs,
            columns: vec!["run".into(), "x".into(), "finish".into()],
            kinds: vec!["int".into(), "float".into(), "text".into()],
            factors: 1,
            levels: vec![None],
            design: design::Kind::Random,
        };
        std::fs::create_dir_all(dir.join("parts").join(&meta.hash)).expect("writable");
        let json = serde_json::to_string(&meta).expect("serialises");
        std::fs::write(dir.join("study.json"), json).expect("writable");
        Store {
            dir: dir.to_owned(),
            meta,
        }
    }

    fn row(run: u64) -> Row {
        let x = if run % 7 == 3 {
            String::new()
        } else {
            (run as f64 / 3.0).to_string()
        };
        (run, vec![run.to_string(), x, "ended".into()])
    }

    /// Rows as two workers send them: alternate runs, in batches of 64, and one slow run last.
    fn send(runs: impl Iterator<Item = u64>, slow: u64) -> mpsc::Receiver<Vec<Row>> {
        let (tx, rx) = mpsc::channel();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for run in runs.filter(|&r| r != slow) {
            let batch = if run % 2 == 0 { &mut a } else { &mut b };
            batch.push(row(run));
            if batch.len() == 64 {
                tx.send(std::mem::take(batch)).expect("received");
            }
        }
        tx.send(a).expect("received");
        tx.send(b).expect("received");
        tx.send(vec![row(slow)]).expect("received");
        rx
    }

    fn names(dir: &std::path::Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .expect("readable")
            .map(|e| {
                e.expect("an entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect()
    }

    /// Written results against those assembled from the chunks, and the chunks' runs.
    fn check(runs: u64, rx: mpsc::Receiver<Vec<Row>>, streamed: bool) {
        let tmp = tempfile::tempdir().expect("a temporary directory");
        let store = study_dir(tmp.path(), runs);
        let results = Results::create(tmp.path(), &store.meta).expect("writable");
        let out = write_rows(&store, &[(0, runs)], rx, Some(results)).expect("written");
        assert_eq!(out.is_some(), streamed);
        let chunks = store.chunks().expect("readable");
        let covered: u64 = chunks.iter().map(|c| c.end - c.first).sum();
        assert_eq!(covered, runs, "{chunks:?}");
        let read = |f: &str| std::fs::read(tmp.path().join(f)).expect("written");
        if streamed {
            let (csv, parquet) = (read("results.csv"), read("results.parquet"));
            assert_eq!(assemble(tmp.path()).expect("assembled").rows, runs);
            assert_eq!(read("results.csv"), csv);
            assert_eq!(read("results.parquet"), parquet);
        } else {
            let left = names(tmp.path());
            assert!(!left.iter().any(|n| n.starts_with("results")), "{left:?}");
        }
    }

    /// Rows that arrive out of order stream into the very results that assembling the
    /// chunks gives.
    #[test]
    fn streamed_results_are_the_assembled_ones() {
        check(2 * CHUNK + 5, send(0..2 * CHUNK + 5, 10), true);
    }

    /// A run slower than `MAX_WAITING` blocks of others: every chunk is still written as soon
    /// as it is complete, and the results are left to be assembled.
    #[test]
    fn a_very_slow_run_gives_up_streaming_not_chunks() {
        let runs = (MAX_WAITING as u64 + 2) * CHUNK;
        check(runs, send(0..runs, 1), false);
    }

    /// A stopped study leaves its finished runs as chunks and no results.
    #[test]
    fn a_stopped_study_leaves_chunks_and_no_results() {
        let tmp = tempfile::tempdir().expect("a temporary directory");
        let runs = 2 * CHUNK + 5;
        let store = study_dir(tmp.path(), runs);
        let results = Results::create(tmp.path(), &store.meta).expect("writable");
        let out = write_rows(&store, &[(0, runs)], send(0..CHUNK + 9, 5), Some(results));
        assert_eq!(out, Ok(None));
        let left = names(tmp.path());
        assert!(!left.iter().any(|n| n.starts_with("results")), "{left:?}");
        let chunks = store.chunks().expect("readable");
        let covered: u64 = chunks.iter().map(|c| c.end - c.first).sum();
        assert_eq!(covered, CHUNK + 9, "{chunks:?}");
    }
}
