//! The scenario file as written: every key optional, unknown keys rejected.
//!
//! Each section is declared once through [`section!`], which gives the serde struct, the list
//! of its keys and a `merge` that lets `--set` overrides replace single keys.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Declares a section struct with optional fields, `deny_unknown_fields`, and `merge`.
macro_rules! section {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident : $ty:ty),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$fmeta])*
            #[serde(skip_serializing_if = "Option::is_none")]
            pub $field: Option<$ty>,)*
        }

        impl $name {
            /// Replaces every key that `other` sets.
            pub fn merge(&mut self, other: Self) {
                $(if other.$field.is_some() { self.$field = other.$field; })*
            }
        }
    };
}

section! {
    /// `[rover]`: the component table of the paper (SPEC.md section 6) and direct overrides.
    RoverSection {
        m_inflated_sphere: f64,
        m_central_rod: f64,
        m_annulus: f64,
        m_pendulum_rod: f64,
        m_payload: f64,
        l_pendulum_rod: f64,
        l_central_rod: f64,
        w_pendulum_rod: f64,
        w_central_rod: f64,
        w_annulus: f64,
        h_payload: f64,
        radius: f64,
        b_r: f64,
        b_s: f64,
        b_p: f64,
        /// Sphere inertia about its centre, in F_s: a diagonal `[a, b, c]` or a full 3×3.
        j_s: Inertia,
        /// Pendulum inertia about the pivot, in F_p.
        j_p: Inertia,
        /// Pendulum first moment about the pivot, in F_p.
        c_p: [f64; 3],
    }
}

section! {
    /// `[environment]`.
    EnvironmentSection {
        g: f64,
        /// The wind velocity (m/s) in F_i.
        wind: [f64; 3],
        /// Derived key: the horizontal wind's speed (m/s); excludes `wind`.
        wind_speed: f64,
        /// Derived key: where the wind blows towards, degrees from +x towards +y.
        wind_direction_deg: f64,
        air_density: f64,
        drag_coefficient: f64,
        frontal_area: f64,
    }
}

section! {
    /// `[initial]`.
    InitialSection {
        contact_xy: [f64; 2],
        /// The start in the terrain model's map coordinates (its CRS: easting and northing in
        /// metres, or longitude and latitude in degrees); excludes `contact_xy`.
        contact_map: [f64; 2],
        q_si: [f64; 4],
        theta: f64,
        omega_s: [f64; 3],
        theta_dot: f64,
    }
}

section! {
    /// `[integrator]`.
    IntegratorSection {
        method: String,
        rtol: f64,
        atol: f64,
        step: f64,
        sample: f64,
        /// A count: an integer, or a float with an integral value (`1e6`).
        #[serde(default, deserialize_with = "integral")]
        max_steps: u64,
    }
}

section! {
    /// `[stop]`.
    StopSection {
        at_rest_speed: f64,
        at_rest_hold: f64,
        /// `[x_min, x_max, y_min, y_max]`: the run stops when the contact point leaves it.
        region: [f64; 4],
    }
}

section! {
    /// `[plot]`.
    PlotSection {
        /// `[x_min, x_max, y_min, y_max]` of the terrain mesh drawn under the trajectories;
        /// default: the trajectories' bounding box with a margin.
        extent: [f64; 4],
    }
}

/// `[surface]` in its table form.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSection {
    /// A built-in surface (`crater`), or a `.surf` path, optionally `FILE.surf:Name`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Values for the surface's `param`s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub params: Option<BTreeMap<String, f64>>,
    /// How a terrain model's grid is made into a surface (window, smoothing, spacing).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain: Option<crate::terrain::TerrainOptions>,
}

impl SurfaceSection {
    fn merge(&mut self, other: Self) {
        if other.source.is_some() {
            self.source = other.source;
        }
        if let Some(params) = other.params {
            self.params.get_or_insert_with(BTreeMap::new).extend(params);
        }
        if let Some(t) = other.terrain {
            let mine = self.terrain.get_or_insert_with(Default::default);
            mine.window = t.window.or(mine.window);
            mine.smooth = t.smooth.or(mine.smooth);
            mine.spacing = t.spacing.or(mine.spacing);
            mine.z_offset = t.z_offset.or(mine.z_offset);
        }
    }
}

/// An inertia matrix given as its diagonal or in full.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum Inertia {
    Diagonal([f64; 3]),
    Full([[f64; 3]; 3]),
}

impl Inertia {
    /// The full matrix, rows first.
    pub fn matrix(self) -> [[f64; 3]; 3] {
        match self {
            Inertia::Diagonal([a, b, c]) => [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]],
            Inertia::Full(m) => m,
        }
    }
}

/// A whole scenario file.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(
        default,
        deserialize_with = "surface_field",
        skip_serializing_if = "Option::is_none"
    )]
    pub surface: Option<SurfaceSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rover: Option<RoverSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub environment: Option<EnvironmentSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial: Option<InitialSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<IntegratorSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plot: Option<PlotSection>,
    /// `[control]`: the hinge motor's controller (`super::control`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<super::control::ControlSection>,
}

impl ScenarioFile {
    /// Replaces every key that `other` sets.
    pub fn merge(&mut self, other: ScenarioFile) {
        fn merge_section<T: Default>(
            mine: &mut Option<T>,
            theirs: Option<T>,
            merge: fn(&mut T, T),
        ) {
            if let Some(theirs) = theirs {
                merge(mine.get_or_insert_with(T::default), theirs);
            }
        }
        if other.name.is_some() {
            self.name = other.name;
        }
        if other.duration.is_some() {
            self.duration = other.duration;
        }
        merge_section(&mut self.surface, other.surface, SurfaceSection::merge);
        merge_section(&mut self.rover, other.rover, RoverSection::merge);
        merge_section(
            &mut self.environment,
            other.environment,
            EnvironmentSection::merge,
        );
        merge_section(&mut self.initial, other.initial, InitialSection::merge);
        merge_section(
            &mut self.integrator,
            other.integrator,
            IntegratorSection::merge,
        );
        merge_section(&mut self.stop, other.stop, StopSection::merge);
        merge_section(&mut self.plot, other.plot, PlotSection::merge);
        merge_section(
            &mut self.control,
            other.control,
            super::control::ControlSection::merge,
        );
    }
}

/// `surface = "crater"` is short for `[surface] source = "crater"`.
fn surface_field<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<SurfaceSection>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = SurfaceSection;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a surface name or path, or a table with `source` and `params`")
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
            Ok(SurfaceSection {
                source: Some(v.to_owned()),
                params: None,
                terrain: None,
            })
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            SurfaceSection::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    deserializer.deserialize_any(Visitor).map(Some)
}

/// A count written as an integer or as an integral float (`100.0`, `1e6`).
fn integral<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Option<u64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Count {
        Int(u64),
        Float(f64),
    }
    match Count::deserialize(deserializer) {
        Ok(Count::Int(n)) => Ok(Some(n)),
        Ok(Count::Float(v))
            if v.fract() == 0.0 && (0.0..=9.007_199_254_740_992e15).contains(&v) =>
        {
            Ok(Some(v as u64))
        }
        Ok(Count::Float(v)) => Err(serde::de::Error::custom(format!(
            "expected a whole number of steps, got {v}"
        ))),
        Err(_) => Err(serde::de::Error::custom(
            "expected a whole number (an integer, or a float such as 1e6)",
        )),
    }
}
