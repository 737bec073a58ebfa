//! Isometric 3D view of the trajectories over a shaded mesh of the surface (Fig. 5/8).
//!
//! The surface is sampled on a `MESH_N × MESH_N` grid over the extent; each grid cell is a
//! quad shaded by its height (colour map) times a Lambert term of its normal against a light
//! from the upper left, and quads are painted far to near (painter's algorithm), outlined so
//! the mesh reads as in the paper's MATLAB figures. Heights are drawn with a vertical
//! exaggeration when the terrain is flat compared with its extent (stated on the z axis).
//! Trajectory points hidden by the surface (tested by marching a ray towards the eye over
//! the height grid) are drawn faint and dashed: hidden-line style.

use nalgebra::Vector3;
use plotters::prelude::*;

use super::camera::{Camera, HeightGrid};
use super::style::{self, Range};
use super::{PlotInput, PlotSample};

mod draw;
mod geometry;

use geometry::{box_geometry, height_colour, mesh_quads, track_runs};

/// Grid cells per side of the mesh.
const MESH_N: usize = 60;
/// Canvas width, its height range, and the legend column at its right.
const WIDTH: u32 = 1400;
const MIN_H: u32 = 720;
const MAX_H: u32 = 1100;
const LEGEND_W: u32 = 270;
/// Target of displayed height span over horizontal span: flat terrains are exaggerated up to
/// this, which keeps a crater bowl legible yet shallow enough for the view to see its bottom.
const TARGET_RATIO: f64 = 0.18;
/// Trajectory points closer than this (pixels) to the previous drawn one are skipped.
const MIN_SCREEN_STEP: f64 = 3.5;

pub(crate) struct Scene {
    title: String,
    size: (u32, u32),
    quads: Vec<Quad>,
    tracks: Vec<Track>,
    axes: Vec<AxisGeom>,
    /// Far walls and floor of the box, drawn as light panels with grid lines.
    walls: Vec<Vec<(f64, f64)>>,
    grid_lines: Vec<[(f64, f64); 2]>,
    markers: Vec<Marker>,
    z_range: Range,
    note: Option<String>,
}

struct Quad {
    pts: [(f64, f64); 4],
    fill: RGBColor,
    edge: RGBColor,
    depth: f64,
}

struct Track {
    label: &'static str,
    color: RGBColor,
    width: u32,
    /// Runs of screen points and whether the run is visible.
    runs: Vec<(bool, Vec<(f64, f64)>)>,
}

struct AxisGeom {
    title: String,
    /// Ticks as (screen position on the edge, label).
    ticks: Vec<((f64, f64), String)>,
    /// Outward unit direction on the screen.
    out: (f64, f64),
    mid: (f64, f64),
    edge: [(f64, f64); 2],
}

struct Marker {
    at: (f64, f64),
    color: RGBColor,
    end: bool,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("title", &self.title)
            .field("quads", &self.quads.len())
            .field("tracks", &self.tracks.len())
            .finish_non_exhaustive()
    }
}

type Pick = fn(&PlotSample) -> [f64; 3];
const TRACKS: [(&str, RGBColor, u32, Pick); 4] = [
    ("lateral point A", style::POINT_A, 2, |p| p.a),
    ("lateral point B", style::POINT_B, 2, |p| p.b),
    ("contact point r_w", style::CONTACT, 3, |p| p.r_w),
    ("centre r_s", style::CENTRE, 3, |p| p.r_s),
];

/// Mapping from data (m) to display coordinates: horizontal centred and scaled by the half
/// span `l`, heights additionally multiplied by the exaggeration `k`.
#[derive(Debug, Clone, Copy)]
struct ToDisplay {
    c: [f64; 3],
    l: f64,
    k: f64,
}

impl ToDisplay {
    fn map(&self, p: [f64; 3]) -> Vector3<f64> {
        Vector3::new(
            (p[0] - self.c[0]) / self.l,
            (p[1] - self.c[1]) / self.l,
            (p[2] - self.c[2]) / self.l * self.k,
        )
    }
}

impl Scene {
    pub fn new(input: &PlotInput) -> Scene {
        let s = input.samples;
        let finite3 = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
        let track_pts = || {
            s.iter()
                .flat_map(|p| [p.r_s, p.r_w, p.a, p.b])
                .filter(finite3)
        };
        let [x0, x1, y0, y1] = extent(input.extent, track_pts().map(|p| (p[0], p[1])));

        // Height grid in data units.
        let n = MESH_N;
        let xs: Vec<f64> = (0..=n)
            .map(|i| x0 + (x1 - x0) * i as f64 / n as f64)
            .collect();
        let ys: Vec<f64> = (0..=n)
            .map(|j| y0 + (y1 - y0) * j as f64 / n as f64)
            .collect();
        let zs: Vec<Option<f64>> = ys
            .iter()
            .flat_map(|y| xs.iter().map(move |x| (*x, *y)))
            .map(|(x, y)| (input.height)(x, y).filter(|z| z.is_finite()))
            .collect();
        let z_data = Range::of(zs.iter().flatten().copied());
        let z_range = Range::of(track_pts().map(|p| p[2]))
            .map(|r| r.union(z_data))
            .or(z_data)
            .unwrap_or(Range { lo: -1.0, hi: 1.0 })
            .padded(0.0);
        let z_range = if z_range.span() > 0.0 {
            z_range
        } else {
            z_range.padded(0.0)
        };

        let span = (x1 - x0).max(y1 - y0);
        let k = exaggeration(z_range.span() / span);
        let td = ToDisplay {
            c: [
                0.5 * (x0 + x1),
                0.5 * (y0 + y1),
                0.5 * (z_range.lo + z_range.hi),
            ],
            l: 0.5 * span,
            k,
        };
        let lo = td.map([x0, y0, z_range.lo]);
        let hi = td.map([x1, y1, z_range.hi]);

        let mut cam = Camera::new(-127.5, 30.0);
        let corners: Vec<Vector3<f64>> = (0..8)
            .map(|c| {
                Vector3::new(
                    if c & 1 == 0 { lo.x } else { hi.x },
                    if c & 2 == 0 { lo.y } else { hi.y },
                    if c & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        // Room for tick labels and axis titles around the box; the canvas is as tall as the
        // box needs at full width, within [MIN_H, MAX_H].
        let plot_w = (WIDTH - LEGEND_W) as f64;
        let (top, bottom) = (100.0, 130.0);
        cam.fit(
            &corners,
            (110.0, top, plot_w - 200.0, MAX_H as f64 - top - bottom),
        );
        let used = Range::of(corners.iter().map(|c| cam.screen(c).1)).map_or(0.0, |r| r.span());
        let height = ((used + top + bottom).ceil() as u32).clamp(MIN_H, MAX_H);
        cam.fit(
            &corners,
            (110.0, top, plot_w - 200.0, height as f64 - top - bottom),
        );

        let grid = HeightGrid {
            xs: xs.iter().map(|x| td.map([*x, 0.0, 0.0]).x).collect(),
            ys: ys.iter().map(|y| td.map([0.0, *y, 0.0]).y).collect(),
            z: zs
                .iter()
                .map(|z| z.map(|z| td.map([0.0, 0.0, z]).z))
                .collect(),
            z_max: hi.z,
        };
        let quads = mesh_quads(&cam, &xs, &ys, &zs, z_range, td);

        let tracks = TRACKS
            .iter()
            .map(|(label, color, width, pick)| Track {
                label,
                color: *color,
                width: *width,
                runs: track_runs(&cam, &grid, s.iter().map(pick), td),
            })
            .collect();

        let mut markers = Vec::new();
        let centre: Vec<[f64; 3]> = s.iter().map(|p| p.r_s).filter(finite3).collect();
        if let (Some(first), Some(last)) = (centre.first(), centre.last()) {
            markers.push(Marker {
                at: cam.screen(&td.map(*first)),
                color: style::CENTRE,
                end: false,
            });
            markers.push(Marker {
                at: cam.screen(&td.map(*last)),
                color: style::CENTRE,
                end: true,
            });
        }

        let (walls, grid_lines, axes) = box_geometry(&cam, lo, hi, [x0, x1, y0, y1], z_range, td);
        let note = if s.is_empty() {
            Some("no samples".to_string())
        } else if centre.is_empty() {
            Some("no finite trajectory points".to_string())
        } else {
            None
        };
        Scene {
            title: format!("{} — trajectories", input.title),
            size: (WIDTH, height),
            quads,
            tracks,
            axes,
            walls,
            grid_lines,
            markers,
            z_range,
            note,
        }
    }
}

/// The mesh extent: the given one if it is finite and not inverted (a zero width is widened),
/// else the bounding box of the trajectories with a 20 % margin, its short side at least half
/// its long one so a straight run still shows terrain either side.
pub(crate) fn extent(given: Option<[f64; 4]>, xy: impl Iterator<Item = (f64, f64)>) -> [f64; 4] {
    if let Some([x0, x1, y0, y1]) = given {
        if [x0, x1, y0, y1].iter().all(|v| v.is_finite()) && x1 >= x0 && y1 >= y0 {
            let xr = Range { lo: x0, hi: x1 }.padded(0.0);
            let yr = Range { lo: y0, hi: y1 }.padded(0.0);
            return [xr.lo, xr.hi, yr.lo, yr.hi];
        }
    }
    let (xs, ys): (Vec<f64>, Vec<f64>) = xy.unzip();
    let (Some(xr), Some(yr)) = (Range::of(xs), Range::of(ys)) else {
        return [-1.0, 1.0, -1.0, 1.0];
    };
    let long = xr.span().max(yr.span()).max(2.0);
    let grow = |r: Range| {
        let half = 0.5 * r.span().max(0.5 * long) + 0.2 * long;
        let mid = 0.5 * (r.lo + r.hi);
        (mid - half, mid + half)
    };
    let ((a, b), (c, d)) = (grow(xr), grow(yr));
    [a, b, c, d]
}

/// Vertical exaggeration for a terrain whose height span over horizontal span is `ratio`:
/// 1 unless the terrain is flatter than `TARGET_RATIO`, then the largest of 1, 2, 3, 4, 5 ×
/// 10ᵏ that stays at or below `TARGET_RATIO / ratio`.
fn exaggeration(ratio: f64) -> f64 {
    if !(ratio.is_finite() && ratio > 0.0) || ratio >= TARGET_RATIO {
        return 1.0;
    }
    let want = (TARGET_RATIO / ratio).min(1e4);
    let mag = 10f64.powf(want.log10().floor());
    [5.0, 4.0, 3.0, 2.0, 1.0]
        .iter()
        .map(|m| m * mag)
        .find(|k| *k <= want)
        .unwrap_or(1.0)
        .max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight_path(z: f64) -> Vec<PlotSample> {
        // Along x + y = 20 (beyond the ridge as seen from the −x, −y quadrant).
        (0..200)
            .map(|k| {
                let u = -30.0 + 0.3 * k as f64;
                let p = [10.0 + u, 10.0 - u, z];
                PlotSample {
                    t: k as f64,
                    r_s: [p[0], p[1], z + 1.0],
                    r_w: p,
                    a: [p[0], p[1] + 1.0, z + 1.0],
                    b: [p[0], p[1] - 1.0, z + 1.0],
                    euler_deg: [0.0; 3],
                    swing_deg: 0.0,
                    hinge_deg: 0.0,
                    omega_s: [0.0; 3],
                    theta_dot: 0.0,
                    speed: 0.0,
                    energy: 0.0,
                    harvested: 0.0,
                    dissipated: 0.0,
                    wind_work: 0.0,
                    motor_work: 0.0,
                    normal_force: 0.0,
                    mu_req: 0.0,
                }
            })
            .collect()
    }

    fn hidden_points(scene: &Scene, label: &str) -> usize {
        scene
            .tracks
            .iter()
            .filter(|t| t.label == label)
            .flat_map(|t| &t.runs)
            .filter(|(visible, _)| !visible)
            .map(|(_, run)| run.len())
            .sum()
    }

    #[test]
    fn a_ridge_hides_the_path_behind_it_and_a_plane_hides_nothing() {
        let samples = straight_path(0.0);
        // A ridge 15 m high along x + y = 0, between the eye and the path.
        let ridge = |x: f64, y: f64| Some(15.0 * (-((x + y) / 6.0).powi(2)).exp());
        let flat = |_: f64, _: f64| Some(0.0);
        let extent = Some([-40.0, 40.0, -40.0, 40.0]);
        let with = |height: &dyn Fn(f64, f64) -> Option<f64>| {
            Scene::new(&PlotInput {
                title: "t",
                samples: &samples,
                height,
                extent,
            })
        };
        let behind = with(&ridge);
        assert!(hidden_points(&behind, "contact point r_w") > 20);
        let open = with(&flat);
        assert_eq!(hidden_points(&open, "contact point r_w"), 0);
        assert_eq!(hidden_points(&open, "centre r_s"), 0);
        // Painter's order: quads far to near.
        assert!(open.quads.windows(2).all(|w| w[0].depth <= w[1].depth));
        assert_eq!(open.quads.len(), MESH_N * MESH_N);
    }

    #[test]
    fn exaggeration_is_a_round_factor() {
        assert_eq!(exaggeration(0.5), 1.0);
        assert_eq!(exaggeration(0.045), 4.0);
        assert_eq!(exaggeration(0.001), 100.0);
        assert_eq!(exaggeration(0.0), 1.0);
        assert_eq!(exaggeration(f64::NAN), 1.0);
    }

    #[test]
    fn extent_defaults_and_degenerate_cases() {
        // A straight run along x gets terrain either side.
        let e = extent(None, [(0.0, 0.0), (100.0, 0.0)].into_iter());
        assert!(e[1] - e[0] > 100.0 && e[3] - e[2] >= 50.0, "{e:?}");
        assert_eq!(extent(None, std::iter::empty()), [-1.0, 1.0, -1.0, 1.0]);
        let e = extent(Some([2.0, 2.0, 0.0, 1.0]), std::iter::empty());
        assert!(e[1] > e[0]);
        let e = extent(Some([f64::NAN, 2.0, 0.0, 1.0]), [(5.0, 5.0)].into_iter());
        assert!(e[0] < 5.0 && e[1] > 5.0);
    }
}
