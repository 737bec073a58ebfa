//! Plots of a run, in the style of the paper's Fig. 5–10, each written as PNG and SVG.
//!
//! - `trajectory_3d`: isometric view of the trajectories of the centre `r_s`, the contact
//!   point `r_w` and the lateral points A, B = `r_s ± r C_siᵀ e2` over a shaded mesh of the
//!   surface (Fig. 5/8);
//! - `side_view`: heights against x and against the distance travelled (Fig. 6/9);
//! - `attitude`: 3-1-2 Euler angles α β γ, the pendulum's swing angle, `ω_s` and `θ̇` against
//!   time (Fig. 7/10);
//! - `energy`: total, harvested and dissipated energy (with a motor acting, also its work and
//!   the balance `E + dissipated − wind work − motor work`), and the centre's speed, against time;
//! - `contact`: normal force N and the friction coefficient μ_req the no-slip contact needs.
//!
//! Text is drawn with a DejaVu Sans subset compiled into the binary, so rendering needs no
//! system font library. Every file is rendered in memory and then written atomically with
//! [`crate::output::write_atomic`]: a reader sees a whole plot or none.
//! Odd input — no samples, one sample, NaN values, a zero extent — gives plots that say so
//! (empty axes, broken lines), never a panic.

mod camera;
pub mod map;
mod raster;
mod scene;
mod series;
mod side;
pub(crate) mod style;

pub(crate) use scene::extent;
pub(crate) use style::{ensure_font, FONT};

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

/// One sampled instant of a run, in SI units except where the name says degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotSample {
    /// Time (s).
    pub t: f64,
    /// Centre of the sphere `r_s` in F_i (m).
    pub r_s: [f64; 3],
    /// Contact point `r_w` on the surface in F_i (m).
    pub r_w: [f64; 3],
    /// Lateral point A = `r_s + r C_siᵀ e2` (m).
    pub a: [f64; 3],
    /// Lateral point B = `r_s − r C_siᵀ e2` (m).
    pub b: [f64; 3],
    /// 3-1-2 Euler angles of `C_si = C2(α) C1(β) C3(γ)` (deg): α pitch, β roll, γ yaw.
    pub euler_deg: [f64; 3],
    /// Pendulum swing angle from its downright vertical, unwrapped (deg).
    pub swing_deg: f64,
    /// Hinge angle `θ = 2 atan2(ε2, η)` (deg).
    pub hinge_deg: f64,
    /// Angular velocity of the sphere `ω_s` in F_s (rad/s).
    pub omega_s: [f64; 3],
    /// Hinge rate `θ̇` (rad/s).
    pub theta_dot: f64,
    /// Speed of the centre |ṙ_s| (m/s).
    pub speed: f64,
    /// Total mechanical energy E (J).
    pub energy: f64,
    /// Energy harvested by the generator so far (J).
    pub harvested: f64,
    /// Energy dissipated so far (J).
    pub dissipated: f64,
    /// Work done by the wind so far (J).
    pub wind_work: f64,
    /// Work done by the hinge motor so far, `∫ τ_m θ̇ dt` (J); 0 throughout without a motor.
    pub motor_work: f64,
    /// Normal contact force N (N).
    pub normal_force: f64,
    /// Friction coefficient the no-slip contact force needs, |f_t| / N (–).
    pub mu_req: f64,
}

/// What the plots are made of.
pub struct PlotInput<'a> {
    /// Figure title prefix, typically the scenario name.
    pub title: &'a str,
    pub samples: &'a [PlotSample],
    /// Surface height z at (x, y), `None` where the surface is undefined there (the mesh then
    /// has a hole).
    pub height: &'a dyn Fn(f64, f64) -> Option<f64>,
    /// `[x0, x1, y0, y1]` of the mesh; default: the trajectories' bounding box plus a margin.
    pub extent: Option<[f64; 4]>,
}

impl std::fmt::Debug for PlotInput<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlotInput")
            .field("title", &self.title)
            .field("samples", &self.samples.len())
            .field("extent", &self.extent)
            .finish_non_exhaustive()
    }
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot render plot `{plot}`: {message}")]
    Render { plot: String, message: String },
    #[error("the embedded plot font could not be loaded")]
    Font,
}

/// The plots `write_plots` writes, by file stem, in order.
pub const PLOT_NAMES: [&str; 5] = [
    "trajectory_3d",
    "side_view",
    "attitude",
    "energy",
    "contact",
];

/// Writes every plot as `<dir>/<name>.png` and `<dir>/<name>.svg` (names in [`PLOT_NAMES`]),
/// creating `dir` if needed, and returns the paths written. Stops at the first error; the
/// files written before it are whole.
pub fn write_plots(dir: &Path, input: &PlotInput) -> Result<Vec<PathBuf>, PlotError> {
    style::ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(2 * PLOT_NAMES.len());
    let scene = scene::Scene::new(input);
    write_figure(dir, "trajectory_3d", &scene, &mut written)?;
    write_figure(dir, "side_view", &side::side_view(input), &mut written)?;
    write_figure(dir, "attitude", &series::attitude(input), &mut written)?;
    write_figure(dir, "energy", &series::energy(input), &mut written)?;
    write_figure(dir, "contact", &series::contact(input), &mut written)?;
    Ok(written)
}

/// A figure drawable on any plotters backend, so PNG and SVG come from one drawing code.
pub(crate) trait Figure {
    /// Canvas size in pixels (PNG) or user units (SVG).
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// plotters' drawing errors as text; the backend's error type differs per backend.
pub(crate) fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

pub(crate) fn write_figure<F: Figure>(
    dir: &Path,
    name: &str,
    fig: &F,
    written: &mut Vec<PathBuf>,
) -> Result<(), PlotError> {
    let render = |message| PlotError::Render {
        plot: name.to_owned(),
        message,
    };
    let png = render_png(fig).map_err(render)?;
    let path = dir.join(format!("{name}.png"));
    write_atomic(&path, &png)?;
    written.push(path);
    let svg = render_svg(fig).map_err(render)?;
    let path = dir.join(format!("{name}.svg"));
    write_atomic(&path, svg.as_bytes())?;
    written.push(path);
    Ok(())
}

fn render_png<F: Figure>(fig: &F) -> Result<Vec<u8>, String> {
    let (w, h) = fig.size();
    let ss = raster::SS as usize;
    let mut big = vec![0u8; w as usize * h as usize * 3 * ss * ss];
    {
        let root = raster::Raster::new(&mut big, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let rgb = raster::downsample(&big, (w, h));
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

fn render_svg<F: Figure>(fig: &F) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Writes `bytes` whole or not at all, through the crate's shared atomic writer.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    crate::output::write_atomic(path, |w| w.write_all(bytes)).map_err(|e| PlotError::Io {
        path: e.path,
        source: e.source,
    })
}

#[cfg(test)]
mod tests;
