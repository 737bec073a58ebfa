//! `tumbleweed study run|merge|report|slurm`: design studies (see [`crate::study`]).

use super::{prepare, simulate, Error};
use crate::output::summary::RunMetrics;
use crate::run;
use crate::scenario::{self, Override};
use crate::study::exec::{self, Options, ProgressMode, Runner, Shard};
use crate::study::results;
use crate::study::store::{self, Store};
use crate::study::Study;
use std::path::{Path, PathBuf};
use tumbleweed_runtime::{Surface, SurfaceParams};

/// `tumbleweed study …`.
#[derive(Debug, clap::Subcommand)]
pub enum StudyCommand {
    /// Run a study: every run of its design, rows streamed to DIR/results.parquet and
    /// DIR/results.csv, then the report.
    Run(RunArgs),
    /// Assemble the parts of a sharded study into DIR/results.{parquet,csv} (the same bytes
    /// as one unsharded run), naming missing or duplicate runs.
    Merge {
        /// The study's output directory.
        dir: PathBuf,
        /// Skip the report.
        #[arg(long)]
        no_report: bool,
    },
    /// Plots, shares of finish reasons and a sensitivity ranking of a finished study.
    Report {
        /// The study's output directory.
        dir: PathBuf,
        /// The metrics to plot against every factor [default: harvested_energy, distance,
        /// min_normal_force, max_abs_roll_deg].
        #[arg(long, value_delimiter = ',')]
        metrics: Vec<String>,
    },
    /// Write (and with --submit, submit) a Slurm array job of N shards plus a merge job that
    /// runs after them.
    Slurm(SlurmArgs),
}

/// `tumbleweed study run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The study file (TOML).
    pub study: PathBuf,
    /// Output directory [default: out/<study file's stem>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs at a time [default: the machine's cores].
    #[arg(long)]
    pub jobs: Option<std::num::NonZeroUsize>,
    /// Run only shard I of N (0-based), writing DIR/parts/; merge with `study merge`.
    /// Default: from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT, or Kubernetes'
    /// JOB_COMPLETION_INDEX with TUMBLEWEED_SHARDS.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Complete a study that was stopped: run only the runs not on disk yet.
    #[arg(long)]
    pub resume: bool,
    /// Override a scenario key for every run, after the study's [set] (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Skip the report at the end.
    #[arg(long)]
    pub no_report: bool,
    /// No progress on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `tumbleweed study slurm`.
#[derive(Debug, clap::Args)]
pub struct SlurmArgs {
    /// The study file (TOML).
    pub study: PathBuf,
    /// Array tasks (shards).
    #[arg(long)]
    pub shards: u64,
    /// Output directory, on a file system every node sees [default: out/<study>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// CPUs per shard (each shard runs that many runs at a time).
    #[arg(long, default_value_t = 1)]
    pub cpus: u32,
    /// Extra `#SBATCH` lines, e.g. `--sbatch "--partition=short" --sbatch "--time=01:00:00"`.
    #[arg(long, allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// Submit with sbatch (else only write the scripts).
    #[arg(long)]
    pub submit: bool,
}

/// Carries out a study command.
pub fn run(command: StudyCommand) -> Result<(), Error> {
    match command {
        StudyCommand::Run(args) => run_study(&args),
        StudyCommand::Merge { dir, no_report } => {
            let assembled = results::assemble(&dir)?;
            println!(
                "merged {} runs into {} and {}",
                assembled.rows,
                assembled.parquet.display(),
                assembled.csv.display()
            );
            if !no_report {
                report(&dir, &[])?;
            }
            Ok(())
        }
        StudyCommand::Report { dir, metrics } => report(&dir, &metrics),
        StudyCommand::Slurm(args) => crate::study::slurm::run(&args.study, &slurm_options(&args)?),
    }
}

fn slurm_options(args: &SlurmArgs) -> Result<crate::study::slurm::Options, Error> {
    let study = Study::read(&args.study, &[])?;
    if args.shards == 0 {
        return Err("--shards must be at least 1".into());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&study.name));
    Ok(crate::study::slurm::Options {
        shards: args.shards,
        out,
        cpus: args.cpus.max(1),
        sbatch: args.sbatch.clone(),
        submit: args.submit,
        runs: study.design.runs(),
    })
}

fn report(dir: &Path, metrics: &[String]) -> Result<(), Error> {
    let report = crate::study::report::write(dir, metrics)?;
    print!("{}", report.text);
    Ok(())
}

/// Parses `I/N`.
fn parse_shard(text: &str, origin: &str) -> Result<Shard, String> {
    let bad = || format!("{origin}: expected I/N with 0 ≤ I < N (e.g. 0/4), got `{text}`");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (index, count): (u64, u64) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if count == 0 || index >= count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// The shard: `--shard`, else Slurm's array variables, else Kubernetes' indexed job.
fn shard(args: &RunArgs) -> Result<Option<Shard>, String> {
    if let Some(text) = &args.shard {
        return parse_shard(text, "--shard").map(Some);
    }
    let var = |k: &str| std::env::var(k).ok().filter(|v| !v.trim().is_empty());
    if let (Some(id), Some(count)) = (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT")) {
        let min = var("SLURM_ARRAY_TASK_MIN").unwrap_or_else(|| "0".into());
        let (id, min): (u64, u64) = (
            id.parse()
                .map_err(|_| format!("SLURM_ARRAY_TASK_ID = `{id}` is not a number"))?,
            min.parse()
                .map_err(|_| format!("SLURM_ARRAY_TASK_MIN = `{min}` is not a number"))?,
        );
        let text = format!("{}/{count}", id.saturating_sub(min));
        return parse_shard(&text, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT").map(Some);
    }
    if let Some(index) = var("JOB_COMPLETION_INDEX") {
        let count = var("TUMBLEWEED_SHARDS").ok_or(
            "JOB_COMPLETION_INDEX is set but not TUMBLEWEED_SHARDS (the job's completions)",
        )?;
        return parse_shard(
            &format!("{index}/{count}"),
            "JOB_COMPLETION_INDEX/TUMBLEWEED_SHARDS",
        )
        .map(Some);
    }
    Ok(None)
}

fn run_study(args: &RunArgs) -> Result<(), Error> {
    let extra = args
        .set
        .iter()
        .map(|s| Override::parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    let study = Study::read(&args.study, &extra)?;
    let shard = shard(args)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&study.name));
    let jobs = args
        .jobs
        .map(|n| n.get())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let progress = ProgressMode::detect(args.quiet);
    execute(
        &study,
        &out,
        jobs,
        shard,
        args.resume,
        progress,
        !args.no_report,
    )
    .map(|_| ())
}

/// Runs `study` into `out` and, when all its runs are on disk, assembles the results (and
/// the report). Shared with `sweep`.
pub(crate) fn execute(
    study: &Study,
    out: &Path,
    jobs: usize,
    shard: Option<Shard>,
    resume: bool,
    progress: ProgressMode,
    with_report: bool,
) -> Result<exec::Outcome, Error> {
    let store = Store::open(out, study)?;
    let range = shard.map_or((0, study.design.runs()), |s| s.range(study.design.runs()));
    let on_disk = store.chunks()?;
    let left = store::missing(range, &on_disk);
    let n_left: u64 = left.iter().map(|(a, b)| b - a).sum();
    if !resume && n_left < range.1 - range.0 {
        return Err(format!(
            "{} already holds {} runs of this study: add --resume to complete it, or choose \
             another --out",
            out.display(),
            range.1 - range.0 - n_left
        )
        .into());
    }
    if progress != ProgressMode::Quiet {
        let what = shard.map_or(String::new(), |s| {
            format!(
                " (shard {}/{}: runs {}–{})",
                s.index,
                s.count,
                range.0,
                range.1.max(1) - 1
            )
        });
        eprintln!(
            "study {}: {} runs{what}, {} to do, on {jobs} threads → {}",
            study.name,
            study.design.runs(),
            n_left,
            out.display()
        );
    }
    let runner = StudyRunner { study, out };
    let outcome = exec::run(
        study,
        &store,
        Options {
            jobs,
            shard,
            progress,
        },
        &runner,
    )?;
    if outcome.stopped {
        return Err(format!(
            "stopped: {} runs finished and are on disk in {}; complete the study with --resume",
            outcome.ran + outcome.skipped,
            out.join("parts").display()
        )
        .into());
    }
    println!(
        "{} runs ({} failed, {} already on disk) on {jobs} threads",
        outcome.ran, outcome.failed, outcome.skipped
    );
    if shard.is_some_and(|s| s.count > 1) {
        println!(
            "wrote runs {}–{} to {}; when every shard is done: tumbleweed study merge {}",
            range.0,
            range.1.max(1) - 1,
            out.join("parts").display(),
            out.display()
        );
        return Ok(outcome);
    }
    let assembled = match outcome.results.clone() {
        Some(streamed) => streamed,
        None => results::assemble(out)?,
    };
    println!(
        "wrote {} and {}",
        assembled.parquet.display(),
        assembled.csv.display()
    );
    if with_report {
        report(out, &[])?;
    }
    Ok(outcome)
}

/// A run of a study: the scenario with the run's overrides, on its terrain.
struct StudyRunner<'a> {
    study: &'a Study,
    out: &'a Path,
}

impl Runner for StudyRunner<'_> {
    fn run(&self, _run: u64, overrides: &[Override]) -> RunMetrics {
        let result = (|| -> Result<RunMetrics, Error> {
            let loaded = self.study.runs.load(overrides)?;
            let resolved = scenario::resolve(&loaded)?;
            prepare::on_terrain(
                &resolved,
                &loaded.sources,
                true,
                MetricsJob {
                    scenario: &resolved,
                    sources: &loaded.sources,
                },
            )
        })();
        result.unwrap_or_else(|e| RunMetrics::not_run(e.to_string()))
    }

    fn keep(&self, run: u64, overrides: &[Override]) -> Result<(), String> {
        let dir = self.out.join("trajectories").join(format!("run-{run:010}"));
        let loaded = self.study.runs.load(overrides).map_err(|e| e.to_string())?;
        let cli = <super::Cli as clap::Parser>::try_parse_from([
            "tumbleweed",
            "simulate",
            &self.study.name,
            "--quiet",
            "--out",
            &dir.display().to_string(),
        ])
        .map_err(|e| e.to_string())?;
        let super::Command::Simulate(args) = cli.command else {
            unreachable!("parsed as simulate")
        };
        match simulate::run_loaded(&loaded, &args, false) {
            Ok(()) => Ok(()),
            // A failed run's outputs are written too: that is what keeping it is for.
            Err(e) if e.downcast_ref::<simulate::RunFailed>().is_some() => Ok(()),
            Err(e) => Err(e.to_string()),
        }
    }
}

/// The lean run of one study point.
pub(crate) struct MetricsJob<'a> {
    pub scenario: &'a scenario::Resolved,
    pub sources: &'a scenario::Sources,
}

impl prepare::TerrainJob for MetricsJob<'_> {
    type Output = RunMetrics;

    fn run<S: Surface<f64> + SurfaceParams + Clone>(
        self,
        surface: S,
        evaluation: &'static str,
    ) -> Result<RunMetrics, Error> {
        let prepared = prepare::prepare(surface, evaluation, self.scenario, self.sources, true)?;
        // The lean path: the metrics computed inside the integration, no output samples.
        let result = run::run_lean(prepared.dynamics, prepared.initial, self.scenario);
        Ok(result.metrics)
    }
}

#[cfg(test)]
mod tests {
    use super::parse_shard;

    #[test]
    fn shards_parse_and_stay_in_range() {
        assert_eq!(parse_shard("1/4", "x").unwrap().index, 1);
        for bad in ["4/4", "1/0", "x/2", "1", "-1/3"] {
            assert!(parse_shard(bad, "--shard").is_err(), "{bad}");
        }
    }
}
