//! `summary.json`: what was run (every parameter actually used) and what came out.

use crate::output::Sample;
use crate::run::{Ending, RunResult};
use crate::scenario::Resolved;
use serde_json::{json, Value};
use tumbleweed_runtime::nalgebra::{Matrix3, Vector3};

/// The terrain of a run, as the summary reports it.
#[derive(Debug, Clone)]
pub struct SurfaceInfo {
    /// The scenario's `surface.source`.
    pub source: String,
    /// The surface's name in its `.surf` file.
    pub name: String,
    /// `compiled` (a built-in, generated code) or `interpreted` (a `.surf` file read now).
    pub evaluation: &'static str,
    /// Every parameter's value as used.
    pub params: Vec<(String, f64)>,
}

fn vec3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn mat3(m: &Matrix3<f64>) -> Value {
    json!([
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]]
    ])
}

/// A finite number, or null (JSON has no NaN or infinity).
fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The summary of a run.
pub fn summary(scenario: &Resolved, surface: &SurfaceInfo, result: &RunResult) -> Value {
    let c = &scenario.components;
    let p = scenario.rover.params();
    let env = &scenario.environment;
    let init = &scenario.initial;
    let samples = &result.samples;
    let fold = |f: fn(&Sample) -> f64, pick: fn(f64, f64) -> f64, start: f64| {
        samples.iter().map(f).fold(start, pick)
    };
    let distance: f64 = samples
        .windows(2)
        .map(|w| {
            let d: Vec<f64> = (0..3).map(|i| w[1].r_s[i] - w[0].r_s[i]).collect();
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .sum();
    let (finish, time_to_rest, error) = match &result.ending {
        Ending::ReachedEnd => ("reached_end", Value::Null, Value::Null),
        Ending::AtRest { t } => ("at_rest", json!(t), Value::Null),
        Ending::LeftRegion { .. } => ("left_region", Value::Null, Value::Null),
        Ending::LeftTerrain { .. } => ("left_terrain", Value::Null, Value::Null),
        Ending::Failed { message, .. } => ("failed", Value::Null, json!(message)),
    };
    let last = samples.last();
    let final_state = result.final_state.map(|(t, s)| {
        json!({
            "t": t,
            "r_s": vec3(&s.r_s()), "r_w": vec3(&s.r_w()),
            "q_si": [s.q_si()[0], s.q_si()[1], s.q_si()[2], s.q_si()[3]],
            "q_ps": [s.q_ps()[0], s.q_ps()[1]],
            "omega_s": vec3(&s.omega_s()), "theta_dot": s.theta_dot(),
        })
    });
    let params: serde_json::Map<String, Value> = surface
        .params
        .iter()
        .map(|(k, v)| (k.clone(), json!(v)))
        .collect();
    let e0 = result.initial_energy;
    json!({
        "scenario": scenario.name,
        "parameters": {
            "surface": {
                "source": surface.source, "name": surface.name,
                "evaluation": surface.evaluation, "params": params,
            },
            "duration": scenario.duration,
            "components": {
                "m_is": c.m_is, "m_cr": c.m_cr, "m_sa": c.m_sa, "m_pr": c.m_pr, "m_pa": c.m_pa,
                "l_pr": c.l_pr, "l_cr": c.l_cr, "w_pr": c.w_pr, "w_cr": c.w_cr, "w_sa": c.w_sa,
                "h_p": c.h_p, "r": c.r, "b_r": c.b_r, "b_s": c.b_s, "b_p": c.b_p,
            },
            "rover": {
                "r": p.r, "m_s": p.m_s, "m_p": p.m_p, "c_p": vec3(&p.c_p),
                "j_s": mat3(&p.j_s), "j_p": mat3(&p.j_p),
                "b_r": p.b_r, "b_s": p.b_s, "b_p": p.b_p,
            },
            "environment": {
                "g": env.g, "wind": vec3(&env.wind), "air_density": env.air_density,
                "drag_coefficient": env.drag_coefficient, "frontal_area": env.frontal_area,
            },
            "initial": {
                "contact_xy": [init.x, init.y], "q_si": [init.q_si[0], init.q_si[1], init.q_si[2], init.q_si[3]],
                "theta": scenario.theta, "omega_s": vec3(&init.omega_s), "theta_dot": init.theta_dot,
            },
            "integrator": scenario.integrator,
            "stop": scenario.stop,
        },
        "finish": finish,
        "error": error,
        "final_state": final_state,
        "samples": samples.len(),
        "distance": distance,
        "time_to_rest": time_to_rest,
        "max_abs_roll_deg": num(fold(|s| s.euler_deg[1].abs(), f64::max, 0.0)),
        "swing_range_deg": [num(fold(|s| s.swing_deg, f64::min, f64::INFINITY)), num(fold(|s| s.swing_deg, f64::max, f64::NEG_INFINITY))],
        "harvested_energy": last.map(|l| l.harvested),
        "dissipated_energy": last.map(|l| l.dissipated),
        "wind_work": last.map(|l| l.wind_work),
        "initial_energy": num(e0),
        "min_normal_force": num(fold(|s| s.normal_force, f64::min, f64::INFINITY)),
        "max_mu_req": num(fold(|s| s.mu_req, f64::max, 0.0)),
        "max_constraint_residuals": {
            "quaternion_norm": result.residuals.quaternion,
            "surface_f": result.residuals.surface,
            "centre_offset": result.residuals.offset,
        },
        "energy_balance_residual": {
            "absolute_j": num(result.energy_balance_residual),
            "relative": num(result.energy_balance_residual / e0.abs().max(f64::MIN_POSITIVE)),
        },
        "steps": result.stats,
        "wall_time_s": result.wall_time_s,
    })
}
