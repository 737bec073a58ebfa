//! What every command that runs a scenario shares: the scenario options of the command line,
//! the choice of terrain (a compiled built-in, or a `.surf` file interpreted), and the checked
//! model and initial state of a run.

use super::Error;
use crate::output::summary::{Params, SurfaceInfo};
use crate::scenario::{Origin, Override, Resolved, ScenarioError, Sources};
use crate::surfaces::{
    with_builtin_grid_surface, with_builtin_surface, BUILTIN_GRID_SURFACES, BUILTIN_SURFACES,
};
use crate::terrain;
use std::path::Path;
use tumbleweed_runtime::{Dynamics, State, StateError, Surface, SurfaceParams};

/// The scenario and the options that override its keys.
#[derive(Debug, clap::Args)]
pub struct ScenarioArgs {
    /// A built-in scenario (see `tumbleweed scenarios`) or a scenario file (TOML).
    pub scenario: String,
    /// Simulated time (s); overrides `duration`.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Relative tolerance; overrides `integrator.rtol`.
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance; overrides `integrator.atol`.
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Sampling interval of the outputs (s); overrides `integrator.sample`.
    #[arg(long, allow_negative_numbers = true)]
    pub sample: Option<f64>,
    /// Terrain: a built-in surface, a `.surf` file, interpreted (`FILE.surf[:NAME]`), or a
    /// terrain model (`FILE.tif`, `FILE.asc`, or a built-in model such as `jacksboro`).
    #[arg(long)]
    pub surface: Option<String>,
    /// Override any scenario key, e.g. `--set rover.m_payload=8` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl ScenarioArgs {
    /// The overrides these options make, in order: `--set`s, then the named options, then
    /// `extra` (a sweep's point).
    pub fn overrides(&self, extra: &[Override]) -> Result<Vec<Override>, ScenarioError> {
        let number = |key: &str, value: f64, flag: &str| {
            // As short as the user likely wrote it: `--rtol 1e-200`, not 200 zeros.
            let text = if value != 0.0 && (value.abs() < 1e-4 || value.abs() >= 1e6) {
                format!("{value:e}")
            } else {
                value.to_string()
            };
            Override::number(key, value, Origin::Option(format!("{flag} {text}")))
        };
        let mut overrides = Vec::new();
        for set in &self.set {
            overrides.push(Override::parse_set(set)?);
        }
        if let Some(v) = self.duration {
            overrides.push(number("duration", v, "--duration"));
        }
        if let Some(v) = self.rtol {
            overrides.push(number("integrator.rtol", v, "--rtol"));
        }
        if let Some(v) = self.atol {
            overrides.push(number("integrator.atol", v, "--atol"));
        }
        if let Some(v) = self.sample {
            overrides.push(number("integrator.sample", v, "--sample"));
        }
        if let Some(spec) = &self.surface {
            overrides.push(Override {
                key: "surface.source".into(),
                value: toml::Value::String(spec.clone()),
                origin: Origin::Option(format!("--surface {spec}")),
            });
        }
        overrides.extend_from_slice(extra);
        Ok(overrides)
    }
}

/// Work to do on a terrain, whatever its type: [`on_terrain`] monomorphizes it over every
/// compiled surface and the interpreter.
pub trait TerrainJob {
    type Output;
    fn run<S: Surface<f64> + SurfaceParams + Clone>(
        self,
        surface: S,
        evaluation: &'static str,
    ) -> Result<Self::Output, Error>;
}

/// Runs `job` on the scenario's terrain: the built-in compiled surface it names, the `.surf`
/// file (`FILE.surf[:NAME]`) it names, interpreted, or the terrain model (GeoTIFF, ESRI
/// ASCII grid, built-in model) it names, made as `[surface.terrain]` says.
pub fn on_terrain<J: TerrainJob>(
    resolved: &Resolved,
    sources: &Sources,
    quiet: bool,
    job: J,
) -> Result<J::Output, Error> {
    let source = resolved.surface.as_str();
    if terrain::is_model(source) {
        let model = terrain::load(source, &resolved.terrain)
            .map_err(|e| sources.error("surface.source", e.to_string()))?;
        return job.run(model.surface, "terrain model");
    }
    // A `.surf` file that cannot be read is the scenario key's fault: name it (a file that
    // does not compile names its own line and column instead).
    let named = |e: Error| match e.downcast_ref::<terrain::TerrainError>() {
        Some(read @ terrain::TerrainError::Read { .. }) => {
            sources.error("surface.source", read.to_string()).into()
        }
        _ => e,
    };
    match on_surface(source, &resolved.terrain, quiet, job).map_err(named)? {
        Some(output) => Ok(output),
        None => Err(sources
            .error("surface.source", unknown_surface(source))
            .into()),
    }
}

/// Runs `job` on the surface `source` names (a built-in's key or `FILE.surf[:NAME]`), its
/// grids (if any) made as `options` says; `None` when it names neither (see
/// [`unknown_surface`] for the message).
pub fn on_surface<J: TerrainJob>(
    source: &str,
    options: &terrain::TerrainOptions,
    quiet: bool,
    job: J,
) -> Result<Option<J::Output>, Error> {
    let (path, name) = terrain::split_spec(source);
    if path.ends_with(".surf") {
        let file = terrain::compile_file(Path::new(path))?;
        if !quiet {
            eprint!("{}", file.warnings);
        }
        let ir = terrain::select(path, &file.surfaces, name)?;
        // A height field runs in the dynamics' height-field form, as compiled ones do.
        return match terrain::interpret(ir, Path::new(path), options)?.into_height_field() {
            Ok(height_field) => job.run(height_field, "interpreted"),
            Err(surface) => job.run(surface, "interpreted"),
        }
        .map(Some);
    }
    let key = source.to_ascii_lowercase();
    if BUILTIN_GRID_SURFACES.iter().any(|b| b.key == key) {
        // A built-in surface with grids: loaded as `options` says.
        let loaded: Option<Result<Result<J::Output, Error>, terrain::TerrainError>> =
            with_builtin_grid_surface!(key.as_str(), options, |s| job.run(s, "compiled"));
        return match loaded {
            Some(Ok(result)) => result.map(Some),
            Some(Err(e)) => Err(e.into()),
            None => Ok(None),
        };
    }
    with_builtin_surface!(key.as_str(), |s| job.run(s, "compiled")).transpose()
}

/// Why `source` is no terrain.
pub fn unknown_surface(source: &str) -> String {
    let names: Vec<&str> = BUILTIN_SURFACES
        .iter()
        .chain(BUILTIN_GRID_SURFACES)
        .map(|b| b.key)
        .collect();
    format!(
        "`{source}` is neither a built-in surface ({}) nor a .surf file",
        names.join(", ")
    )
}

/// A run ready to start: the model, the initial state, and the terrain as configured.
#[derive(Debug)]
pub struct Prepared<S> {
    pub info: SurfaceInfo,
    /// The surface with the scenario's parameters (a copy, for plots).
    pub terrain: S,
    pub dynamics: Dynamics<f64, S>,
    pub initial: State<f64>,
}

/// Sets the surface's parameters, builds the initial state on it and the model; every error
/// names the scenario key it comes from.
pub fn prepare<S: Surface<f64> + SurfaceParams + Clone>(
    mut surface: S,
    evaluation: &'static str,
    scenario: &Resolved,
    sources: &Sources,
    quiet: bool,
) -> Result<Prepared<S>, Error> {
    for (name, value) in &scenario.surface_params {
        let key = format!("surface.params.{name}");
        terrain::set_params(&mut surface, [(name.as_str(), *value)])
            .map_err(|e| sources.error(&key, e.to_string()))?;
    }
    let info = SurfaceInfo {
        source: scenario.surface.clone(),
        name: surface.surface_name().to_owned(),
        evaluation: evaluation.to_owned(),
        params: Params(
            (0..surface.param_count())
                .map(|i| (surface.param_name(i).to_owned(), surface.param_value(i)))
                .collect(),
        ),
        // A terrain model's, or a surface's with grids (the only surfaces with a domain).
        terrain: (terrain::is_model(&scenario.surface) || surface.domain().is_some())
            .then(|| scenario.terrain.clone()),
    };
    let r = scenario.rover.params().r;
    let (x, y) = (scenario.initial.x, scenario.initial.y);
    if let Some(d) = surface.domain() {
        if !d.contains(x, y) {
            return Err(sources
                .error(
                    "initial.contact_xy",
                    format!(
                        "({x}, {y}) is off the terrain, whose grid covers x in [{}, {}], y in [{}, {}] (m)",
                        d.x_min, d.x_max, d.y_min, d.y_max
                    ),
                )
                .into());
        }
    }
    let initial = scenario.initial.build(&surface, r).map_err(|e| {
        // An undefined surface is the surface's fault, not the starting point's.
        let key = match e {
            StateError::NotFiniteSurface { .. } => "surface.source",
            _ => "initial.contact_xy",
        };
        sources.error(key, e.to_string())
    })?;
    // Where the surface is not a height field over (x, y), the builder walks along ∇f to the
    // nearest surface point; a contact point far from the one asked for is an error, not a
    // silent change of the scenario.
    let r_w = initial.r_w();
    let moved = ((r_w.x - x).powi(2) + (r_w.y - y).powi(2)).sqrt();
    if moved > r {
        return Err(sources
            .error(
                "initial.contact_xy",
                format!(
                    "the surface has no point above or below ({x}, {y}); the nearest one is \
                     ({:.3}, {:.3}, {:.3}), {moved:.3} m away",
                    r_w.x, r_w.y, r_w.z
                ),
            )
            .into());
    }
    if moved > 1e-9 * (1.0 + x.abs().max(y.abs())) && !quiet {
        eprintln!(
            "note: the surface is (nearly) vertical at ({x}, {y}): the contact point starts at \
             ({:.6}, {:.6}, {:.6}), {moved:.3e} m away",
            r_w.x, r_w.y, r_w.z
        );
    }
    let terrain = surface.clone();
    let dynamics = Dynamics::new(surface, scenario.rover, scenario.environment).map_err(|e| {
        ScenarioError {
            origin: Origin::File {
                file: sources.file().to_owned(),
                line: None,
            },
            key: Some(e.field.to_owned()),
            message: e.reason.to_owned(),
        }
    })?;
    Ok(Prepared {
        info,
        terrain,
        dynamics,
        initial,
    })
}
