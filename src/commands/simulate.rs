//! `tumbleweed simulate`: load the scenario, pick the terrain (compiled built-in or an
//! interpreted `.surf` file), run, and write the trajectory, summary and plots.

use super::{prepare, Error, SimulateArgs};
use crate::output;
use crate::output::summary::Summary;
use crate::run::{self, Progress};
use crate::scenario::{self, Resolved};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::{Surface, SurfaceParams};

/// A run that failed part-way (its outputs were written).
#[derive(Debug, thiserror::Error)]
#[error("the run failed at t = {} s: {message}\n(what was sampled so far is in {})", time(*t), dir.display())]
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
        // Before the run: an unwritable place fails now, not after the simulation.
        let mut out = output::OutputDir::create(self.out_dir)?;

        let mut bar = ProgressBar::new(!self.args.quiet && std::io::stderr().is_terminal());
        if !self.args.quiet {
            eprintln!(
                "simulating {} on {} ({evaluation}) for {} s …",
                scenario.name, info.name, scenario.duration
            );
        }
        let result = run::run(prepared.dynamics, prepared.initial, scenario, &mut bar);

        out.write("trajectory.csv", |w| output::write_csv(w, &result.samples))?;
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
            for path in crate::plot::write_plots(out.staging(), &input)? {
                out.add(path);
            }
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
            let html = crate::replay::page(&input);
            out.write("replay.html", |w| w.write_all(html.as_bytes()))?;
        }
        // The summary comes last and lists every file of the run, itself included.
        out.add("summary.json");
        let mut summary = Summary::new(
            scenario,
            &info,
            result.metrics.clone(),
            result.final_state,
            Some(result.samples.len()),
        );
        summary.files = out.files().to_vec();
        out.write("summary.json", |w| summary.write_json(w))?;
        let written: Vec<PathBuf> = out.files().iter().map(|f| out.path().join(f)).collect();
        out.commit()?;
        // The time the run ended, the same on stdout and (for a failure) stderr.
        let ended = result
            .ending
            .failure()
            .map_or(summary.metrics.t_end, |(t, _)| t);
        if self.report {
            // A closed stdout does not hide a failed run.
            if let Err(e) = print_report(&summary, ended, &written) {
                if result.ending.failure().is_none() {
                    return Err(e.into());
                }
            }
        }
        match result.ending.failure() {
            Some((t, message)) => Err(RunFailed {
                t,
                message: message.to_owned(),
                dir: self.out_dir.to_owned(),
            }
            .into()),
            None => Ok(()),
        }
    }
}

/// The height `z` of the surface above `(x, y)`: Newton on `f` along the vertical, from `z = 0`.
/// `None` where it does not converge (no surface above that point, or a vertical wall) and off
/// the surface's domain.
pub fn height_at<S: Surface<f64>>(surface: &S, x: f64, y: f64) -> Option<f64> {
    // Off a terrain model's grid there is no ground.
    if surface.domain().is_some_and(|d| !d.contains(x, y)) {
        return None;
    }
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
pub(crate) fn print_report(
    summary: &Summary,
    ended: f64,
    written: &[PathBuf],
) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    let m = &summary.metrics;
    writeln!(out, "scenario        {}", summary.scenario)?;
    writeln!(
        out,
        "finished        {} at t = {} s",
        m.finish.as_str(),
        time(ended)
    )?;
    writeln!(out, "distance        {} m", fmt(m.distance))?;
    writeln!(
        out,
        "final centre    ({}, {}, {}) m",
        fmt(m.final_x),
        fmt(m.final_y),
        fmt(m.final_z)
    )?;
    writeln!(out, "max |roll β|    {} deg", fmt(m.max_abs_roll_deg))?;
    writeln!(
        out,
        "swing range     [{}, {}] deg",
        fmt(m.swing_min_deg),
        fmt(m.swing_max_deg)
    )?;
    writeln!(out, "harvested       {} J", fmt(m.harvested_energy))?;
    if summary.parameters.control.is_some() {
        writeln!(
            out,
            "motor           {} J work, {} J spent driving",
            fmt(m.motor_work),
            fmt(m.motor_energy_spent)
        )?;
    }
    writeln!(
        out,
        "min N / max μ   {} N / {}",
        fmt(m.min_normal_force),
        fmt(m.max_mu_req)
    )?;
    writeln!(
        out,
        "energy balance  {} J (relative {})",
        fmt(m.energy_balance_residual),
        fmt(m.energy_balance_relative)
    )?;
    writeln!(
        out,
        "steps           {} accepted, {} rejected, {} evaluations",
        m.steps_accepted, m.steps_rejected, m.evaluations
    )?;
    writeln!(out, "wall time       {:.3} s", m.wall_time_s)?;
    for path in written {
        writeln!(out, "wrote           {}", path.display())?;
    }
    Ok(())
}

/// A time as both the report and a failure's message print it: every digit needed to tell
/// it apart (the shortest text that reads back as the same number), in scientific notation
/// when tiny or huge (`1e-297`, not 297 zeros).
pub(crate) fn time(t: f64) -> String {
    let t = output::unsigned_zero(t);
    if t != 0.0 && (t.abs() < 1e-4 || t.abs() >= 1e16) {
        format!("{t:e}")
    } else {
        t.to_string()
    }
}

/// A number of the report: three decimals, or three significant digits in scientific
/// notation when tiny or huge; never "-0.000".
fn fmt(x: f64) -> String {
    if !x.is_finite() {
        "n/a".into()
    } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
        format!("{x:.3e}")
    } else {
        output::fixed(x, 3)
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
