//! Scenarios: what to simulate, as a TOML file (documented in the README) or a built-in.
//!
//! [`load`] reads one and applies the command line's overrides; every key is optional except
//! the surface, and defaults come from SPEC.md section 6 (through the runtime's defaults).

pub mod control;
mod file;
pub mod keys;
mod load;
mod resolve;
mod vary;

pub use control::{ControlKind, ControlSection, ControlSettings};
pub use file::{
    EnvironmentSection, Inertia, InitialSection, IntegratorSection, PlotSection, RoverSection,
    ScenarioFile, StopSection, SurfaceSection,
};
pub use load::{plain as plain_message, Origin, Override, ScenarioError, Sources, Template};
pub use resolve::{resolve, IntegratorSettings, Method, Resolved, StopSettings};
pub use vary::Varied;

/// A scenario that ships with the program.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinScenario {
    /// The name given on the command line (`tumbleweed simulate crater`).
    pub name: &'static str,
    /// One line for `tumbleweed scenarios`.
    pub summary: &'static str,
    /// The scenario file's text (in `scenarios/`).
    pub text: &'static str,
}

/// The built-in scenarios, the paper's two simulations first.
pub const BUILTIN_SCENARIOS: &[BuiltinScenario] = &[
    BuiltinScenario {
        name: "crater",
        summary:
            "paper §4.1: rolling at 7 rad/s towards a Martian crater, veering in to its bottom",
        text: include_str!("../../scenarios/crater.toml"),
    },
    BuiltinScenario {
        name: "wavefield",
        summary: "paper §4.2: from rest down a hill into a wave field that excites roll and yaw",
        text: include_str!("../../scenarios/wavefield.toml"),
    },
    BuiltinScenario {
        name: "wavefield-no-annulus",
        summary: "the wavefield run without the spherical annulus (m_SA = 0): larger roll",
        text: include_str!("../../scenarios/wavefield-no-annulus.toml"),
    },
    BuiltinScenario {
        name: "incline",
        summary: "straight down a 0.2 rad plane incline from rest, with damping and drag",
        text: include_str!("../../scenarios/incline.toml"),
    },
    BuiltinScenario {
        name: "jacksboro",
        summary: "a real DEM (Jacksboro fault, 3″ posts), relief × 0.1, smoothed: rolling down a ridge's flank from rest",
        text: include_str!("../../scenarios/jacksboro.toml"),
    },
];

/// A scenario as read, with where each key came from.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The scenario's name: its `name` key, else the built-in's name or the file's stem.
    pub name: String,
    pub file: ScenarioFile,
    pub sources: Sources,
}

/// Reads the built-in scenario `spec`, or else the scenario file at path `spec`, and applies
/// `overrides` in order.
pub fn load(spec: &str, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
    read(spec)?.load(overrides)
}

/// A scenario read once, to be loaded with different overrides (the runs of a study).
#[derive(Debug, Clone)]
pub struct Base {
    template: Template,
    default_name: String,
}

impl Base {
    /// The scenario with `overrides` applied in order.
    pub fn load(&self, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
        let (file, sources) = self.template.apply(overrides)?;
        Ok(Loaded::named(file, sources, &self.default_name))
    }

    /// Prepares runs of the scenario with `overrides` whose last `varied` entries change from
    /// run to run (a study's factors; here the first run's values): checked once, patched
    /// per run ([`Varied`]).
    pub fn vary(&self, overrides: &[Override], varied: usize) -> Result<Runs, ScenarioError> {
        Ok(Runs {
            varied: self.template.vary(overrides, varied)?,
            default_name: self.default_name.clone(),
        })
    }

    /// The scenario's content as read, without where it was read from (for a study's hash).
    pub fn table(&self) -> &toml::Table {
        self.template.table()
    }

    /// The file it was read from (`<built-in crater>` for a built-in).
    pub fn file(&self) -> &str {
        self.template.file()
    }
}

/// A scenario prepared for runs that change a few keys ([`Base::vary`]).
#[derive(Debug, Clone)]
pub struct Runs {
    varied: Varied,
    default_name: String,
}

impl Runs {
    /// The scenario of one run: the overrides given to [`Base::vary`], with this run's
    /// values in the varied entries.
    pub fn load(&self, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
        let (file, sources) = self.varied.apply(overrides)?;
        Ok(Loaded::named(file, sources, &self.default_name))
    }
}

impl Loaded {
    /// Named by its `name` key, else `default_name`.
    fn named(file: ScenarioFile, sources: Sources, default_name: &str) -> Loaded {
        let name = file.name.clone().unwrap_or_else(|| default_name.to_owned());
        Loaded {
            name,
            file,
            sources,
        }
    }
}

/// Reads the built-in scenario `spec`, or else the scenario file at path `spec`.
pub fn read(spec: &str) -> Result<Base, ScenarioError> {
    let (file_name, text, default_name) = match BUILTIN_SCENARIOS.iter().find(|b| b.name == spec) {
        Some(b) => (
            format!("<built-in {}>", b.name),
            b.text.to_owned(),
            b.name.to_owned(),
        ),
        None => {
            let path = std::path::Path::new(spec);
            let text = crate::input::read_text(path, crate::input::SCENARIO_LIMIT).map_err(|e| {
                ScenarioError {
                    origin: Origin::File {
                        file: spec.to_owned(),
                        line: match &e {
                            crate::input::ReadError::Utf8(bad) => Some(bad.line),
                            _ => None,
                        },
                    },
                    key: None,
                    message: match e {
                        crate::input::ReadError::NotFound => {
                            let names: Vec<&str> =
                                BUILTIN_SCENARIOS.iter().map(|b| b.name).collect();
                            format!(
                                "no such scenario file, and not a built-in scenario (built-ins: {})",
                                names.join(", ")
                            )
                        }
                        e => format!("cannot read the scenario file: {e}"),
                    },
                }
            })?;
            let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
            (
                spec.to_owned(),
                text,
                stem.unwrap_or_else(|| "scenario".into()),
            )
        }
    };
    Ok(Base {
        template: Template::parse(&file_name, &text)?,
        default_name,
    })
}

#[cfg(test)]
mod tests;
