//! End-to-end tests of the `tumbleweed` program: every built-in scenario (shortened), scenario
//! files with overrides, interpreted terrains, every kind of bad input (message and exit code),
//! and outputs that are complete and parse.

mod common;

use common::{assert_exit, read_csv, read_summary, stderr, stdout, tumbleweed, TempDir};
use std::path::Path;
use tumbleweed::output::summary::Finish;

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("column {name}"))
}

/// Checks what every successful run writes.
fn check_outputs(
    dir: &Path,
    duration: f64,
    sample: f64,
    plots: bool,
) -> (Vec<String>, Vec<Vec<f64>>) {
    let (header, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(header.first().map(String::as_str), Some("t"));
    let expected_rows = (duration / sample).round() as usize + 1;
    assert_eq!(
        rows.len(),
        expected_rows,
        "one row per sample from 0 to the end"
    );
    assert!(
        rows.iter().flatten().all(|v| v.is_finite()),
        "all values finite"
    );
    let t = column(&header, "t");
    assert_eq!(rows[0][t], 0.0);
    assert!((rows.last().unwrap()[t] - duration).abs() < 1e-9);
    let summary = read_summary(dir);
    let m = &summary.metrics;
    assert!(m.error.is_none(), "{m:?}");
    assert_eq!(summary.samples, Some(rows.len() as u64));
    assert_eq!(summary.final_state.map(|f| f.t), Some(m.t_end));
    for (name, v) in [
        ("distance", m.distance),
        ("max_abs_roll_deg", m.max_abs_roll_deg),
        ("swing_min_deg", m.swing_min_deg),
        ("swing_max_deg", m.swing_max_deg),
        ("harvested_energy", m.harvested_energy),
        ("min_normal_force", m.min_normal_force),
        ("energy_balance_residual", m.energy_balance_residual),
        ("wall_time_s", m.wall_time_s),
    ] {
        assert!(v.is_finite(), "summary.json's {name} is a number: {m:?}");
    }
    if plots {
        for name in [
            "trajectory_3d",
            "side_view",
            "attitude",
            "energy",
            "contact",
        ] {
            let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is a PNG");
            let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
            assert!(svg.contains("<svg"), "{name}.svg is an SVG");
        }
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(
        leftovers.is_empty(),
        "no temporary files left: {leftovers:?}"
    );
    (header, rows)
}

#[test]
fn scenarios_lists_the_builtins() {
    let out = tumbleweed(&["scenarios"]);
    assert_exit(&out, 0);
    for name in ["crater", "wavefield", "wavefield-no-annulus", "incline"] {
        assert!(
            stdout(&out).lines().any(|l| l.starts_with(name)),
            "{name} listed"
        );
    }
}

/// The summary the README shows for `tumbleweed simulate crater` is what the program prints,
/// line for line, up to the wall time and the files written (which depend on the machine and
/// on `--out`).
#[test]
fn the_readmes_crater_summary_is_what_the_program_prints() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let shown: Vec<&str> = readme
        .split("```")
        .find(|block| block.trim_start().starts_with("scenario        crater"))
        .expect("the README shows the crater run's summary")
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.is_empty())
        .take_while(|l| !l.starts_with("wall time"))
        .collect();
    let tmp = TempDir::new("readme-summary");
    let out = tumbleweed(&[
        "simulate",
        "crater",
        "--no-plots",
        "--out",
        tmp.path("out").to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    let printed = stdout(&out);
    let printed: Vec<&str> = printed
        .lines()
        .take_while(|l| !l.starts_with("wall time"))
        .collect();
    assert!(shown.len() >= 10, "{shown:?}");
    assert_eq!(shown, printed, "README.md's crater summary is stale");
}

#[test]
fn every_builtin_scenario_runs_shortened_and_writes_complete_outputs() {
    let tmp = TempDir::new("builtins");
    for name in ["crater", "wavefield", "wavefield-no-annulus", "incline"] {
        let dir = tmp.path(name);
        let plots = name == "crater";
        let mut args = vec!["simulate", name, "--duration", "2", "--quiet", "--out"];
        let dir_text = dir.to_string_lossy().into_owned();
        args.push(&dir_text);
        if !plots {
            args.push("--no-plots");
        }
        let out = tumbleweed(&args);
        assert_exit(&out, 0);
        let summary = read_summary(&dir);
        let sample = summary.parameters.integrator.sample;
        check_outputs(&dir, 2.0, sample, plots);
        assert_eq!(summary.scenario, name);
    }
}

#[test]
fn crater_rolls_in_along_the_papers_initial_direction() {
    let tmp = TempDir::new("crater-direction");
    let dir = tmp.path("out");
    let out = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "3",
        "--quiet",
        "--no-plots",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    let (header, rows) = check_outputs(&dir, 3.0, 0.05, false);
    let (x, y) = (column(&header, "rs_x"), column(&header, "rw_y"));
    let first = &rows[0];
    let last = rows.last().unwrap();
    // ω_s = 7 e2 about s2 = e_y: the centre moves along +x at ≈ 7 m/s at first.
    assert!(
        last[x] - first[x] > 10.0,
        "moved along +x: {} → {}",
        first[x],
        last[x]
    );
    assert!(
        (first[y] - 40.0).abs() < 1e-9,
        "the contact point starts at y = 40"
    );
}

#[test]
fn scenario_file_with_overrides_and_cli_options() {
    let tmp = TempDir::new("overrides");
    let scenario = tmp.write(
        "hill.toml",
        r#"
name = "my-hill"
surface = "crater"
duration = 5.0

[rover]
m_payload = 6.0

[initial]
contact_xy = [-45.0, 0.0]
omega_s = [0.0, 2.0, 0.0]

[integrator]
sample = 0.1
"#,
    );
    let dir = tmp.path("out");
    let out = tumbleweed(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--set",
        "rover.m_payload=8",
        "--set",
        "environment.wind=[0, 3, 0]",
        "--duration",
        "1.5",
        "--sample",
        "0.25",
        "--rtol",
        "1e-8",
        "--quiet",
        "--no-plots",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    check_outputs(&dir, 1.5, 0.25, false);
    let summary = read_summary(&dir);
    assert_eq!(summary.scenario, "my-hill");
    let p = &summary.parameters;
    assert_eq!(p.components.m_pa, 8.0, "{p:?}");
    assert_eq!(p.environment.wind, [0.0, 3.0, 0.0]);
    assert_eq!(p.integrator.rtol, 1e-8);
    assert_eq!(p.duration, 1.5);
}

#[test]
fn interpreted_surf_terrain_runs() {
    let tmp = TempDir::new("interpreted");
    let surf = tmp.write(
        "ramp.surf",
        "/// A gentle ramp that flattens out.\nsurface Ramp {\n    param drop = 2;\n    f = z + drop * tanh(x / 20);\n}\n",
    );
    let dir = tmp.path("out");
    let spec = format!("{}:Ramp", surf.display());
    let out = tumbleweed(&[
        "simulate",
        "incline",
        "--surface",
        &spec,
        "--duration",
        "2",
        "--quiet",
        "--no-plots",
        "--set",
        "surface.params.drop=3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    // The incline scenario sets `slope`, which Ramp does not have: a clear error.
    assert_exit(&out, 1);
    assert!(stderr(&out).contains("slope"), "{}", stderr(&out));

    let scenario = tmp.write(
        "ramp.toml",
        &format!(
            "surface = {:?}\nduration = 2.0\n[initial]\ncontact_xy = [-10.0, 0.0]\n",
            surf.display().to_string()
        ),
    );
    let out = tumbleweed(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--set",
        "surface.params.drop=3",
        "--quiet",
        "--no-plots",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    let (header, rows) = check_outputs(&dir, 2.0, 0.05, false);
    let x = column(&header, "rs_x");
    assert!(
        rows.last().unwrap()[x] > rows[0][x],
        "rolls down the ramp towards +x"
    );
    let summary = read_summary(&dir);
    let surface = &summary.parameters.surface;
    assert_eq!(surface.params.0, vec![("drop".to_owned(), 3.0)]);
    assert_eq!(surface.evaluation, "interpreted");
}

#[test]
fn bad_scenario_inputs_are_clear_errors_with_exit_code_1() {
    let tmp = TempDir::new("bad");
    let cases: Vec<(&str, String, Vec<&str>, &[&str])> = vec![
        (
            "unknown key",
            "surface = \"crater\"\n[rover]\nm_paylod = 3\n".into(),
            vec![],
            &["bad.toml:3", "m_paylod"],
        ),
        (
            "wrong type",
            "surface = \"crater\"\n[initial]\n\nomega_s = 7\n".into(),
            vec![],
            &["bad.toml:4"],
        ),
        (
            "bad value",
            "surface = \"crater\"\n[rover]\nradius = -1\n".into(),
            vec![],
            &["bad.toml:3", "rover.radius", "positive"],
        ),
        (
            "unknown surface",
            "surface = \"moon\"\n".into(),
            vec![],
            &["moon", "crater"],
        ),
        (
            "bad override",
            "surface = \"crater\"\n".into(),
            vec!["--set", "rover.m_payload=heavy"],
            &["--set rover.m_payload=heavy"],
        ),
        (
            "bad set syntax",
            "surface = \"crater\"\n".into(),
            vec!["--set", "novalue"],
            &["KEY=VALUE"],
        ),
        (
            "nan",
            "surface = \"crater\"\n[environment]\ng = nan\n".into(),
            vec![],
            &["bad.toml:3", "environment.g", "finite"],
        ),
        (
            "negative duration",
            "surface = \"crater\"\n".into(),
            vec!["--duration", "-1"],
            &["--duration", "finite and >= 0, got -1"],
        ),
    ];
    for (what, text, extra, expected) in cases {
        let scenario = tmp.write("bad.toml", &text);
        let dir = tmp.path("out");
        let mut args = vec![
            "simulate",
            scenario.to_str().unwrap(),
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend(extra);
        let out = tumbleweed(&args);
        assert_exit(&out, 1);
        let err = stderr(&out);
        for e in expected {
            assert!(
                err.contains(e),
                "{what}: message should contain {e:?}: {err}"
            );
        }
        assert!(
            !dir.join("trajectory.csv").exists(),
            "{what}: nothing simulated"
        );
    }
    let out = tumbleweed(&["simulate", "no/such/file.toml", "--quiet"]);
    assert_exit(&out, 1);
    assert!(stderr(&out).contains("no/such/file.toml"));
}

#[test]
fn bad_usage_is_exit_code_2() {
    assert_exit(&tumbleweed(&["simulate"]), 2);
    assert_exit(&tumbleweed(&["simulate", "crater", "--no-such-flag"]), 2);
    assert_exit(&tumbleweed(&["frobnicate"]), 2);
    let help = tumbleweed(&["simulate", "--help"]);
    assert_exit(&help, 0);
    assert!(stdout(&help).contains("--duration"));
    for sub in [
        &["surface", "eval", "--help"][..],
        &["surface", "check", "--help"],
        &["scenarios", "--help"],
    ] {
        assert_exit(&tumbleweed(sub), 0);
    }
}

#[test]
fn surface_commands_check_eval_and_emit() {
    let out = tumbleweed(&["surface", "check", "surfaces/crater.surf"]);
    assert_exit(&out, 0);

    let out = tumbleweed(&[
        "surface",
        "eval",
        "surfaces/crater.surf",
        "--at",
        "-40,40,0",
        "--json",
    ]);
    assert_exit(&out, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    // f = z + exp(1.5 (1 − (x/30)² − (y/30)²)) at (−40, 40, 0).
    let u: f64 = 1.5 * (1.0 - 2.0 * (40.0f64 / 30.0).powi(2));
    assert!((v["f"].as_f64().unwrap() - u.exp()).abs() < 1e-14);
    let fx = u.exp() * 1.5 * (-2.0 * -40.0 / 900.0);
    assert!((v["grad"][0].as_f64().unwrap() - fx).abs() < 1e-14);
    assert_eq!(v["grad"][2], 1.0);
    assert_eq!(v["hessian"].as_array().unwrap().len(), 3);

    let out = tumbleweed(&[
        "surface",
        "eval",
        "surfaces/crater.surf",
        "--at",
        "0,0,0",
        "--set",
        "depth=0",
        "--json",
    ]);
    assert_exit(&out, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["f"], 1.0, "exp(0) with depth = 0");

    let out = tumbleweed(&[
        "surface",
        "eval",
        "surfaces/crater.surf",
        "--at",
        "0,0",
        "--json",
    ]);
    assert_exit(&out, 1);
    assert!(stderr(&out).contains("X,Y,Z"));
    let out = tumbleweed(&[
        "surface",
        "eval",
        "surfaces/crater.surf",
        "--at",
        "0,0,0",
        "--set",
        "dept=1",
    ]);
    assert_exit(&out, 1);
    assert!(
        stderr(&out).contains("depth"),
        "lists the parameters: {}",
        stderr(&out)
    );

    let out = tumbleweed(&["surface", "emit", "surfaces/crater.surf"]);
    assert_exit(&out, 0);
    assert!(stdout(&out).contains("impl"), "{}", stdout(&out));
    assert!(stdout(&out).contains("Crater"));
}

#[test]
fn surface_check_reports_every_error_with_file_line_and_column() {
    let tmp = TempDir::new("surfcheck");
    let surf = tmp.write(
        "bad.surf",
        "surface Bad {\n    param radius = 30;\n    f = z + exp(-(x / radus)^2) + abs(y);\n}\n",
    );
    let out = tumbleweed(&["surface", "check", surf.to_str().unwrap()]);
    assert_exit(&out, 1);
    let err = stderr(&out);
    assert!(err.contains("bad.surf:3:"), "{err}");
    assert!(err.contains("radius"), "did you mean: {err}");
    assert!(err.contains("abs"), "second error reported too: {err}");
}

#[test]
fn a_run_that_fails_keeps_what_it_sampled_and_says_why() {
    let tmp = TempDir::new("fail");
    // A hollow more curved than the sphere (curvature 2 > 1/r at the bottom): the run must stop
    // with a clear error once the rover gets there, not integrate through it.
    let surf = tmp.write("pit.surf", "surface Pit {\n    f = z - (x^2 + y^2);\n}\n");
    let scenario = tmp.write(
        "pit.toml",
        &format!(
            "surface = {:?}\nduration = 20.0\n[initial]\ncontact_xy = [1.5, 0.0]\n",
            surf.display().to_string()
        ),
    );
    let dir = tmp.path("out");
    let out = tumbleweed(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--quiet",
        "--no-plots",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 1);
    let err = stderr(&out);
    assert!(err.contains("curved"), "{err}");
    let (_, rows) = read_csv(&dir.join("trajectory.csv"));
    assert!(!rows.is_empty(), "the samples before the failure are kept");
    let summary = read_summary(&dir);
    let error = summary.metrics.error.unwrap_or_default();
    assert!(error.contains("curved"), "{error}");
}

#[test]
fn bad_terrains_and_paths_are_clear_errors() {
    let tmp = TempDir::new("bad-terrain");
    let dir = tmp.path("out");
    let out_dir = dir.to_str().unwrap().to_owned();

    // (file, text, what the message must contain)
    let cases: [(&str, &str, &[&str]); 3] = [
        // A mistake: the compiler's diagnostics, with file:line:column and "did you mean".
        (
            "bad.surf",
            "surface Bad {\n    f = z + sinn(x);\n}\n",
            &["bad.surf:2:13", "sin"],
        ),
        // No surface under the starting point: a small ball far from (−40, 40).
        (
            "ball.surf",
            "surface Ball {\n    f = x^2 + y^2 + z^2 - 4;\n}\n",
            &["initial.contact_xy"],
        ),
        // A file with several surfaces needs `:NAME`.
        (
            "two.surf",
            "surface A { f = z; }\nsurface B { f = z - x / 10; }\n",
            &["A, B"],
        ),
    ];
    for (file, text, expected) in cases {
        let surf = tmp.write(file, text);
        let out = tumbleweed(&[
            "simulate",
            "crater",
            "--surface",
            surf.to_str().unwrap(),
            "--quiet",
            "--out",
            &out_dir,
        ]);
        assert_exit(&out, 1);
        for e in expected {
            assert!(
                stderr(&out).contains(e),
                "{file}: expected {e:?} in {}",
                stderr(&out)
            );
        }
    }

    // An output directory that cannot be created.
    let file = tmp.write("not-a-dir", "");
    let blocked = file.join("out");
    let out = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "0.1",
        "--quiet",
        "--out",
        blocked.to_str().unwrap(),
    ]);
    assert_exit(&out, 1);
    assert!(stderr(&out).contains("not-a-dir"), "{}", stderr(&out));
}

/// Undamped and without drag, the wavefield rover rolls down the hill fast enough that the
/// normal force reaches zero at about 6.8 s: both integrators must stop there with "lost
/// contact", keep what they sampled, and agree on when.
#[test]
fn lost_contact_stops_both_integrators_at_the_same_time() {
    let tmp = TempDir::new("lost-contact");
    let mut times = Vec::new();
    for method in ["dopri5", "rk4"] {
        let dir = tmp.path(method);
        let method_set = format!("integrator.method={method}");
        let out = tumbleweed(&[
            "simulate",
            "wavefield",
            "--duration",
            "10",
            "--quiet",
            "--no-plots",
            "--set",
            "rover.b_r=0",
            "--set",
            "rover.b_s=0",
            "--set",
            "rover.b_p=0",
            "--set",
            "environment.air_density=0",
            "--set",
            &method_set,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_exit(&out, 1);
        let err = stderr(&out);
        assert!(err.contains("lost contact"), "{method}: {err}");
        let summary = read_summary(&dir);
        assert_eq!(summary.metrics.finish, Finish::LostContact);
        let (header, rows) = read_csv(&dir.join("trajectory.csv"));
        let t = rows.last().unwrap()[column(&header, "t")];
        assert!(t > 6.0 && t < 7.0, "{method}: sampled up to {t}");
        let message = summary.metrics.error.as_deref().unwrap();
        let at: f64 = message
            .split("at t = ")
            .nth(1)
            .and_then(|rest| rest.split([' ', ':', 's']).next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("time in {message}"));
        times.push(at);
    }
    // Both locate the event on their step's interpolant (found 2.3e-5 s apart: Dormand–Prince
    // at rtol 1e-6, RK4 at its 1 ms step).
    assert!((times[0] - times[1]).abs() < 1e-4, "{times:?}");
}

#[test]
fn sweep_runs_every_combination_and_reports_failures_as_rows() {
    let tmp = TempDir::new("sweep");
    let dir = tmp.path("out");
    let out = tumbleweed(&[
        "sweep",
        "crater",
        "--vary",
        "rover.m_payload=8:12:3",
        "--vary",
        "rover.b_p=1,2",
        "--duration",
        "1",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 6, "a header and one row per combination");
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        &header[..4],
        &["run", "rover.m_payload", "rover.b_p", "finish"]
    );
    let rows: Vec<Vec<&str>> = lines[1..].iter().map(|l| l.split(',').collect()).collect();
    assert_eq!((rows[0][1], rows[0][2]), ("8", "1"));
    assert_eq!((rows[5][1], rows[5][2]), ("12", "2"));
    assert!(rows.iter().all(|r| r[3] == "reached_end"), "{text}");
    assert!(dir.join("results.parquet").exists());
    // The run with the paper's payload and damping agrees with `simulate`.
    let single = tmp.path("single");
    let out = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "1",
        "--quiet",
        "--no-plots",
        "--set",
        "rover.b_p=2",
        "--out",
        single.to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    let summary = read_summary(&single);
    let distance: f64 = rows[3][header.iter().position(|h| *h == "distance").unwrap()]
        .parse()
        .unwrap();
    assert_eq!(
        distance, summary.metrics.distance,
        "m_payload = 10, b_p = 2"
    );

    // A bad value at a later point is that row's error; the sweep still writes every row.
    let out = tumbleweed(&[
        "sweep",
        "crater",
        "--vary",
        "rover.radius=1,-1",
        "--duration",
        "0.5",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 1);
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(text.lines().count(), 3);
    assert!(
        text.lines().nth(2).unwrap().contains("rover.radius"),
        "{text}"
    );
    // A bad axis, or a bad first point, is a user error before any run.
    let out = tumbleweed(&[
        "sweep",
        "crater",
        "--vary",
        "rover.m_payload=1:2",
        "--quiet",
    ]);
    assert_exit(&out, 1);
    assert!(
        stderr(&out).contains("START:STOP:COUNT"),
        "{}",
        stderr(&out)
    );
    let out = tumbleweed(&["sweep", "crater", "--vary", "rover.m_paylod=1,2", "--quiet"]);
    assert_exit(&out, 1);
    assert!(stderr(&out).contains("m_paylod"), "{}", stderr(&out));
    // A key varied twice is an error naming both options; integer keys take integral values.
    let out = tumbleweed(&[
        "sweep",
        "crater",
        "--vary",
        "rover.b_p=1,2",
        "--vary",
        "rover.b_p=3",
        "--quiet",
    ]);
    assert_exit(&out, 1);
    assert!(
        stderr(&out).contains("--vary rover.b_p=1,2")
            && stderr(&out).contains("--vary rover.b_p=3"),
        "{}",
        stderr(&out)
    );
    let out = tumbleweed(&[
        "sweep",
        "crater",
        "--vary",
        "integrator.max_steps=5,100000",
        "--duration",
        "0.5",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert!(
        text.lines().nth(1).unwrap().contains(",failed,"),
        "5 steps are too few: {text}"
    );
    assert!(
        text.lines().nth(2).unwrap().contains(",reached_end,"),
        "{text}"
    );
    assert_exit(&out, 1);
    assert_exit(&tumbleweed(&["sweep", "crater"]), 2);
}

/// The texts of an SVG's `<text>` elements.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("</text>")
        .filter_map(|chunk| chunk.rfind('>').map(|i| chunk[i + 1..].trim().to_owned()))
        .filter(|t| !t.is_empty())
        .collect()
}

#[test]
fn the_3d_view_covers_the_scenarios_plot_extent() {
    let tmp = TempDir::new("extent");
    let texts = |extra: &[&str]| {
        let dir = tmp.path("out");
        let mut args = vec![
            "simulate",
            "crater",
            "--duration",
            "1",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        assert_exit(&tumbleweed(&args), 0);
        svg_texts(&std::fs::read_to_string(dir.join("trajectory_3d.svg")).unwrap())
    };
    // The crater scenario draws the whole bowl ([-55, 55]²), although in 1 s the rover only
    // gets from x = −40 to about −33.
    let whole = texts(&[]);
    assert!(whole.iter().any(|t| t == "40"), "{whole:?}");
    let narrow = texts(&["--set", "plot.extent=[-30, 30, -30, 30]"]);
    assert!(narrow.iter().any(|t| t == "30"), "{narrow:?}");
    assert!(!narrow.iter().any(|t| t == "40"), "{narrow:?}");
}

#[test]
fn a_run_that_comes_to_rest_ends_at_the_rest_event() {
    let tmp = TempDir::new("rest");
    let dir = tmp.path("out");
    let out = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "120",
        "--set",
        "stop.at_rest_speed=0.05",
        "--set",
        "stop.at_rest_hold=2",
        "--quiet",
        "--no-plots",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_exit(&out, 0);
    let summary = read_summary(&dir);
    assert_eq!(summary.metrics.finish, Finish::AtRest);
    let t_rest = summary.metrics.time_to_rest.unwrap();
    // SPEC §7: still rocking at 60 s; the speed peaks halve about every 10 s.
    assert!(t_rest > 60.0 && t_rest < 100.0, "{t_rest}");
    assert_eq!(
        summary.final_state.map(|f| f.t),
        Some(t_rest),
        "the final state is the event's"
    );
    let (header, rows) = read_csv(&dir.join("trajectory.csv"));
    let last_t = rows.last().unwrap()[column(&header, "t")];
    assert!(
        last_t <= t_rest && t_rest - last_t < 0.05,
        "samples up to the event: {last_t}"
    );
}
