//! `replay.html` in a real browser: headless Chromium (Debian's package), driven by
//! `tests/replay/browser.cjs` over node's `playwright-core` (installed into
//! `target/replay-node` by `.ci/services-chromium.sh start`).
//!
//! Checks: the page loads from `file://` with no console error and no request but itself;
//! the canvas draws the terrain (the screenshot is not blank); `#t=30` puts the sphere, A and
//! B where trajectory.csv has them at 30 s (read back from `window.replayState`); play
//! advances time and the address follows; between samples the page's Hermite/slerp pose
//! agrees with a finer-sampled run. Screenshots at 0, 30 and 60 s are kept under
//! `target/ci-artifacts/`. Without Chromium, node or playwright-core the test prints
//! `SKIPPED: …` and passes, unless `TUMBLEWEED_REQUIRE_SERVICES=1`.

mod common;

use common::{read_csv, TempDir};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Report {
    console: Vec<ConsoleMessage>,
    requests: Vec<String>,
    page_errors: Vec<String>,
    failure: Option<String>,
    views: BTreeMap<String, View>,
    probes: Vec<PageState>,
    opened30: Option<PageState>,
    after_play: Option<PageState>,
    after_play_hash: Option<String>,
    after_slider: Option<PageState>,
    after_slider_hash: Option<String>,
}

#[derive(Debug, Deserialize)]
struct ConsoleMessage {
    #[serde(rename = "type")]
    kind: String,
    text: String,
}

#[derive(Debug, Deserialize)]
struct View {
    state: PageState,
    screenshot: PathBuf,
    hash: String,
}

/// `window.replayState`, the fields the test reads.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct PageState {
    ready: bool,
    errors: Vec<String>,
    t: f64,
    playing: bool,
    frames: u64,
    #[serde(rename = "r_s")]
    r_s: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    ready_ms: f64,
    renderer: String,
}

/// What the browser test needs, or why it cannot run.
struct Browser {
    chromium: PathBuf,
    node_modules: PathBuf,
}

fn which(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|p| p.is_file())
    })
}

fn browser() -> Result<Browser, String> {
    let chromium = std::env::var_os("TUMBLEWEED_CHROMIUM")
        .map(PathBuf::from)
        .or_else(|| which("chromium"))
        .ok_or("no `chromium` on PATH (run .ci/services-chromium.sh start)")?;
    which("node").ok_or("no `node` on PATH")?;
    let node_modules = std::env::var_os("TUMBLEWEED_PLAYWRIGHT_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| target_dir().join("replay-node"))
        .join("node_modules");
    if !node_modules.join("playwright-core").is_dir() {
        return Err(format!(
            "no playwright-core in {} (run .ci/services-chromium.sh start)",
            node_modules.display()
        ));
    }
    Ok(Browser {
        chromium,
        node_modules,
    })
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"))
}

/// The browser, or `None` after printing why the test skips (a panic under
/// `TUMBLEWEED_REQUIRE_SERVICES=1`).
fn browser_or_skip(test: &str) -> Option<Browser> {
    browser().map_err(|why| common::skip(test, &why)).ok()
}

/// Runs `tumbleweed simulate SCENARIO --out DIR --no-plots ARGS…`.
fn simulate(scenario: &str, dir: &Path, args: &[&str]) {
    let out = common::bin()
        .args(["simulate", scenario, "--quiet", "--no-plots", "--out"])
        .arg(dir)
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The row of the sample at time `t` and a getter of its named columns.
fn row_at(csv: &(Vec<String>, Vec<Vec<f64>>), t: f64) -> impl Fn(&str) -> f64 + '_ {
    let (header, rows) = csv;
    let row = rows
        .iter()
        .find(|r| (r[0] - t).abs() < 1e-9)
        .unwrap_or_else(|| panic!("a sample at t = {t}"));
    move |name: &str| row[header.iter().position(|h| h == name).unwrap()]
}

fn run_page(b: &Browser, page: &Path, out: &Path, probes: &[f64]) -> Report {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/replay/browser.cjs");
    let out = Command::new("node")
        .arg(script)
        .arg(&b.chromium)
        .arg(page)
        .arg(out)
        .args(probes.iter().map(|t| t.to_string()))
        .env("NODE_PATH", &b.node_modules)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "browser script failed\n--- stdout\n{stdout}\n--- stderr\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Report =
        serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("report: {e}\n{stdout}"));
    assert_eq!(report.failure, None, "the browser script hit an error");
    report
}

/// No console errors, no page errors, no request but the page itself.
fn assert_clean(report: &Report, page: &Path) {
    let errors: Vec<&str> = report
        .console
        .iter()
        .filter(|m| m.kind == "error")
        .map(|m| m.text.as_str())
        .collect();
    assert!(errors.is_empty(), "console errors: {errors:?}");
    assert!(report.page_errors.is_empty(), "{:?}", report.page_errors);
    let url = format!("file://{}", page.display());
    let other: Vec<&String> = report.requests.iter().filter(|r| **r != url).collect();
    assert!(other.is_empty(), "requests besides the page: {other:?}");
    assert!(!report.requests.is_empty(), "the page itself was requested");
}

#[track_caller]
fn assert_close(what: &str, got: [f64; 3], want: [f64; 3], tol: f64) {
    let d = (0..3).map(|k| (got[k] - want[k]).abs()).fold(0.0, f64::max);
    assert!(
        d <= tol,
        "{what}: page {got:?}, expected {want:?} (off by {d:.2e} > {tol:.0e})"
    );
}

/// Pixels of the 3D view (the canvas, left of the strips and above the controls, outside the
/// readout panel) in an RGB(A) PNG: how many differ from the sky (clear) colour, and how many
/// distinct colours there are.
fn canvas_pixels(png_path: &Path) -> (f64, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let (w, h) = (info.width as usize, info.height as usize);
    assert_eq!((w, h), (1280, 720), "screenshot size");
    let sky = [158i32, 179, 204]; // clearColor (0.62, 0.7, 0.8)
    let (mut ground, mut total) = (0usize, 0usize);
    let mut colours = std::collections::HashSet::new();
    for y in 240..660 {
        for x in 0..1000 {
            let p = &buf[(y * w + x) * channels..][..3];
            let c = [p[0] as i32, p[1] as i32, p[2] as i32];
            total += 1;
            if (0..3).map(|k| (c[k] - sky[k]).abs()).sum::<i32>() > 30 {
                ground += 1;
            }
            colours.insert((c[0] >> 2, c[1] >> 2, c[2] >> 2));
        }
    }
    (ground as f64 / total as f64, colours.len())
}

#[test]
fn replay_page_in_headless_chromium() {
    let Some(b) = browser_or_skip("replay_page_in_headless_chromium") else {
        return;
    };
    let tmp = TempDir::new("browser");
    let run = tmp.0.join("crater");
    simulate("crater", &run, &[]);
    let page = run.join("replay.html");
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size < 3 << 20, "replay.html of a 60 s run is {size} bytes");
    let report = run_page(&b, &page, &tmp.0, &[]);
    assert_clean(&report, &page);

    let csv = read_csv(&run.join("trajectory.csv"));
    let artifacts = target_dir().join("ci-artifacts");
    std::fs::create_dir_all(&artifacts).unwrap();
    for t in ["0", "30", "60"] {
        let view = &report.views[t];
        assert!(view.state.ready && view.state.errors.is_empty(), "{view:?}");
        assert_eq!(view.hash, format!("#t={t}"));
        let (ground, colours) = canvas_pixels(&view.screenshot);
        eprintln!(
            "t = {t} s: {:.0} % of the view is not sky, {colours} colours ({})",
            100.0 * ground,
            view.state.renderer
        );
        assert!(ground > 0.5, "the terrain fills the lower view at t = {t}");
        assert!(colours > 40, "a shaded scene, not a flat fill, at t = {t}");
        std::fs::copy(&view.screenshot, artifacts.join(format!("replay-t{t}.png"))).unwrap();
        // The sphere, A and B where trajectory.csv has them (f32 data: 1e-4 m).
        let row = row_at(&csv, t.parse().unwrap());
        let v = |p: &str| {
            [
                row(&format!("{p}_x")),
                row(&format!("{p}_y")),
                row(&format!("{p}_z")),
            ]
        };
        assert_close(&format!("r_s at {t} s"), view.state.r_s, v("rs"), 1e-4);
        assert_close(&format!("A at {t} s"), view.state.a, v("a"), 1e-4);
        assert_close(&format!("B at {t} s"), view.state.b, v("b"), 1e-4);
    }

    // Opened at #t=30: paused there.
    let opened = report.opened30.as_ref().unwrap();
    assert!(
        opened.ready && !opened.playing && opened.t == 30.0,
        "{opened:?}"
    );
    eprintln!("page ready {:.0} ms after navigation", opened.ready_ms);
    // Play for 1.5 s, pause: time moved on, and the address says where.
    let played = report.after_play.as_ref().unwrap();
    assert!(!played.playing && played.t > 30.5, "{played:?}");
    assert!(played.frames > opened.frames);
    assert_eq!(
        report.after_play_hash.as_deref(),
        Some(format!("#t={:.2}", played.t).as_str())
    );
    // The slider sets the time and the address.
    let slid = report.after_slider.as_ref().unwrap();
    assert_eq!(slid.t, 12.5);
    assert_eq!(report.after_slider_hash.as_deref(), Some("#t=12.50"));
    let row = row_at(&csv, 12.5);
    assert_close(
        "r_s at 12.5 s",
        slid.r_s,
        [row("rs_x"), row("rs_y"), row("rs_z")],
        1e-4,
    );
}

/// Between samples the page interpolates: positions by cubic Hermite from the velocities,
/// attitude by slerp. A run sampled every 0.2 s, shown half-way between samples, agrees with
/// the same run sampled every 0.1 s to a few millimetres, where straight lines are
/// centimetres off on the rolling sphere's lateral points.
#[test]
fn replay_interpolates_between_samples() {
    let Some(b) = browser_or_skip("replay_interpolates_between_samples") else {
        return;
    };
    let tmp = TempDir::new("interp");
    let (coarse, fine) = (tmp.0.join("coarse"), tmp.0.join("fine"));
    simulate("crater", &coarse, &["--duration", "12", "--sample", "0.2"]);
    simulate("crater", &fine, &["--duration", "12", "--sample", "0.1"]);
    let csv = read_csv(&fine.join("trajectory.csv"));
    let times = [2.1, 5.3, 10.7];
    let report = run_page(&b, &coarse.join("replay.html"), &tmp.0, &times);
    assert_clean(&report, &coarse.join("replay.html"));
    assert_eq!(report.probes.len(), times.len());
    for (t, state) in times.iter().zip(&report.probes) {
        let row = row_at(&csv, *t);
        let v = |p: &str| {
            [
                row(&format!("{p}_x")),
                row(&format!("{p}_y")),
                row(&format!("{p}_z")),
            ]
        };
        assert_close(&format!("r_s at {t} s"), state.r_s, v("rs"), 5e-3);
        assert_close(&format!("A at {t} s"), state.a, v("a"), 5e-3);
        assert_close(&format!("B at {t} s"), state.b, v("b"), 5e-3);
        // A straight line between the coarse samples is several times further off.
        let coarse_csv = read_csv(&coarse.join("trajectory.csv"));
        let (r0, r1) = (row_at(&coarse_csv, t - 0.1), row_at(&coarse_csv, t + 0.1));
        let lin = [
            0.5 * (r0("a_x") + r1("a_x")),
            0.5 * (r0("a_y") + r1("a_y")),
            0.5 * (r0("a_z") + r1("a_z")),
        ];
        let err = |p: [f64; 3]| (0..3).map(|k| (p[k] - v("a")[k]).abs()).fold(0.0, f64::max);
        let (page_err, line_err) = (err(state.a), err(lin));
        eprintln!("t = {t}: A off by {page_err:.2e} m (page), {line_err:.2e} m (straight line)");
        assert!(
            page_err < 0.5 * line_err,
            "interpolation no better than a straight line at {t} s"
        );
    }
}
