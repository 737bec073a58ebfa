//! Running a study's runs in parallel (a rayon pool whose workers take the runs one at a
//! time), streaming finished rows to chunks on disk, reporting progress, and stopping cleanly
//! on Ctrl-C / SIGTERM with every finished run written.

use super::results::{Assembled, Results};
use super::store::{self, Store};
use super::writer::{write_rows, Row};
use super::{Keep, Study};
use crate::output::row::Kind;
use crate::output::summary::RunMetrics;
use crate::scenario::Override;
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Finished rows a worker hands to the row writer at once. One message per run woke the
/// writer thread for every run (a futex call and, on a busy machine, two context switches
/// that evict the worker's caches: time that counts no instructions of the run's own); a
/// batch wakes it once per `BATCH` runs. The rows reach disk no later than before: a chunk
/// is written only when all its runs are in, and a stopped study flushes every batch.
const BATCH: usize = 64;

/// A worker's finished rows on their way to the writer, sent [`BATCH`] at a time; what is
/// left is sent when the worker runs out of runs (or it stopped: on drop).
struct Rows {
    tx: mpsc::Sender<Vec<Row>>,
    batch: Vec<Row>,
}

impl Rows {
    fn new(tx: mpsc::Sender<Vec<Row>>) -> Self {
        Rows {
            tx,
            batch: Vec::with_capacity(BATCH),
        }
    }

    fn push(&mut self, row: Row) {
        self.batch.push(row);
        if self.batch.len() >= BATCH {
            self.send();
        }
    }

    fn send(&mut self) {
        if !self.batch.is_empty() {
            let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
            // The writer only goes away when every sender has.
            let _ = self.tx.send(batch);
        }
    }
}

impl Drop for Rows {
    fn drop(&mut self) {
        self.send();
    }
}

/// Set by Ctrl-C / SIGTERM: no new run starts.
static STOP: AtomicBool = AtomicBool::new(false);

/// How progress is shown on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// Nothing.
    Quiet,
    /// A bar redrawn in place (stderr is a terminal).
    Bar,
    /// A line every so often (stderr is a file or pipe, e.g. a Slurm log).
    Lines(Duration),
}

impl ProgressMode {
    /// A bar on a terminal, else a line every 10 s (`TUMBLEWEED_PROGRESS_SECS` changes it).
    pub fn detect(quiet: bool) -> ProgressMode {
        if quiet {
            ProgressMode::Quiet
        } else if std::io::stderr().is_terminal() {
            ProgressMode::Bar
        } else {
            let secs = std::env::var("TUMBLEWEED_PROGRESS_SECS")
                .ok()
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|s| *s > 0.0)
                .unwrap_or(10.0);
            ProgressMode::Lines(Duration::from_secs_f64(secs))
        }
    }
}

/// A shard: part `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// The runs of this shard: a contiguous block, `[I n / N, (I + 1) n / N)`.
    pub fn range(self, runs: u64) -> (u64, u64) {
        let at = |i: u64| ((i as u128 * runs as u128) / self.count as u128) as u64;
        (at(self.index), at(self.index + 1))
    }
}

/// Options of a study run.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub jobs: usize,
    pub shard: Option<Shard>,
    pub progress: ProgressMode,
}

/// How a study run went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    /// Runs this invocation ran.
    pub ran: u64,
    /// Of those, runs that failed or could not start.
    pub failed: u64,
    /// Runs of the range already on disk before (resume).
    pub skipped: u64,
    /// Stopped by a signal before the range was done.
    pub stopped: bool,
    /// The results files, when the rows were streamed into them as the runs finished (a
    /// fresh, unsharded study that ran to the end); else they are still to be assembled.
    pub results: Option<Assembled>,
}

/// What a run is: its metrics from its overrides.
pub trait Runner: Sync {
    fn run(&self, run: u64, overrides: &[Override]) -> RunMetrics;
    /// Writes the full outputs of a kept run.
    fn keep(&self, run: u64, overrides: &[Override]) -> Result<(), String>;
}

/// A row's cells as text, in the study's columns.
fn row_cells(study: &Study, run: u64, values: &[f64], metrics: &RunMetrics) -> Vec<String> {
    let cells = metrics.cells();
    let mut row = Vec::with_capacity(1 + values.len() + study.metrics.len());
    row.push(run.to_string());
    row.extend(values.iter().map(|v| v.to_string()));
    row.extend(study.metrics.iter().map(|&i| cells[i].text()));
    row
}

fn kept(study: &Study, run: u64, row: &[String]) -> bool {
    match &study.keep {
        None => false,
        Some(Keep::First(n)) => run < *n,
        Some(Keep::Where(p)) => {
            let columns = study.columns();
            p.eval(|name| {
                let i = columns
                    .names
                    .iter()
                    .position(|c| c == name)
                    .expect("checked when parsed");
                let cell = row[i].as_str();
                match columns.kinds[i] {
                    Kind::Text => super::keep::Value::Text((!cell.is_empty()).then_some(cell)),
                    _ => super::keep::Value::Number(cell.parse().ok()),
                }
            })
        }
    }
}

/// Runs the runs of `study` in `options.shard` (all by default) that `store` does not hold
/// yet.
pub fn run(
    study: &Study,
    store: &Store,
    options: Options,
    runner: &dyn Runner,
) -> Result<Outcome, String> {
    let runs = study.design.runs();
    let range = options.shard.map_or((0, runs), |s| s.range(runs));
    let todo = store::missing(range, &store.chunks()?);
    let n_todo: u64 = todo.iter().map(|(a, b)| b - a).sum();
    let skipped = (range.1 - range.0) - n_todo;
    // Run k of the to-do list is `todo_run(k)`.
    let starts: Vec<u64> = todo
        .iter()
        .scan(0u64, |acc, (a, b)| {
            let s = *acc;
            *acc += b - a;
            Some(s)
        })
        .collect();
    let todo_run = |k: u64| {
        let i = starts.partition_point(|&s| s <= k) - 1;
        todo[i].0 + (k - starts[i])
    };

    // A fresh study of all the runs streams its rows into the results as they come in.
    let whole = options.shard.is_none_or(|s| s.count == 1) && todo == [(0, runs)];
    let results = whole
        .then(|| Results::create(&store.dir, &store.meta))
        .transpose()?;

    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
    STOP.store(false, Ordering::SeqCst);
    let done = AtomicU64::new(0);
    let failed = AtomicU64::new(0);
    let finished = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<Vec<Row>>();
    // Named threads (`tw-run-N`, `tw-rows`, `tw-progress`), as `top -H`, gdb and
    // `benches/study-sched.sh` show them.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .thread_name(|i| format!("tw-run-{i}"))
        .build()
        .map_err(|e| format!("cannot start {} threads: {e}", options.jobs))?;
    let started = Instant::now();
    let mut keep_errors = Vec::new();

    let write_result = std::thread::scope(|scope| {
        // Nothing waits on the writer yet if it cannot start; the progress line is only shown.
        let writer = std::thread::Builder::new()
            .name("tw-rows".into())
            .spawn_scoped(scope, || write_rows(store, &todo, rx, results))
            .map_err(|e| format!("cannot start the row writer's thread: {e}"))?;
        let progress = std::thread::Builder::new()
            .name("tw-progress".into())
            .spawn_scoped(scope, || {
                show_progress(options.progress, n_todo, &done, &failed, &finished, started)
            })
            .inspect_err(|e| eprintln!("warning: no progress shown (cannot start its thread: {e})"))
            .ok();
        let keep_error = std::sync::Mutex::new(Vec::new());
        // Each worker takes the next run from one shared counter until none is left. A rayon
        // parallel iterator split the runs into pieces that, once small, are not split again
        // and cannot be stolen: one worker finished up to ≈ 200 ms before the other
        // (`benches/study-sched.sh`). Taken one at a time, the tail is one run (≈ 0.5 ms),
        // and runs start in index order, so chunks fill in order and few are pending at once.
        let next = AtomicU64::new(0);
        pool.broadcast(|_| {
            let mut rows = Rows::new(tx.clone());
            while !STOP.load(Ordering::Relaxed) {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= n_todo {
                    break;
                }
                let run = todo_run(k);
                let overrides = study.overrides(run);
                let values = study.design.values(run);
                let metrics = runner.run(run, &overrides);
                if metrics.finish.is_failure() {
                    failed.fetch_add(1, Ordering::Relaxed);
                }
                let row = row_cells(study, run, &values, &metrics);
                if kept(study, run, &row) {
                    if let Err(e) = runner.keep(run, &overrides) {
                        keep_error
                            .lock()
                            .expect("no panics while held")
                            .push(format!("run {run}: {e}"));
                    }
                }
                rows.push((run, row));
                done.fetch_add(1, Ordering::Relaxed);
            }
        });
        // The writer stops once every sender is gone: the workers' went with their loops.
        drop(tx);
        let written = writer.join().expect("the row writer does not panic");
        finished.store(true, Ordering::SeqCst);
        if let Some(progress) = progress {
            progress
                .join()
                .expect("the progress reporter does not panic");
        }
        keep_errors = keep_error.into_inner().expect("no panics while held");
        written
    });
    let results = write_result?;
    if !keep_errors.is_empty() {
        eprintln!(
            "warning: could not keep the outputs of {} runs: {}",
            keep_errors.len(),
            keep_errors.join("; ")
        );
    }
    let ran = done.load(Ordering::SeqCst);
    let stopped = ran < n_todo;
    Ok(Outcome {
        ran,
        failed: failed.load(Ordering::SeqCst),
        skipped,
        stopped,
        results: results.filter(|_| !stopped),
    })
}

fn show_progress(
    mode: ProgressMode,
    total: u64,
    done: &AtomicU64,
    failed: &AtomicU64,
    finished: &AtomicBool,
    started: Instant,
) {
    let line = |done: u64| {
        let elapsed = started.elapsed().as_secs_f64();
        let rate = done as f64 / elapsed.max(1e-9);
        let eta = if done > 0 {
            (total - done) as f64 / rate
        } else {
            f64::NAN
        };
        let eta = if eta.is_finite() {
            format!("{:.0} s", eta)
        } else {
            "?".into()
        };
        format!(
            "{done}/{total} runs, {} failed, {rate:.0} runs/s, ETA {eta}",
            failed.load(Ordering::Relaxed)
        )
    };
    let (tick, bar) = match mode {
        ProgressMode::Quiet => return,
        ProgressMode::Bar => (Duration::from_millis(200), true),
        ProgressMode::Lines(every) => (every, false),
    };
    let mut last = Instant::now();
    let mut stderr = std::io::stderr();
    while !finished.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(50).min(tick));
        if last.elapsed() < tick {
            continue;
        }
        last = Instant::now();
        let d = done.load(Ordering::Relaxed);
        if bar {
            let width = 30;
            let filled = (d as f64 / total.max(1) as f64 * width as f64) as usize;
            let _ = write!(
                stderr,
                "\r[{}{}] {}",
                "#".repeat(filled),
                " ".repeat(width - filled.min(width)),
                line(d)
            );
        } else {
            let _ = writeln!(stderr, "study: {}", line(d));
        }
    }
    let d = done.load(Ordering::Relaxed);
    if bar {
        let _ = writeln!(stderr, "\r{}{}", line(d), " ".repeat(20));
    } else {
        let _ = writeln!(stderr, "study: {}", line(d));
    }
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn shards_cover_the_runs_once() {
        for (runs, count) in [(10u64, 3u64), (4, 4), (3, 5), (1_000_000_000, 7)] {
            let mut at = 0;
            for index in 0..count {
                let (a, b) = Shard { index, count }.range(runs);
                assert_eq!(a, at);
                at = b;
            }
            assert_eq!(at, runs);
        }
    }
}
