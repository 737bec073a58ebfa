//! The data a replay page embeds: samples as interleaved `f32` columns, the terrain as a
//! height grid, the rover's geometry; all serialized to JSON with the arrays as base64.

use crate::output::Sample;
use serde::Serialize;
use tumbleweed_runtime::kinematics::dcm;
use tumbleweed_runtime::nalgebra::{Vector3, Vector4};

/// Samples per run at most; longer runs are thinned evenly (the last sample is kept), which
/// keeps a page under 3 MiB for any run length.
pub const MAX_SAMPLES: usize = 20_000;
/// Grid nodes along the longer side of the terrain mesh: at most, at least, and the cell
/// size aimed for (m) in between.
const GRID_MAX: usize = 400;
const GRID_MIN: usize = 64;
const GRID_CELL: f64 = 0.4;

/// The fields of one sample the page needs, in SI units except where the name says degrees.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReplaySample {
    pub t: f64,
    pub r_s: [f64; 3],
    pub r_w: [f64; 3],
    /// `q_si = (ε1, ε2, ε3, η)`.
    pub q_si: [f64; 4],
    /// `q̂_ps = (ε2, η)`.
    pub q_ps: [f64; 2],
    /// `ω_s` (rad/s, F_s).
    pub omega_s: [f64; 3],
    pub speed: f64,
    /// Roll β of the 3-1-2 Euler angles (deg).
    pub roll_deg: f64,
    /// Swing angle from the downright vertical (deg).
    pub swing_deg: f64,
    pub normal_force: f64,
    pub mu_req: f64,
    pub harvested: f64,
}

impl From<&Sample> for ReplaySample {
    fn from(s: &Sample) -> Self {
        ReplaySample {
            t: s.t,
            r_s: s.r_s,
            r_w: s.r_w,
            q_si: s.q_si,
            q_ps: s.q_ps,
            omega_s: s.omega_s,
            speed: s.speed,
            roll_deg: s.euler_deg[1],
            swing_deg: s.swing_deg,
            normal_force: s.normal_force,
            mu_req: s.mu_req,
            harvested: s.harvested,
        }
    }
}

impl ReplaySample {
    /// Velocity of the centre, `ṙ_s = −r n× C_siᵀ ω_s` with `r n = r_s − r_w` (SPEC §3):
    /// the page interpolates positions by cubic Hermite from it.
    pub fn r_s_dot(&self) -> [f64; 3] {
        let q = Vector4::from(self.q_si);
        let omega_i = dcm(&q).transpose() * Vector3::from(self.omega_s);
        let rn = Vector3::from(self.r_s) - Vector3::from(self.r_w);
        let v = omega_i.cross(&rn);
        [v.x, v.y, v.z]
    }
}

/// The lengths the page draws the rover with (SPEC §6, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Geometry {
    /// Sphere radius `r`.
    pub r: f64,
    /// Central rod length `ℓ_CR` and width `w_CR` (along and across s2).
    pub l_cr: f64,
    pub w_cr: f64,
    /// Pendulum rod length `ℓ_PR` and width `w_PR` (from the hinge along −p3).
    pub l_pr: f64,
    pub w_pr: f64,
    /// Payload height `h_P` (centred at the rod's end).
    pub h_p: f64,
    /// Annulus width `w_SA` (a band about the s1-s3 great circle); not drawn when `m_sa = 0`.
    pub w_sa: f64,
    pub m_sa: f64,
}

impl From<&tumbleweed_runtime::Components<f64>> for Geometry {
    fn from(c: &tumbleweed_runtime::Components<f64>) -> Self {
        Geometry {
            r: c.r,
            l_cr: c.l_cr,
            w_cr: c.w_cr,
            l_pr: c.l_pr,
            w_pr: c.w_pr,
            h_p: c.h_p,
            w_sa: c.w_sa,
            m_sa: c.m_sa,
        }
    }
}

/// The columns of a run's `data` array, per sample, in order (the page reads them by name).
pub(crate) const FIELDS: &[&str] = &[
    "t",
    "rs_x",
    "rs_y",
    "rs_z",
    "vs_x",
    "vs_y",
    "vs_z",
    "rw_x",
    "rw_y",
    "rw_z",
    "q_e1",
    "q_e2",
    "q_e3",
    "q_eta",
    "qps_e2",
    "qps_eta",
    "speed",
    "roll_deg",
    "swing_deg",
    "normal_force",
    "mu_req",
    "harvested",
];

fn row(s: &ReplaySample) -> [f64; 22] {
    let v = s.r_s_dot();
    [
        s.t,
        s.r_s[0],
        s.r_s[1],
        s.r_s[2],
        v[0],
        v[1],
        v[2],
        s.r_w[0],
        s.r_w[1],
        s.r_w[2],
        s.q_si[0],
        s.q_si[1],
        s.q_si[2],
        s.q_si[3],
        s.q_ps[0],
        s.q_ps[1],
        s.speed,
        s.roll_deg,
        s.swing_deg,
        s.normal_force,
        s.mu_req,
        s.harvested,
    ]
}

/// Every `k`-th sample so that at most `max` remain, always with the last one.
pub(crate) fn thin(samples: &[ReplaySample], max: usize) -> Vec<ReplaySample> {
    if samples.len() <= max {
        return samples.to_vec();
    }
    let k = samples.len().div_ceil(max - 1);
    let mut out: Vec<ReplaySample> = samples.iter().step_by(k).copied().collect();
    if let (Some(last), Some(kept)) = (samples.last(), out.last()) {
        if last.t != kept.t {
            out.push(*last);
        }
    }
    out
}

/// The terrain as a grid of heights over `[x0, x1] × [y0, y1]`, `nx × ny` nodes, row-major
/// in x; NaN where the surface has no height.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    pub extent: [f64; 4],
    pub nx: usize,
    pub ny: usize,
    pub z: Vec<f32>,
}

impl Terrain {
    /// Samples `height` over `extent`, with about `GRID_CELL` m cells along the longer side
    /// (between `GRID_MIN` and `GRID_MAX` nodes).
    pub fn sample(height: &dyn Fn(f64, f64) -> Option<f64>, extent: [f64; 4]) -> Terrain {
        let [x0, x1, y0, y1] = extent;
        let long = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
        let n_long = ((long / GRID_CELL).ceil() as usize + 1).clamp(GRID_MIN, GRID_MAX);
        let cell = long / (n_long - 1) as f64;
        let nodes = |span: f64| ((span / cell).round() as usize + 1).clamp(2, GRID_MAX);
        let (nx, ny) = (nodes(x1 - x0), nodes(y1 - y0));
        let mut z = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            let y = y0 + (y1 - y0) * j as f64 / (ny - 1) as f64;
            for i in 0..nx {
                let x = x0 + (x1 - x0) * i as f64 / (nx - 1) as f64;
                z.push(height(x, y).filter(|z| z.is_finite()).unwrap_or(f64::NAN) as f32);
            }
        }
        Terrain { extent, nx, ny, z }
    }
}

/// Standard base64 (RFC 4648, with padding).
pub(crate) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (k, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if k <= chunk.len() {
                out.push(A[(n >> shift) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// `f32` little-endian bytes of `values`, base64.
pub(crate) fn f32_base64(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect();
    base64(&bytes)
}

/// The JSON the page reads (`<script id="replay-data" type="application/json">`).
#[derive(Debug, Serialize)]
pub(crate) struct PageData<'a> {
    pub title: &'a str,
    pub generator: String,
    pub terrain: TerrainJson,
    pub runs: Vec<RunJson<'a>>,
}

#[derive(Debug, Serialize)]
pub(crate) struct TerrainJson {
    pub extent: [f64; 4],
    pub nx: usize,
    pub ny: usize,
    /// `nx · ny` f32 heights, base64; NaN = no surface.
    pub z: String,
}

#[derive(Debug, Serialize)]
pub(crate) struct RunJson<'a> {
    pub name: &'a str,
    pub geometry: Geometry,
    pub wind: [f64; 3],
    pub fields: &'static [&'static str],
    /// Samples in the run (before thinning) and in `data`.
    pub samples_total: usize,
    pub n: usize,
    /// `n · fields.len()` f32 values, sample-major, base64.
    pub data: String,
}

impl<'a> RunJson<'a> {
    pub fn new(run: &'a super::ReplayRun) -> RunJson<'a> {
        let kept = thin(&run.samples, MAX_SAMPLES);
        RunJson {
            name: &run.name,
            geometry: run.geometry,
            wind: run.wind,
            fields: FIELDS,
            samples_total: run.samples.len(),
            n: kept.len(),
            data: f32_base64(kept.iter().flat_map(row)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
    }

    #[test]
    fn thinning_keeps_the_ends_and_the_bound() {
        let samples: Vec<ReplaySample> = (0..100_001)
            .map(|i| ReplaySample {
                t: i as f64 * 0.001,
                ..Default::default()
            })
            .collect();
        let kept = thin(&samples, MAX_SAMPLES);
        assert!(kept.len() <= MAX_SAMPLES, "{}", kept.len());
        assert_eq!(kept[0].t, 0.0);
        assert_eq!(kept.last().unwrap().t, samples.last().unwrap().t);
        assert!(kept.windows(2).all(|w| w[1].t > w[0].t));
        assert_eq!(thin(&samples[..10], MAX_SAMPLES).len(), 10);
    }

    #[test]
    fn centre_velocity_is_rolling_without_slip() {
        // Identity attitude, rolling about s2 = e2 at 7 rad/s on flat ground (r = 1):
        // ṙ_s = ω × (r_s − r_w) = 7 e2 × e3 = 7 e1.
        let s = ReplaySample {
            r_s: [0.0, 0.0, 1.0],
            q_si: [0.0, 0.0, 0.0, 1.0],
            omega_s: [0.0, 7.0, 0.0],
            ..Default::default()
        };
        let v = s.r_s_dot();
        assert!((v[0] - 7.0).abs() < 1e-12 && v[1].abs() < 1e-12 && v[2].abs() < 1e-12);
        // Yawed by 90° about e3 (q = (0, 0, sin 45°, cos 45°)): the same body rate turns the
        // sphere about C_siᵀ e2.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let s = ReplaySample {
            q_si: [0.0, 0.0, h, h],
            ..s
        };
        let axis = dcm(&Vector4::from(s.q_si)).transpose() * Vector3::y();
        let want = (axis * 7.0).cross(&Vector3::z());
        let v = s.r_s_dot();
        for k in 0..3 {
            assert!((v[k] - want[k]).abs() < 1e-12, "{v:?} vs {want:?}");
        }
    }

    #[test]
    fn terrain_grid_spans_the_extent_and_marks_holes() {
        let t = Terrain::sample(
            &|x, y| (x >= 0.0).then_some(x + 2.0 * y),
            [-10.0, 10.0, 0.0, 5.0],
        );
        assert_eq!(t.z.len(), t.nx * t.ny);
        assert!(t.nx > t.ny && t.nx <= GRID_MAX && t.nx >= GRID_MIN);
        assert!(t.z[0].is_nan(), "x = -10 has no surface");
        let last = *t.z.last().unwrap();
        assert!((last - 20.0).abs() < 1e-4, "{last}");
    }
}
