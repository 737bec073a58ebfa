//! The summary figures come from one code path, the lean metrics inside the integration:
//! a study row, `run_lean` and `simulate` agree; no figure depends on `--sample`; the energy
//! columns of trajectory.csv are the quadrature states at the sample times.

mod common;

use common::{assert_exit, read_csv, read_summary, TempDir};
use tumbleweed::output::row::Cell;
use tumbleweed::output::summary::RunMetrics;
use tumbleweed::run::{self, Silent};
use tumbleweed::scenario::{self, Override, Resolved};
use tumbleweed::surfaces::Crater;
use tumbleweed_runtime::{Dynamics, State};

/// `tumbleweed ARGS…`, which must succeed.
fn tumbleweed(args: &[&str]) {
    assert_exit(&common::tumbleweed(args), 0);
}

/// Every column of two runs' results agrees to `rel` (relative), except the wall time.
fn assert_same(a: &RunMetrics, b: &RunMetrics, rel: f64) {
    for ((col, x), y) in RunMetrics::COLUMNS.iter().zip(a.cells()).zip(b.cells()) {
        if col.name == "wall_time_s" {
            continue;
        }
        match (&x, &y) {
            (Cell::Float(Some(x)), Cell::Float(Some(y))) => assert!(
                (x - y).abs() <= rel * x.abs().max(y.abs()),
                "{}: {x} vs {y}",
                col.name
            ),
            _ => assert_eq!(x, y, "{}", col.name),
        }
    }
}

fn crater(overrides: &[(&str, &str)]) -> (Resolved, Dynamics<f64, Crater<f64>>, State<f64>) {
    let overrides: Vec<Override> = overrides
        .iter()
        .map(|(k, v)| Override::parse_set(&format!("{k}={v}")).unwrap())
        .collect();
    let loaded = scenario::load("crater", &overrides).unwrap();
    let resolved = scenario::resolve(&loaded).unwrap();
    let surface = Crater::<f64>::default();
    let dynamics = Dynamics::new(surface, resolved.rover, resolved.environment).unwrap();
    let r = resolved.rover.params().r;
    let y0 = resolved.initial.build(&surface, r).unwrap();
    (resolved, dynamics, y0)
}

#[test]
fn lean_and_sampled_runs_give_the_same_figures() {
    let (mut scenario, dynamics, y0) = crater(&[("duration", "20")]);
    let lean = run::run_lean(dynamics, y0, &scenario);
    assert!(lean.samples.is_empty());
    for sample in [0.05, 7.0] {
        scenario.integrator.sample = sample;
        let sampled = run::run(dynamics, y0, &scenario, &mut Silent);
        assert!(!sampled.samples.is_empty());
        // The same steps feed the same metrics: equal, not merely close.
        assert_same(&lean.metrics, &sampled.metrics, 0.0);
        assert_eq!(lean.final_state, sampled.final_state);
    }
    // At rest early, RK4 too: the same code path whatever the method and the ending.
    let (mut scenario, dynamics, y0) = crater(&[
        ("duration", "5"),
        ("integrator.method", "\"rk4\""),
        ("integrator.step", "0.01"),
    ]);
    let lean = run::run_lean(dynamics, y0, &scenario);
    for sample in [0.05, 0.7] {
        scenario.integrator.sample = sample;
        let sampled = run::run(dynamics, y0, &scenario, &mut Silent);
        assert_same(&lean.metrics, &sampled.metrics, 0.0);
    }
}

#[test]
fn a_study_row_and_simulate_agree_and_no_figure_depends_on_the_sample_interval() {
    let tmp = TempDir::new("one-code-path");
    let dir = |name: &str| tmp.path(name);
    let out = |name: &str| dir(name).to_str().unwrap().to_owned();
    for (name, sample) in [("fine", "0.05"), ("coarse", "7")] {
        tumbleweed(&[
            "simulate",
            "crater",
            "--duration",
            "10",
            "--sample",
            sample,
            "--set",
            "rover.b_p=1.5",
            "--quiet",
            "--no-plots",
            "--out",
            &out(name),
        ]);
    }
    let (fine, coarse) = (read_summary(&dir("fine")), read_summary(&dir("coarse")));
    // `--sample 7` once changed the distance from 107.6 m to 100.0 m.
    assert_same(&fine.metrics, &coarse.metrics, 1e-12);
    // Samples at 0 and 7 s only: 10 s is not a multiple of 7.
    assert_eq!((fine.samples, coarse.samples), (Some(201), Some(2)));

    tumbleweed(&[
        "sweep",
        "crater",
        "--vary",
        "rover.b_p=1.5",
        "--duration",
        "10",
        "--quiet",
        "--out",
        &out("sweep"),
    ]);
    let text = std::fs::read_to_string(dir("sweep").join("results.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    // The sweep's columns by the summary's own column list and typed cells.
    let cells = fine.metrics.cells();
    let mut compared = 0;
    for (name, cell) in header.iter().zip(&row) {
        let Some(i) = RunMetrics::COLUMNS.iter().position(|c| c.name == *name) else {
            continue;
        };
        match &cells[i] {
            Cell::Float(Some(x)) => {
                let y: f64 = cell.parse().unwrap();
                assert!((x - y).abs() <= 1e-9 * x.abs(), "{name}: {x} vs {y}");
            }
            other => assert_eq!(other.text(), *cell, "{name}"),
        }
        compared += 1;
    }
    assert!(compared >= RunMetrics::COLUMNS.len() - 2, "{header:?}");

    // trajectory.csv's energy columns are the quadrature states at the sample times: the last
    // row is the summary's figure, the coarse run's rows equal the fine run's at the same
    // times, and they are the integrals of the sampled powers (Simpson at 0.05 s: ≈ 1e-5).
    let read = |name: &str| read_csv(&dir(name).join("trajectory.csv"));
    let (header, rows) = read("fine");
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let last = rows.last().unwrap();
    let m = &fine.metrics;
    for (column, figure) in [
        ("harvested", m.harvested_energy),
        ("dissipated", m.dissipated_energy),
        ("wind_work", m.wind_work),
    ] {
        assert_eq!(last[col(column)], figure, "{column}");
    }
    let (_, coarse_rows) = read("coarse");
    for column in ["harvested", "dissipated", "wind_work"] {
        let (a, b) = (coarse_rows[1][col(column)], rows[140][col(column)]);
        assert!(
            (a - b).abs() <= 1e-12 * a.abs().max(1.0),
            "{column} at 7 s: {a} vs {b}"
        );
    }
    let b_p = fine.parameters.rover.b_p;
    let dt = 0.05;
    let simpson: f64 = rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let w = if i == 0 || i == rows.len() - 1 {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * b_p * r[col("theta_dot")].powi(2)
        })
        .sum::<f64>()
        * dt
        / 3.0;
    let rel = (simpson - m.harvested_energy).abs() / m.harvested_energy;
    assert!(
        rel < 1e-4,
        "harvested {} vs Simpson over the samples {simpson}",
        m.harvested_energy
    );
}
