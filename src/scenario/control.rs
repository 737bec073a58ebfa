//! `[control]`: the hinge motor's controller, as written and resolved.
//!
//! ```toml
//! [control]
//! kind = "speed"      # "constant" | "schedule" | "speed" | "brake"
//! target_speed = 2.0  # m/s (speed)
//! kp = 20.0           # N·m per m/s (speed, brake; default DEFAULT_KP)
//! ki = 5.0            # N·m per m (speed, brake; default DEFAULT_KI)
//! kw = 20.0           # N·m·s/rad, swing damping (speed, brake; default DEFAULT_KW)
//! max_torque = 60.0   # N·m (default: none)
//! max_power = 300.0   # W (default: none)
//! rate = 50.0         # Hz, zero-order hold; 0 = continuous (default)
//! ```
//!
//! `kind = "constant"` takes `torque` (N·m), `kind = "schedule"` takes `schedule`, a list of
//! `[time, torque]` points with increasing times (piecewise linear, constant outside). A key
//! the kind does not use is an error naming it, as is every bad value. The runtime's
//! controllers ([`tumbleweed_runtime::control`]) do the work; this module only checks and
//! converts.

use super::{ScenarioError, Sources};
use serde::{Deserialize, Serialize};
use tumbleweed_runtime::control::{
    Constant, Limits, Rate, Schedule, Shipped, SpeedPi, DEFAULT_KI, DEFAULT_KP, DEFAULT_KW,
};

/// `[control]` as written: every key optional, unknown keys rejected.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControlSection {
    /// `constant`, `schedule`, `speed` or `brake`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// The constant torque (N·m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
    /// `[time (s), torque (N·m)]` points, times strictly increasing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<Vec<[f64; 2]>>,
    /// The speed controller's target (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_speed: Option<f64>,
    /// Proportional gain (N·m per m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp: Option<f64>,
    /// Integral gain (N·m per m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ki: Option<f64>,
    /// Swing-rate damping (N·m·s/rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kw: Option<f64>,
    /// Largest torque magnitude (N·m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_torque: Option<f64>,
    /// Largest power magnitude (W).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_power: Option<f64>,
    /// Control rate (Hz); 0 = continuous.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
}

impl ControlSection {
    /// Replaces every key that `other` sets.
    pub fn merge(&mut self, other: Self) {
        macro_rules! take {
            ($($f:ident),*) => { $(if other.$f.is_some() { self.$f = other.$f; })* };
        }
        take!(
            kind,
            torque,
            schedule,
            target_speed,
            kp,
            ki,
            kw,
            max_torque,
            max_power,
            rate
        );
    }
}

/// The controller a scenario selects, resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ControlKind {
    Constant {
        torque: f64,
    },
    Schedule {
        points: Vec<(f64, f64)>,
    },
    Speed {
        target_speed: f64,
        kp: f64,
        ki: f64,
        kw: f64,
    },
    Brake {
        kp: f64,
        ki: f64,
        kw: f64,
    },
}

/// `[control]` resolved: the controller, its limits and its rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlSettings {
    #[serde(flatten)]
    pub kind: ControlKind,
    /// N·m; `None`: no limit.
    pub max_torque: Option<f64>,
    /// W; `None`: no limit.
    pub max_power: Option<f64>,
    /// Hz; 0 = continuous.
    pub rate: f64,
}

/// The highest control rate accepted (Hz): a period of 1 µs, far below any rover's loop and
/// above what the step-size control resolves over a run of minutes.
pub const MAX_RATE: f64 = 1e6;

impl ControlSettings {
    /// The runtime controller (borrowing a schedule's points).
    pub fn controller(&self) -> Shipped<'_, f64> {
        // Every value was checked when the scenario resolved.
        const CHECKED: &str = "the [control] values were checked when the scenario resolved";
        match &self.kind {
            ControlKind::Constant { torque } => Shipped::Constant(Constant { torque: *torque }),
            ControlKind::Schedule { points } => {
                Shipped::Schedule(Schedule::new(points).expect(CHECKED))
            }
            ControlKind::Speed {
                target_speed,
                kp,
                ki,
                kw,
            } => Shipped::Speed(self.pi(*target_speed, *kp, *ki, *kw).expect(CHECKED)),
            ControlKind::Brake { kp, ki, kw } => {
                Shipped::Brake(self.pi(0.0, *kp, *ki, *kw).expect(CHECKED))
            }
        }
    }

    fn pi(
        &self,
        target: f64,
        kp: f64,
        ki: f64,
        kw: f64,
    ) -> Result<SpeedPi<f64>, tumbleweed_runtime::ParamError> {
        SpeedPi::new(target, kp, ki, self.max_torque.unwrap_or(f64::INFINITY))?
            .with_swing_damping(kw)
    }

    /// The motor's limits.
    pub fn limits(&self) -> Limits<f64> {
        let inf = f64::INFINITY;
        Limits::new(
            self.max_torque.unwrap_or(inf),
            self.max_power.unwrap_or(inf),
        )
        .expect("the [control] limits were checked when the scenario resolved")
    }

    /// When the controller acts.
    pub fn rate(&self) -> Rate<f64> {
        Rate::from_hz(self.rate).expect("the [control] rate was checked when the scenario resolved")
    }
}

const KINDS: &str = "`constant`, `schedule`, `speed` or `brake`";

/// What bounds the control rate: the run's length and step budget, and RK4's fixed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateBudget {
    /// The run's duration (s).
    pub duration: f64,
    /// `integrator.max_steps`.
    pub max_steps: u64,
    /// RK4's `integrator.step` (s); `None` for the adaptive integrator.
    pub fixed_step: Option<f64>,
}

/// Checks `[control]` and resolves it; `None` without the table. `budget` bounds the rate:
/// each control instant ends a step, and RK4 takes a step of its own on every grid point, so
/// a rate above `1 / integrator.step` (more instants than fixed steps) is refused.
pub fn resolve(
    section: Option<&ControlSection>,
    src: &Sources,
    budget: RateBudget,
) -> Result<Option<ControlSettings>, ScenarioError> {
    let RateBudget {
        duration,
        max_steps,
        fixed_step,
    } = budget;
    let Some(c) = section else {
        return Ok(None);
    };
    let kind = c.kind.as_deref().ok_or_else(|| {
        src.error(
            "control.kind",
            format!("missing: the controller, one of {KINDS}"),
        )
    })?;
    // Which keys each kind uses, beside the limits and the rate.
    let uses: &[&str] = match kind {
        "constant" => &["torque"],
        "schedule" => &["schedule"],
        "speed" => &["target_speed", "kp", "ki", "kw"],
        "brake" => &["kp", "ki", "kw"],
        other => {
            return Err(src.error(
                "control.kind",
                format!("unknown controller `{other}`: expected {KINDS}"),
            ))
        }
    };
    let given = [
        ("torque", c.torque.is_some()),
        ("schedule", c.schedule.is_some()),
        ("target_speed", c.target_speed.is_some()),
        ("kp", c.kp.is_some()),
        ("ki", c.ki.is_some()),
        ("kw", c.kw.is_some()),
    ];
    if let Some((key, _)) = given.iter().find(|(k, set)| *set && !uses.contains(k)) {
        return Err(src.error(
            &format!("control.{key}"),
            format!(
                "not used by `kind = \"{kind}\"` (it takes {})",
                uses.iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    let required = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            src.error(
                &format!("control.{key}"),
                format!("missing: `kind = \"{kind}\"` needs it"),
            )
        })
    };
    let gain = |key: &str, v: Option<f64>, default: f64| {
        let v = v.unwrap_or(default);
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(src.error(
                &format!("control.{key}"),
                format!("must not be negative, got {v}"),
            ))
        }
    };
    let limit = |key: &str, v: Option<f64>| match v {
        None => Ok(None),
        Some(v) if v >= 0.0 => Ok(Some(v)),
        Some(v) => Err(src.error(
            &format!("control.{key}"),
            format!("must not be negative, got {v}"),
        )),
    };
    let max_torque = limit("max_torque", c.max_torque)?;
    let max_power = limit("max_power", c.max_power)?;
    let rate = c.rate.unwrap_or(0.0);
    if !(0.0..=MAX_RATE).contains(&rate) {
        return Err(src.error(
            "control.rate",
            format!("must be in [0, {MAX_RATE:e}] Hz (0 = continuous), got {rate}"),
        ));
    }
    if let Some(step) = fixed_step {
        if rate * step > 1.0 + 1e-9 {
            return Err(src.error(
                "control.rate",
                format!(
                    "{rate} Hz is above the rate of RK4's fixed steps, 1 / integrator.step = {} \
                     Hz: every control instant would cut a step short; lower the rate or the step",
                    1.0 / step
                ),
            ));
        }
    }
    let instants = (rate * duration).floor();
    // RK4: its grid steps, and one more for each instant that cuts one.
    let grid_steps = fixed_step.map_or(0.0, |step| (duration / step).ceil());
    if instants + grid_steps > max_steps as f64 {
        let steps = if fixed_step.is_some() {
            format!(" besides {grid_steps:.0} RK4 steps")
        } else {
            String::new()
        };
        return Err(src.error(
            "control.rate",
            format!(
                "{rate} Hz for {duration} s makes {instants:.0} control instants, each ending a \
                 step{steps}: more than `integrator.max_steps` = {max_steps}; lower the rate or \
                 raise the step budget"
            ),
        ));
    }
    let pi_gains = || -> Result<(f64, f64, f64), ScenarioError> {
        Ok((
            gain("kp", c.kp, DEFAULT_KP)?,
            gain("ki", c.ki, DEFAULT_KI)?,
            gain("kw", c.kw, DEFAULT_KW)?,
        ))
    };
    let kind = match kind {
        "constant" => ControlKind::Constant {
            torque: required("torque", c.torque)?,
        },
        "schedule" => {
            let points: Vec<(f64, f64)> = c
                .schedule
                .as_deref()
                .ok_or_else(|| {
                    src.error(
                        "control.schedule",
                        "missing: `kind = \"schedule\"` needs `[[time, torque], ...]` points",
                    )
                })?
                .iter()
                .map(|&[t, tau]| (t, tau))
                .collect();
            if let Some(i) = points
                .windows(2)
                .position(|w| w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater))
            {
                return Err(src.error(
                    "control.schedule",
                    format!(
                        "times must increase: point {} is at t = {} s, point {} at t = {} s",
                        i,
                        points[i].0,
                        i + 1,
                        points[i + 1].0
                    ),
                ));
            }
            Schedule::new(&points).map_err(|e| src.error("control.schedule", e.reason))?;
            ControlKind::Schedule { points }
        }
        "speed" => {
            let (kp, ki, kw) = pi_gains()?;
            ControlKind::Speed {
                target_speed: required("target_speed", c.target_speed)?,
                kp,
                ki,
                kw,
            }
        }
        _ => {
            let (kp, ki, kw) = pi_gains()?;
            ControlKind::Brake { kp, ki, kw }
        }
    };
    Ok(Some(ControlSettings {
        kind,
        max_torque,
        max_power,
        rate,
    }))
}

#[cfg(test)]
mod tests {
    use super::super::{load, resolve, Loaded, Origin, Override};
    use super::*;

    fn resolved(control: &str, overrides: &[&str]) -> Result<Resolved, ScenarioError> {
        let text = format!("surface = \"plane\"\nduration = 10.0\n\n[control]\n{control}\n");
        let overrides: Vec<Override> = overrides
            .iter()
            .map(|s| Override::parse_set(s).unwrap())
            .collect();
        let (file, sources) = load::parse("c.toml", &text, &overrides)?;
        resolve(&Loaded {
            name: "c".into(),
            file,
            sources,
        })
    }
    use super::super::Resolved;

    #[test]
    fn each_kind_resolves_with_its_defaults() {
        let r = resolved("kind = \"speed\"\ntarget_speed = 2.0\nrate = 50", &[]).unwrap();
        let c = r.control.unwrap();
        assert_eq!(
            c.kind,
            ControlKind::Speed {
                target_speed: 2.0,
                kp: DEFAULT_KP,
                ki: DEFAULT_KI,
                kw: DEFAULT_KW
            }
        );
        assert_eq!((c.max_torque, c.max_power, c.rate), (None, None, 50.0));
        assert_eq!(c.rate(), Rate::Sampled { period: 0.02 });
        let r = resolved("kind = \"constant\"\ntorque = -3\nmax_torque = 2", &[]).unwrap();
        let c = r.control.unwrap();
        assert_eq!(c.kind, ControlKind::Constant { torque: -3.0 });
        assert_eq!(c.limits().apply(-3.0, 0.0), -2.0);
        assert_eq!(c.rate(), Rate::Continuous);
        let r = resolved("kind = \"schedule\"\nschedule = [[0, 1], [2, 5]]", &[]).unwrap();
        let c = r.control.unwrap();
        assert!(matches!(c.controller(), Shipped::Schedule(s) if s.at(1.0) == 3.0));
        let r = resolved("kind = \"brake\"\nkp = 4\nmax_torque = 40", &[]).unwrap();
        assert!(matches!(r.control.unwrap().kind, ControlKind::Brake { kp, .. } if kp == 4.0));
        assert!(resolved("kind = \"brake\"", &[]).unwrap().control.is_some());
    }

    /// RK4 drives the motor too, at any rate up to its own step rate.
    #[test]
    fn rk4_takes_a_controller() {
        for (rate, overrides) in [
            ("0", &["integrator.method=rk4"][..]),
            ("1000", &["integrator.method=rk4"]),
            ("7", &["integrator.method=rk4", "integrator.step=0.01"]),
        ] {
            let r = resolved(
                &format!("kind = \"speed\"\ntarget_speed = 2.0\nrate = {rate}"),
                overrides,
            )
            .unwrap();
            assert_eq!(r.control.unwrap().rate, rate.parse::<f64>().unwrap());
        }
    }

    #[test]
    fn gains_are_overridable_keys() {
        let r = resolved(
            "kind = \"speed\"\ntarget_speed = 2.0",
            &["control.kp=7.5", "control.target_speed=1"],
        )
        .unwrap();
        assert!(matches!(
            r.control.unwrap().kind,
            ControlKind::Speed { kp, target_speed, .. } if kp == 7.5 && target_speed == 1.0
        ));
    }

    /// Every bad `[control]` is an error naming its key (and the line it is on).
    #[test]
    fn bad_values_name_their_key() {
        let cases: &[(&str, &[&str], &str, &str)] = &[
            ("target_speed = 2", &[], "control.kind", "missing"),
            (
                "kind = \"warp\"",
                &[],
                "control.kind",
                "unknown controller `warp`",
            ),
            ("kind = \"speed\"", &[], "control.target_speed", "missing"),
            ("kind = \"constant\"", &[], "control.torque", "missing"),
            ("kind = \"schedule\"", &[], "control.schedule", "missing"),
            (
                "kind = \"constant\"\ntorque = 1\nkp = 3",
                &[],
                "control.kp",
                "not used by `kind = \"constant\"`",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\ntorque = 3",
                &[],
                "control.torque",
                "not used",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nmax_torque = -1",
                &[],
                "control.max_torque",
                "must not be negative",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nmax_power = -5",
                &[],
                "control.max_power",
                "must not be negative",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nki = -1",
                &[],
                "control.ki",
                "must not be negative",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nrate = -1",
                &[],
                "control.rate",
                "must be in [0",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nrate = 1e7",
                &[],
                "control.rate",
                "must be in [0",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nrate = 1000",
                &["integrator.max_steps=5000"],
                "control.rate",
                "more than `integrator.max_steps` = 5000",
            ),
            (
                "kind = \"schedule\"\nschedule = [[0, 1], [2, 5], [2, 6]]",
                &[],
                "control.schedule",
                "times must increase: point 1 is at t = 2 s, point 2 at t = 2 s",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nrate = 2000",
                &["integrator.method=rk4"],
                "control.rate",
                "above the rate of RK4's fixed steps, 1 / integrator.step = 1000 Hz",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1\nrate = 100",
                &["integrator.method=rk4", "integrator.max_steps=10500"],
                "control.rate",
                "1000 control instants, each ending a step besides 10000 RK4 steps",
            ),
            (
                "kind = \"speed\"\ntarget_speed = 1",
                &["control.kind=constant"],
                "control.kind",
                "",
            ),
        ];
        for (i, &(control, overrides, key, message)) in cases.iter().enumerate() {
            let err = match resolved(control, overrides) {
                Ok(_) => panic!("case {i}: {control:?} resolved"),
                Err(e) => e,
            };
            // The last case: `kind = "constant"` without `torque` but with `target_speed`.
            let key = if i == cases.len() - 1 {
                "control.target_speed"
            } else {
                key
            };
            assert_eq!(err.key.as_deref(), Some(key), "case {i}: {err}");
            assert!(err.message.contains(message), "case {i}: {err}");
            // A key that is set is named with its line (a missing one has none).
            if overrides.is_empty() && message != "missing" {
                assert!(
                    matches!(err.origin, Origin::File { line: Some(_), .. }),
                    "case {i}: {err:?} has no line"
                );
            }
        }
    }

    #[test]
    fn unknown_and_ill_typed_keys_are_refused_by_name() {
        let err = resolved("kind = \"speed\"\ntarget_speed = 1\nk_p = 3", &[]).unwrap_err();
        assert!(err.to_string().contains("k_p"), "{err}");
        let err = resolved("kind = \"speed\"\ntarget_speed = \"fast\"", &[]).unwrap_err();
        assert!(err.to_string().contains("target_speed"), "{err}");
        let err = resolved("kind = \"schedule\"\nschedule = [[0, 1, 2]]", &[]).unwrap_err();
        assert!(err.to_string().contains("control.schedule"), "{err}");
        let err = resolved("kind = \"speed\"\ntarget_speed = nan", &[]).unwrap_err();
        assert_eq!(err.key.as_deref(), Some("control.target_speed"), "{err}");
        let err = resolved("kind = \"speed\"\ntarget_speed = 1", &["control.gain=3"]).unwrap_err();
        assert_eq!(err.key.as_deref(), Some("control.gain"), "{err}");
    }
}
