//! `tumbleweed study`: designs, results files, shards and merge, resume after a signal, bad
//! input, and agreement with `simulate`.

mod common;

use common::{assert_exit, bin, stderr, stdout, TempDir};
use std::path::Path;
use std::process::{Command, Output};

/// `tumbleweed ARGS…` with progress lines every 0.2 s (stderr is not a terminal here).
fn tumbleweed(args: &[&str]) -> Output {
    bin()
        .args(args)
        .env("TUMBLEWEED_PROGRESS_SECS", "0.2")
        .output()
        .expect("the binary runs")
}

/// Both streams, for the messages the tests look for.
fn text(out: &Output) -> String {
    format!("stdout:\n{}\nstderr:\n{}", stdout(out), stderr(out))
}

const LHS: &str = r#"scenario = "crater"
duration = 0.5
design = "lhs"
runs = 24
seed = 7
[set]
"environment.air_density" = 0.02
[factors]
"rover.m_payload" = { uniform = [5.0, 15.0] }
"rover.b_p" = { log_uniform = [0.5, 5.0] }
"environment.wind_speed" = { normal = [8.3, 1.0], min = 0.0 }
"environment.wind_direction_deg" = { uniform = [0.0, 360.0] }
"rover.m_annulus" = { values = [0.0, 5.0] }
"initial.omega_s[1]" = { linspace = [3.0, 9.0, 4] }
"integrator.max_steps" = { values = [100000, 1000000] }
"#;

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_owned).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_owned).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_sampled_study_writes_one_row_per_run_in_parquet_and_csv() {
    let tmp = TempDir::new("sampled");
    let study = tmp.write("s.toml", LHS);
    let out = tmp.path("out");
    let o = tumbleweed(&[
        "study",
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert_exit(&o, 0);
    let (header, rows) = csv_rows(&out.join("results.csv"));
    assert_eq!(
        &header[..9],
        &[
            "run",
            "rover.m_payload",
            "rover.b_p",
            "environment.wind_speed",
            "environment.wind_direction_deg",
            "rover.m_annulus",
            "initial.omega_s[1]",
            "integrator.max_steps",
            "finish"
        ]
    );
    assert!(
        !header.contains(&"wall_time_s".to_owned()),
        "left out by default"
    );
    assert_eq!(rows.len(), 24);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], i.to_string(), "sorted by run");
        assert_eq!(row[8], "reached_end", "{row:?}");
        let payload: f64 = row[1].parse().unwrap();
        assert!((5.0..=15.0).contains(&payload));
    }
    // LHS: one payload in each of the 24 strata.
    let mut strata: Vec<usize> = rows
        .iter()
        .map(|r| ((r[1].parse::<f64>().unwrap() - 5.0) / 10.0 * 24.0) as usize)
        .collect();
    strata.sort();
    assert_eq!(strata, (0..24).collect::<Vec<_>>());

    // The Parquet file holds the same rows.
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let file = std::fs::File::open(out.join("results.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    assert_eq!(reader.metadata().file_metadata().num_rows(), 24);
    let schema = reader.metadata().file_metadata().schema_descr();
    let names: Vec<String> = schema
        .columns()
        .iter()
        .map(|c| c.name().to_owned())
        .collect();
    assert_eq!(names, header);

    // The report.
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["runs"], 24);
    assert_eq!(report["finish"]["reached_end"][0], 24);
    let ranking = &report["sensitivity"][1];
    assert_eq!(ranking["metric"], "distance");
    // Over half a second, the distance is the initial rolling rate's.
    assert_eq!(
        ranking["ranking"][0]["factor"], "initial.omega_s[1]",
        "{ranking}"
    );
    assert!(out.join("report/scatter_distance.png").exists());
    assert!(out.join("report/scatter_distance.svg").exists());

    // A row agrees with `simulate` at the same values.
    let row = &rows[5];
    let single = tmp.path("single");
    let mut args = vec![
        "simulate".to_owned(),
        "crater".into(),
        "--duration".into(),
        "0.5".into(),
        "--quiet".into(),
        "--no-plots".into(),
    ];
    for (k, v) in header[1..8].iter().zip(&row[1..8]) {
        args.push("--set".into());
        args.push(format!("{k}={v}"));
    }
    args.extend([
        "--set".into(),
        "environment.air_density=0.02".into(),
        "--out".into(),
        single.display().to_string(),
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_exit(&tumbleweed(&args), 0);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(single.join("summary.json")).unwrap())
            .unwrap();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for metric in ["distance", "harvested_energy", "max_abs_roll_deg"] {
        let ours: f64 = row[col(metric)].parse().unwrap();
        let theirs = summary[metric].as_f64().unwrap();
        assert!(
            (ours - theirs).abs() <= 1e-9 * theirs.abs().max(1e-12),
            "{metric}: {ours} vs {theirs}"
        );
    }
}

#[test]
fn shards_merge_to_the_same_bytes_and_merge_names_missing_runs() {
    let tmp = TempDir::new("shards");
    let study = tmp.write(
        "s.toml",
        &LHS.replace("design = \"lhs\"", "design = \"sobol\""),
    );
    let s = study.to_str().unwrap();
    let whole = tmp.path("whole");
    assert_exit(
        &tumbleweed(&[
            "study",
            "run",
            s,
            "--out",
            whole.to_str().unwrap(),
            "--no-report",
            "--quiet",
        ]),
        0,
    );
    let sharded = tmp.path("sharded");
    let d = sharded.to_str().unwrap();
    for i in [0, 2] {
        let o = tumbleweed(&[
            "study",
            "run",
            s,
            "--out",
            d,
            "--shard",
            &format!("{i}/3"),
            "--quiet",
        ]);
        assert_exit(&o, 0);
    }
    // Shard 1 (runs 8–15) is missing.
    let o = tumbleweed(&["study", "merge", d, "--no-report"]);
    assert_exit(&o, 1);
    assert!(
        text(&o).contains("8 of 24 runs are missing: 8–15"),
        "{}",
        text(&o)
    );
    // The same shard from Slurm's variables.
    let o = bin()
        .args(["study", "run", s, "--out", d, "--quiet"])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_ARRAY_TASK_MIN", "0")
        .output()
        .unwrap();
    assert_exit(&o, 0);
    assert_exit(&tumbleweed(&["study", "merge", d, "--no-report"]), 0);
    for f in ["results.parquet", "results.csv"] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(sharded.join(f)).unwrap(),
            "{f}: the merge is the unsharded result, bit for bit"
        );
    }
    // A shard run twice is refused without --resume; parts of another study are refused.
    let o = tumbleweed(&["study", "run", s, "--out", d, "--shard", "1/3", "--quiet"]);
    assert_exit(&o, 1);
    assert!(text(&o).contains("--resume"), "{}", text(&o));
    let other = tmp.write("other.toml", &LHS.replace("seed = 7", "seed = 8"));
    let o = tumbleweed(&[
        "study",
        "run",
        other.to_str().unwrap(),
        "--out",
        d,
        "--quiet",
    ]);
    assert_exit(&o, 1);
    assert!(text(&o).contains("holds another study"), "{}", text(&o));
    let stray = sharded.join("parts").join("0123456789abcdef");
    std::fs::create_dir_all(&stray).unwrap();
    std::fs::copy(
        std::fs::read_dir(
            sharded.join("parts").join(
                serde_json::from_str::<serde_json::Value>(
                    &std::fs::read_to_string(sharded.join("study.json")).unwrap(),
                )
                .unwrap()["hash"]
                    .as_str()
                    .unwrap(),
            ),
        )
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path(),
        stray.join("runs-0000000000-0000000008.csv"),
    )
    .unwrap();
    let o = tumbleweed(&["study", "merge", d, "--no-report"]);
    assert_exit(&o, 1);
    assert!(text(&o).contains("parts of another study"), "{}", text(&o));
}

#[test]
fn a_study_stopped_by_sigterm_resumes_without_losing_or_repeating_runs() {
    let tmp = TempDir::new("sigterm");
    let body = LHS
        .replace("runs = 24", "runs = 6000")
        .replace("duration = 0.5", "duration = 2.0");
    let study = tmp.write("s.toml", &body);
    let s = study.to_str().unwrap();
    let dir = tmp.path("out");
    let d = dir.to_str().unwrap();
    let child = bin()
        .args(["study", "run", s, "--out", d, "--jobs", "2", "--no-report"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first runs, then stop it.
    let parts = dir.join("parts");
    let started = std::time::Instant::now();
    while !parts.exists() && started.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(600));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let o = child.wait_with_output().unwrap();
    if o.status.success() {
        eprintln!("the study finished before the signal; the resume below has nothing to do");
    } else {
        assert_exit(&o, 1);
        assert!(
            text(&o).contains("stopped") && text(&o).contains("--resume"),
            "{}",
            text(&o)
        );
        assert!(!dir.join("results.csv").exists());
        // Nor half-written results under their temporary names.
        let tmp_left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp"))
            .collect();
        assert!(tmp_left.is_empty(), "left behind: {tmp_left:?}");
    }
    let o = tumbleweed(&[
        "study",
        "run",
        s,
        "--out",
        d,
        "--jobs",
        "2",
        "--no-report",
        "--resume",
        "--quiet",
    ]);
    assert_exit(&o, 0);
    let (_, rows) = csv_rows(&dir.join("results.csv"));
    assert_eq!(rows.len(), 6000);
    assert!(
        rows.iter().enumerate().all(|(i, r)| r[0] == i.to_string()),
        "every run once, in order"
    );
}

#[test]
fn keep_trajectories_writes_full_outputs_of_the_chosen_runs() {
    let tmp = TempDir::new("keep");
    let body = r#"scenario = "crater"
duration = 0.3
keep_trajectories = { where = "rover.b_p >= 2 and finish == 'reached_end'" }
[factors]
"rover.b_p" = { values = [1.0, 2.0, 3.0] }
"rover.m_payload" = { linspace = [5.0, 15.0, 2] }
"#;
    let study = tmp.write("grid.toml", body);
    let dir = tmp.path("out");
    let o = tumbleweed(&[
        "study",
        "run",
        study.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_exit(&o, 0);
    let kept: Vec<String> = std::fs::read_dir(dir.join("trajectories"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut kept = kept;
    kept.sort();
    assert_eq!(
        kept,
        [
            "run-0000000002",
            "run-0000000003",
            "run-0000000004",
            "run-0000000005"
        ]
    );
    assert!(dir
        .join("trajectories/run-0000000002/trajectory.csv")
        .exists());
    assert!(dir
        .join("trajectories/run-0000000002/summary.json")
        .exists());
    // A two-factor grid gets heatmaps.
    assert!(dir.join("report/heatmap_distance.png").exists());
}

#[test]
fn bad_studies_are_refused_before_any_run_naming_key_and_line() {
    let tmp = TempDir::new("bad");
    let cases: &[(&str, &str, &[&str])] = &[
        ("\"rover.m_paylod\" = { uniform = [1.0, 2.0] }", "", &["s.toml:", "m_paylod"]),
        ("\"rover.m_payload\" = { uniform = [1.0] }", "", &["s.toml:6", "length 2"]),
        ("\"rover.m_payload\" = { normal = [1.0, -1.0] }", "", &["s.toml:6", "rover.m_payload", "sd < 0"]),
        ("\"rover.m_payload\" = { uniform = [3.0, 2.0] }", "", &["s.toml:6", "low > high"]),
        ("\"rover.m_payload\" = { uniform = [1.0, 2.0], values = [1.0] }", "", &["s.toml:6", "exactly one"]),
        ("\"rover.m_payload\" = { uniform = [1.0, 2.0] }", "runs = 0", &["s.toml:", "`runs` must be at least 1"]),
        ("\"rover.m_payload\" = { uniform = [1.0, 2.0] }", "runs = 1000000001", &["s.toml:", "more than 1000000000"]),
        ("\"integrator.max_steps\" = { uniform = [1.0, 2.0] }", "", &["s.toml:6", "integrator.max_steps"]),
        ("\"environment.wind_speed\" = { uniform = [1.0, 2.0] }\n[set]\n\"environment.wind\" = [1.0, 0.0, 0.0]", "", &["environment.wind_speed", "`environment.wind`"]),
    ];
    for (factor, runs, expect) in cases {
        let runs = if runs.is_empty() { "runs = 4" } else { runs };
        let body = format!("scenario = \"crater\"\nduration = 0.1\ndesign = \"lhs\"\n{runs}\n[factors]\n{factor}\n");
        let study = tmp.write("s.toml", &body);
        let dir = tmp.path("never");
        let o = tumbleweed(&[
            "study",
            "run",
            study.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ]);
        assert_exit(&o, 1);
        for e in *expect {
            assert!(
                text(&o).contains(e),
                "{factor} / {runs}: expected `{e}` in\n{}",
                text(&o)
            );
        }
        assert!(!dir.join("results.csv").exists(), "{factor}");
    }
    let study = tmp.write(
        "ok.toml",
        "scenario = \"crater\"\nduration = 0.1\n[factors]\n\"rover.b_p\" = { values = [1.0] }\n",
    );
    let s = study.to_str().unwrap();
    let o = tumbleweed(&[
        "study",
        "run",
        s,
        "--shard",
        "3/3",
        "--out",
        tmp.path("x").to_str().unwrap(),
    ]);
    assert_exit(&o, 1);
    assert!(text(&o).contains("--shard"), "{}", text(&o));
    // An unwritable output directory (a path under a regular file) is found before any run.
    let file = tmp.write("plain", "");
    let o = tumbleweed(&[
        "study",
        "run",
        s,
        "--out",
        file.join("out").to_str().unwrap(),
    ]);
    assert_exit(&o, 1);
    assert!(
        text(&o).contains("cannot create the output directory"),
        "{}",
        text(&o)
    );
}
