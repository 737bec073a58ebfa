//! `tumbleweed terrain info | check | preview FILE`: what a terrain model is (size, spacing,
//! extent, CRS, where its origin is on the map, heights), whether a sphere of radius r can
//! follow it (the largest curvature against 1/r, where, and a PNG map of the curvature
//! margin), and a shaded-relief PNG.

use super::{Error, MapArgs, ModelArgs, TerrainCommand};
use crate::plot::map::{ramp, write_map, MapImage, MAX_CELLS};
use crate::terrain::dem::Crs;
use crate::terrain::{self, TerrainModel};
use plotters::style::RGBColor;
use std::io::Write;
use std::path::{Path, PathBuf};
use tumbleweed_runtime::kinematics::curvature_margin;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::{Surface, SurfaceParams};

pub fn run(command: TerrainCommand) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match command {
        TerrainCommand::Info { model, json, map } => {
            let m = load(&model)?;
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&m.info)?)?;
            } else {
                print_info(&mut out, &m)?;
            }
            if let Some(text) = map {
                let p = parse_pair(&text, "--map")?;
                let [x, y] = m.info.map_to_model(p);
                writeln!(
                    out,
                    "map ({}, {}) is at model (x, y) = ({x:.3}, {y:.3}) m",
                    p[0], p[1]
                )?;
            }
            Ok(())
        }
        TerrainCommand::Check { model, radius, map } => {
            let m = load(&model)?;
            let report = check(&m, radius);
            writeln!(
                out,
                "{}: largest curvature of a hollow {:.4} 1/m (radius {:.2} m) at ({:.1}, {:.1}); \
                 of a crest {:.4} 1/m at ({:.1}, {:.1}); 1/r = {:.4} 1/m",
                m.info.source,
                report.hollow.0,
                1.0 / report.hollow.0.max(1e-300),
                report.hollow.1[0],
                report.hollow.1[1],
                report.crest.0,
                report.crest.1[0],
                report.crest.1[1],
                1.0 / radius
            )?;
            writeln!(
                out,
                "curvature margin 1 + r κ_min: smallest {:.4} (≤ 0: the sphere cannot follow)",
                report.worst_margin
            )?;
            let path = map_path(&map, &m.info.source, "curvature")?;
            write_map(&path, &margin_map(&m, radius, &report))?;
            writeln!(out, "wrote {}", path.display())?;
            if report.worst_margin > 0.0 {
                writeln!(
                    out,
                    "ok: a sphere of radius {radius} m can follow this terrain"
                )?;
                Ok(())
            } else {
                Err(format!(
                    "{}: too curved for a sphere of radius {radius} m at ({:.1}, {:.1}) (smooth it: \
                     --smooth SIGMA, or `[surface.terrain] smooth` in a scenario)",
                    m.info.source, report.hollow.1[0], report.hollow.1[1]
                )
                .into())
            }
        }
        TerrainCommand::Preview { model, map } => {
            let m = load(&model)?;
            let path = map_path(&map, &m.info.source, "relief")?;
            write_map(&path, &relief_map(&m))?;
            writeln!(out, "wrote {}", path.display())?;
            Ok(())
        }
    }
}

fn load(args: &ModelArgs) -> Result<TerrainModel, Error> {
    let options = terrain::TerrainOptions {
        window: match &args.window {
            Some(w) => Some(parse_window(w)?),
            None => None,
        },
        smooth: args.smooth,
        spacing: match &args.spacing {
            Some(s) => Some(parse_pair(s, "--spacing")?),
            None => None,
        },
        z_offset: None,
    };
    let mut m = terrain::load(&args.file.display().to_string(), &options)?;
    if let Some(relief) = args.relief {
        m.surface.set_param_value(0, relief);
    }
    Ok(m)
}

/// The PNG `--png` names, or `WHAT.png` in `--out` (default `out/<stem>`, as `simulate`
/// writes to `out/<scenario>`), that folder made if missing.
fn map_path(args: &MapArgs, source: &str, what: &str) -> Result<PathBuf, Error> {
    if let Some(png) = &args.png {
        return Ok(png.clone());
    }
    let dir = match &args.out {
        Some(dir) => dir.clone(),
        None => {
            let stem = Path::new(source)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "terrain".into());
            Path::new("out").join(stem)
        }
    };
    std::fs::create_dir_all(&dir)
        .map_err(|e| format!("cannot create the output directory {}: {e}", dir.display()))?;
    Ok(dir.join(format!("{what}.png")))
}

fn bad(option: &str, text: &str, message: &str) -> Error {
    super::surface::BadValue {
        option: format!("{option} {text}"),
        message: message.into(),
    }
    .into()
}

fn parse_pair(text: &str, option: &str) -> Result<[f64; 2], Error> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad(option, text, "expected two numbers A,B"))?;
    match v.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() => Ok([*a, *b]),
        _ => Err(bad(option, text, "expected two finite numbers A,B")),
    }
}

fn parse_window(text: &str) -> Result<[usize; 4], Error> {
    let v: Vec<usize> = text
        .split(',')
        .map(|s| s.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad("--window", text, "expected four whole numbers I0,J0,NX,NY"))?;
    v.try_into()
        .map_err(|_| bad("--window", text, "expected four whole numbers I0,J0,NX,NY"))
}

fn print_info(out: &mut impl Write, m: &TerrainModel) -> std::io::Result<()> {
    let i = &m.info;
    writeln!(out, "{}", i.source)?;
    writeln!(
        out,
        "  size     {} × {} nodes (east × north), spacing {:.4} × {:.4} m",
        i.size[0], i.size[1], i.spacing[0], i.spacing[1]
    )?;
    writeln!(
        out,
        "  extent   x 0 … {:.3} m, y 0 … {:.3} m (from the south-west node)",
        i.extent[0], i.extent[1]
    )?;
    match &i.crs {
        Crs::Projected { epsg, citation } => writeln!(
            out,
            "  CRS      projected, metres{}{}",
            epsg.map(|c| format!(", EPSG:{c}")).unwrap_or_default(),
            citation
                .as_ref()
                .map(|c| format!(" ({c})"))
                .unwrap_or_default()
        )?,
        Crs::Geographic { epsg, centre, .. } => writeln!(
            out,
            "  CRS      geographic (degrees){}, as local metres about the centre ({:.6}°, {:.6}°) \
             (WGS 84 metres per degree there)",
            epsg.map(|c| format!(", EPSG:{c}")).unwrap_or_default(),
            centre[0],
            centre[1]
        )?,
        Crs::None => writeln!(out, "  CRS      none (spacing given by the user)")?,
    }
    writeln!(
        out,
        "  origin   the south-west node is at map ({}, {})",
        i.origin_map[0], i.origin_map[1]
    )?;
    writeln!(
        out,
        "  heights  {} … {} m{}",
        i.range[0],
        i.range[1],
        if m.surface.relief() != 1.0 {
            format!(" (× relief {})", m.surface.relief())
        } else {
            String::new()
        }
    )?;
    Ok(())
}

/// The curvature survey of `terrain check`.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Largest curvature of a hollow (1/m) and where.
    pub hollow: (f64, [f64; 2]),
    /// Largest curvature of a crest (1/m) and where.
    pub crest: (f64, [f64; 2]),
    /// Smallest `1 + r κ_min`.
    pub worst_margin: f64,
    /// `1 + r κ_min` on the thinned lattice of the map (cols × rows).
    pub margins: Vec<f64>,
    pub cols: usize,
    pub rows: usize,
}

/// `(1 + r κ_min, 1 − r κ_max)` at `(x, y)`, through the runtime's `curvature_margin` (the
/// crest's from the negated Hessian).
fn margins_at<S: Surface<f64>>(s: &S, x: f64, y: f64, r: f64) -> (f64, f64) {
    let e = s.eval(&Vector3::new(x, y, 0.0));
    let g = e.grad.norm();
    let n = e.grad / g;
    let hn = e.hessian * n;
    (
        curvature_margin(&e.hessian, &n, &hn, r / g),
        curvature_margin(&(-e.hessian), &n, &(-hn), r / g),
    )
}

/// Surveys every node and every cell centre (twice the node density along each axis).
pub fn check(m: &TerrainModel, r: f64) -> CheckReport {
    let [nx, ny] = m.info.size;
    let [dx, dy] = m.info.spacing;
    let mut hollow = (f64::INFINITY, [0.0, 0.0]);
    let mut crest = (f64::INFINITY, [0.0, 0.0]);
    for j in 0..2 * ny - 1 {
        for i in 0..2 * nx - 1 {
            let (x, y) = (0.5 * i as f64 * dx, 0.5 * j as f64 * dy);
            let (a, b) = margins_at(&m.surface, x, y, r);
            if a < hollow.0 {
                hollow = (a, [x, y]);
            }
            if b < crest.0 {
                crest = (b, [x, y]);
            }
        }
    }
    let (cols, rows) = lattice(nx, ny);
    let [xm, ym] = m.info.extent;
    let mut margins = Vec::with_capacity(cols * rows);
    for j in 0..rows {
        for i in 0..cols {
            let x = (i as f64 + 0.5) / cols as f64 * xm;
            let y = (j as f64 + 0.5) / rows as f64 * ym;
            margins.push(margins_at(&m.surface, x, y, r).0);
        }
    }
    CheckReport {
        // 1 + r κ_min = margin ⇒ the hollow's curvature is (1 − margin)/r.
        hollow: ((1.0 - hollow.0) / r, hollow.1),
        crest: ((1.0 - crest.0) / r, crest.1),
        worst_margin: hollow.0,
        margins,
        cols,
        rows,
    }
}

fn lattice(nx: usize, ny: usize) -> (usize, usize) {
    (nx.min(MAX_CELLS), ny.min(MAX_CELLS))
}

fn margin_map(m: &TerrainModel, r: f64, report: &CheckReport) -> MapImage {
    let stops = [
        (0.0, RGBColor(180, 20, 20)),
        (0.5, RGBColor(240, 200, 60)),
        (0.9, RGBColor(200, 230, 200)),
        (1.0, RGBColor(245, 245, 245)),
    ];
    let colors = report
        .margins
        .iter()
        .map(|&v| {
            if v <= 0.0 {
                RGBColor(90, 0, 60)
            } else {
                ramp(&stops, v)
            }
        })
        .collect();
    MapImage {
        title: format!(
            "{} — curvature margin 1 + r κ_min, r = {r} m",
            m.info.source
        ),
        caption: format!(
            "white: flat or a crest (1); yellow: a hollow of radius 2r (0.5); red: radius → r (0); \
             purple: too curved (≤ 0). Smallest {:.3}",
            report.worst_margin
        ),
        x_max: m.info.extent[0],
        y_max: m.info.extent[1],
        cols: report.cols,
        rows: report.rows,
        colors,
        marks: vec![(
            (report.hollow.1[0], report.hollow.1[1]),
            format!(" smallest {:.3}", report.worst_margin),
        )],
    }
}

fn relief_map(m: &TerrainModel) -> MapImage {
    let [nx, ny] = m.info.size;
    let (cols, rows) = lattice(nx, ny);
    let [xm, ym] = m.info.extent;
    let s = m.surface.relief();
    let (lo, hi) = (m.info.range[0] * s, m.info.range[1] * s);
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let stops = [
        (0.0, RGBColor(60, 120, 70)),
        (0.35, RGBColor(170, 190, 110)),
        (0.7, RGBColor(180, 140, 90)),
        (1.0, RGBColor(245, 240, 235)),
    ];
    // Light from the north-west, 45° up.
    let light = Vector3::new(-1.0, 1.0, std::f64::consts::SQRT_2).normalize();
    let mut colors = Vec::with_capacity(cols * rows);
    for j in 0..rows {
        for i in 0..cols {
            let x = (i as f64 + 0.5) / cols as f64 * xm;
            let y = (j as f64 + 0.5) / rows as f64 * ym;
            let e = m.surface.spline().eval(x, y);
            let normal = Vector3::new(-s * e.hx, -s * e.hy, 1.0).normalize();
            let shade = 0.35 + 0.65 * normal.dot(&light).max(0.0);
            let base = ramp(&stops, (s * e.h - lo) / (hi - lo).max(1e-300));
            let f = |c: u8| (c as f64 * shade).round().clamp(0.0, 255.0) as u8;
            colors.push(RGBColor(f(base.0), f(base.1), f(base.2)));
        }
    }
    MapImage {
        title: format!("{} — shaded relief", m.info.source),
        caption: format!(
            "heights {lo:.1} … {hi:.1} m (green low, white high), lit from the north-west; \
             {nx} × {ny} nodes"
        ),
        x_max: xm,
        y_max: ym,
        cols,
        rows,
        colors,
        marks: Vec::new(),
    }
}
