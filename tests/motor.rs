//! The hinge motor from the command line: the README's two `[control]` examples (the commands
//! are the README's, and their claims are checked), the motor columns and summary figures, a
//! bad `[control]` value, and controller gains as study factors.

mod common;

use common::{assert_exit, read_csv, read_summary, stderr, tumbleweed, TempDir};
use std::collections::HashMap;
use std::path::Path;
use tumbleweed::output::summary::{Finish, Summary};
use tumbleweed::scenario::ControlKind;

/// Runs a README command line (`tumbleweed simulate …`) with `--out dir -q --no-plots` added,
/// after checking the README shows it.
fn readme_command(line: &str, dir: &Path) -> Summary {
    let readme = std::fs::read_to_string("README.md").unwrap();
    assert!(readme.contains(line), "the README no longer shows `{line}`");
    let mut args: Vec<&str> = line.split_whitespace().skip(1).collect();
    args.extend(["--out", dir.to_str().unwrap(), "-q", "--no-plots"]);
    assert_exit(&tumbleweed(&args), 0);
    read_summary(dir)
}

/// trajectory.csv as columns by name.
fn columns(dir: &Path) -> HashMap<String, Vec<f64>> {
    let (header, rows) = read_csv(&dir.join("trajectory.csv"));
    header
        .into_iter()
        .enumerate()
        .map(|(i, name)| (name, rows.iter().map(|row| row[i]).collect()))
        .collect()
}

/// README: the speed controller holds 2 m/s on the plane from rest, within its limits; the
/// motor columns close the energy balance at every sample, and the summary's motor work is
/// the last sample's.
#[test]
fn readme_speed_controller_holds_two_metres_per_second() {
    let tmp = TempDir::new("speed");
    let s = readme_command("tumbleweed simulate scenarios/speed-plane.toml", &tmp.0);
    let c = columns(&tmp.0);
    let (t, v, tau, w) = (&c["t"], &c["speed"], &c["motor_torque"], &c["motor_work"]);
    let late = (0..t.len())
        .filter(|&i| t[i] >= 20.0)
        .map(|i| (v[i] - 2.0).abs())
        .fold(0.0, f64::max);
    let t90 = (0..t.len()).find(|&i| v[i] >= 1.8).map(|i| t[i]).unwrap();
    println!("90 % of 2 m/s at {t90} s, |v − 2| ≤ {late:.2e} m/s after 20 s");
    assert!(late < 0.01, "{late}");
    assert!(t90 < 5.0, "{t90}");
    let theta_dot = &c["theta_dot"];
    for i in 0..t.len() {
        assert!(tau[i].abs() <= 60.0 + 1e-9, "τ = {} at {}", tau[i], t[i]);
        assert!(
            (tau[i] * theta_dot[i]).abs() <= 300.0 + 1e-6,
            "power {} at {}",
            tau[i] * theta_dot[i],
            t[i]
        );
    }
    assert!(tau.iter().any(|&x| x != 0.0));
    let e0 = c["energy"][0];
    let worst = (0..t.len())
        .map(|i| (c["energy"][i] + c["dissipated"][i] - c["wind_work"][i] - w[i] - e0).abs())
        .fold(0.0, f64::max);
    println!("max |E + dissipated − wind − motor − E0| over the samples: {worst:.2e} J");
    assert!(worst < 1e-5, "{worst}");
    assert_eq!(*w.last().unwrap(), s.metrics.motor_work);
    assert!(s.metrics.motor_work > 500.0);
    assert!(s.metrics.motor_energy_spent >= s.metrics.motor_work - 1e-9);
    assert!(s.metrics.energy_balance_residual < 1e-6);
    let control = s.parameters.control.expect("the scenario has [control]");
    assert!(
        matches!(control.kind, ControlKind::Speed { .. }),
        "{control:?}"
    );
}

/// README: with 60 N·m the speed controller drives the rover out of the crater against the
/// wind; with 30 N·m it cannot (the flank needs ≈ 40 N·m to hold).
#[test]
fn readme_crater_escape_needs_the_torque() {
    let tmp = TempDir::new("escape");
    let out = tmp.0.join("60");
    let s = readme_command("tumbleweed simulate scenarios/crater-escape.toml", &out);
    println!(
        "60 N·m: {} at {} s, motor work {} J",
        s.metrics.finish.as_str(),
        s.metrics.t_end,
        s.metrics.motor_work
    );
    assert_eq!(s.metrics.finish, Finish::LeftRegion);
    assert!(s.metrics.t_end < 30.0);
    assert!(s.metrics.final_x <= -30.0 + 1e-6);
    assert!(s.metrics.energy_balance_residual < 1e-6);

    let out = tmp.0.join("30");
    let s = readme_command(
        "tumbleweed simulate scenarios/crater-escape.toml --set control.max_torque=30",
        &out,
    );
    let c = columns(&out);
    let farthest = c["rs_x"].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!(
        "30 N·m: {} at {} s, farthest |x| {farthest:.2} m",
        s.metrics.finish.as_str(),
        s.metrics.t_end
    );
    assert_eq!(s.metrics.finish, Finish::ReachedEnd);
    assert!(farthest < 20.0, "{farthest}");
    assert!(c["motor_torque"].iter().all(|x| x.abs() <= 30.0 + 1e-9));
}

/// A bad `[control]` value stops before simulating, naming the key.
#[test]
fn a_bad_control_value_names_its_key() {
    let tmp = TempDir::new("bad-control");
    for (set, key) in [
        ("control.kind=warp", "control.kind"),
        ("control.max_torque=-1", "control.max_torque"),
        ("control.rate=1e9", "control.rate"),
        ("control.torque=3", "control.torque"),
    ] {
        let o = tumbleweed(&[
            "simulate",
            "scenarios/speed-plane.toml",
            "--set",
            set,
            "--out",
            tmp.0.join("x").to_str().unwrap(),
            "-q",
        ]);
        assert_exit(&o, 1);
        let err = stderr(&o);
        assert!(err.contains(&format!("`{key}`")), "{set}: {err}");
        assert!(!tmp.0.join("x").exists(), "{set}: wrote outputs");
    }
}

/// Controller gains and limits are scenario keys, so they are study factors; each run's
/// motor work is in the results.
#[test]
fn controller_gains_are_study_factors() {
    let tmp = TempDir::new("gains");
    let study = tmp.0.join("gains.toml");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/speed-plane.toml");
    std::fs::write(
        &study,
        format!(
            "scenario = {:?}\nduration = 4.0\ndesign = \"grid\"\n[factors]\n\
             \"control.kp\" = {{ values = [5.0, 20.0] }}\n\
             \"control.max_torque\" = {{ values = [20.0, 60.0] }}\n",
            scenario.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = tmp.0.join("out");
    let o = tumbleweed(&[
        "study",
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_exit(&o, 0);
    let mut r = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (kp, tq, work, speed) = (
        col("control.kp"),
        col("control.max_torque"),
        col("motor_work"),
        col("max_speed"),
    );
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            [kp, tq, work, speed]
                .iter()
                .map(|&i| rec[i].parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 4);
    let mut works: Vec<f64> = rows.iter().map(|r| r[2]).collect();
    works.sort_by(f64::total_cmp);
    works.dedup();
    assert_eq!(
        works.len(),
        4,
        "every gain pair drives differently: {rows:?}"
    );
    // More torque allowed, at the same gain, reaches a higher speed in 4 s.
    for k in [5.0, 20.0] {
        let at = |t: f64| rows.iter().find(|r| r[0] == k && r[1] == t).unwrap()[3];
        assert!(at(60.0) > at(20.0), "kp {k}: {rows:?}");
    }
}

/// RK4 drives the motor from a scenario too: the README's speed controller with
/// `integrator.method=rk4` (5 ms steps, 50 Hz, so every instant is on the grid) holds 2 m/s
/// as the adaptive run does, and its motor columns close the energy balance at every sample
/// to the method's accuracy; a rate above the step rate is refused naming `control.rate`.
#[test]
fn rk4_drives_the_motor_from_a_scenario() {
    let tmp = TempDir::new("rk4");
    let dir = tmp.0.join("rk4");
    let o = tumbleweed(&[
        "simulate",
        "scenarios/speed-plane.toml",
        "--set",
        "integrator.method=rk4",
        "--set",
        "integrator.step=0.005",
        "--out",
        dir.to_str().unwrap(),
        "-q",
        "--no-plots",
    ]);
    assert_exit(&o, 0);
    let s = read_summary(&dir);
    let c = columns(&dir);
    let (t, v, w) = (&c["t"], &c["speed"], &c["motor_work"]);
    let late = (0..t.len())
        .filter(|&i| t[i] >= 20.0)
        .map(|i| (v[i] - 2.0).abs())
        .fold(0.0, f64::max);
    let e0 = c["energy"][0];
    let worst = (0..t.len())
        .map(|i| (c["energy"][i] + c["dissipated"][i] - c["wind_work"][i] - w[i] - e0).abs())
        .fold(0.0, f64::max);
    println!(
        "rk4, 5 ms: |v − 2| ≤ {late:.2e} m/s after 20 s, motor work {} J, balance over the samples {worst:.2e} J, summary residual {}",
        s.metrics.motor_work, s.metrics.energy_balance_residual
    );
    assert_eq!(s.metrics.finish, Finish::ReachedEnd);
    assert!(late < 0.01, "{late}");
    assert!(s.metrics.motor_work > 500.0);
    assert!(worst < 1e-6, "{worst}");
    assert!(s.metrics.energy_balance_residual < 1e-6);

    let o = tumbleweed(&[
        "simulate",
        "scenarios/speed-plane.toml",
        "--set",
        "integrator.method=rk4",
        "--set",
        "integrator.step=0.05",
        "--out",
        tmp.0.join("x").to_str().unwrap(),
        "-q",
    ]);
    assert_exit(&o, 1);
    let err = stderr(&o);
    assert!(
        err.contains("`control.rate`") && err.contains("20 Hz"),
        "{err}"
    );
}
