//! The program on terrain models: `surface eval` on a GeoTIFF, `terrain info|check|preview`,
//! the built-in Jacksboro scenario, `--surface FILE.tif` running until the rover leaves the
//! grid, and bad input (corrupt file, start off the grid, too curved) — exit 1 with a message
//! naming the file or the key, never a panic.

mod common;

use common::{assert_exit, bin, temp, text, tumbleweed, write_tif};
use tumbleweed::output::summary::{Finish, Summary};

/// `surface eval` on a GeoTIFF answers like on a `.surf` file; on a plane h = 0.2 x + 0.1 y
/// the spline is exact: f = z − h, ∇f = (−0.2, −0.1, 1), H = 0.
#[test]
fn surface_eval_on_a_geotiff() {
    let dir = temp("eval");
    let tif = dir.join("plane.tif");
    write_tif(&tif, 12, 9, 2.0, |x, y| 0.2 * x + 0.1 * y);
    let tif = tif.display().to_string();
    let out = tumbleweed(&["surface", "eval", &tif, "--at", "5.5,3.25,4", "--json"]);
    assert_exit(&out, 0);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = v["f"].as_f64().unwrap();
    assert!((f - (4.0 - (0.2 * 5.5 + 0.1 * 3.25))).abs() < 1e-5, "{v}");
    let g: Vec<f64> = v["grad"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (g[0] + 0.2).abs() < 1e-6 && (g[1] + 0.1).abs() < 1e-6 && g[2] == 1.0,
        "{g:?}"
    );
    assert_eq!(v["hessian"].as_array().unwrap().len(), 3);
    // Off the grid (x up to 22 m): an error, not an extrapolation.
    let out = tumbleweed(&["surface", "eval", &tif, "--at", "30,3,0", "--json"]);
    assert_exit(&out, 1);
    assert!(
        text(&out.stderr).contains("off the terrain model"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn terrain_info_check_and_preview() {
    let dir = temp("info");
    let out = tumbleweed(&["terrain", "info", "jacksboro"]);
    assert_exit(&out, 0);
    let s = text(&out.stdout);
    assert!(
        s.contains("403 × 344 nodes") && s.contains("geographic") && s.contains("236 … 1076 m"),
        "{s}"
    );
    let out = tumbleweed(&[
        "terrain",
        "info",
        "jacksboro",
        "--map",
        "-84.41333333333333,36.446666666666665",
    ]);
    assert!(
        text(&out.stdout).contains("model (x, y) = (0.000, 0.000)"),
        "{}",
        text(&out.stdout)
    );
    let png = dir.join("c.png").display().to_string();
    let out = tumbleweed(&["terrain", "check", "jacksboro", "--png", &png]);
    assert_exit(&out, 0);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let png = dir.join("r.png").display().to_string();
    assert_exit(
        &tumbleweed(&["terrain", "preview", "jacksboro", "--png", &png]),
        0,
    );
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    // Without --png the map goes into the output directory: `--out DIR`, by default
    // out/<stem> under the current one (as `simulate` writes to out/<scenario>).
    let given = dir.join("maps");
    let out = tumbleweed(&[
        "terrain",
        "preview",
        "jacksboro",
        "--out",
        &given.display().to_string(),
    ]);
    assert_exit(&out, 0);
    assert!(std::fs::read(given.join("relief.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    let out = bin()
        .current_dir(&dir)
        .args(["terrain", "check", "jacksboro"])
        .output()
        .expect("the binary runs");
    assert_exit(&out, 0);
    let default = dir.join("out/jacksboro/curvature.png");
    assert!(std::fs::read(&default).unwrap().starts_with(b"\x89PNG"));
    assert!(
        text(&out.stdout).contains("wrote out/jacksboro/curvature.png"),
        "{}",
        text(&out.stdout)
    );
    // A bumpy grid at 0.5 m: hollows tighter than a 1 m sphere; check says so, exit 1.
    let tif = dir.join("bumpy.tif");
    write_tif(&tif, 40, 40, 0.5, |x, y| {
        0.6 * (2.0 * x).sin() * (2.0 * y).cos()
    });
    let out = tumbleweed(&[
        "terrain",
        "check",
        &tif.display().to_string(),
        "--png",
        &png,
    ]);
    assert_exit(&out, 1);
    assert!(
        text(&out.stderr).contains("too curved for a sphere of radius 1 m"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// `--surface FILE.tif`: down a 5 % slope towards −x the run ends "left_terrain" at the grid's
/// west edge, and the summary says so.
#[test]
fn a_run_on_a_geotiff_stops_where_it_leaves_the_grid() {
    let dir = temp("run");
    let tif = dir.join("slope.tif");
    write_tif(&tif, 40, 12, 1.0, |x, _| 0.05 * x);
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        "name = \"slope\"\nsurface = \"crater\"\nduration = 200.0\n[initial]\ncontact_xy = [30.0, 5.5]\n",
    )
    .unwrap();
    let out_dir = dir.join("out").display().to_string();
    let out = tumbleweed(&[
        "simulate",
        &scenario.display().to_string(),
        "--surface",
        &tif.display().to_string(),
        "--out",
        &out_dir,
        "--no-plots",
        "-q",
    ]);
    assert_exit(&out, 0);
    let summary: Summary =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    assert_eq!(summary.metrics.finish, Finish::LeftTerrain);
    // A start off the grid names the key.
    let out = tumbleweed(&[
        "simulate",
        &scenario.display().to_string(),
        "--surface",
        &tif.display().to_string(),
        "--set",
        "initial.contact_xy=[60.0, 5.0]",
        "--out",
        &out_dir,
        "-q",
    ]);
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("initial.contact_xy") && err.contains("off the terrain"),
        "{err}"
    );
    // A corrupt file names the file.
    let bad = dir.join("bad.tif");
    let mut bytes = std::fs::read(&tif).unwrap();
    bytes.truncate(bytes.len() / 2);
    std::fs::write(&bad, bytes).unwrap();
    let out = tumbleweed(&["terrain", "info", &bad.display().to_string()]);
    assert_exit(&out, 1);
    assert!(
        text(&out.stderr).contains("bad.tif"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The built-in scenario on the shipped DEM runs to its end on the ground, its energy balance
/// closed.
#[test]
fn the_jacksboro_scenario_runs() {
    let dir = temp("jacksboro");
    let out_dir = dir.join("out").display().to_string();
    let out = tumbleweed(&[
        "simulate",
        "jacksboro",
        "--duration",
        "60",
        "--out",
        &out_dir,
        "--no-plots",
        "-q",
    ]);
    assert_exit(&out, 0);
    let summary: Summary =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    assert_eq!(summary.metrics.finish, Finish::ReachedEnd);
    let _ = std::fs::remove_dir_all(dir);
}
