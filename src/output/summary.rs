//! `summary.json`, typed: what was run (every parameter actually used) and what came out.
//!
//! [`RunMetrics`] is the flat record of one run's results; it is both the top level of
//! `summary.json` (flattened into [`Summary`]) and one row of a sweep or study, whose header is
//! [`RunMetrics::COLUMNS`]. A new result is one new field there.

use super::row::{record, Cell, Field, Kind};
use crate::scenario::{IntegratorSettings, Resolved, StopSettings};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use tumbleweed_runtime::nalgebra::{Matrix3, Vector3};
use tumbleweed_runtime::State;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finish {
    /// The duration was reached.
    ReachedEnd,
    /// The rover came to rest (`stop.at_rest_*`).
    AtRest,
    /// The centre left `stop.region`.
    LeftRegion,
    /// The contact point left the terrain model's grid.
    LeftTerrain,
    /// The normal force reached zero: the rover would leave the ground, where the model no
    /// longer holds (`error` says when and where; the figures cover the run up to there).
    LostContact,
    /// The integration failed part-way (`error` says why, with time and state).
    Failed,
    /// The run could not start (a bad value of a sweep or study point).
    Error,
}

impl Finish {
    /// The name written in `summary.json` and the `finish` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Finish::ReachedEnd => "reached_end",
            Finish::AtRest => "at_rest",
            Finish::LeftRegion => "left_region",
            Finish::LeftTerrain => "left_terrain",
            Finish::LostContact => "lost_contact",
            Finish::Failed => "failed",
            Finish::Error => "error",
        }
    }

    /// Whether the run stopped short of a normal ending (lost contact, a failure, or it
    /// could not start).
    pub fn is_failure(self) -> bool {
        matches!(self, Finish::LostContact | Finish::Failed | Finish::Error)
    }
}

impl Field for Finish {
    const KIND: Kind = Kind::Text;
    fn cell(&self) -> Cell<'_> {
        Cell::Text(Some(self.as_str()))
    }
    fn de<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Finish::deserialize(d)
    }
}

record! {
    /// The results of one run: the top-level fields of `summary.json` and one row of a sweep
    /// or study (columns in this order). Every figure comes from the lean metrics computed
    /// inside the integration (`tumbleweed_runtime::metrics`), never from output samples.
    #[derive(Debug, Clone, PartialEq)]
    pub struct RunMetrics {
        /// How the run ended.
        pub finish: Finish,
        /// When it ended (s): the duration, the event, or the last good step.
        pub t_end: f64,
        /// Path length of the sphere centre, `∫ ‖ṙ_s‖ dt` (m).
        pub distance: f64,
        /// Final centre `r_s` (m).
        pub final_x: f64,
        pub final_y: f64,
        pub final_z: f64,
        /// When the rover came to rest (s), if it did.
        pub time_to_rest: Option<f64>,
        /// Largest `|β|`, the 3-1-2 roll angle (deg).
        pub max_abs_roll_deg: f64,
        /// Range of the pendulum's swing from its downright vertical (deg, unwrapped).
        pub swing_min_deg: f64,
        pub swing_max_deg: f64,
        /// Largest speed of the centre `‖ṙ_s‖` (m/s).
        pub max_speed: f64,
        /// Energy harvested by the generator, `∫ b_p θ̇² dt` (J).
        pub harvested_energy: f64,
        /// Energy dissipated by all dampers, generator included (J).
        pub dissipated_energy: f64,
        /// Work of the aerodynamic force, `∫ f_w·ṙ_s dt` (J).
        pub wind_work: f64,
        /// Work of the hinge motor, `∫ τ_m θ̇ dt` (J).
        pub motor_work: f64,
        /// Energy the motor spent driving, `∫ max(τ_m θ̇, 0) dt` (J); what it took back braking
        /// is `motor_energy_spent − motor_work`, beside the generator's `harvested_energy`.
        pub motor_energy_spent: f64,
        /// Mechanical energy `E` at the start and at the end (J).
        pub initial_energy: f64,
        pub final_energy: f64,
        /// Smallest normal force `N` (N).
        pub min_normal_force: f64,
        /// Largest friction coefficient rolling without slip needs.
        pub max_mu_req: f64,
        /// Largest `|E(t) + dissipated − wind work − motor work − E(0)|` (J), and relative to
        /// `|E(0)|`.
        pub energy_balance_residual: f64,
        pub energy_balance_relative: f64,
        /// Largest constraint residuals after a step, before projection: quaternion norms,
        /// `|f(r_w)|`, `‖r_s − r_w − r n‖`.
        pub max_quaternion_residual: f64,
        pub max_surface_residual: f64,
        pub max_offset_residual: f64,
        /// Integrator work.
        pub steps_accepted: u64,
        pub steps_rejected: u64,
        pub evaluations: u64,
        pub projections: u64,
        /// Wall-clock time of the integration (s).
        pub wall_time_s: f64,
        /// Why the run failed, if it did.
        pub error: Option<String>,
    }
}

impl RunMetrics {
    /// The row of a run that could not start: `finish = error`, `message` in `error`, every
    /// figure absent.
    pub fn not_run(message: String) -> Self {
        let nan = f64::NAN;
        RunMetrics {
            finish: Finish::Error,
            t_end: nan,
            distance: nan,
            final_x: nan,
            final_y: nan,
            final_z: nan,
            time_to_rest: None,
            max_abs_roll_deg: nan,
            swing_min_deg: nan,
            swing_max_deg: nan,
            max_speed: nan,
            harvested_energy: nan,
            dissipated_energy: nan,
            wind_work: nan,
            motor_work: nan,
            motor_energy_spent: nan,
            initial_energy: nan,
            final_energy: nan,
            min_normal_force: nan,
            max_mu_req: nan,
            energy_balance_residual: nan,
            energy_balance_relative: nan,
            max_quaternion_residual: nan,
            max_surface_residual: nan,
            max_offset_residual: nan,
            steps_accepted: 0,
            steps_rejected: 0,
            evaluations: 0,
            projections: 0,
            wall_time_s: 0.0,
            error: Some(message),
        }
    }
}

/// `value` as pretty-printed JSON with a final newline, every zero written `0.0`.
fn write_pretty<V: Serialize>(value: &V, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let mut json = serde_json::Serializer::with_formatter(&mut *w, UnsignedZero::default());
    value.serialize(&mut json)?;
    w.write_all(b"\n")
}

/// serde_json's pretty printer writing every zero as `0.0`: a signed zero (a swing that never
/// went below 0, a coordinate that stayed 0) is a zero, and `-0.0` reads as a small negative
/// number that is not there. (Not-finite numbers are `null` before they reach the formatter.)
#[derive(Default)]
struct UnsignedZero(serde_json::ser::PrettyFormatter<'static>);

/// Forwards each method to the pretty printer.
macro_rules! forward {
    ($($name:ident $(, $arg:ident: $ty:ty)?;)*) => {$(
        fn $name<W: ?Sized + std::io::Write>(
            &mut self,
            w: &mut W
            $(, $arg: $ty)?
        ) -> std::io::Result<()> {
            self.0.$name(w $(, $arg)?)
        }
    )*};
}

impl serde_json::ser::Formatter for UnsignedZero {
    fn write_f64<W: ?Sized + std::io::Write>(&mut self, w: &mut W, v: f64) -> std::io::Result<()> {
        self.0.write_f64(w, if v == 0.0 { 0.0 } else { v })
    }
    forward! {
        begin_array;
        end_array;
        begin_array_value, first: bool;
        end_array_value;
        begin_object;
        end_object;
        begin_object_key, first: bool;
        begin_object_value;
        end_object_value;
    }
}

/// The terrain of a run, as the summary reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceInfo {
    /// The scenario's `surface.source` (a relative path in a scenario file joined to the
    /// file's folder).
    pub source: String,
    /// The surface's name in its `.surf` file.
    pub name: String,
    /// `compiled` (a built-in, generated code) or `interpreted` (a `.surf` file read now).
    pub evaluation: String,
    /// Every parameter's value as used, in declaration order (a JSON object).
    pub params: Params,
    /// For a terrain model (or a surface with grids), `[surface.terrain]` as used (window,
    /// smoothing, spacing, offset): with `source` it rebuilds the terrain, as `view` does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<crate::terrain::TerrainOptions>,
}

/// Named values in order, written as a JSON object.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Params(pub Vec<(String, f64)>);

impl Serialize for Params {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

impl<'de> Deserialize<'de> for Params {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Params;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of numbers")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<Params, A::Error> {
                let mut v = Vec::new();
                while let Some(entry) = m.next_entry::<String, f64>()? {
                    v.push(entry);
                }
                Ok(Params(v))
            }
        }
        d.deserialize_map(Visit)
    }
}

/// The component table (SPEC section 6) as used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ComponentValues {
    pub m_is: f64,
    pub m_cr: f64,
    pub m_sa: f64,
    pub m_pr: f64,
    pub m_pa: f64,
    pub l_pr: f64,
    pub l_cr: f64,
    pub w_pr: f64,
    pub w_cr: f64,
    pub w_sa: f64,
    pub h_p: f64,
    pub r: f64,
    pub b_r: f64,
    pub b_s: f64,
    pub b_p: f64,
}

/// The rover's derived parameters as used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoverValues {
    pub r: f64,
    pub m_s: f64,
    pub m_p: f64,
    pub c_p: [f64; 3],
    pub j_s: [[f64; 3]; 3],
    pub j_p: [[f64; 3]; 3],
    pub b_r: f64,
    pub b_s: f64,
    pub b_p: f64,
}

/// The environment as used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvironmentValues {
    pub g: f64,
    pub wind: [f64; 3],
    pub air_density: f64,
    pub drag_coefficient: f64,
    pub frontal_area: f64,
}

/// The initial conditions as given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InitialValues {
    pub contact_xy: [f64; 2],
    pub q_si: [f64; 4],
    pub theta: f64,
    pub omega_s: [f64; 3],
    pub theta_dot: f64,
}

/// Every parameter of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameters {
    pub surface: SurfaceInfo,
    pub duration: f64,
    pub components: ComponentValues,
    pub rover: RoverValues,
    pub environment: EnvironmentValues,
    pub initial: InitialValues,
    pub integrator: IntegratorSettings,
    pub stop: StopSettings,
    /// `[plot] extent` (`[x0, x1, y0, y1]`, m) when the scenario sets one: the terrain shown
    /// by the plots and the replay page (which `tumbleweed view` rebuilds the same).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plot_extent: Option<[f64; 4]>,
    /// The hinge motor's controller (`[control]`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control: Option<crate::scenario::ControlSettings>,
}

/// The state where the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalState {
    pub t: f64,
    pub r_s: [f64; 3],
    pub r_w: [f64; 3],
    pub q_si: [f64; 4],
    pub q_ps: [f64; 2],
    pub omega_s: [f64; 3],
    pub theta_dot: f64,
}

impl FinalState {
    pub fn new(t: f64, s: &State<f64>) -> Self {
        let (q, p) = (s.q_si(), s.q_ps());
        FinalState {
            t,
            r_s: vec3(&s.r_s()),
            r_w: vec3(&s.r_w()),
            q_si: [q[0], q[1], q[2], q[3]],
            q_ps: [p[0], p[1]],
            omega_s: vec3(&s.omega_s()),
            theta_dot: s.theta_dot(),
        }
    }
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub scenario: String,
    pub parameters: Parameters,
    #[serde(flatten)]
    pub metrics: RunMetrics,
    pub final_state: Option<FinalState>,
    /// Rows written to `trajectory.csv`; `null` for a run without output samples.
    pub samples: Option<u64>,
    /// The files of the run's output folder, by name (summary.json included): the folder holds
    /// exactly these ([`crate::output::OutputDir`]). Empty where nothing else is written.
    #[serde(default)]
    pub files: Vec<String>,
}

fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn mat3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
}

impl Parameters {
    /// Every parameter `scenario` ran with, on `surface`.
    pub fn new(scenario: &Resolved, surface: &SurfaceInfo) -> Self {
        let c = &scenario.components;
        let p = scenario.rover.params();
        let env = &scenario.environment;
        let init = &scenario.initial;
        Parameters {
            surface: surface.clone(),
            duration: scenario.duration,
            components: ComponentValues {
                m_is: c.m_is,
                m_cr: c.m_cr,
                m_sa: c.m_sa,
                m_pr: c.m_pr,
                m_pa: c.m_pa,
                l_pr: c.l_pr,
                l_cr: c.l_cr,
                w_pr: c.w_pr,
                w_cr: c.w_cr,
                w_sa: c.w_sa,
                h_p: c.h_p,
                r: c.r,
                b_r: c.b_r,
                b_s: c.b_s,
                b_p: c.b_p,
            },
            rover: RoverValues {
                r: p.r,
                m_s: p.m_s,
                m_p: p.m_p,
                c_p: vec3(&p.c_p),
                j_s: mat3(&p.j_s),
                j_p: mat3(&p.j_p),
                b_r: p.b_r,
                b_s: p.b_s,
                b_p: p.b_p,
            },
            environment: EnvironmentValues {
                g: env.g,
                wind: vec3(&env.wind),
                air_density: env.air_density,
                drag_coefficient: env.drag_coefficient,
                frontal_area: env.frontal_area,
            },
            initial: InitialValues {
                contact_xy: [init.x, init.y],
                q_si: [init.q_si[0], init.q_si[1], init.q_si[2], init.q_si[3]],
                theta: scenario.theta,
                omega_s: vec3(&init.omega_s),
                theta_dot: init.theta_dot,
            },
            integrator: scenario.integrator,
            stop: scenario.stop,
            plot_extent: scenario.plot_extent,
            control: scenario.control.clone(),
        }
    }
}

impl Summary {
    /// The summary of a run of `scenario` on `surface` that produced `metrics` and ended in
    /// `final_state`, having written `samples` output rows (if it wrote any).
    pub fn new(
        scenario: &Resolved,
        surface: &SurfaceInfo,
        metrics: RunMetrics,
        final_state: Option<(f64, State<f64>)>,
        samples: Option<usize>,
    ) -> Self {
        Summary {
            scenario: scenario.name.clone(),
            parameters: Parameters::new(scenario, surface),
            metrics,
            final_state: final_state.map(|(t, s)| FinalState::new(t, &s)),
            samples: samples.map(|n| n as u64),
            files: Vec::new(),
        }
    }

    /// summary.json's text: pretty-printed JSON and a final newline, with no `-0.0`.
    pub fn write_json(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        write_pretty(self, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics() -> RunMetrics {
        RunMetrics {
            finish: Finish::AtRest,
            time_to_rest: Some(3.5),
            distance: 12.25,
            max_mu_req: f64::INFINITY,
            steps_accepted: 42,
            error: None,
            ..RunMetrics::not_run("x".into())
        }
    }

    #[test]
    fn columns_come_from_the_fields_and_match_the_json_keys() {
        let m = metrics();
        assert_eq!(RunMetrics::COLUMNS.len(), m.cells().len());
        let json = serde_json::to_value(&m).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let names: Vec<&str> = RunMetrics::COLUMNS.iter().map(|c| c.name).collect();
        assert_eq!(keys, names);
        assert_eq!(names[0], "finish");
        assert_eq!(RunMetrics::COLUMNS[0].kind, Kind::Text);
    }

    #[test]
    fn non_finite_numbers_are_null_and_read_back_as_missing() {
        let m = metrics();
        let text = serde_json::to_string(&m).unwrap();
        assert!(text.contains("\"max_mu_req\":null"), "{text}");
        assert!(text.contains("\"distance\":12.25"), "{text}");
        assert!(text.contains("\"finish\":\"at_rest\""), "{text}");
        let back: RunMetrics = serde_json::from_str(&text).unwrap();
        assert!(back.max_mu_req.is_nan() && back.final_x.is_nan());
        assert_eq!(back.time_to_rest, Some(3.5));
        assert_eq!(back.steps_accepted, 42);
        let cells = m.cells();
        let at = |name: &str| {
            RunMetrics::COLUMNS
                .iter()
                .position(|c| c.name == name)
                .unwrap()
        };
        assert_eq!(cells[at("max_mu_req")], Cell::Float(None));
        assert_eq!(cells[at("max_mu_req")].text(), "");
        assert_eq!(cells[at("distance")].text(), "12.25");
        assert_eq!(cells[at("finish")].text(), "at_rest");
    }

    #[test]
    fn json_has_no_negative_zero_and_is_otherwise_the_pretty_printer_s() {
        let mut m = metrics();
        (m.final_y, m.swing_max_deg, m.distance) = (-0.0, -0.0, -1.5);
        let mut ours = Vec::new();
        super::write_pretty(&m, &mut ours).unwrap();
        let ours = String::from_utf8(ours).unwrap();
        assert!(!ours.contains("-0.0"), "{ours}");
        assert!(ours.contains("\"final_y\": 0.0,"), "{ours}");
        assert!(ours.contains("\"distance\": -1.5,"), "{ours}");
        let plain = serde_json::to_string_pretty(&m).unwrap();
        assert!(plain.contains("-0.0"));
        assert_eq!(ours, plain.replace("-0.0", "0.0") + "\n");
    }

    #[test]
    fn params_keep_their_order() {
        let p = Params(vec![("z".into(), 1.0), ("a".into(), 2.0)]);
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(text, r#"{"z":1.0,"a":2.0}"#);
        assert_eq!(serde_json::from_str::<Params>(&text).unwrap(), p);
    }
}
