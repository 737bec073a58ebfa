//! Terrains for a run: the compiled built-ins (`surfaces/*.surf`, compiled by `surfaces/build.rs`),
//! `.surf` files read at run time, which the interpreter evaluates without recompiling, and
//! terrain models — elevation grids (GeoTIFF, ESRI ASCII) as exact bicubic spline surfaces
//! ([`model`]).

pub mod ascii;
pub mod dem;
pub mod geotiff;
pub mod model;
pub mod smooth;

pub use model::{is_model, load, TerrainModel, TerrainOptions, TerrainSurface};

use std::path::Path;
use tumbleweed_codegen::interp::InterpretedSurface;
use tumbleweed_codegen::ir::SurfaceIr;
use tumbleweed_runtime::terrain::SharedSpline;
use tumbleweed_runtime::SurfaceParams;

/// A terrain (`.surf` file or terrain model) that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum TerrainError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: String,
        source: crate::input::ReadError,
    },
    /// A terrain model's file that is not a usable elevation grid.
    #[error("{path}: {message}")]
    Model { path: String, message: String },
    /// The compiler's diagnostics, rendered (file, line, column, what was expected): a block
    /// of `error: …` lines, printed as it is (without another `error: ` in front).
    #[error("{0}")]
    Compile(String),
    #[error("{path} defines no surface")]
    Empty { path: String },
    #[error("{path} defines several surfaces ({names}); choose one with `{path}:NAME`")]
    Ambiguous { path: String, names: String },
    #[error("{path} has no surface `{name}` (it has: {names})")]
    NoSuchSurface {
        path: String,
        name: String,
        names: String,
    },
    #[error("surface {surface} has no parameter `{param}` (it has: {names})")]
    NoSuchParam {
        surface: String,
        param: String,
        names: String,
    },
}

/// A `.surf` file compiled to the expression graph, with its warnings rendered.
#[derive(Debug)]
pub struct SurfFile {
    pub surfaces: Vec<SurfaceIr>,
    pub warnings: String,
}

/// Reads and compiles a `.surf` file.
pub fn compile_file(path: &Path) -> Result<SurfFile, TerrainError> {
    let name = path.display().to_string();
    let bytes = crate::input::read_bounded(path, crate::input::SURF_LIMIT).map_err(|source| {
        TerrainError::Read {
            path: name.clone(),
            source,
        }
    })?;
    match tumbleweed_codegen::compile_bytes(&bytes, &name) {
        Ok(compiled) => {
            let warnings = if compiled.warnings.is_empty() {
                String::new()
            } else {
                tumbleweed_codegen::Diagnostics(compiled.warnings).to_string()
            };
            Ok(SurfFile {
                surfaces: compiled.surfaces,
                warnings,
            })
        }
        Err(diagnostics) => Err(TerrainError::Compile(
            diagnostics.render(&String::from_utf8_lossy(&bytes)),
        )),
    }
}

/// Splits `FILE.surf:NAME` into the path and the surface's name.
pub fn split_spec(spec: &str) -> (&str, Option<&str>) {
    match spec.rsplit_once(':') {
        Some((path, name)) if path.ends_with(".surf") && !name.is_empty() => (path, Some(name)),
        _ => (spec, None),
    }
}

/// Picks the surface `name` of a file, or its only one.
pub fn select<'a>(
    path: &str,
    surfaces: &'a [SurfaceIr],
    name: Option<&str>,
) -> Result<&'a SurfaceIr, TerrainError> {
    let names = || {
        surfaces
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match name {
        Some(name) => {
            surfaces
                .iter()
                .find(|s| s.name == name)
                .ok_or_else(|| TerrainError::NoSuchSurface {
                    path: path.into(),
                    name: name.into(),
                    names: names(),
                })
        }
        None => match surfaces {
            [] => Err(TerrainError::Empty { path: path.into() }),
            [only] => Ok(only),
            _ => Err(TerrainError::Ambiguous {
                path: path.into(),
                names: names(),
            }),
        },
    }
}

/// Sets named parameters on any surface, checking the names.
pub fn set_params<'a>(
    surface: &mut dyn SurfaceParams,
    params: impl IntoIterator<Item = (&'a str, f64)>,
) -> Result<(), TerrainError> {
    for (param, value) in params {
        let index = surface.param_index(param).ok_or_else(|| {
            let names: Vec<&str> = (0..surface.param_count())
                .map(|i| surface.param_name(i))
                .collect();
            TerrainError::NoSuchParam {
                surface: surface.surface_name().to_owned(),
                param: param.to_owned(),
                names: if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                },
            }
        })?;
        surface.set_param_value(index, value);
    }
    Ok(())
}

/// The interpreted surface `spec` (`FILE.surf` or `FILE.surf:NAME`) with `params` set, its
/// grids loaded as `options` says.
pub fn interpreted<'a>(
    spec: &str,
    params: impl IntoIterator<Item = (&'a str, f64)>,
    options: &TerrainOptions,
) -> Result<(InterpretedSurface, String), TerrainError> {
    let (path, name) = split_spec(spec);
    let file = compile_file(Path::new(path))?;
    let ir = select(path, &file.surfaces, name)?;
    let mut surface = interpret(ir, Path::new(path), options)?;
    set_params(&mut surface, params)?;
    Ok((surface, file.warnings))
}

/// The interpreter of `ir`, a surface of the `.surf` file `surf`, with its `grid`s loaded (see
/// [`grid_spline`]).
pub fn interpret(
    ir: &SurfaceIr,
    surf: &Path,
    options: &TerrainOptions,
) -> Result<InterpretedSurface, TerrainError> {
    let grids = ir
        .grids
        .iter()
        .map(|g| grid_spline(surf, &g.name, &g.path, options))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(InterpretedSurface::with_grids(ir, grids))
}

/// The spline of `grid NAME = "file";` in the `.surf` file `surf` (see [`grid_model`]).
pub fn grid_spline(
    surf: &Path,
    name: &str,
    file: &str,
    options: &TerrainOptions,
) -> Result<SharedSpline, TerrainError> {
    Ok(grid_model(surf, name, file, options)?
        .surface
        .spline()
        .clone())
}

/// The terrain model of `grid NAME = "file";` in the `.surf` file `surf`: `file` is a terrain
/// model (GeoTIFF, ESRI ASCII grid, or a built-in model's name such as `jacksboro`), a
/// relative path being relative to the `.surf` file's folder; it is made as `options` (a
/// scenario's `[surface.terrain]`: window, smoothing, spacing, offset) says, like a bare
/// terrain model.
pub fn grid_model(
    surf: &Path,
    name: &str,
    file: &str,
    options: &TerrainOptions,
) -> Result<TerrainModel, TerrainError> {
    let in_surf = |message: String| TerrainError::Model {
        path: surf.display().to_string(),
        message,
    };
    if !is_model(file) {
        return Err(in_surf(format!(
            "grid `{name}`: `{file}` is not a terrain model (a .tif, .tiff or .asc file, or \
             one of the built-in models: {})",
            model::BUILTIN_MODELS
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    load(&grid_source(surf, file), options).map_err(|e| match e {
        TerrainError::Read { path, source } => {
            in_surf(format!("grid `{name}`: cannot read {path}: {source}"))
        }
        TerrainError::Model { path, message } => {
            in_surf(format!("grid `{name}` ({path}): {message}"))
        }
        other => other,
    })
}

/// The file a grid of the `.surf` file `surf` names: a built-in model or an absolute path as
/// it is, a relative path from the `.surf` file's folder.
fn grid_source(surf: &Path, file: &str) -> String {
    let builtin = model::BUILTIN_MODELS
        .iter()
        .any(|(n, _)| n.eq_ignore_ascii_case(file));
    if builtin || Path::new(file).is_absolute() {
        file.to_owned()
    } else {
        let dir = surf.parent().unwrap_or_else(|| Path::new(""));
        dir.join(file).display().to_string()
    }
}

/// The start `map`, given in map coordinates, as a point of the surface `spec` (`[initial]
/// contact_map`): for a terrain model, in its map coordinates; for a `.surf` file with one
/// grid, in that grid's map coordinates, taken to x and y through the grid's placement in the
/// expression (`dem(x - x0, y)` under the scenario's `params`). An error (the message) for
/// any other surface, or if the point is off the grid.
pub fn map_start<'a>(
    spec: &str,
    params: impl IntoIterator<Item = (&'a str, f64)>,
    options: &TerrainOptions,
    map: [f64; 2],
) -> Result<[f64; 2], String> {
    let (path, name) = split_spec(spec);
    if !path.ends_with(".surf") {
        return model::map_start(spec, options, map);
    }
    let message = |e: TerrainError| e.to_string();
    let file = compile_file(Path::new(path)).map_err(message)?;
    let ir = select(path, &file.surfaces, name).map_err(message)?;
    let grid = match ir.grids.as_slice() {
        [one] => one,
        [] => {
            return Err(format!(
                "map coordinates need a terrain model: {spec} has no grid; give the start as \
                 contact_xy"
            ))
        }
        several => {
            return Err(format!(
                "{spec} has {} grids ({}): map coordinates would be ambiguous; give the start \
                 as contact_xy",
                several.len(),
                several
                    .iter()
                    .map(|g| g.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        }
    };
    let model = grid_model(Path::new(path), &grid.name, &grid.path, options).map_err(message)?;
    let mut surface = InterpretedSurface::with_grids(ir, vec![model.surface.spline().clone()]);
    set_params(&mut surface, params).map_err(message)?;
    let placements = surface.grid_placements();
    let Some(&(_, [u0, du, v0, dv])) = placements.first() else {
        return Err(format!(
            "{spec} declares grid `{}` but does not use it; give the start as contact_xy",
            grid.name
        ));
    };
    let invertible = |d: f64| d != 0.0 && d.is_finite();
    if !(invertible(du) && invertible(dv)) || placements.iter().any(|(_, c)| *c != [u0, du, v0, dv])
    {
        return Err(format!(
            "{spec} reads grid `{}` at several placements, or at one that does not move with \
             both x and y: map coordinates would be ambiguous; give the start as contact_xy",
            grid.name
        ));
    }
    let source = format!("{} (grid `{}` of {spec})", model.info.source, grid.name);
    let [u, v] = model::model_point(&model.info, &source, map)?;
    Ok([(u - u0) / du, (v - v0) / dv])
}
