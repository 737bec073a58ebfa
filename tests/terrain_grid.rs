//! Grids inside terrain expressions through the program: `grid dem = "file";` in a `.surf`
//! file, the file found next to the `.surf`, `[surface.terrain]` applied to it, `surface eval`
//! answering with the spline's derivatives and the chain rule, a run stopping where the grid
//! ends, the shipped blend of the Jacksboro DEM with a mound, and bad grids named.

mod common;

use common::{assert_exit, temp, text, tumbleweed, write_tif};
use std::path::Path;
use tumbleweed::output::summary::{Finish, Summary};

/// A plane `h = 0.2 u + 0.1 v` (which the spline reproduces exactly) under a shifted call,
/// plus a bump: `f = z − 2 h(x − 3, y) − 0.5 exp(−x²/4)`.
const SLOPE_SURF: &str = r#"
surface Slope {
    grid dem = "plane.tif";
    param s = 2;
    f = z - s * dem(x - 3, y) - 0.5 * exp(-x^2 / 4);
}
"#;

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|x| match x.as_array() {
            Some(row) => row.iter().map(|y| y.as_f64().unwrap()).collect::<Vec<_>>(),
            None => vec![x.as_f64().unwrap()],
        })
        .collect()
}

#[test]
fn surface_eval_through_a_grid() {
    let dir = temp("eval");
    write_tif(&dir.join("plane.tif"), 12, 9, 2.0, |x, y| 0.2 * x + 0.1 * y);
    let surf = dir.join("slope.surf");
    std::fs::write(&surf, SLOPE_SURF).unwrap();
    let surf = surf.display().to_string();
    let (x, y, z) = (5.5, 3.25, 4.0);
    let out = tumbleweed(&["surface", "eval", &surf, "--at", "5.5,3.25,4", "--json"]);
    assert_exit(&out, 0);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let b = 0.5 * (-x * x / 4.0f64).exp();
    let h = 0.2 * (x - 3.0) + 0.1 * y;
    assert!(
        (v["f"].as_f64().unwrap() - (z - 2.0 * h - b)).abs() < 1e-5,
        "{v}"
    );
    let g = numbers(&v["grad"]);
    assert!((g[0] - (-0.4 + b * x / 2.0)).abs() < 1e-6, "{g:?}");
    assert!((g[1] + 0.2).abs() < 1e-6 && g[2] == 1.0, "{g:?}");
    let hess = numbers(&v["hessian"]);
    assert!(
        (hess[0] - (b / 2.0 - b * x * x / 4.0)).abs() < 1e-6,
        "{hess:?}"
    );
    assert!(hess[1].abs() < 1e-6 && hess[4].abs() < 1e-6, "{hess:?}");
    // The grid covers x − 3 ∈ [0, 22]: x = 2 is off it.
    let out = tumbleweed(&["surface", "eval", &surf, "--at", "2,3,0", "--json"]);
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("off the grids") && err.contains("x in [3, 25]"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// A run on a `.surf` with a grid stops where the shifted grid ends (x = 3 m), `left_terrain`.
#[test]
fn a_run_through_a_grid_stops_at_its_edge() {
    let dir = temp("run");
    write_tif(&dir.join("plane.tif"), 40, 12, 1.0, |x, _| 0.05 * x);
    std::fs::write(
        dir.join("slope.surf"),
        "surface Slope {\n    grid dem = \"plane.tif\";\n    f = z - dem(x - 3, y);\n}\n",
    )
    .unwrap();
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        "name = \"slope\"\nsurface = \"crater\"\nduration = 200.0\n[initial]\ncontact_xy = [30.0, 5.5]\n",
    )
    .unwrap();
    let out_dir = dir.join("out").display().to_string();
    let surf = dir.join("slope.surf").display().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            scenario.to_str().unwrap(),
            "--surface",
            &surf,
            "--out",
            &out_dir,
            "--no-plots",
            "-q",
        ];
        args.extend_from_slice(extra);
        tumbleweed(&args)
    };
    let out = run(&[]);
    assert_exit(&out, 0);
    let summary: Summary =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    assert_eq!(summary.metrics.finish, Finish::LeftTerrain);
    let csv = std::fs::read_to_string(dir.join("out/trajectory.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    let rw_x: f64 = last.split(',').nth(4).unwrap().parse().unwrap();
    assert!(
        (rw_x - 3.0).abs() < 0.05,
        "the contact ends at x = {rw_x}, the grid at 3"
    );
    // A start off the grid names the key.
    let out = run(&["--set", "initial.contact_xy=[1.0, 5.0]"]);
    assert_exit(&out, 1);
    assert!(
        text(&out.stderr).contains("initial.contact_xy"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// Bad grids: a missing file, a file that is not a terrain model, a corrupt one — each names
/// the `.surf`, the grid and the file; exit 1.
#[test]
fn bad_grids_are_named() {
    let dir = temp("bad");
    let surf = dir.join("s.surf");
    let surf_s = surf.display().to_string();
    let eval = || tumbleweed(&["surface", "eval", &surf_s, "--at", "1,1,0"]);
    std::fs::write(
        &surf,
        "surface S {\n    grid dem = \"missing.tif\";\n    f = z - dem(x, y);\n}\n",
    )
    .unwrap();
    let out = eval();
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("s.surf") && err.contains("grid `dem`") && err.contains("missing.tif"),
        "{err}"
    );
    std::fs::write(
        &surf,
        "surface S {\n    grid dem = \"heights.png\";\n    f = z - dem(x, y);\n}\n",
    )
    .unwrap();
    let err = text(&eval().stderr);
    assert!(
        err.contains("not a terrain model") && err.contains("jacksboro"),
        "{err}"
    );
    std::fs::write(dir.join("bad.tif"), b"II*\0garbage").unwrap();
    std::fs::write(
        &surf,
        "surface S {\n    grid dem = \"bad.tif\";\n    f = z - dem(x, y);\n}\n",
    )
    .unwrap();
    let out = eval();
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("grid `dem`") && err.contains("bad.tif"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The shipped blend: the Jacksboro DEM (relief 0.1, σ = 150 m from the scenario) with a mound
/// in the rover's path. The mound stops the rover, which otherwise rolls on west.
#[test]
fn the_shipped_blend_runs_and_the_mound_stops_the_rover() {
    let dir = temp("blend");
    let final_x = |surface: Option<&str>| {
        let out_dir = dir.join("out").display().to_string();
        let mut args = vec![
            "simulate",
            "jacksboro",
            "--duration",
            "120",
            "--out",
            &out_dir,
        ];
        if let Some(s) = surface {
            args.extend(["--surface", s]);
        }
        args.extend(["--no-plots", "-q"]);
        let out = tumbleweed(&args);
        assert_exit(&out, 0);
        let summary: Summary =
            serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
        assert_eq!(summary.metrics.finish, Finish::ReachedEnd);
        let csv = std::fs::read_to_string(dir.join("out/trajectory.csv")).unwrap();
        let last = csv.lines().last().unwrap().to_owned();
        last.split(',').nth(4).unwrap().parse::<f64>().unwrap()
    };
    let bare = final_x(None);
    let blended = final_x(Some("data/jacksboro-mound.surf"));
    assert!(
        bare < 16400.0,
        "without the mound the rover rolls on to x = {bare}"
    );
    assert!(
        (16450.0..16460.0).contains(&blended),
        "the mound (at x = 16445 ± 6 m) stops it: x = {blended}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The map coordinates (longitude, latitude) of the Jacksboro model's point `(x, y)` m, from
/// what `terrain info --json` says of its placement.
fn jacksboro_map_point(x: f64, y: f64) -> [f64; 2] {
    let info = tumbleweed(&["terrain", "info", "jacksboro", "--json"]);
    assert_exit(&info, 0);
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let origin = numbers(&v["origin_map"]);
    let spacing = numbers(&v["spacing"]);
    let per_node = numbers(&v["crs"]["degrees_per_node"]);
    [
        origin[0] + x / spacing[0] * per_node[0],
        origin[1] + y / spacing[1] * per_node[1],
    ]
}

/// `[initial] contact_map`: the start in the terrain model's own map coordinates (here
/// longitude and latitude) gives the same run as the equivalent `contact_xy`; off the model,
/// with `contact_xy` too, or on a surface that is no terrain model, it is an error naming the
/// key.
#[test]
fn a_start_in_map_coordinates() {
    let dir = temp("map");
    // The scenario's own start, (16500, 9000) m, in degrees.
    let [lon, lat] = jacksboro_map_point(16500.0, 9000.0);
    let out_dir = dir.join("out").display().to_string();
    let run = |set: &[String]| {
        let mut args: Vec<String> = ["simulate", "jacksboro", "--duration", "5", "--out"]
            .map(String::from)
            .to_vec();
        args.push(out_dir.clone());
        for s in set {
            args.extend(["--set".to_owned(), s.clone()]);
        }
        args.extend(["--no-plots".to_owned(), "-q".to_owned()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        tumbleweed(&args)
    };
    let out = run(&[]);
    assert_exit(&out, 0);
    let by_xy = std::fs::read_to_string(dir.join("out/trajectory.csv")).unwrap();
    // contact_xy is the scenario's; it must go for contact_map to be given.
    let map = format!("initial.contact_map=[{lon}, {lat}]");
    let out = run(std::slice::from_ref(&map));
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("initial.contact_map") && err.contains("not both"),
        "{err}"
    );
    let scenario = dir.join("s.toml");
    let jacksboro = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/jacksboro.toml"),
    )
    .unwrap();
    let without_xy: String = jacksboro
        .lines()
        .filter(|l| !l.starts_with("contact_xy"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scenario, &without_xy).unwrap();
    let s = scenario.display().to_string();
    let run_file = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            &s,
            "--duration",
            "5",
            "--out",
            &out_dir,
            "--no-plots",
            "-q",
        ];
        args.extend_from_slice(extra);
        tumbleweed(&args)
    };
    let out = run_file(&["--set", &map]);
    assert_exit(&out, 0);
    let by_map = std::fs::read_to_string(dir.join("out/trajectory.csv")).unwrap();
    let start = |csv: &str| -> Vec<f64> {
        let row = csv.lines().nth(1).unwrap();
        row.split(',')
            .skip(4)
            .take(2)
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (a, b) = (start(&by_xy), start(&by_map));
    assert!(
        (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6,
        "{a:?} vs {b:?}"
    );
    // Off the model: the key, the model and its span in map units.
    let out = run_file(&["--set", "initial.contact_map=[-80.0, 36.5]"]);
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("initial.contact_map")
            && err.contains("off the terrain model jacksboro")
            && err.contains("longitude, latitude"),
        "{err}"
    );
    // Not a terrain model.
    let out = run_file(&["--set", &map, "--surface", "crater"]);
    assert_exit(&out, 1);
    assert!(
        text(&out.stderr).contains("need a terrain model"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// `[initial] contact_map` on a `.surf` terrain with one grid: the map point is read in the
/// grid's map coordinates and taken to x, y through the grid's placement in the expression
/// (`dem(x + x0, y - 40)`, `x0` set by the scenario), so the run starts where the
/// equivalent `contact_xy` puts it; two grids, or none, are an error naming the key.
#[test]
fn a_start_in_map_coordinates_on_a_grid_expression() {
    let dir = temp("map-surf");
    std::fs::write(
        dir.join("site.surf"),
        "surface Site {\n  grid dem = \"jacksboro\";\n  param relief = 0.1;\n  param x0 = 0;\n  \
         f = z - relief * dem(x + x0, y - 40) - 0.2 * exp(-((x - 16000)^2 + y^2) / 100);\n}\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("two.surf"),
        "surface Two {\n  grid a = \"jacksboro\";\n  grid b = \"jacksboro\";\n  \
         f = z - 0.1 * a(x, y) - 0.01 * b(x, y);\n}\n",
    )
    .unwrap();
    let scenario = |surf: &str, start: &str| {
        format!(
            "name = \"site\"\nduration = 3.0\n[surface]\nsource = \"{surf}\"\n\
             params = {{ x0 = 500.0 }}\nterrain = {{ smooth = 150.0 }}\n[initial]\n{start}\n\
             [integrator]\nmethod = \"dopri5\"\nrtol = 1e-6\natol = 1e-6\nsample = 0.1\n"
        )
    };
    // Grid point (16500, 9000) m is x = 16500 − x0 = 16000, y = 9000 + 40 = 9040.
    let [lon, lat] = jacksboro_map_point(16500.0, 9000.0);
    let run = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out_dir = dir.join(format!("out-{name}"));
        let out = tumbleweed(&[
            "simulate",
            &path.display().to_string(),
            "--out",
            &out_dir.display().to_string(),
            "--no-plots",
            "-q",
        ]);
        (out, out_dir)
    };
    let start = |out_dir: &Path| -> Vec<f64> {
        let csv = std::fs::read_to_string(out_dir.join("trajectory.csv")).unwrap();
        let row = csv.lines().nth(1).unwrap().to_owned();
        row.split(',')
            .skip(4)
            .take(2)
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (out, by_xy) = run(
        "xy.toml",
        scenario("site.surf", "contact_xy = [16000.0, 9040.0]"),
    );
    assert_exit(&out, 0);
    let (out, by_map) = run(
        "map.toml",
        scenario("site.surf", &format!("contact_map = [{lon}, {lat}]")),
    );
    assert_exit(&out, 0);
    let (a, b) = (start(&by_xy), start(&by_map));
    assert!(
        (a[0] - 16000.0).abs() < 1e-6 && (a[1] - 9040.0).abs() < 1e-6,
        "the contact_xy run starts at {a:?}"
    );
    assert!(
        (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6,
        "{a:?} vs {b:?}"
    );
    // Off the grid: named as the grid of the .surf file.
    let (out, _) = run(
        "off.toml",
        scenario("site.surf", "contact_map = [-80.0, 36.5]"),
    );
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("initial.contact_map") && err.contains("grid `dem`") && err.contains("off"),
        "{err}"
    );
    // Two grids: ambiguous.
    let (out, _) = run(
        "two.toml",
        scenario("two.surf", &format!("contact_map = [{lon}, {lat}]"))
            .replace("params = { x0 = 500.0 }\n", ""),
    );
    assert_exit(&out, 1);
    let err = text(&out.stderr);
    assert!(
        err.contains("initial.contact_map") && err.contains("2 grids (a, b)"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
