//! `tumbleweed simulate`: load the scenario, pick the terrain (compiled built-in or an
//! interpreted `.surf` file), run, and write the trajectory, summary and plots.

use super::{prepare, Error, SimulateArgs};
use crate::output;
use crate::output::summary::Summary;
use crate::run::{self, Ending, Progress};
use crate::scenario::{self, Resolved};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::{Surface, SurfaceParams};

/// A run that failed part-way (its outputs were written).
#[derive(Debug, thiserror::Error)]
#[error("the run failed at t = {t} s: {message}\n(what was sampled so far is in {})", dir.display())]
pub struct RunFailed {
    pub t: f64,
    pub message: String,
    pub dir: PathBuf,
}

pub fn run(args: &SimulateArgs) -> Result<(), Error> {
    let overrides = args.scenario.overrides(&[])?;
    let loaded = scenario::load(&args.scenario.scenario, &overrides)?;
    run_loaded(&loaded, args, true)
}

/// Runs an already loaded scenario with the outputs `args` ask for; `report`: print the
/// report on stdout (a study keeping a run's outputs does not).
pub(crate) fn run_loaded(
    loaded: &scenario::Loaded,
    args: &SimulateArgs,
    report: bool,
) -> Result<(), Error> {
    let resolved = scenario::resolve(loaded)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&resolved.name));
    let job = Job {
        resolved: &resolved,
        sources: &loaded.sources,
        out_dir: &out_dir,
        args,
        report,
    };

    prepare::on_terrain(&resolved, &loaded.sources, args.quiet, &job)
}

struct Job<'a> {
    resolved: &'a Resolved,
    sources: &'a scenario::Sources,
    out_dir: &'a Path,
    args: &'a SimulateArgs,
    report: bool,
}

impl prepare::TerrainJob for &Job<'_> {
    type Output = ();

    fn run<S: Surface<f64> + SurfaceParams + Clone>(
        self,
        surface: S,
        evaluation: &'static str,
    ) -> Result<(), Error> {
        let scenario = self.resolved;
        let prepared =
            prepare::prepare(surface, evaluation, scenario, self.sources, self.args.quiet)?;
        let (info, terrain) = (prepared.info.clone(), prepared.terrain.clone());
        std::fs::create_dir_all(self.out_dir)
            .map_err(|e| format!("cannot create {}: {e}", self.out_dir.display()))?;

        let mut bar = ProgressBar::new(!self.args.quiet && std::io::stderr().is_terminal());
        if !self.args.quiet {
            eprintln!(
                "simulating {} on {} ({evaluation}) for {} s …",
                scenario.name, info.name, scenario.duration
            );
        }
        let result = run::run(prepared.dynamics, prepared.initial, scenario, &mut bar);

        let csv = self.out_dir.join("trajectory.csv");
        output::write_atomic(&csv, |w| output::write_csv(w, &result.samples))?;
        let summary = Summary::new(
            scenario,
            &info,
            result.metrics.clone(),
            result.final_state,
            Some(result.samples.len()),
        );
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
                extent: scenario.plot_extent,
            };
            written.extend(crate::plot::write_plots(self.out_dir, &input)?);
        }
        if !self.args.no_replay {
            let run = crate::replay::ReplayRun {
                name: scenario.name.clone(),
                samples: result.samples.iter().map(Into::into).collect(),
                geometry: (&scenario.components).into(),
                wind: scenario.environment.wind.into(),
            };
            let runs = std::slice::from_ref(&run);
            let ground = crate::replay::sample_terrain(
                runs,
                &|x, y| height_at(&terrain, x, y),
                scenario.plot_extent,
            );
            let title = format!("{} on {}", scenario.name, info.name);
            let input = crate::replay::ReplayInput {
                title: &title,
                runs,
                terrain: &ground,
            };
            written.push(crate::replay::write_replay(self.out_dir, &input)?);
        }
        if self.report {
            print_report(&summary, &written);
        }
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
pub(crate) fn print_report(summary: &Summary, written: &[PathBuf]) {
    let m = &summary.metrics;
    println!("scenario        {}", summary.scenario);
    println!(
        "finished        {} at t = {} s",
        m.finish.as_str(),
        fmt(m.t_end)
    );
    println!("distance        {:.3} m", m.distance);
    println!(
        "final centre    ({}, {}, {}) m",
        fmt(m.final_x),
        fmt(m.final_y),
        fmt(m.final_z)
    );
    println!("max |roll β|    {} deg", fmt(m.max_abs_roll_deg));
    println!(
        "swing range     [{}, {}] deg",
        fmt(m.swing_min_deg),
        fmt(m.swing_max_deg)
    );
    println!("harvested       {} J", fmt(m.harvested_energy));
    println!(
        "min N / max μ   {} N / {}",
        fmt(m.min_normal_force),
        fmt(m.max_mu_req)
    );
    println!(
        "energy balance  {} J (relative {})",
        fmt(m.energy_balance_residual),
        fmt(m.energy_balance_relative)
    );
    println!(
        "steps           {} accepted, {} rejected, {} evaluations",
        m.steps_accepted, m.steps_rejected, m.evaluations
    );
    println!("wall time       {:.3} s", m.wall_time_s);
    for path in written {
        println!("wrote           {}", path.display());
    }
}

fn fmt(x: f64) -> String {
    if !x.is_finite() {
        "n/a".into()
    } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
        format!("{x:.3e}")
    } else {
        format!("{x:.3}")
    }
}

/// A one-line progress bar on stderr, shown only on a terminal and only once the run has
/// taken more than half a second.
pub(crate) struct ProgressBar {
    enabled: bool,
    started: Instant,
    shown: bool,
    last_percent: i64,
}

impl ProgressBar {
    pub(crate) fn new(enabled: bool) -> Self {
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
