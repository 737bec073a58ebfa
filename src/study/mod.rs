//! Design studies: a scenario run over a design of factor values — any numeric scenario key,
//! vector components by index and the derived wind keys — with one row of results per run,
//! streamed to disk, resumable, and split into shards for a cluster.
//!
//! - [`file`](mod@file): the study file; [`factor`] and [`design`]: what each run sets;
//! - [`store`]: the rows on disk (chunks of runs), resume and merge; [`results`]:
//!   `results.parquet` and `results.csv`; [`exec`]: running the runs in parallel;
//! - [`report`]: the analysis written at the end (plots, shares, sensitivities).

pub mod design;
pub mod exec;
pub mod factor;
pub mod file;
pub mod keep;
pub mod report;
pub mod results;
mod rng;
pub mod slurm;
mod sobol;
mod sobol_table;
pub mod store;
pub mod writer;

use crate::output::row::{Column, Kind};
use crate::output::summary::RunMetrics;
use crate::scenario::{self, keys, Origin, Override, ScenarioError};
use crate::toml_lines::{keys_in_order, line_of_offset, line_of_path};
use design::Design;
use factor::{Dist, Factor};
use file::{FactorSpec, KeepSpec, StudyFile};
use std::path::Path;

/// Which runs keep their full outputs.
#[derive(Debug, Clone)]
pub enum Keep {
    First(u64),
    Where(keep::Predicate),
}

/// A study ready to run: every value checked.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study's name (the study file's stem, or `<scenario>-sweep`).
    pub name: String,
    /// Where it was written, for messages.
    pub file: String,
    pub base: scenario::Base,
    /// The scenario with the fixed overrides, checked once, into which each run's factor
    /// values are patched.
    pub runs: scenario::Runs,
    /// Overrides every run applies before its factors: `[set]`, `duration`, the command line.
    pub fixed: Vec<Override>,
    pub factors: Vec<Factor>,
    pub design: Design,
    /// The result columns written, as indices into [`RunMetrics::COLUMNS`].
    pub metrics: Vec<usize>,
    pub keep: Option<Keep>,
    /// A hash of everything that decides the results (see [`Study::hash`]).
    pub hash: u64,
}

/// The columns a study writes: `run`, one per factor, then the chosen metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub names: Vec<String>,
    pub kinds: Vec<Kind>,
}

/// What a study file may not do; the caller adds the file and line.
fn error(
    file: &str,
    line: Option<usize>,
    key: Option<&str>,
    message: impl Into<String>,
) -> ScenarioError {
    ScenarioError {
        origin: Origin::File {
            file: file.to_owned(),
            line,
        },
        key: key.map(str::to_owned),
        message: message.into(),
    }
}

/// The columns written by default: all but the wall time, the one figure that differs
/// between two runs of the same study.
pub fn default_metrics() -> Vec<usize> {
    (0..RunMetrics::COLUMNS.len())
        .filter(|&i| RunMetrics::COLUMNS[i].name != "wall_time_s")
        .collect()
}

impl Study {
    /// Reads a study file; `extra` overrides (from the command line) apply after its `[set]`.
    pub fn read(path: &Path, extra: &[Override]) -> Result<Study, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            error(
                &file,
                None,
                None,
                format!("cannot read the study file: {e}"),
            )
        })?;
        let spec: StudyFile = toml::from_str(&text).map_err(|e| {
            error(
                &file,
                e.span().map(|s| line_of_offset(&text, s.start)),
                None,
                scenario::plain_message(e.message().trim()),
            )
        })?;
        let top = |key: &str| line_of_path(&text, [key]);

        // The scenario: a built-in, or a file relative to the study file.
        let scenario_spec = if scenario::BUILTIN_SCENARIOS
            .iter()
            .any(|b| b.name == spec.scenario)
            || Path::new(&spec.scenario).is_absolute()
        {
            spec.scenario.clone()
        } else {
            let dir = path.parent().unwrap_or(Path::new(""));
            dir.join(&spec.scenario).display().to_string()
        };
        let base = scenario::read(&scenario_spec)?;

        let mut fixed = Vec::new();
        if let Some(set) = &spec.set {
            let mut flat = Vec::new();
            flatten(set, "", &mut flat);
            for (key, value) in flat {
                let top_key = key.split('.').next().unwrap_or(&key).to_owned();
                let line = line_of_path(&text, ["set", key.as_str()])
                    .or_else(|| line_of_path(&text, ["set", top_key.as_str()]));
                fixed.push(Override {
                    key,
                    value,
                    origin: Origin::File {
                        file: file.clone(),
                        line,
                    },
                });
            }
        }
        if let Some(d) = spec.duration {
            fixed.push(Override::number(
                "duration",
                d,
                Origin::File {
                    file: file.clone(),
                    line: top("duration"),
                },
            ));
        }
        fixed.extend_from_slice(extra);

        let mut factors = Vec::new();
        let specs = spec.factors.clone().unwrap_or_default();
        for key in keys_in_order(&text, "factors") {
            let Some(f) = specs.get(&key) else { continue };
            let line = line_of_path(&text, ["factors", key.as_str()]);
            let dist = factor_dist(f).map_err(|m| error(&file, line, Some(&key), m))?;
            factors.push(Factor { key, dist, line });
        }
        let kind = spec.design.unwrap_or(design::Kind::Grid);
        let design = Design::new(
            kind,
            &factors,
            spec.runs,
            spec.replicates.unwrap_or(1),
            spec.seed.unwrap_or(0),
        )
        .map_err(|m| {
            let key = ["runs", "replicates", "design"]
                .into_iter()
                .find(|k| top(k).is_some() && m.contains(k))
                .unwrap_or("design");
            error(&file, top(key), None, m)
        })?;

        let metrics = match &spec.metrics {
            None => default_metrics(),
            Some(names) => names
                .iter()
                .map(|n| {
                    RunMetrics::COLUMNS
                        .iter()
                        .position(|c| c.name == n)
                        .ok_or_else(|| {
                            let all: Vec<&str> =
                                RunMetrics::COLUMNS.iter().map(|c| c.name).collect();
                            error(
                                &file,
                                top("metrics"),
                                Some("metrics"),
                                format!("no metric `{n}` (metrics: {})", all.join(", ")),
                            )
                        })
                })
                .collect::<Result<_, _>>()?,
        };
        let name = path
            .file_stem()
            .map_or_else(|| "study".to_owned(), |s| s.to_string_lossy().into_owned());
        let mut study = Study::assemble(name, file.clone(), base, fixed, factors, design, metrics)?;
        if let Some(keep) = &spec.keep_trajectories {
            let line = top("keep_trajectories");
            study.keep = Some(
                study
                    .keep_rule(keep)
                    .map_err(|m| error(&file, line, Some("keep_trajectories"), m))?,
            );
        }
        Ok(study)
    }

    /// A grid study from parts (the quick `sweep --vary` form).
    pub fn grid(
        name: String,
        file: String,
        base: scenario::Base,
        fixed: Vec<Override>,
        factors: Vec<Factor>,
    ) -> Result<Study, ScenarioError> {
        let design = Design::new(design::Kind::Grid, &factors, None, 1, 0)
            .map_err(|m| error(&file, None, None, m))?;
        Study::assemble(name, file, base, fixed, factors, design, default_metrics())
    }

    /// The study from its parts, checked before any run: no factor twice or also fixed, and
    /// the first run's scenario resolves (every key exists and takes its value); the
    /// scenario is prepared for patching each run's values in.
    fn assemble(
        name: String,
        file: String,
        base: scenario::Base,
        fixed: Vec<Override>,
        factors: Vec<Factor>,
        design: Design,
        metrics: Vec<usize>,
    ) -> Result<Study, ScenarioError> {
        check_factors(&file, &factors, &fixed)?;
        let first = overrides(&file, &fixed, &factors, &design, 0);
        let runs = base.vary(&first, factors.len())?;
        if design.runs() > 0 {
            scenario::resolve(&runs.load(&first)?)?;
        }
        let mut study = Study {
            name,
            file,
            base,
            runs,
            fixed,
            factors,
            design,
            metrics,
            keep: None,
            hash: 0,
        };
        study.hash = study.compute_hash();
        Ok(study)
    }

    fn keep_rule(&self, spec: &KeepSpec) -> Result<Keep, String> {
        Ok(match spec {
            KeepSpec::First(n) => Keep::First(*n),
            KeepSpec::Where(text) => {
                let columns = self.columns();
                let names: Vec<&str> = columns.names.iter().map(String::as_str).collect();
                let p = keep::Predicate::parse(text, &names)?;
                p.check_types(|n| {
                    columns
                        .names
                        .iter()
                        .position(|c| c == n)
                        .is_some_and(|i| columns.kinds[i] != Kind::Text)
                })?;
                Keep::Where(p)
            }
        })
    }

    /// The overrides of run `run`: the fixed ones, then the factors' values.
    pub fn overrides(&self, run: u64) -> Vec<Override> {
        overrides(&self.file, &self.fixed, &self.factors, &self.design, run)
    }

    /// The columns written.
    pub fn columns(&self) -> Columns {
        let mut names = vec!["run".to_owned()];
        let mut kinds = vec![Kind::Int];
        for f in &self.factors {
            names.push(f.key.clone());
            kinds.push(Kind::Float);
        }
        for &i in &self.metrics {
            let Column { name, kind } = RunMetrics::COLUMNS[i];
            names.push(name.to_owned());
            kinds.push(kind);
        }
        Columns { names, kinds }
    }

    /// FNV-1a over everything that decides the rows: the scenario as read, the fixed
    /// overrides, the factors, the design and the columns — so parts of different studies
    /// are never merged, and a resumed study is the one that was started.
    fn compute_hash(&self) -> u64 {
        let text = format!(
            "{}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{}",
            env!("CARGO_PKG_VERSION"),
            self.base.table(),
            self.fixed
                .iter()
                .map(|o| (&o.key, &o.value))
                .collect::<Vec<_>>(),
            self.factors
                .iter()
                .map(|f| (&f.key, &f.dist))
                .collect::<Vec<_>>(),
            (
                self.design.kind,
                self.design.points,
                self.design.replicates,
                self.design.seed
            ),
            self.columns(),
            self.name,
        );
        text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
        })
    }
}

/// No factor twice or also fixed, and every factor's key a key.
fn check_factors(file: &str, factors: &[Factor], fixed: &[Override]) -> Result<(), ScenarioError> {
    let at = |f: &Factor| Origin::File {
        file: file.to_owned(),
        line: f.line,
    };
    for (i, f) in factors.iter().enumerate() {
        if let Some(g) = factors[..i].iter().find(|g| g.key == f.key) {
            return Err(ScenarioError {
                origin: at(f),
                key: Some(f.key.clone()),
                message: format!("varied twice (also at {})", at(g)),
            });
        }
        if let Some(o) = fixed.iter().find(|o| o.key == f.key) {
            return Err(ScenarioError {
                origin: at(f),
                key: Some(f.key.clone()),
                message: format!("both varied and set (at {})", o.origin),
            });
        }
        keys::KeyPath::parse(&f.key).map_err(|m| ScenarioError {
            origin: at(f),
            key: Some(f.key.clone()),
            message: m,
        })?;
    }
    Ok(())
}

/// The overrides of run `run`: the fixed ones, then the factors' values (a design of no
/// runs gives the factors' first values, for the checks).
fn overrides(
    file: &str,
    fixed: &[Override],
    factors: &[Factor],
    design: &Design,
    run: u64,
) -> Vec<Override> {
    let values = if design.runs() > 0 {
        design.values(run)
    } else {
        vec![0.0; factors.len()]
    };
    let mut overrides = fixed.to_vec();
    overrides.extend(factors.iter().zip(values).map(|(f, v)| {
        Override::number(
            &f.key,
            v,
            Origin::File {
                file: file.to_owned(),
                line: f.line,
            },
        )
    }));
    overrides
}

/// `[set]` keys: quoted dotted keys, or nested tables, flattened to dotted keys.
fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flatten(t, &key, out),
            _ => out.push((key, v.clone())),
        }
    }
}

/// The distribution a factor's spec gives, every value checked.
fn factor_dist(f: &FactorSpec) -> Result<Dist, String> {
    let given: Vec<&str> = [
        ("uniform", f.uniform.is_some()),
        ("log_uniform", f.log_uniform.is_some()),
        ("normal", f.normal.is_some()),
        ("values", f.values.is_some()),
        ("linspace", f.linspace.is_some()),
    ]
    .into_iter()
    .filter_map(|(k, g)| g.then_some(k))
    .collect();
    let [kind] = given[..] else {
        return Err(format!(
            "give exactly one of uniform = [low, high], log_uniform = [low, high], \
             normal = [mean, sd] (with optional min, max), values = [...] or \
             linspace = [start, stop, count]; got {}",
            if given.is_empty() {
                "none".to_owned()
            } else {
                given.join(" and ")
            }
        ));
    };
    if kind != "normal" && (f.min.is_some() || f.max.is_some()) {
        return Err("`min` and `max` truncate a normal factor only".into());
    }
    let finite = |v: &[f64]| {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(format!("`{kind}` needs finite numbers"))
        }
    };
    let range = |[low, high]: [f64; 2]| {
        finite(&[low, high])?;
        if low > high {
            Err(format!("`{kind}` = [{low}, {high}]: low > high"))
        } else {
            Ok((low, high))
        }
    };
    Ok(match kind {
        "uniform" => {
            let (low, high) = range(f.uniform.expect("given"))?;
            Dist::Uniform { low, high }
        }
        "log_uniform" => {
            let (low, high) = range(f.log_uniform.expect("given"))?;
            if low <= 0.0 {
                return Err(format!("`log_uniform` needs 0 < low, got {low}"));
            }
            Dist::LogUniform { low, high }
        }
        "normal" => {
            let [mean, sd] = f.normal.expect("given");
            finite(&[mean, sd])?;
            if sd < 0.0 {
                return Err(format!("`normal` = [{mean}, {sd}]: sd < 0"));
            }
            let (min, max) = (
                f.min.unwrap_or(f64::NEG_INFINITY),
                f.max.unwrap_or(f64::INFINITY),
            );
            if min.is_nan() || max.is_nan() || min >= max {
                return Err(format!("`min` = {min} must be below `max` = {max}"));
            }
            if sd == 0.0 && !(min..=max).contains(&mean) {
                return Err("sd = 0 and the mean is outside [min, max]".into());
            }
            Dist::Normal { mean, sd, min, max }
        }
        "values" => {
            let v = f.values.clone().expect("given");
            finite(&v)?;
            if v.is_empty() {
                return Err("`values` is empty".into());
            }
            Dist::Values(v)
        }
        _ => {
            let (start, stop, count) = f.linspace.expect("given");
            finite(&[start, stop])?;
            if count == 0 {
                return Err("`linspace` needs a count ≥ 1".into());
            }
            Dist::Linspace { start, stop, count }
        }
    })
}
