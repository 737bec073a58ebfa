//! From a scenario as written to the values a run uses: defaults filled in (SPEC.md section 6
//! through the runtime's `Components::paper` and `Environment::paper`), every value checked,
//! and every error naming its key and where it was written.

use super::{Loaded, ScenarioError};
use tumbleweed_runtime::nalgebra::{Matrix3, Vector2, Vector3, Vector4};
use tumbleweed_runtime::{Components, Environment, InitialState, Rover};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4), as ode45.
    Dopri5,
    /// Classic fixed-step Runge–Kutta 4, for real-time use.
    Rk4,
}

/// `[integrator]` with defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorSettings {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    /// The fixed step of RK4 (s).
    pub step: f64,
    /// The output sampling interval (s).
    pub sample: f64,
    pub max_steps: u64,
}

/// `[stop]` with defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StopSettings {
    /// The rover is at rest once its speed stays below this (m/s)…
    pub at_rest_speed: f64,
    /// …for this long (s).
    pub at_rest_hold: f64,
    /// `[x_min, x_max, y_min, y_max]` the sphere centre must stay in (a centre outside it at
    /// the start ends the run there, `left_region` at t = 0).
    pub region: Option<[f64; 4]>,
}

/// A scenario ready to run.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub name: String,
    /// A built-in surface's key or a `.surf` path (`FILE.surf[:NAME]`).
    pub surface: String,
    /// Values for the surface's parameters, in the order written.
    pub surface_params: Vec<(String, f64)>,
    /// How a terrain model's grid becomes the surface (`[surface.terrain]`).
    pub terrain: crate::terrain::TerrainOptions,
    pub duration: f64,
    pub components: Components<f64>,
    pub rover: Rover<f64>,
    pub environment: Environment<f64>,
    pub initial: InitialState<f64>,
    /// The initial hinge angle θ (rad).
    pub theta: f64,
    pub integrator: IntegratorSettings,
    pub stop: StopSettings,
    /// `[x_min, x_max, y_min, y_max]` of the plots' terrain mesh, if given.
    pub plot_extent: Option<[f64; 4]>,
    /// The hinge motor's controller (`[control]`), if any.
    pub control: Option<super::ControlSettings>,
}

/// Largest size of a value of the component table (kg, m, damping): with every mass and
/// length at most this, the derived masses, first moments and inertias (sums of products of
/// up to three of them) stay far from overflowing, so no derived quantity without a line of
/// its own is blamed for a value that was written.
const COMPONENT_LIMIT: f64 = 1e100;

/// Scenario keys of the component table and the runtime's field names, in table order.
const COMPONENT_KEYS: [(&str, &str); 15] = [
    ("m_inflated_sphere", "m_is"),
    ("m_central_rod", "m_cr"),
    ("m_annulus", "m_sa"),
    ("m_pendulum_rod", "m_pr"),
    ("m_payload", "m_pa"),
    ("l_pendulum_rod", "l_pr"),
    ("l_central_rod", "l_cr"),
    ("w_pendulum_rod", "w_pr"),
    ("w_central_rod", "w_cr"),
    ("w_annulus", "w_sa"),
    ("h_payload", "h_p"),
    ("radius", "r"),
    ("b_r", "b_r"),
    ("b_s", "b_s"),
    ("b_p", "b_p"),
];

/// Checks that the scenario's name can name its output folder (`out/<name>`): one plain file
/// name, so that no name writes outside `out/` or into a hidden or special place.
fn check_name(name: &str) -> Result<(), String> {
    let why = if name.is_empty() {
        "is empty"
    } else if name == "." || name == ".." {
        "is `.` or `..`"
    } else if name.contains(['/', '\\']) {
        "contains a path separator"
    } else if name.starts_with('.') {
        "starts with `.` (a hidden file)"
    } else if name.chars().any(char::is_control) {
        "contains a control character"
    } else if name.len() > 200 {
        "is longer than 200 bytes"
    } else if name.contains(':') || name.starts_with('-') || name.trim() != name {
        "contains `:`, starts with `-`, or starts or ends with a space"
    } else {
        return Ok(());
    };
    Err(format!(
        "the name {name:?} {why}: it names the output folder, so it must be one plain file name \
         (letters, digits, `-`, `_`, `.`, spaces)"
    ))
}

/// The largest start coordinate accepted (m): 10⁹ m, six times the radius of Jupiter, where
/// a double still resolves 0.2 µm.
pub const MAX_COORDINATE: f64 = 1e9;

/// The relative tolerances Dormand–Prince can meet: above 10⁻¹⁴ (a few ulps of the state)
/// and at most 1 (larger is no control at all).
pub const RTOL_RANGE: (f64, f64) = (1e-14, 1.0);
/// The absolute tolerances accepted (m, rad, m/s, rad/s; the state is of order one).
pub const ATOL_RANGE: (f64, f64) = (1e-16, 1.0);

/// The most samples a run keeps (each is a row of trajectory.csv and a point of the plots).
pub const MAX_SAMPLES: f64 = 2e6;

/// Refuses a fixed step that would need more steps than `integrator.max_steps` to cover
/// `duration`, before the run rather than after ten million steps.
fn check_step_count(duration: f64, step: f64, max_steps: u64) -> Result<(), String> {
    let steps = (duration / step).ceil();
    if steps > max_steps as f64 {
        return Err(format!(
            "a fixed step of {step:e} s over {duration} s takes {steps:.3e} steps, more than \
             `integrator.max_steps` = {max_steps}: take a step of at least {:e} s, or raise \
             `integrator.max_steps`",
            duration / max_steps as f64
        ));
    }
    Ok(())
}

/// Refuses, before the run, a sampling that would keep more than [`MAX_SAMPLES`] samples,
/// saying what it would take.
fn check_sample_count(duration: f64, sample: f64) -> Result<(), String> {
    let count = (duration / sample).floor() + 1.0;
    if count <= MAX_SAMPLES {
        return Ok(());
    }
    let bytes = count * std::mem::size_of::<crate::output::Sample>() as f64;
    // A CSV row holds 35 numbers of up to ~20 characters.
    let csv = count * 35.0 * 20.0;
    Err(format!(
        "sampling every {sample} s for {duration} s makes {count:.0} samples ({} in memory, \
         about {} of trajectory.csv); at most {MAX_SAMPLES:.0} are kept: sample every {} s or \
         more, or shorten `duration`",
        size_text(bytes),
        size_text(csv),
        round_up(duration / (MAX_SAMPLES - 1.0))
    ))
}

/// `x > 0` rounded up to three significant digits, as text.
fn round_up(x: f64) -> String {
    let magnitude = x.log10().floor();
    let unit = 10f64.powf(magnitude - 2.0);
    let decimals = (2.0 - magnitude).max(0.0) as usize;
    format!("{:.decimals$}", (x / unit).ceil() * unit)
}

/// A byte count as people read it (`3.2 GB`).
fn size_text(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    format!("{value:.1} {}", units[unit])
}

/// `surface.source` as a path to read: a relative file path written in a scenario file is
/// relative to that file's folder (as a study's `scenario` is to the study file); one given
/// on the command line (`--surface`, `--set`) or by a built-in scenario is left as it is,
/// relative to the current directory.
fn surface_path(source: &str, src: &super::Sources) -> String {
    let (path, name) = crate::terrain::split_spec(source);
    let lower = path.to_ascii_lowercase();
    let is_file = [".surf", ".tif", ".tiff", ".asc"]
        .iter()
        .any(|e| lower.ends_with(e));
    if !(is_file && std::path::Path::new(path).is_relative()) {
        return source.to_owned();
    }
    // (The origin looks the key's line up in the file's text: only for a relative file.)
    let folder = match src.origin("surface.source") {
        super::Origin::File { file, .. } if !file.starts_with("<built-in") => {
            std::path::Path::new(&file)
                .parent()
                .map(|p| p.to_path_buf())
        }
        _ => None,
    };
    match folder {
        Some(dir) => {
            let joined = dir.join(path).display().to_string();
            match name {
                Some(n) => format!("{joined}:{n}"),
                None => joined,
            }
        }
        _ => source.to_owned(),
    }
}

/// Fills in defaults and checks every value.
pub fn resolve(loaded: &Loaded) -> Result<Resolved, ScenarioError> {
    let file = &loaded.file;
    let src = &loaded.sources;
    check_name(&loaded.name).map_err(|message| src.error("name", message))?;

    let surface_section = file.surface.clone().unwrap_or_default();
    let surface = surface_section
        .source
        .as_deref()
        .map(|source| surface_path(source, src))
        .ok_or_else(|| ScenarioError {
            origin: super::Origin::File {
                file: src.file().to_owned(),
                line: None,
            },
            key: Some("surface".into()),
            message:
                "missing: name a built-in surface (e.g. `surface = \"crater\"`) or a .surf file"
                    .into(),
        })?;
    let surface_params: Vec<(String, f64)> = surface_section
        .params
        .clone()
        .unwrap_or_default()
        .into_iter()
        .collect();
    let terrain = surface_section.terrain.clone().unwrap_or_default();

    let positive = |key: &str, v: f64| {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(src.error(key, format!("must be positive, got {v}")))
        }
    };
    let non_negative = |key: &str, v: f64| {
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(src.error(key, format!("must not be negative, got {v}")))
        }
    };

    let within = |key: &str, v: f64, (lo, hi): (f64, f64)| {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(src.error(key, format!("must be in [{lo:e}, {hi:e}], got {v:e}")))
        }
    };
    // A zero duration is a run that ends where it starts: one sample, the initial state.
    let duration = match file.duration.unwrap_or(60.0) {
        v if v >= 0.0 && v.is_finite() => v,
        v => return Err(src.error("duration", format!("must be finite and >= 0, got {v}"))),
    };

    // The rover: the component table, then direct overrides of derived quantities.
    let rover_section = file.rover.clone().unwrap_or_default();
    let mut components = Components::<f64>::paper();
    let r = rover_section.radius.unwrap_or(components.r);
    // b_s defaults to r² b_r for the radius and b_r actually used.
    let b_r = rover_section.b_r.unwrap_or(components.b_r);
    components.b_s = r * r * b_r;
    {
        let c = &mut components;
        let fields: [&mut f64; 15] = [
            &mut c.m_is,
            &mut c.m_cr,
            &mut c.m_sa,
            &mut c.m_pr,
            &mut c.m_pa,
            &mut c.l_pr,
            &mut c.l_cr,
            &mut c.w_pr,
            &mut c.w_cr,
            &mut c.w_sa,
            &mut c.h_p,
            &mut c.r,
            &mut c.b_r,
            &mut c.b_s,
            &mut c.b_p,
        ];
        let given = [
            rover_section.m_inflated_sphere,
            rover_section.m_central_rod,
            rover_section.m_annulus,
            rover_section.m_pendulum_rod,
            rover_section.m_payload,
            rover_section.l_pendulum_rod,
            rover_section.l_central_rod,
            rover_section.w_pendulum_rod,
            rover_section.w_central_rod,
            rover_section.w_annulus,
            rover_section.h_payload,
            rover_section.radius,
            rover_section.b_r,
            rover_section.b_s,
            rover_section.b_p,
        ];
        for ((field, value), (key, _)) in fields.into_iter().zip(given).zip(COMPONENT_KEYS) {
            if let Some(v) = value {
                if v.abs() > COMPONENT_LIMIT {
                    return Err(src.error(
                        &format!("rover.{key}"),
                        format!(
                            "{v:e} is too large: at most {COMPONENT_LIMIT:e} (the derived masses \
                             and inertias would overflow)"
                        ),
                    ));
                }
                *field = v;
            }
        }
    }
    for (key, value) in [
        ("rover.b_r", components.b_r),
        ("rover.b_s", components.b_s),
        ("rover.b_p", components.b_p),
    ] {
        non_negative(key, value)?;
    }
    let scenario_key = |field: &str| -> String {
        let key = COMPONENT_KEYS
            .iter()
            .find(|(_, f)| *f == field)
            .map_or(field, |(k, _)| k);
        format!("rover.{key}")
    };
    let mut params = components
        .derive()
        .map_err(|e| src.error(&scenario_key(e.field), e.reason))?;
    if let Some(j_s) = rover_section.j_s {
        params.j_s = Matrix3::from_fn(|i, j| j_s.matrix()[i][j]);
    }
    if let Some(j_p) = rover_section.j_p {
        params.j_p = Matrix3::from_fn(|i, j| j_p.matrix()[i][j]);
    }
    if let Some(c_p) = rover_section.c_p {
        params.c_p = Vector3::from(c_p);
    }
    let rover = Rover::new(params).map_err(|e| src.error(&scenario_key(e.field), e.reason))?;

    let env_section = file.environment.clone().unwrap_or_default();
    let mut environment = Environment::<f64>::paper(components.r);
    if let Some(g) = env_section.g {
        environment.g = g;
    }
    if let Some(w) = env_section.wind {
        environment.wind = Vector3::from(w);
    }
    let (speed, direction) = (env_section.wind_speed, env_section.wind_direction_deg);
    if speed.is_some() || direction.is_some() {
        let derived = if speed.is_some() {
            super::keys::WIND_SPEED
        } else {
            super::keys::WIND_DIRECTION
        };
        if env_section.wind.is_some() {
            return Err(src.error(
                derived,
                format!(
                    "give either `{derived}` or `{}`, not both",
                    super::keys::WIND
                ),
            ));
        }
        if let Some(s) = speed {
            non_negative(super::keys::WIND_SPEED, s)?;
        }
        environment.wind = Vector3::from(super::keys::wind_vector(speed, direction));
    }
    if let Some(v) = env_section.air_density {
        environment.air_density = v;
    }
    if let Some(v) = env_section.drag_coefficient {
        environment.drag_coefficient = v;
    }
    if let Some(v) = env_section.frontal_area {
        environment.frontal_area = v;
    }
    environment
        .validate()
        .map_err(|e| src.error(&format!("environment.{}", e.field), e.reason))?;

    let init = file.initial.clone().unwrap_or_default();
    let [x, y] = match (init.contact_xy, init.contact_map) {
        (Some(_), Some(_)) => {
            return Err(src.error(
                "initial.contact_map",
                "give the start either as contact_xy (m from the terrain's origin) or as \
                 contact_map (the terrain model's map coordinates), not both",
            ))
        }
        (_, Some(map)) => crate::terrain::map_start(
            &surface,
            surface_params.iter().map(|(k, v)| (k.as_str(), *v)),
            &terrain,
            map,
        )
        .map_err(|message| src.error("initial.contact_map", message))?,
        (xy, None) => xy.unwrap_or([0.0, 0.0]),
    };
    if !(x.abs() <= MAX_COORDINATE && y.abs() <= MAX_COORDINATE) {
        let key = if init.contact_map.is_some() {
            "initial.contact_map"
        } else {
            "initial.contact_xy"
        };
        return Err(src.error(
            key,
            format!(
                "the start ({x:e}, {y:e}) m is farther than {MAX_COORDINATE:e} m from the \
                 terrain's origin: there a double's resolution ({:e} m) is too coarse to \
                 follow the motion",
                (x.abs().max(y.abs()) * f64::EPSILON)
            ),
        ));
    }
    let q_si = init.q_si.unwrap_or([0.0, 0.0, 0.0, 1.0]);
    // Scaled before the norm, so that huge components do not overflow it.
    let scale = q_si.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let q_si = if scale > 0.0 {
        q_si.map(|v| v / scale)
    } else {
        q_si
    };
    if Vector4::from(q_si).norm() == 0.0 {
        return Err(src.error(
            "initial.q_si",
            "must be a non-zero quaternion (ε1, ε2, ε3, η)",
        ));
    }
    let theta = init.theta.unwrap_or(0.0);
    let initial = InitialState {
        x,
        y,
        z_guess: 0.0,
        q_si: Vector4::from(q_si),
        q_ps: Vector2::new((theta / 2.0).sin(), (theta / 2.0).cos()),
        omega_s: Vector3::from(init.omega_s.unwrap_or([0.0; 3])),
        theta_dot: init.theta_dot.unwrap_or(0.0),
    };

    let int = file.integrator.clone().unwrap_or_default();
    let method = match int.method.as_deref() {
        None | Some("dopri5") => Method::Dopri5,
        Some("rk4") => Method::Rk4,
        Some(other) => {
            return Err(src.error(
                "integrator.method",
                format!("unknown method `{other}`: expected `dopri5` or `rk4`"),
            ))
        }
    };
    let integrator = IntegratorSettings {
        method,
        rtol: within("integrator.rtol", int.rtol.unwrap_or(1e-6), RTOL_RANGE)?,
        atol: within("integrator.atol", int.atol.unwrap_or(1e-6), ATOL_RANGE)?,
        // RK4 ends exactly at the duration (its last step shortened), so any step longer
        // than the duration is one step; Dormand–Prince does not use it.
        step: positive("integrator.step", int.step.unwrap_or(1e-3))?,
        sample: positive("integrator.sample", int.sample.unwrap_or(0.05))?,
        max_steps: match int.max_steps.unwrap_or(10_000_000) {
            0 => return Err(src.error("integrator.max_steps", "must be positive")),
            n => n,
        },
    };
    if method == Method::Rk4 {
        check_step_count(duration, integrator.step, integrator.max_steps)
            .map_err(|message| src.error("integrator.step", message))?;
    }

    check_sample_count(duration, integrator.sample)
        .map_err(|message| src.error("integrator.sample", message))?;

    let stop_section = file.stop.clone().unwrap_or_default();
    if let Some([x0, x1, y0, y1]) = stop_section.region {
        if !(x0 < x1 && y0 < y1) {
            return Err(src.error(
                "stop.region",
                "expected [x_min, x_max, y_min, y_max] with min < max",
            ));
        }
    }
    let stop = StopSettings {
        at_rest_speed: non_negative(
            "stop.at_rest_speed",
            stop_section.at_rest_speed.unwrap_or(1e-3),
        )?,
        at_rest_hold: non_negative(
            "stop.at_rest_hold",
            stop_section.at_rest_hold.unwrap_or(2.0),
        )?,
        region: stop_section.region,
    };

    let plot_extent = file.plot.as_ref().and_then(|p| p.extent);
    if let Some([x0, x1, y0, y1]) = plot_extent {
        if !(x0 < x1 && y0 < y1) {
            return Err(src.error(
                "plot.extent",
                "expected [x_min, x_max, y_min, y_max] with min < max",
            ));
        }
    }

    let control = super::control::resolve(
        file.control.as_ref(),
        src,
        super::control::RateBudget {
            duration,
            max_steps: integrator.max_steps,
            fixed_step: (integrator.method == Method::Rk4).then_some(integrator.step),
        },
    )?;

    Ok(Resolved {
        name: loaded.name.clone(),
        surface,
        surface_params,
        terrain,
        duration,
        components,
        rover,
        environment,
        initial,
        theta,
        integrator,
        stop,
        plot_extent,
        control,
    })
}
