//! `tumbleweed sweep`: a scenario run over every combination of values of some of its keys
//! (payload mass, damping, wind, surface parameters, initial speed…), the runs spread over the
//! machine's cores, one row of results per run in `sweep.csv`.

use super::{prepare, Error, SweepArgs};
use crate::output;
use crate::run::{self, Progress};
use crate::scenario::{self, Origin, Override, ScenarioError};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tumbleweed_runtime::{Surface, SurfaceParams};

/// The result columns of `sweep.csv`, after one column per varied key; each is the
/// `summary.json` field of the same name (`final_x` etc. from `final_state.r_s`).
pub const RESULT_COLUMNS: &[&str] = &[
    "finish",
    "distance",
    "final_x",
    "final_y",
    "final_z",
    "max_abs_roll_deg",
    "swing_min_deg",
    "swing_max_deg",
    "harvested_energy",
    "min_normal_force",
    "max_mu_req",
    "energy_balance_relative",
    "steps",
    "wall_time_s",
    "error",
];

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq)]
struct Axis {
    key: String,
    values: Vec<f64>,
    option: String,
}

/// Parses `KEY=START:STOP:COUNT` or `KEY=V1,V2,…`.
fn parse_axis(text: &str) -> Result<Axis, ScenarioError> {
    let option = format!("--vary {text}");
    let bad = |message: &str| ScenarioError {
        origin: Origin::Option(option.clone()),
        key: None,
        message: message.to_owned(),
    };
    let (key, values) = text
        .split_once('=')
        .filter(|(k, _)| !k.trim().is_empty())
        .ok_or_else(|| bad("expected KEY=START:STOP:COUNT or KEY=V1,V2,…"))?;
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let values = if values.contains(':') {
        let parts: Vec<&str> = values.split(':').collect();
        let [start, stop, count] = parts.as_slice() else {
            return Err(bad("expected START:STOP:COUNT"));
        };
        let (Some(start), Some(stop)) = (number(start), number(stop)) else {
            return Err(bad("START and STOP must be finite numbers"));
        };
        let count: usize = match count.trim().parse() {
            Ok(n) if n >= 1 => n,
            _ => return Err(bad("COUNT must be a whole number ≥ 1")),
        };
        if count == 1 {
            vec![start]
        } else {
            (0..count)
                .map(|i| start + (stop - start) * i as f64 / (count - 1) as f64)
                .collect()
        }
    } else {
        values
            .split(',')
            .map(|v| number(v).ok_or_else(|| bad("every value must be a finite number")))
            .collect::<Result<_, _>>()?
    };
    Ok(Axis {
        key: key.trim().to_owned(),
        values,
        option,
    })
}

/// Every combination of the axes' values (the last axis varying fastest).
fn grid(axes: &[Axis]) -> Vec<Vec<f64>> {
    axes.iter().fold(vec![Vec::new()], |points, axis| {
        points
            .iter()
            .flat_map(|p| {
                axis.values.iter().map(move |&v| {
                    let mut q = p.clone();
                    q.push(v);
                    q
                })
            })
            .collect()
    })
}

/// Runs the sweep.
pub fn run(args: &SweepArgs) -> Result<(), Error> {
    let axes: Vec<Axis> = args
        .vary
        .iter()
        .map(|v| parse_axis(v))
        .collect::<Result<_, _>>()?;
    let points = grid(&axes);
    const MAX_RUNS: usize = 1_000_000;
    if points.len() > MAX_RUNS {
        return Err(format!("the sweep has {} runs, more than {MAX_RUNS}", points.len()).into());
    }
    let overrides_at = |point: &[f64]| -> Vec<Override> {
        axes.iter()
            .zip(point)
            .map(|(axis, &v)| Override::number(&axis.key, v, Origin::Option(axis.option.clone())))
            .collect()
    };
    // The first point is checked up front: a bad key or value is a user error before any run.
    let first = scenario::load(
        &args.scenario.scenario,
        &args.scenario.overrides(&overrides_at(&points[0]))?,
    )?;
    scenario::resolve(&first)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(format!("{}-sweep", first.name)));
    std::fs::create_dir_all(&out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;

    let jobs = args
        .jobs
        .map(|n| n.get())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(points.len());
    let show_progress = !args.quiet && std::io::stderr().is_terminal();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<Vec<String>>>> = Mutex::new(vec![None; points.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(point) = points.get(i) else { break };
                let row = run_point(args, &overrides_at(point));
                let mut cells: Vec<String> = point.iter().map(|v| v.to_string()).collect();
                cells.extend(row);
                rows.lock().expect("a sweep worker panicked")[i] = Some(cells);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if show_progress {
                    eprint!("\rrun {n} of {}", points.len());
                }
            });
        }
    });
    if show_progress {
        eprintln!();
    }
    let rows: Vec<Vec<String>> = rows
        .into_inner()
        .expect("a sweep worker panicked")
        .into_iter()
        .map(|r| r.expect("every point was run"))
        .collect();
    let failed = rows
        .iter()
        .filter(|r| r[axes.len()] == "failed" || r[axes.len()] == "error")
        .count();

    let path = out_dir.join("sweep.csv");
    output::write_atomic(&path, |w| {
        let header: Vec<&str> = axes
            .iter()
            .map(|a| a.key.as_str())
            .chain(RESULT_COLUMNS.iter().copied())
            .collect();
        writeln!(w, "{}", header.join(","))?;
        for row in &rows {
            writeln!(
                w,
                "{}",
                row.iter()
                    .map(|c| csv_cell(c))
                    .collect::<Vec<_>>()
                    .join(",")
            )?;
        }
        Ok(())
    })?;
    println!(
        "{} runs ({} failed) on {jobs} threads; wrote {}",
        rows.len(),
        failed,
        path.display()
    );
    if failed > 0 {
        return Err(format!(
            "{failed} of {} runs failed; see the `error` column of {}",
            rows.len(),
            path.display()
        )
        .into());
    }
    Ok(())
}

/// Quotes a CSV cell that needs it.
fn csv_cell(cell: &str) -> String {
    if cell.contains([',', '"', '\n']) {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_owned()
    }
}

/// One run of the sweep: its [`RESULT_COLUMNS`]. A failure is a row, not an abort.
fn run_point(args: &SweepArgs, point: &[Override]) -> Vec<String> {
    let error_row = |message: String| {
        let mut row = vec!["error".to_owned()];
        row.extend(std::iter::repeat_n(String::new(), RESULT_COLUMNS.len() - 2));
        row.push(message);
        row
    };
    let result = (|| -> Result<serde_json::Value, Error> {
        let overrides = args.scenario.overrides(point)?;
        let loaded = scenario::load(&args.scenario.scenario, &overrides)?;
        let resolved = scenario::resolve(&loaded)?;
        prepare::on_terrain(
            &resolved,
            &loaded.sources,
            true,
            SweepJob {
                scenario: &resolved,
                sources: &loaded.sources,
            },
        )
    })();
    match result {
        Ok(s) => {
            let num = |v: &serde_json::Value| v.as_f64().map_or(String::new(), |x| x.to_string());
            let r_s = &s["final_state"]["r_s"];
            vec![
                s["finish"].as_str().unwrap_or("").to_owned(),
                num(&s["distance"]),
                num(&r_s[0]),
                num(&r_s[1]),
                num(&r_s[2]),
                num(&s["max_abs_roll_deg"]),
                num(&s["swing_range_deg"][0]),
                num(&s["swing_range_deg"][1]),
                num(&s["harvested_energy"]),
                num(&s["min_normal_force"]),
                num(&s["max_mu_req"]),
                num(&s["energy_balance_residual"]["relative"]),
                s["steps"]["accepted"]
                    .as_u64()
                    .map_or(String::new(), |n| n.to_string()),
                num(&s["wall_time_s"]),
                s["error"].as_str().unwrap_or("").to_owned(),
            ]
        }
        Err(e) => error_row(e.to_string()),
    }
}

struct SweepJob<'a> {
    scenario: &'a scenario::Resolved,
    sources: &'a scenario::Sources,
}

impl prepare::TerrainJob for SweepJob<'_> {
    type Output = serde_json::Value;

    fn run<S: Surface<f64> + SurfaceParams + Clone>(
        self,
        surface: S,
        evaluation: &'static str,
    ) -> Result<serde_json::Value, Error> {
        let prepared = prepare::prepare(surface, evaluation, self.scenario, self.sources, true)?;
        let result = run::run(
            prepared.dynamics,
            prepared.initial,
            self.scenario,
            &mut Silent,
        );
        Ok(output::summary::summary(
            self.scenario,
            &prepared.info,
            &result,
        ))
    }
}

/// No progress reporting for the runs of a sweep (the sweep reports runs done).
struct Silent;

impl Progress for Silent {
    fn update(&mut self, _t: f64, _duration: f64) {}
    fn finish(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_ranges_and_lists() {
        let a = parse_axis("rover.m_payload=5:15:3").unwrap();
        assert_eq!(a.key, "rover.m_payload");
        assert_eq!(a.values, vec![5.0, 10.0, 15.0]);
        assert_eq!(parse_axis("b=-1,2.5").unwrap().values, vec![-1.0, 2.5]);
        assert_eq!(parse_axis("b=4:9:1").unwrap().values, vec![4.0]);
        for bad in [
            "novalue",
            "=1,2",
            "a=1:2",
            "a=1:2:0",
            "a=x,1",
            "a=1:nan:3",
            "a=1:2:1.5",
        ] {
            assert!(parse_axis(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_grid_is_every_combination() {
        let axes = [
            parse_axis("a=1,2").unwrap(),
            parse_axis("b=10,20,30").unwrap(),
        ];
        let g = grid(&axes);
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], vec![1.0, 10.0]);
        assert_eq!(g[5], vec![2.0, 30.0]);
    }

    #[test]
    fn csv_cells_are_quoted_when_needed() {
        assert_eq!(csv_cell("plain"), "plain");
        assert_eq!(csv_cell("a, \"b\""), "\"a, \"\"b\"\"\"");
    }
}
