//! `replay.html`: a self-contained 3D replay of one run (or several on one terrain), and
//! frames of the same scene rendered in Rust for a video.
//!
//! The page is one file that opens offline from disk: its HTML, CSS and JavaScript come from
//! `assets/replay/` (compiled in with `include_str!`), and the run's data is embedded in it as
//! JSON with base64 little-endian `Float32Array`s — the samples (thinned to at most
//! [`MAX_SAMPLES`] per run) and a grid of terrain heights sampled through the run's
//! [`Surface`](tumbleweed_runtime::Surface) by the caller's height function. The scene is
//! drawn with WebGL written directly (no library): the terrain mesh, the sphere, its central
//! rod, annulus, pendulum rod and payload at their true geometry (SPEC §6), the contact point,
//! the lateral points A and B, tracks and a wind arrow.

mod data;
mod page;
mod pose;
mod raster;
pub mod serve;
pub mod video;

pub use data::{Geometry, ReplaySample, Terrain, MAX_SAMPLES};
pub use page::page;
pub use pose::Pose;

/// One run of a replay: its samples, the rover's geometry and the wind.
#[derive(Debug, Clone)]
pub struct ReplayRun {
    /// What the page calls the run (the scenario's name, or the run folder's).
    pub name: String,
    pub samples: Vec<ReplaySample>,
    pub geometry: Geometry,
    /// Wind velocity (m/s, F_i).
    pub wind: [f64; 3],
}

/// What a replay shows: runs over one terrain.
#[derive(Debug, Clone, Copy)]
pub struct ReplayInput<'a> {
    /// The page's title.
    pub title: &'a str,
    /// One or more runs; the first one is followed by the camera and read out at start.
    pub runs: &'a [ReplayRun],
    /// The terrain's heights, from [`sample_terrain`].
    pub terrain: &'a Terrain,
}

/// The terrain under `runs`: `height` (surface height z at (x, y), `None` where there is
/// none — the mesh has a hole there) sampled over `extent`, or by default over the tracks'
/// box with a margin (the rule the 3D plot uses, so both show the same ground).
pub fn sample_terrain(
    runs: &[ReplayRun],
    height: &dyn Fn(f64, f64) -> Option<f64>,
    extent: Option<[f64; 4]>,
) -> Terrain {
    let xy = runs
        .iter()
        .flat_map(|run| run.samples.iter())
        .flat_map(|s| [s.r_s, s.r_w])
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .map(|p| (p[0], p[1]));
    Terrain::sample(height, crate::plot::extent(extent, xy))
}
