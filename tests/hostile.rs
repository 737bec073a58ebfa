//! The program tried as a hostile user would (issue 10): one test per class of failure, each
//! over several instances of its class. Every error is exit code 1 with a message naming the
//! key and where it was written; nothing panics.

mod common;

use common::{bin, read_summary, text, tumbleweed};
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use tumbleweed::output::summary::Finish;

/// Exit code 1, no panic, and stderr containing every one of `needles`.
#[track_caller]
fn assert_error(out: &Output, needles: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "exit code\n--- stdout\n{}\n--- stderr\n{err}",
        text(&out.stdout)
    );
    assert!(!err.contains("panicked"), "a panic: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("error: error:"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}:\n{err}");
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp paths")
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The `t` column of a run's trajectory.csv.
fn sample_times(dir: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = header.iter().position(|h| *h == "t").unwrap();
    lines
        .map(|l| l.split(',').nth(at).unwrap().parse().unwrap())
        .collect()
}

/// `simulate SCENARIO --no-plots -q --out OUT` with `--set` for each of `sets`.
fn simulate(scenario: &str, out: &Path, extra: &[&str], sets: &[&str]) -> Output {
    let mut c = bin();
    c.args(["simulate", scenario, "--no-plots", "-q"])
        .arg("--out")
        .arg(out)
        .args(extra);
    for set in sets {
        c.args(["--set", set]);
    }
    c.output().expect("the binary runs")
}

/// A scenario on a `.surf` terrain written next to it.
fn scenario_on(dir: &Path, name: &str, surf: &str, toml: &str) -> PathBuf {
    std::fs::write(dir.join(format!("{name}.surf")), surf).unwrap();
    let path = dir.join(format!("{name}.toml"));
    let surface = dir.join(format!("{name}.surf"));
    std::fs::write(&path, format!("surface = {:?}\n{toml}", s(&surface))).unwrap();
    path
}

/// Class 1: panics and aborts. A stdout whose reader is gone ends the program quietly;
/// endless or special input files are refused before they are read; a sampling that would
/// not fit in memory is refused up front, saying what it would take.
#[test]
fn class1_closed_stdout_endless_files_and_huge_runs_are_refused_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let commands: Vec<Vec<&str>> = vec![
        vec!["scenarios"],
        vec!["surface", "emit", "surfaces/crater.surf"],
        vec!["surface", "check", "surfaces/crater.surf"],
        vec!["surface", "eval", "surfaces/crater.surf", "--at", "1,2,3"],
        vec![
            "surface",
            "eval",
            "surfaces/crater.surf",
            "--at",
            "1,2,3",
            "--json",
        ],
        vec![
            "simulate",
            "crater",
            "--duration",
            "0.1",
            "--no-plots",
            "-q",
            "--out",
            s(&out),
        ],
    ];
    for args in &commands {
        // A pipe whose reading end is closed before the program writes: every write fails
        // with EPIPE.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let result = bin()
            .args(args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let err = text(&result.stderr);
        assert_eq!(result.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?} is not quiet: {err}");
    }

    // Endless and special files, as scenarios and as terrains.
    #[cfg(unix)]
    {
        let zero_surf = dir.path().join("zero.surf");
        std::os::unix::fs::symlink("/dev/zero", &zero_surf).unwrap();
        let zero_toml = dir.path().join("zero.toml");
        std::os::unix::fs::symlink("/dev/zero", &zero_toml).unwrap();
        for args in [
            vec!["simulate", "/dev/zero"],
            vec!["simulate", s(&zero_toml)],
            vec!["sweep", "/dev/zero", "--vary", "duration=1,2"],
            vec!["surface", "check", s(&zero_surf)],
            vec!["surface", "emit", "/dev/zero"],
            vec!["simulate", "crater", "--surface", s(&zero_surf)],
        ] {
            assert_error(
                &tumbleweed(&args),
                &["not a regular file", "character device"],
            );
        }
    }
    assert_error(
        &tumbleweed(&["simulate", s(dir.path())]),
        &["not a regular file", "folder"],
    );
    let big = dir.path().join("big.toml");
    std::fs::write(&big, " ".repeat(2 << 20)).unwrap();
    assert_error(&tumbleweed(&["simulate", s(&big)]), &["too large"]);

    // Too many samples: refused before anything runs or is written.
    for args in [
        vec!["--duration", "100000", "--sample", "1e-4"],
        vec!["--set", "duration=1e9"],
        vec!["--sample", "1e-300"],
    ] {
        let mut all = vec!["simulate", "crater", "--out", s(&out)];
        all.extend(args);
        let _ = std::fs::remove_dir_all(&out);
        let result = tumbleweed(&all);
        assert_error(&result, &["`integrator.sample`", "samples", "B in memory"]);
        assert!(!out.exists(), "nothing written for a refused run");
    }
}

/// Class 4: outputs. A folder describes exactly one run and its summary lists the files;
/// temporaries of killed runs are cleared; names are plain file names; an unwritable place
/// is found before the simulation; a folder of someone else's files is never replaced.
#[test]
fn class4_an_output_folder_describes_exactly_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "crater",
            "--duration",
            "0.2",
            "-q",
            "--out",
            s(&out),
        ];
        args.extend(extra);
        tumbleweed(&args)
    };
    assert_eq!(run(&[]).status.code(), Some(0));
    assert!(names(&out).contains(&"energy.png".to_owned()));
    // Leftovers of a run killed while writing: a temporary in the folder, a staging folder
    // beside it (PIDs above any pid_max: their writers are gone).
    std::fs::write(out.join(".trajectory.csv.tmp-4294967295"), "half").unwrap();
    std::fs::create_dir(dir.path().join(".run.staging-4294967295-x")).unwrap();
    std::fs::write(
        dir.path().join(".run.staging-4294967295-x/summary.json"),
        "{",
    )
    .unwrap();
    let result = run(&["--no-plots"]);
    assert_eq!(result.status.code(), Some(0), "{}", text(&result.stderr));
    assert_eq!(
        names(&out),
        ["replay.html", "summary.json", "trajectory.csv"],
        "no older plots"
    );
    assert_eq!(names(dir.path()), ["run"], "no staging folder left");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let mut files: Vec<String> = summary["files"]
        .as_array()
        .expect("summary.json lists its files")
        .iter()
        .map(|f| f.as_str().unwrap().to_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        names(&out),
        "the summary lists exactly the folder's files"
    );
    // Every path written in the report is in the folder.
    for line in text(&result.stdout).lines() {
        if let Some(path) = line.strip_prefix("wrote           ") {
            assert!(Path::new(path).is_file(), "{path}");
        }
    }

    // Names that are not one plain file name.
    for name in [
        "../x",
        "/tmp/abs",
        ".",
        "..",
        "",
        "a/b",
        ".hidden",
        "a\\b",
        "tab\there",
    ] {
        let set = format!("name={name:?}");
        assert_error(
            &tumbleweed(&["simulate", "crater", "--set", &set]),
            &["`name`", "plain file name"],
        );
    }
    let scenario = dir.path().join("s.toml");
    std::fs::write(&scenario, "name = \"../../escape\"\nsurface = \"crater\"\n").unwrap();
    assert_error(
        &tumbleweed(&["simulate", s(&scenario)]),
        &["s.toml:1", "`name`"],
    );

    // An unwritable place is found before the simulation starts.
    let file = dir.path().join("file.txt");
    std::fs::write(&file, "x").unwrap();
    let under_file = file.join("out");
    let result = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "0.2",
        "--out",
        s(&under_file),
    ]);
    assert_error(&result, &["output folder"]);
    assert!(
        !text(&result.stderr).contains("simulating"),
        "checked before the run"
    );

    // Someone's folder is not replaced by a run's.
    let foreign = dir.path().join("thesis");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("chapter1.tex"), "precious").unwrap();
    let result = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "0.2",
        "--out",
        s(&foreign),
    ]);
    assert_error(&result, &["`chapter1.tex`", "not a run folder"]);
    assert_eq!(names(&foreign), ["chapter1.tex"]);
    // A file where a folder of the path should be: named, before the run.
    let file = foreign.join("chapter1.tex");
    let result = tumbleweed(&["simulate", "crater", "--out", &format!("{}/run", s(&file))]);
    assert_error(&result, &["chapter1.tex: it is a file, not a folder"]);
}

/// Class 7: terrain files. Bytes that are not UTF-8 get the line and column of the first
/// one; control characters are never echoed raw; a file without a surface fails `surface
/// check` as it fails `simulate`; names are ASCII everywhere; no "error: error:".
#[test]
fn class7_terrain_files_fail_with_positions_and_printable_messages() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| -> PathBuf {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    };
    let cases: Vec<(PathBuf, Vec<&str>)> = vec![
        (
            write(
                "latin1.surf",
                b"surface Hill {\n  f = z - x; // h\xe9ight\n}\n",
            ),
            vec![":2:18", "not UTF-8", "0xE9"],
        ),
        (
            write("bom16.surf", b"\xff\xfes\x00u\x00"),
            vec![":1:1", "not UTF-8"],
        ),
        (
            write("nul.surf", b"surface Hill { f = z - x + \x00; }"),
            vec![":1:28", "U+0000"],
        ),
        (
            write("esc.surf", b"surface Hill { f = z \x1b[31m; }"),
            vec![":1:22", "U+001B"],
        ),
        (write("empty.surf", b""), vec!["defines no surface"]),
        (
            write("blank.surf", b"  \n// nothing\n"),
            vec!["defines no surface"],
        ),
        (
            write("fns.surf", b"fn bump(u) = exp(-u^2);\n"),
            vec!["defines no surface"],
        ),
        (
            write("greek.surf", "surface Hügel { f = z - x; }".as_bytes()),
            vec![":1:9", "not ASCII"],
        ),
        (
            write(
                "param.surf",
                "surface Hill { param höhe = 1; f = z - höhe * x; }".as_bytes(),
            ),
            vec![":1:22", "not ASCII"],
        ),
    ];
    for (path, needles) in &cases {
        for args in [
            vec!["surface", "check", s(path)],
            vec!["surface", "emit", s(path)],
            vec![
                "simulate",
                "crater",
                "--duration",
                "0.1",
                "--surface",
                s(path),
            ],
        ] {
            let result = tumbleweed(&args);
            assert_error(&result, needles);
            assert!(
                !result
                    .stderr
                    .iter()
                    .any(|&b| b < 0x20 && b != b'\n' && b != b'\t'),
                "{args:?}: a raw control byte in {:?}",
                text(&result.stderr)
            );
        }
    }
}

/// Class 5: silent acceptance. Vectors of the wrong length, `--set` values hiding more keys,
/// and tolerances no integrator can meet are errors naming the key and where it was written.
#[test]
fn class5_wrong_lengths_hidden_keys_and_absurd_tolerances_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (key, value, expected) in [
        (
            "environment.wind",
            "[1, 2, 3, 4, 5]",
            "expected 3 numbers, got 5",
        ),
        ("environment.wind", "[1, 2]", "expected 3 numbers, got 2"),
        (
            "initial.contact_xy",
            "[1, 2, 3]",
            "expected 2 numbers, got 3",
        ),
        (
            "initial.q_si",
            "[0, 0, 0, 1, 5]",
            "expected 4 numbers, got 5",
        ),
        (
            "initial.omega_s",
            "[1, 2, 3, 4]",
            "expected 3 numbers, got 4",
        ),
        ("stop.region", "[0, 1, 0]", "expected 4 numbers, got 3"),
        ("rover.c_p", "[0, 0, 0, 0]", "expected 3 numbers, got 4"),
        // Finite but beyond what a double can follow: the rover would not move at all.
        (
            "initial.contact_xy",
            "[1e308, 0]",
            "is farther than 1e9 m from the terrain's origin",
        ),
    ] {
        // In a file: the key and its line.
        let (section, name) = key.split_once('.').unwrap();
        let path = dir.path().join("v.toml");
        std::fs::write(
            &path,
            format!("surface = \"crater\"\n\n[{section}]\n{name} = {value}\n"),
        )
        .unwrap();
        assert_error(
            &tumbleweed(&["simulate", s(&path)]),
            &[&format!("v.toml:4: `{key}`"), expected],
        );
        // On the command line: the key and the option.
        let set = format!("{key}={value}");
        assert_error(
            &tumbleweed(&["simulate", "crater", "--set", &set]),
            &[&format!("`{key}`"), "--set", expected],
        );
    }
    for set in [
        "rover.m_payload=8\nname=\"other\"",
        "duration=1\rintegrator.method=\"rk4\"",
        "rover.m_payload=8\u{1b}[0m",
    ] {
        assert_error(
            &tumbleweed(&["simulate", "crater", "--set", set]),
            &["one line"],
        );
    }
    for (option, value, key) in [
        ("--rtol", "1e-200", "integrator.rtol"),
        ("--rtol", "1e308", "integrator.rtol"),
        ("--rtol", "0", "integrator.rtol"),
        ("--atol", "0", "integrator.atol"),
        ("--atol", "1e300", "integrator.atol"),
    ] {
        assert_error(
            &tumbleweed(&["simulate", "crater", option, value]),
            &[
                &format!("`{key}`"),
                "must be in [",
                &format!("{option} {value}"),
            ],
        );
    }
}

/// Class 6: errors blaming the wrong thing. The message names the actual cause and key.
#[test]
fn class6_errors_name_the_real_cause_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert_error(
        &tumbleweed(&["simulate", "crater", "--duration", "nan"]),
        &["`duration`", "finite", "--duration"],
    );
    assert_error(
        &tumbleweed(&["simulate", "crater", "--set", "initial.q_si=[0,0,0,0]"]),
        &["`initial.q_si`"],
    );
    // A huge but valid quaternion is normalised, not an overflow blamed on contact_xy.
    let huge = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "0.1",
        "--no-plots",
        "-q",
        "--out",
        s(&out),
        "--set",
        "initial.q_si=[0,0,0,1e308]",
    ]);
    assert_eq!(huge.status.code(), Some(0), "{}", text(&huge.stderr));
    // Integral floats for integer keys, in files and options.
    for set in ["integrator.max_steps=100.0", "integrator.max_steps=1e6"] {
        let result = tumbleweed(&[
            "simulate",
            "crater",
            "--duration",
            "0.1",
            "--no-plots",
            "-q",
            "--out",
            s(&out),
            "--set",
            set,
        ]);
        assert_eq!(
            result.status.code(),
            Some(0),
            "{set}: {}",
            text(&result.stderr)
        );
    }
    assert_error(
        &tumbleweed(&["simulate", "crater", "--set", "integrator.max_steps=1.5"]),
        &["`integrator.max_steps`", "whole number"],
    );
    // A failure's time is the same on stdout and stderr.
    let failed = tumbleweed(&[
        "simulate",
        "crater",
        "--duration",
        "5",
        "--no-plots",
        "-q",
        "--out",
        s(&out),
        "--set",
        "integrator.max_steps=3",
    ]);
    let (stdout, stderr) = (text(&failed.stdout), text(&failed.stderr));
    let t_out = stdout
        .lines()
        .find_map(|l| l.strip_prefix("finished        failed at t = "))
        .unwrap_or_else(|| panic!("{stdout}"));
    let t_err = stderr
        .strip_prefix("error: the run failed at t = ")
        .unwrap_or_else(|| panic!("{stderr}"));
    let number = |s: &str| s.split(' ').next().unwrap().to_owned();
    assert_eq!(number(t_out), number(t_err));
}

/// Class 8: no "-0" or "-0.000" in what the program writes.
#[test]
fn class8_no_negative_zero_in_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    // From rest on a flat plane: many quantities stay at (signed) zero.
    let surf = dir.path().join("flat.surf");
    std::fs::write(&surf, "surface Flat { f = z; }\n").unwrap();
    let scenario = dir.path().join("flat.toml");
    let toml = format!(
        "surface = {:?}\n[initial]\nomega_s = [0, -0.0, 0]\n",
        s(&surf)
    );
    std::fs::write(&scenario, toml).unwrap();
    let args = [
        "simulate",
        s(&scenario),
        "--duration",
        "0.5",
        "--no-plots",
        "-q",
    ];
    let result = bin().args(args).arg("--out").arg(&out).output().unwrap();
    assert_eq!(result.status.code(), Some(0), "{}", text(&result.stderr));
    let report = text(&result.stdout);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    // `surface eval` at a point typed with negative zeros, where f is a negative zero too.
    let bowl = dir.path().join("bowl.surf");
    std::fs::write(&bowl, "surface Bowl { f = z - x^2 / 40 - y; }\n").unwrap();
    let eval = |extra: &[&str]| {
        let mut args = vec!["surface", "eval", s(&bowl), "--at", "-0,-0,-0"];
        args.extend(extra);
        let r = tumbleweed(&args);
        assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
        text(&r.stdout)
    };
    let (eval_text, eval_json) = (eval(&[]), eval(&["--json"]));
    for (what, body) in [
        ("report", &report),
        ("trajectory.csv", &csv),
        ("summary.json", &json),
        ("surface eval", &eval_text),
        ("surface eval --json", &eval_json),
    ] {
        for token in body.split([',', ' ', '(', '[', '\n', ':']) {
            let t = token.trim_end_matches([',', ')', ']']);
            assert!(
                !(t.starts_with("-0") && t.trim_start_matches('-').parse::<f64>() == Ok(0.0)),
                "{what} has {t:?}"
            );
        }
    }
}

/// Class 2: RK4 is a first-class integrator. It ends exactly at the duration (the last step
/// shortened), honours `max_steps`, and stops on every rule — at rest, left the region, lost
/// contact — where Dormand–Prince does, because both go through the same events.
#[test]
fn class2_rk4_ends_exactly_and_honours_every_stop_rule() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let rk4 = "integrator.method=\"rk4\"";
    // Exact end times: a duration shorter than the step, and one that is not a multiple.
    for (duration, step, steps) in [("0.001", "1e-3", 1), ("1.03", "0.0625", 17)] {
        let step_set = format!("integrator.step={step}");
        let r = simulate("crater", &out, &["--duration", duration], &[rk4, &step_set]);
        assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
        let m = read_summary(&out).metrics;
        assert_eq!(m.finish, Finish::ReachedEnd);
        assert_eq!(m.t_end, duration.parse::<f64>().unwrap(), "{duration}");
        assert_eq!(m.steps_accepted, steps, "{duration} with step {step}");
        // Four evaluations a step, one more at the start.
        assert_eq!(m.evaluations, 4 * steps + 1 + m.projections);
    }
    // A step so small that the run would need more than `max_steps`: refused before it
    // starts, with the count and the step that would do (in scientific notation, not 300
    // zeros), and no output folder.
    let never = dir.path().join("never");
    let r = simulate(
        "crater",
        &never,
        &["--duration", "5"],
        &[rk4, "integrator.step=1e-300", "integrator.max_steps=1000"],
    );
    assert_error(
        &r,
        &[
            "`integrator.step`",
            "1e-300 s over 5 s takes 5.000e300 steps",
            "`integrator.max_steps` = 1000",
            "at least 5e-3 s",
        ],
    );
    assert!(!never.exists());
    // Dormand–Prince does not use the step: a run shorter than its default is a run.
    let r = simulate("crater", &out, &["--duration", "0.0005"], &[]);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
    assert_eq!(read_summary(&out).metrics.t_end, 0.0005);

    // The stop rules: RK4 at 1 ms stops where Dormand–Prince at rtol = atol = 1e-10 does
    // (4e-10 s apart leaving the region; Dormand–Prince at the default 1e-6 is 5e-5 s off).
    let flat = scenario_on(
        dir.path(),
        "flat",
        "surface Flat { f = z; }\n",
        "[initial]\nomega_s = [0, 0.05, 0]\n[stop]\nat_rest_speed = 0.02\nat_rest_hold = 0.25\n",
    );
    let cases: [(&str, &[&str], Finish); 2] = [
        (s(&flat), &["rover.b_r=20"], Finish::AtRest),
        (
            "crater",
            &["stop.region=[-41, -30, 30, 50]"],
            Finish::LeftRegion,
        ),
    ];
    for (scenario, sets, finish) in cases {
        let mut ends = Vec::new();
        let reference = "integrator.rtol=1e-10";
        for method in [reference, rk4] {
            let mut all = sets.to_vec();
            all.extend([method, "integrator.atol=1e-10"]);
            let r = simulate(scenario, &out, &["--duration", "10"], &all);
            assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
            let m = read_summary(&out).metrics;
            assert_eq!(m.finish, finish, "{scenario} {method}");
            assert!(
                m.t_end > 0.1 && m.t_end < 9.0,
                "{scenario} {method}: {}",
                m.t_end
            );
            ends.push(m.t_end);
        }
        assert!((ends[0] - ends[1]).abs() < 1e-8, "{scenario}: {ends:?}");
    }
}

/// Class 3: stop rules that already hold at t = 0 end the run there, with that state as the
/// one row of trajectory.csv and a summary saying why — for both methods.
#[test]
fn class3_stops_that_hold_at_the_start_end_the_run_there() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let flat = scenario_on(
        dir.path(),
        "still",
        "surface Flat { f = z; }\n",
        "[environment]\nair_density = 0\n",
    );
    // Over a ridge z = -x²/2 (curvature 1/m) at 20 m/s the centripetal demand far exceeds
    // g: the normal force is negative from the start.
    let ridge = scenario_on(
        dir.path(),
        "ridge",
        "surface Ridge { f = z + 0.5 * x^2; }\n",
        "[initial]\ncontact_xy = [0, 0]\nomega_s = [0, 20, 0]\n",
    );
    for method in ["integrator.method=\"dopri5\"", "integrator.method=\"rk4\""] {
        // (scenario, sets, finish, end time)
        let cases: [(&str, Vec<&str>, Finish, f64); 5] = [
            (s(&flat), vec!["stop.at_rest_hold=0"], Finish::AtRest, 0.0),
            (
                "crater",
                vec!["stop.region=[0, 10, 0, 10]"],
                Finish::LeftRegion,
                0.0,
            ),
            ("crater", vec!["duration=0"], Finish::ReachedEnd, 0.0),
            (s(&ridge), vec![], Finish::LostContact, 0.0),
            // Already slow at the start: at rest once the hold has passed, not never.
            (s(&flat), vec!["stop.at_rest_hold=0.3"], Finish::AtRest, 0.3),
        ];
        for (scenario, case, finish, t) in cases {
            // Later `--set`s override earlier ones.
            let mut sets = vec!["duration=5"];
            sets.extend(case);
            sets.push(method);
            let r = simulate(scenario, &out, &[], &sets);
            let m = read_summary(&out).metrics;
            assert_eq!(m.finish, finish, "{scenario} {sets:?}: {}", text(&r.stderr));
            assert!(
                (m.t_end - t).abs() < 1e-9,
                "{scenario} {sets:?}: {}",
                m.t_end
            );
            let times = sample_times(&out);
            if t == 0.0 {
                assert_eq!(times, [0.0], "{scenario} {sets:?}");
            }
            assert!(names(&out).contains(&"summary.json".to_owned()));
            if finish == Finish::LostContact {
                assert_error(&r, &["lost contact at t = 0", "normal force"]);
                let summary = read_summary(&out);
                let error = summary.metrics.error.as_deref().unwrap();
                assert!(error.starts_with("lost contact at t = 0"), "{error}");
                assert_eq!(summary.final_state.map(|f| f.t), Some(0.0));
            } else {
                assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
            }
        }
    }
    // A stop between two sample times: the state where it stopped is the last row.
    for method in ["integrator.method=\"dopri5\"", "integrator.method=\"rk4\""] {
        let sets = ["stop.region=[-40.5, -39.5, 39.5, 40.5]", method];
        let r = simulate("crater", &out, &[], &sets);
        assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
        let m = read_summary(&out).metrics;
        assert_eq!(m.finish, Finish::LeftRegion, "{method}");
        let times = sample_times(&out);
        assert!(m.t_end > 0.05 && m.t_end < 0.1, "{method}: {}", m.t_end);
        assert_eq!(times.last().copied(), Some(m.t_end), "{method}: {times:?}");
        assert_eq!(times[times.len() - 2], 0.05, "{method}: the grid is kept");
    }
}

/// Class 6, the surface's part: an undefined surface value, an overflowing component, a
/// missing or relative `.surf` file — each named by its actual cause, key and place.
#[test]
fn class6_surface_and_rover_errors_name_the_cause_key_and_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    // ln of a negative number at the start: f is NaN there, not "∇f vanishes".
    let undefined = scenario_on(
        dir.path(),
        "undefined",
        "surface Log { f = z - ln(x); }\n",
        "[initial]\ncontact_xy = [-1, 0]\n",
    );
    let r = simulate(s(&undefined), &out, &[], &[]);
    assert_error(
        &r,
        &[
            "undefined.toml",
            "`surface.source`",
            "the surface's f is not finite at (-1, 0, 0) (f = NaN)",
        ],
    );
    assert!(!text(&r.stderr).contains("vanishes"), "{}", text(&r.stderr));
    // Undefined further on (sqrt of a negative number past x = -39, multiplied by a zero
    // parameter so that the ground stays flat): found where the run gets there, by name.
    let later = scenario_on(
        dir.path(),
        "later",
        "surface Later { param k = 0; f = z + k * sqrt(-39 - x); }\n",
        "[initial]\ncontact_xy = [-40, 0]\nomega_s = [0, 6, 0]\n",
    );
    for method in ["integrator.method=\"dopri5\"", "integrator.method=\"rk4\""] {
        let r = simulate(s(&later), &out, &[], &["duration=1", method]);
        assert_error(
            &r,
            &[
                "the run failed at t = 0.1",
                "f or its derivatives are not finite",
            ],
        );
        assert!(!text(&r.stderr).contains("vanishes"), "{}", text(&r.stderr));
        assert!(!text(&r.stderr).contains(": at t ="), "{}", text(&r.stderr));
    }
    // In a file, a number too large for f64 (TOML refuses it), and a mass so large that the
    // derived inertias would overflow: the key and its line, and the cause.
    for (mass, cause) in [("1e400", "overflow"), ("1e300", "1e300 is too large")] {
        let heavy = dir.path().join("heavy.toml");
        let toml = format!("surface = \"crater\"\n\n[rover]\nm_payload = {mass}\n");
        std::fs::write(&heavy, toml).unwrap();
        assert_error(
            &tumbleweed(&["simulate", s(&heavy)]),
            &["heavy.toml:4: `rover.m_payload`", cause],
        );
    }
    // On the command line: the key, and the cause in plain words.
    for (set, needles) in [
        (
            "rover.m_payload=1e400",
            ["`rover.m_payload`", "`1e400` is too large"],
        ),
        ("rover=1", ["`rover`", "expected a table"]),
    ] {
        assert_error(&tumbleweed(&["simulate", "crater", "--set", set]), &needles);
    }
    assert_error(
        &tumbleweed(&["simulate", "crater", "--set", "rover.l_central_rod=1e200"]),
        &["`rover.l_central_rod`", "--set rover.l_central_rod=1e200"],
    );
    // A missing .surf: the scenario file and its key, not only the path.
    let missing = dir.path().join("missing.toml");
    std::fs::write(&missing, "surface = \"nowhere.surf\"\n").unwrap();
    assert_error(
        &tumbleweed(&["simulate", s(&missing)]),
        &["missing.toml", "`surface.source`", "nowhere.surf"],
    );
    // A relative .surf path in a scenario file is relative to that file's folder, whatever
    // the current directory (the tests run in the repository).
    let sub = dir.path().join("site");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(sub.join("level.surf"), "surface Level { f = z; }\n").unwrap();
    std::fs::write(sub.join("here.toml"), "surface = \"level.surf\"\n").unwrap();
    let r = simulate(s(&sub.join("here.toml")), &out, &["--duration", "0.1"], &[]);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
    let source = read_summary(&out).parameters.surface.source;
    assert_eq!(Path::new(&source), sub.join("level.surf"));
    // On the command line a path stays relative to the current directory.
    let r = simulate(
        s(&sub.join("here.toml")),
        &out,
        &["--duration", "0.1", "--surface", "surfaces/plane.surf"],
        &[],
    );
    assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
}
