//! `trajectory.csv`: one row per sample; the columns are documented in the README.

use std::io::Write;

/// One sampled instant of a run, with the diagnostics a reader wants next to the state.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Sphere centre `r_s` (m, F_i).
    pub r_s: [f64; 3],
    /// Contact point `r_w` (m, F_i).
    pub r_w: [f64; 3],
    /// Sphere attitude `q_si = (ε1, ε2, ε3, η)`.
    pub q_si: [f64; 4],
    /// Pendulum attitude relative to the sphere `q̂_ps = (ε2, η)`.
    pub q_ps: [f64; 2],
    /// Sphere angular velocity `ω_s` (rad/s, F_s).
    pub omega_s: [f64; 3],
    /// Hinge rate `θ̇` (rad/s).
    pub theta_dot: f64,
    /// 3-1-2 Euler angles α (pitch), β (roll), γ (yaw) of `C_si` (deg).
    pub euler_deg: [f64; 3],
    /// Pendulum swing angle from its downright vertical (deg, unwrapped).
    pub swing_deg: f64,
    /// Hinge angle `θ = 2 atan2(ε2, η)` (deg, unwrapped).
    pub hinge_deg: f64,
    /// Speed of the centre `‖ṙ_s‖` (m/s).
    pub speed: f64,
    /// Total mechanical energy `E` (J).
    pub energy: f64,
    /// Energy harvested by the pendulum generator, `∫ b_p θ̇² dt` (J).
    pub harvested: f64,
    /// Energy dissipated by all dampers, generator included (J).
    pub dissipated: f64,
    /// Work done by the wind, `∫ f_w·ṙ_s dt` (J).
    pub wind_work: f64,
    /// Hinge motor torque `τ_m` acting at the sample (N·m; 0 without `[control]`).
    pub motor_torque: f64,
    /// Work of the hinge motor so far, `∫ τ_m θ̇ dt` (J).
    pub motor_work: f64,
    /// Normal contact force `N` (N).
    pub normal_force: f64,
    /// Friction coefficient rolling without slip needs, `μ_req`.
    pub mu_req: f64,
    /// Lateral point A `= r_s + r C_siᵀ e2` (m, F_i).
    pub a: [f64; 3],
    /// Lateral point B `= r_s − r C_siᵀ e2` (m, F_i).
    pub b: [f64; 3],
}

/// The CSV header, in column order (README "Output columns" documents each).
pub const COLUMNS: &[&str] = &[
    "t",
    "rs_x",
    "rs_y",
    "rs_z",
    "rw_x",
    "rw_y",
    "rw_z",
    "qsi_e1",
    "qsi_e2",
    "qsi_e3",
    "qsi_eta",
    "qps_e2",
    "qps_eta",
    "ws_1",
    "ws_2",
    "ws_3",
    "theta_dot",
    "alpha_deg",
    "beta_deg",
    "gamma_deg",
    "swing_deg",
    "hinge_deg",
    "speed",
    "energy",
    "harvested",
    "dissipated",
    "wind_work",
    "motor_torque",
    "motor_work",
    "normal_force",
    "mu_req",
    "a_x",
    "a_y",
    "a_z",
    "b_x",
    "b_y",
    "b_z",
];

impl Sample {
    /// The row's values in [`COLUMNS`] order.
    pub fn values(&self) -> [f64; 37] {
        let s = self;
        [
            s.t,
            s.r_s[0],
            s.r_s[1],
            s.r_s[2],
            s.r_w[0],
            s.r_w[1],
            s.r_w[2],
            s.q_si[0],
            s.q_si[1],
            s.q_si[2],
            s.q_si[3],
            s.q_ps[0],
            s.q_ps[1],
            s.omega_s[0],
            s.omega_s[1],
            s.omega_s[2],
            s.theta_dot,
            s.euler_deg[0],
            s.euler_deg[1],
            s.euler_deg[2],
            s.swing_deg,
            s.hinge_deg,
            s.speed,
            s.energy,
            s.harvested,
            s.dissipated,
            s.wind_work,
            s.motor_torque,
            s.motor_work,
            s.normal_force,
            s.mu_req,
            s.a[0],
            s.a[1],
            s.a[2],
            s.b[0],
            s.b[1],
            s.b[2],
        ]
    }
}

/// Writes the header and one row per sample. Numbers are written with enough digits to
/// round-trip (`{:e}` would too, but this stays readable in a spreadsheet).
pub fn write_csv(out: &mut dyn Write, samples: &[Sample]) -> std::io::Result<()> {
    writeln!(out, "{}", COLUMNS.join(","))?;
    for s in samples {
        let mut first = true;
        for v in s.values() {
            if !first {
                out.write_all(b",")?;
            }
            first = false;
            // No "-0": a zero is a zero.
            write!(out, "{}", super::unsigned_zero(v))?;
        }
        out.write_all(b"\n")?;
    }
    Ok(())
}

impl From<&Sample> for crate::plot::PlotSample {
    fn from(s: &Sample) -> Self {
        crate::plot::PlotSample {
            t: s.t,
            r_s: s.r_s,
            r_w: s.r_w,
            a: s.a,
            b: s.b,
            euler_deg: s.euler_deg,
            swing_deg: s.swing_deg,
            hinge_deg: s.hinge_deg,
            omega_s: s.omega_s,
            theta_dot: s.theta_dot,
            speed: s.speed,
            energy: s.energy,
            harvested: s.harvested,
            dissipated: s.dissipated,
            wind_work: s.wind_work,
            motor_work: s.motor_work,
            normal_force: s.normal_force,
            mu_req: s.mu_req,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_rows_have_the_same_width_and_round_trip() {
        assert_eq!(COLUMNS.len(), Sample::default().values().len());
        let s = Sample {
            t: 0.1,
            energy: -1234.5678901234567,
            mu_req: 1e-17,
            ..Sample::default()
        };
        let mut buf = Vec::new();
        write_csv(&mut buf, &[s, s]).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let row: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(row.len(), COLUMNS.len());
        assert_eq!(row.as_slice(), &s.values());
    }
}
