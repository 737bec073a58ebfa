//! `tumbleweed view`: the page rebuilt from a run folder equals the one `simulate` wrote;
//! several folders overlay on one terrain; bad folders give an error naming the file (exit
//! 1); `--video` writes a GIF (and an MP4 where ffmpeg is installed); `--serve` serves the
//! page on localhost.

use std::io::{BufRead, Read, Write};
mod common;

use common::{tumbleweed, TempDir};
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "--- stdout\n{}\n--- stderr\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `simulate` into `dir` (no plots) and returns the folder as a string.
fn simulate(dir: &Path, scenario: &str, args: &[&str]) -> String {
    let d = dir.to_str().unwrap();
    let mut all = vec!["simulate", scenario, "--quiet", "--no-plots", "--out", d];
    all.extend_from_slice(args);
    ok(tumbleweed(&all));
    d.to_owned()
}

#[track_caller]
fn fails_naming(args: &[&str], file: &str, also: &str) {
    let out = tumbleweed(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "exit 1; stderr: {err}");
    assert!(err.contains(file), "the error names {file}: {err}");
    assert!(err.contains(also), "the error says `{also}`: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn view_rebuilds_the_page_simulate_wrote() {
    let tmp = TempDir::new("same");
    // The wavefield has no [plot] extent, so both take the tracks' box.
    let run = simulate(&tmp.path("wf"), "wavefield", &["--duration", "8"]);
    let written = std::fs::read(tmp.path("wf/replay.html")).unwrap();
    let out = tmp.path("rebuilt.html");
    ok(tumbleweed(&["view", &run, "--out", out.to_str().unwrap()]));
    let rebuilt = std::fs::read(&out).unwrap();
    assert!(
        written == rebuilt,
        "the page from trajectory.csv + summary.json equals simulate's ({} vs {} bytes)",
        written.len(),
        rebuilt.len()
    );
    // Without --out the page goes back into the folder.
    std::fs::remove_file(tmp.path("wf/replay.html")).unwrap();
    let stdout = String::from_utf8(ok(tumbleweed(&["view", &run])).stdout).unwrap();
    assert!(stdout.contains("replay.html"), "{stdout}");
    assert_eq!(std::fs::read(tmp.path("wf/replay.html")).unwrap(), written);
}

/// `view` rebuilds the page of a run on a terrain model (its `[surface.terrain]` comes from
/// summary.json) and of a run with a `[plot] extent` (the crater), byte for byte.
#[test]
fn view_rebuilds_terrain_model_and_plot_extent_runs() {
    let tmp = TempDir::new("model");
    for scenario in ["jacksboro", "crater"] {
        let run = simulate(&tmp.path(scenario), scenario, &["--duration", "2"]);
        let written = std::fs::read(tmp.path(&format!("{scenario}/replay.html"))).unwrap();
        let out = tmp.path(&format!("{scenario}.html"));
        ok(tumbleweed(&["view", &run, "--out", out.to_str().unwrap()]));
        assert!(
            std::fs::read(&out).unwrap() == written,
            "{scenario}: the rebuilt page equals simulate's"
        );
    }
}

#[test]
fn no_replay_skips_the_page() {
    let tmp = TempDir::new("skip");
    simulate(
        &tmp.path("r"),
        "incline",
        &["--duration", "1", "--no-replay"],
    );
    assert!(tmp.path("r/trajectory.csv").is_file());
    assert!(!tmp.path("r/replay.html").exists());
    // `view` puts the page into the folder, and the summary then lists it.
    let files = |dir: &str| -> Vec<String> {
        let json = std::fs::read(tmp.path(dir).join("summary.json")).unwrap();
        let summary: serde_json::Value = serde_json::from_slice(&json).unwrap();
        let listed = summary["files"].as_array().unwrap().iter();
        listed.map(|f| f.as_str().unwrap().to_owned()).collect()
    };
    assert_eq!(files("r"), ["trajectory.csv", "summary.json"]);
    ok(tumbleweed(&["view", tmp.path("r").to_str().unwrap()]));
    assert_eq!(
        files("r"),
        ["trajectory.csv", "replay.html", "summary.json"]
    );
}

#[test]
fn several_runs_overlay_on_one_terrain() {
    let tmp = TempDir::new("overlay");
    let a = simulate(&tmp.path("a"), "wavefield", &["--duration", "4"]);
    let b = simulate(&tmp.path("b"), "wavefield-no-annulus", &["--duration", "6"]);
    let out = tmp.path("both.html");
    ok(tumbleweed(&[
        "view",
        &a,
        &b,
        "--out",
        out.to_str().unwrap(),
    ]));
    let html = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        html.matches("\"geometry\":").count(),
        2,
        "two runs in the page"
    );
    assert!(
        html.contains("\"m_sa\":0.0"),
        "the second run has no annulus"
    );
    assert!(html.contains("2 runs on WaveField"));

    // A run on another terrain cannot share the page.
    let c = simulate(&tmp.path("c"), "incline", &["--duration", "1"]);
    fails_naming(&["view", &a, &c], "summary.json", "one terrain");
}

#[test]
fn bad_run_folders_name_the_file() {
    let tmp = TempDir::new("bad");
    let run = simulate(&tmp.path("r"), "incline", &["--duration", "2"]);
    let csv = std::fs::read_to_string(tmp.path("r/trajectory.csv")).unwrap();
    let summary = std::fs::read_to_string(tmp.path("r/summary.json")).unwrap();
    let dir = |name: &str, csv: Option<&str>, summary: Option<&str>| {
        let d = tmp.path(name);
        std::fs::create_dir_all(&d).unwrap();
        if let Some(text) = csv {
            std::fs::write(d.join("trajectory.csv"), text).unwrap();
        }
        if let Some(text) = summary {
            std::fs::write(d.join("summary.json"), text).unwrap();
        }
        d.to_str().unwrap().to_owned()
    };
    // No trajectory at all; no summary.
    fails_naming(
        &["view", &dir("empty", None, Some(&summary))],
        "trajectory.csv",
        "no such file",
    );
    fails_naming(
        &["view", &dir("nosummary", Some(&csv), None)],
        "summary.json",
        "no such file",
    );
    // A trajectory cut mid-row, and one cut at a row's end (fewer rows than the summary says).
    let cut = &csv[..csv.len() * 2 / 3];
    fails_naming(
        &["view", &dir("cut", Some(cut), Some(&summary))],
        "trajectory.csv",
        "line",
    );
    let rows: Vec<&str> = csv.lines().collect();
    let short = rows[..rows.len() / 2].join("\n") + "\n";
    fails_naming(
        &["view", &dir("short", Some(&short), Some(&summary))],
        "trajectory.csv",
        "truncated",
    );
    // A header without the columns a replay reads.
    let renamed = csv.replacen("rs_x", "centre_x", 1);
    fails_naming(
        &["view", &dir("renamed", Some(&renamed), Some(&summary))],
        "trajectory.csv",
        "rs_x",
    );
    // A summary from another version: other keys; not JSON at all.
    let other = summary.replacen("\"parameters\"", "\"params\"", 1);
    fails_naming(
        &["view", &dir("other", Some(&csv), Some(&other))],
        "summary.json",
        "parameters",
    );
    fails_naming(
        &["view", &dir("garbage", Some(&csv), Some("{\"scen"))],
        "summary.json",
        "version",
    );
    // An unknown terrain in the summary.
    let unknown = summary.replacen("\"source\": \"incline\"", "\"source\": \"nowhere\"", 1);
    assert_ne!(unknown, summary, "the summary names its surface source");
    fails_naming(
        &["view", &dir("unknown", Some(&csv), Some(&unknown))],
        "summary.json",
        "nowhere",
    );
    // The good folder still works.
    ok(tumbleweed(&[
        "view",
        &run,
        "--out",
        tmp.path("ok.html").to_str().unwrap(),
    ]));
}

#[test]
fn video_as_gif_and_mp4() {
    let tmp = TempDir::new("video");
    let run = simulate(&tmp.path("r"), "crater", &["--duration", "3"]);
    let gif = tmp.path("replay.gif");
    let args = ["--fps", "4", "--video-speed", "1", "--size", "160x90"];
    let mut all = vec!["view", run.as_str(), "--video", gif.to_str().unwrap()];
    all.extend_from_slice(&args);
    ok(tumbleweed(&all));
    let mut decoder = gif::DecodeOptions::new();
    decoder.set_color_output(gif::ColorOutput::RGBA);
    let mut frames = decoder
        .read_info(std::fs::File::open(&gif).unwrap())
        .unwrap();
    let mut count = 0;
    let (mut first, mut last) = (Vec::new(), Vec::new());
    while let Some(f) = frames.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (160, 90));
        if count == 0 {
            first = f.buffer.to_vec();
        }
        last = f.buffer.to_vec();
        count += 1;
    }
    assert_eq!(count, 13, "3 s at 4 frames per simulated second, both ends");
    assert_ne!(first, last, "the rover moved");
    // Colours: terrain, sky and rover, not one flat fill.
    let distinct: std::collections::HashSet<&[u8]> = last.chunks(4).collect();
    assert!(distinct.len() > 10, "{} colours", distinct.len());

    let mp4 = tmp.path("replay.mp4");
    let mut all = vec!["view", run.as_str(), "--video", mp4.to_str().unwrap()];
    all.extend_from_slice(&args);
    let out = tumbleweed(&all);
    let have_ffmpeg = Command::new("ffmpeg").arg("-version").output().is_ok();
    if !have_ffmpeg {
        common::skip(
            "video_as_gif_and_mp4 (MP4 half)",
            "ffmpeg is not installed; checking its error instead",
        );
    }
    if have_ffmpeg {
        ok(out);
        let bytes = std::fs::read(&mp4).unwrap();
        assert_eq!(&bytes[4..8], b"ftyp", "an MP4 file");
    } else {
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("ffmpeg") && err.contains("replay.mp4"),
            "{err}"
        );
        assert!(!mp4.exists());
    }
    fails_naming(&["view", &run, "--video", "x.avi"], "x.avi", ".mp4 or .gif");
}

#[test]
fn serve_prints_the_address_and_serves_the_page() {
    let tmp = TempDir::new("serve");
    let run = simulate(&tmp.path("r"), "incline", &["--duration", "1"]);
    let page = std::fs::read_to_string(tmp.path("r/replay.html")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_tumbleweed"))
        .args(["view", &run, "--serve"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let address = lines
        .by_ref()
        .map(|l| l.unwrap())
        .find_map(|l| l.strip_prefix("serving").map(|a| a.trim().to_owned()))
        .expect("a `serving ADDRESS` line");
    let host = address
        .strip_prefix("http://")
        .and_then(|a| a.strip_suffix("/replay.html"))
        .unwrap_or_else(|| panic!("{address}"));
    let mut stream = std::net::TcpStream::connect(host).unwrap();
    write!(stream, "GET /replay.html HTTP/1.1\r\nHost: {host}\r\n\r\n").unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        response.starts_with("HTTP/1.1 200 OK"),
        "{}",
        &response[..80.min(response.len())]
    );
    assert!(
        response.ends_with(&page),
        "the served page is the run's replay.html"
    );
}
