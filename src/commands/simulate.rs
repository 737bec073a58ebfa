//! `tumbleweed simulate`: load the scenario, pick the terrain (compiled built-in or an
//! interpreted `.surf` file), run, and write the trajectory, summary and plots.

use super::{Error, SimulateArgs};
use crate::output::{self, summary::SurfaceInfo};
use crate::run::{self, Ending, Progress};
use crate::scenario::{self, Override, Resolved, ScenarioError};
use crate::surfaces::{with_builtin_surface, BUILTIN_SURFACES};
use crate::terrain;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::{Dynamics, Surface, SurfaceParams};

/// A run that failed part-way (its outputs were written).
#[derive(Debug, thiserror::Error)]
#[error("the run failed at t = {t} s: {message}\n(what was sampled so far is in {})", dir.display())]
pub struct RunFailed {
    pub t: f64,
    pub message: String,
    pub dir: PathBuf,
}

pub fn run(args: &SimulateArgs) -> Result<(), Error> {
    let mut overrides = Vec::new();
    let option = |key: &str, value: String, flag: &str| Override {
        key: key.to_owned(),
        option: format!("{flag} {value}"),
        value,
    };
    for set in &args.set {
        overrides.push(Override::parse_set(set)?);
    }
    if let Some(v) = args.duration {
        overrides.push(option("duration", toml_number(v), "--duration"));
    }
    if let Some(v) = args.rtol {
        overrides.push(option("integrator.rtol", toml_number(v), "--rtol"));
    }
    if let Some(v) = args.atol {
        overrides.push(option("integrator.atol", toml_number(v), "--atol"));
    }
    if let Some(v) = args.sample {
        overrides.push(option("integrator.sample", toml_number(v), "--sample"));
    }
    if let Some(spec) = &args.surface {
        overrides.push(option("surface.source", format!("{spec:?}"), "--surface"));
    }
    let loaded = scenario::load(&args.scenario, &overrides)?;
    let resolved = scenario::resolve(&loaded)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&resolved.name));
    let job = Job {
        resolved: &resolved,
        sources: &loaded.sources,
        out_dir: &out_dir,
        args,
    };

    let source = resolved.surface.as_str();
    if terrain::split_spec(source).0.ends_with(".surf") {
        let (path, name) = terrain::split_spec(source);
        let file = terrain::compile_file(Path::new(path))?;
        eprint!("{}", file.warnings);
        let ir = terrain::select(path, &file.surfaces, name)?;
        let surface = tumbleweed_codegen::interp::InterpretedSurface::new(ir);
        return job.run(surface, "interpreted");
    }
    let key = source.to_ascii_lowercase();
    match with_builtin_surface!(key.as_str(), |s| job.run(s, "compiled")) {
        Some(result) => result,
        None => {
            let names: Vec<&str> = BUILTIN_SURFACES.iter().map(|b| b.key).collect();
            Err(loaded
                .sources
                .error(
                    "surface.source",
                    format!(
                        "`{source}` is neither a built-in surface ({}) nor a .surf file",
                        names.join(", ")
                    ),
                )
                .into())
        }
    }
}

/// A number as TOML text (`1e-8` stays a float).
fn toml_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

struct Job<'a> {
    resolved: &'a Resolved,
    sources: &'a scenario::Sources,
    out_dir: &'a Path,
    args: &'a SimulateArgs,
}

impl Job<'_> {
    fn run<S: Surface<f64> + SurfaceParams + Clone>(
        &self,
        mut surface: S,
        evaluation: &'static str,
    ) -> Result<(), Error> {
        let scenario = self.resolved;
        for (name, value) in &scenario.surface_params {
            let key = format!("surface.params.{name}");
            terrain::set_params(&mut surface, [(name.as_str(), *value)])
                .map_err(|e| self.sources.error(&key, e.to_string()))?;
        }
        let info = SurfaceInfo {
            source: scenario.surface.clone(),
            name: surface.surface_name().to_owned(),
            evaluation,
            params: (0..surface.param_count())
                .map(|i| (surface.param_name(i).to_owned(), surface.param_value(i)))
                .collect(),
        };
        let r = scenario.rover.params().r;
        let initial = scenario
            .initial
            .build(&surface, r)
            .map_err(|e| self.sources.error("initial.contact_xy", e.to_string()))?;
        // Where the surface is not a height field over (x, y), the builder walks along ∇f to
        // the nearest surface point; a contact point far from the one asked for is an error,
        // not a silent change of the scenario.
        let (x, y) = (scenario.initial.x, scenario.initial.y);
        let r_w = initial.r_w();
        let moved = ((r_w.x - x).powi(2) + (r_w.y - y).powi(2)).sqrt();
        if moved > r {
            return Err(self
                .sources
                .error(
                    "initial.contact_xy",
                    format!(
                        "the surface has no point above or below ({x}, {y}); the nearest one is \
                         ({:.3}, {:.3}, {:.3}), {moved:.3} m away",
                        r_w.x, r_w.y, r_w.z
                    ),
                )
                .into());
        }
        if moved > 1e-9 * (1.0 + x.abs().max(y.abs())) && !self.args.quiet {
            eprintln!(
                "note: the surface is (nearly) vertical at ({x}, {y}): the contact point starts at \
                 ({:.6}, {:.6}, {:.6}), {moved:.3e} m away",
                r_w.x, r_w.y, r_w.z
            );
        }
        let terrain = surface.clone();
        let dynamics =
            Dynamics::new(surface, scenario.rover, scenario.environment).map_err(|e| {
                ScenarioError {
                    origin: scenario::Origin::File {
                        file: self.sources.file().to_owned(),
                        line: None,
                    },
                    key: Some(e.field.to_owned()),
                    message: e.reason.to_owned(),
                }
            })?;
        std::fs::create_dir_all(self.out_dir)
            .map_err(|e| format!("cannot create {}: {e}", self.out_dir.display()))?;

        let mut bar = ProgressBar::new(!self.args.quiet && std::io::stderr().is_terminal());
        if !self.args.quiet {
            eprintln!(
                "simulating {} on {} ({evaluation}) for {} s …",
                scenario.name, info.name, scenario.duration
            );
        }
        let result = run::run(dynamics, initial, scenario, &mut bar);

        let csv = self.out_dir.join("trajectory.csv");
        output::write_atomic(&csv, |w| output::write_csv(w, &result.samples))?;
        let summary = output::summary::summary(scenario, &info, &result);
        let json = self.out_dir.join("summary.json");
        output::write_atomic(&json, |w| {
            serde_json::to_writer_pretty(&mut *w, &summary)?;
            w.write_all(b"\n")
        })?;
        let mut written = vec![csv, json];
        if !self.args.no_plots {
            let plot_samples: Vec<crate::plot::PlotSample> = result
                .samples
                .iter()
                .map(crate::plot::PlotSample::from)
                .collect();
            let height = |x: f64, y: f64| height_at(&terrain, x, y);
            let title = format!("{} on {}", scenario.name, info.name);
            let input = crate::plot::PlotInput {
                title: &title,
                samples: &plot_samples,
                height: &height,
                extent: None,
            };
            written.extend(crate::plot::write_plots(self.out_dir, &input)?);
        }
        print_report(&summary, &written, result.wall_time_s);
        match result.ending {
            Ending::Failed { t, message } => Err(RunFailed {
                t,
                message,
                dir: self.out_dir.to_owned(),
            }
            .into()),
            _ => Ok(()),
        }
    }
}

/// The height `z` of the surface above `(x, y)`: Newton on `f` along the vertical, from `z = 0`.
/// `None` where it does not converge (no surface above that point, or a vertical wall).
pub fn height_at<S: Surface<f64>>(surface: &S, x: f64, y: f64) -> Option<f64> {
    let mut z = 0.0;
    for _ in 0..50 {
        let e = surface.eval(&Vector3::new(x, y, z));
        // A (nearly) vertical surface, or NaN: no height there.
        if e.grad.z.is_nan() || e.grad.z.abs() <= 1e-12 {
            return None;
        }
        let step = e.f / e.grad.z;
        z -= step;
        if step.abs() <= 1e-10 * (1.0 + z.abs()) {
            return z.is_finite().then_some(z);
        }
    }
    None
}

/// The lines a person reads after a run (stdout).
fn print_report(summary: &serde_json::Value, written: &[PathBuf], wall: f64) {
    let s = summary;
    println!("scenario        {}", s["scenario"].as_str().unwrap_or("?"));
    println!(
        "finished        {} at t = {} s",
        s["finish"].as_str().unwrap_or("?"),
        fmt(&s["final_state"]["t"])
    );
    println!(
        "distance        {:.3} m",
        s["distance"].as_f64().unwrap_or(f64::NAN)
    );
    let rs = &s["final_state"]["r_s"];
    println!(
        "final centre    ({}, {}, {}) m",
        fmt(&rs[0]),
        fmt(&rs[1]),
        fmt(&rs[2])
    );
    println!("max |roll β|    {} deg", fmt(&s["max_abs_roll_deg"]));
    println!(
        "swing range     [{}, {}] deg",
        fmt(&s["swing_range_deg"][0]),
        fmt(&s["swing_range_deg"][1])
    );
    println!("harvested       {} J", fmt(&s["harvested_energy"]));
    println!(
        "min N / max μ   {} N / {}",
        fmt(&s["min_normal_force"]),
        fmt(&s["max_mu_req"])
    );
    println!(
        "energy balance  {} J (relative {})",
        fmt(&s["energy_balance_residual"]["absolute_j"]),
        fmt(&s["energy_balance_residual"]["relative"])
    );
    let st = &s["steps"];
    println!(
        "steps           {} accepted, {} rejected, {} evaluations",
        st["accepted"], st["rejected"], st["evaluations"]
    );
    println!("wall time       {:.3} s", wall);
    for path in written {
        println!("wrote           {}", path.display());
    }
}

fn fmt(v: &serde_json::Value) -> String {
    match v.as_f64() {
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) => format!("{x:.3e}"),
        Some(x) => format!("{x:.3}"),
        None => "n/a".into(),
    }
}

/// A one-line progress bar on stderr, shown only on a terminal and only once the run has
/// taken more than half a second.
struct ProgressBar {
    enabled: bool,
    started: Instant,
    shown: bool,
    last_percent: i64,
}

impl ProgressBar {
    fn new(enabled: bool) -> Self {
        ProgressBar {
            enabled,
            started: Instant::now(),
            shown: false,
            last_percent: -1,
        }
    }
}

impl Progress for ProgressBar {
    fn update(&mut self, t: f64, duration: f64) {
        if !self.enabled || self.started.elapsed().as_secs_f64() < 0.5 {
            return;
        }
        let percent = ((t / duration) * 100.0).clamp(0.0, 100.0) as i64;
        if percent == self.last_percent {
            return;
        }
        self.last_percent = percent;
        self.shown = true;
        let filled = (percent / 4) as usize;
        eprint!(
            "\r[{}{}] {percent:3}%  t = {t:.2} s",
            "#".repeat(filled),
            " ".repeat(25 - filled)
        );
    }
    fn finish(&mut self) {
        if self.shown {
            eprintln!();
        }
    }
}
