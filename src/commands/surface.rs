//! `tumbleweed surface check | eval | emit`.

use super::{Error, SurfaceCommand};
use crate::terrain;
use std::io::Write;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::Surface;

pub fn run(command: SurfaceCommand) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match command {
        SurfaceCommand::Check { file } => {
            let compiled = terrain::compile_file(&file)?;
            eprint!("{}", compiled.warnings);
            let names: Vec<&str> = compiled.surfaces.iter().map(|s| s.name.as_str()).collect();
            writeln!(out, "{}: ok ({})", file.display(), names.join(", "))?;
            Ok(())
        }
        SurfaceCommand::Eval {
            file,
            name,
            at,
            set,
            json,
        } => {
            let point = parse_point(&at)?;
            let params = set
                .iter()
                .map(|s| parse_param(s))
                .collect::<Result<Vec<_>, _>>()?;
            let path = file.display().to_string();
            let params = params.iter().map(|(k, v)| (k.as_str(), *v));
            let (surface_name, e) = if terrain::is_model(&path) {
                let mut model = terrain::load(&path, &terrain::TerrainOptions::default())?;
                terrain::set_params(&mut model.surface, params)?;
                if !model.surface.spline().contains(point[0], point[1]) {
                    let [xm, ym] = model.info.extent;
                    return Err(BadValue {
                        option: format!("--at {at}"),
                        message: format!(
                            "({}, {}) is off the terrain model {path}, which covers x in [0, {xm}], \
                             y in [0, {ym}] (m from its south-west node)",
                            point[0], point[1]
                        ),
                    }
                    .into());
                }
                (
                    "Terrain".to_owned(),
                    model.surface.eval(&Vector3::from(point)),
                )
            } else {
                let compiled = terrain::compile_file(&file)?;
                eprint!("{}", compiled.warnings);
                let ir = terrain::select(&path, &compiled.surfaces, name.as_deref())?;
                let mut surface =
                    terrain::interpret(ir, &file, &terrain::TerrainOptions::default())?;
                terrain::set_params(&mut surface, params)?;
                if surface
                    .domain()
                    .is_some_and(|d| !d.contains(point[0], point[1]))
                {
                    return Err(off_the_grids(&at, &path, &surface).into());
                }
                (ir.name.clone(), surface.eval(&Vector3::from(point)))
            };
            let report = EvalReport::new(surface_name, point, &e);
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
            } else {
                report.write_text(&mut out)?;
            }
            Ok(())
        }
        SurfaceCommand::Emit { file } => {
            let compiled = terrain::compile_file(&file)?;
            eprint!("{}", compiled.warnings);
            let options = tumbleweed_codegen::emit::EmitOptions::default();
            write!(
                out,
                "{}",
                tumbleweed_codegen::emit::emit_to_string(&compiled.surfaces, &options)
            )?;
            Ok(())
        }
    }
}

/// A command-line value that is not what the option expects.
#[derive(Debug, thiserror::Error)]
#[error("{option}: {message}")]
pub struct BadValue {
    pub option: String,
    pub message: String,
}

fn parse_point(text: &str) -> Result<[f64; 3], BadValue> {
    let bad = |message: &str| BadValue {
        option: format!("--at {text}"),
        message: message.into(),
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(bad("expected three numbers X,Y,Z"));
    };
    let number = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
    match (number(x), number(y), number(z)) {
        (Some(x), Some(y), Some(z)) => Ok([x, y, z]),
        _ => Err(bad("expected three finite numbers X,Y,Z")),
    }
}

fn parse_param(text: &str) -> Result<(String, f64), BadValue> {
    let bad = |message: &str| BadValue {
        option: format!("--set {text}"),
        message: message.into(),
    };
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| bad("expected PARAM=VALUE"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| bad("the value is not a number"))?;
    if !value.is_finite() {
        return Err(bad("the value must be finite"));
    }
    Ok((name.trim().to_owned(), value))
}

/// `--at` outside the box a `.surf` file's grids cover.
fn off_the_grids(at: &str, path: &str, surface: &InterpretedSurface) -> BadValue {
    let d = surface.domain().unwrap_or(tumbleweed_runtime::Domain {
        x_min: f64::NAN,
        x_max: f64::NAN,
        y_min: f64::NAN,
        y_max: f64::NAN,
    });
    BadValue {
        option: format!("--at {at}"),
        message: format!(
            "the point is off the grids of {path}, which cover x in [{}, {}], y in [{}, {}] (m)",
            d.x_min, d.x_max, d.y_min, d.y_max
        ),
    }
}

/// What `surface eval` prints: f, ∇f and the Hessian at a point, without negative zeros (a
/// `-0` typed in `--at`, or a product that rounds to `-0.0`, reads as 0).
#[derive(Debug, serde::Serialize)]
struct EvalReport {
    surface: String,
    at: [f64; 3],
    f: f64,
    grad: [f64; 3],
    hessian: [[f64; 3]; 3],
}

impl EvalReport {
    fn new(surface: String, at: [f64; 3], e: &tumbleweed_runtime::SurfaceEval<f64>) -> Self {
        let z = crate::output::unsigned_zero;
        EvalReport {
            surface,
            at: at.map(z),
            f: z(e.f),
            grad: [z(e.grad.x), z(e.grad.y), z(e.grad.z)],
            hessian: [0, 1, 2].map(|i| [0, 1, 2].map(|j| z(e.hessian[(i, j)]))),
        }
    }

    fn write_text(&self, out: &mut impl Write) -> std::io::Result<()> {
        let [x, y, z] = self.at;
        writeln!(out, "surface {} at ({x}, {y}, {z})", self.surface)?;
        writeln!(out, "f       = {:.17e}", self.f)?;
        let [gx, gy, gz] = self.grad;
        writeln!(out, "grad    = [{gx:.17e}, {gy:.17e}, {gz:.17e}]")?;
        for (i, [a, b, c]) in self.hessian.iter().enumerate() {
            let label = if i == 0 { "hessian = " } else { "          " };
            writeln!(out, "{label}[{a:.17e}, {b:.17e}, {c:.17e}]")?;
        }
        Ok(())
    }
}
