//! The scene's geometry on the screen: the shaded mesh quads, the tracks' runs with their
//! visibility, and the box's far walls, grid lines and axes.

use nalgebra::Vector3;
use plotters::prelude::*;

use super::super::camera::{Camera, HeightGrid};
use super::super::style::{mix, nice_ticks, tick_label, Range};
use super::{AxisGeom, Quad, ToDisplay, MIN_SCREEN_STEP};

/// Light from the upper left of the viewer, in display coordinates.
pub(super) fn light_dir(cam: &Camera) -> Vector3<f64> {
    let e = cam.eye_dir;
    let left = Vector3::z().cross(&e).normalize();
    (e * 0.5 + left * 0.7 + Vector3::z() * 0.6).normalize()
}

/// Height colour map: taupe in the lows through sand to pale ivory on the highs, so the
/// blue, red, green and purple tracks all stand out on it.
pub(super) fn height_colour(t: f64) -> RGBColor {
    let stops = [
        RGBColor(150, 132, 112),
        RGBColor(190, 170, 140),
        RGBColor(225, 210, 180),
        RGBColor(245, 240, 228),
    ];
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    mix(stops[i], stops[i + 1], t - i as f64)
}

pub(super) fn mesh_quads(
    cam: &Camera,
    xs: &[f64],
    ys: &[f64],
    zs: &[Option<f64>],
    z_range: Range,
    td: ToDisplay,
) -> Vec<Quad> {
    let nx = xs.len();
    let light = light_dir(cam);
    let mut quads = Vec::with_capacity(nx * nx);
    for j in 0..ys.len().saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let node = |a: usize, b: usize| zs[b * nx + a].map(|z| td.map([xs[a], ys[b], z]));
            let (Some(p00), Some(p10), Some(p11), Some(p01)) = (
                node(i, j),
                node(i + 1, j),
                node(i + 1, j + 1),
                node(i, j + 1),
            ) else {
                continue;
            };
            let mut normal = (p11 - p00).cross(&(p01 - p10));
            if normal.z < 0.0 {
                normal = -normal;
            }
            let normal = normal.try_normalize(1e-15).unwrap_or(Vector3::z());
            let lambert = normal.dot(&light).max(0.0);
            let z_mean = 0.25 * (p00.z + p10.z + p11.z + p01.z) / td.k * td.l + td.c[2];
            let base = height_colour((z_mean - z_range.lo) / z_range.span());
            let shade = 0.35 + 0.75 * lambert;
            let lit = RGBColor(
                (base.0 as f64 * shade).min(255.0) as u8,
                (base.1 as f64 * shade).min(255.0) as u8,
                (base.2 as f64 * shade).min(255.0) as u8,
            );
            let centre = 0.25 * (p00 + p10 + p11 + p01);
            quads.push(Quad {
                pts: [p00, p10, p11, p01].map(|p| cam.screen(&p)),
                fill: lit,
                edge: mix(lit, RGBColor(60, 50, 40), 0.25),
                depth: cam.depth(&centre),
            });
        }
    }
    quads.sort_by(|a, b| a.depth.total_cmp(&b.depth));
    quads
}

/// Screen runs of one track, split where a point is non-finite and where its visibility
/// changes; points closer than `MIN_SCREEN_STEP` pixels to the last kept one are dropped.
pub(super) fn track_runs(
    cam: &Camera,
    grid: &HeightGrid,
    pts: impl Iterator<Item = [f64; 3]>,
    td: ToDisplay,
) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut runs = Vec::new();
    let mut cur: Option<(bool, Vec<(f64, f64)>)> = None;
    // The last point dropped for being too close: it ends a run, so a run reaches its end.
    let mut skipped: Option<(f64, f64)> = None;
    for p in pts {
        if !p.iter().all(|v| v.is_finite()) {
            if let Some(mut c) = cur.take() {
                c.1.extend(skipped.take());
                runs.push(c);
            }
            continue;
        }
        let d = td.map(p);
        let sp = cam.screen(&d);
        // A point too close on screen to the last drawn one is neither drawn nor ray-tested
        // (a long, finely sampled run would otherwise march a ray per sample).
        if let Some(c) = cur.as_ref() {
            let last = c.1.last().copied().unwrap_or(sp);
            if (sp.0 - last.0).hypot(sp.1 - last.1) < MIN_SCREEN_STEP {
                skipped = Some(sp);
                continue;
            }
        }
        let visible = !grid.hides(&d, &cam.eye_dir);
        match cur.as_mut() {
            None => {
                cur = Some((visible, vec![sp]));
                skipped = None;
            }
            Some(c) if c.0 == visible => {
                c.1.push(sp);
                skipped = None;
            }
            Some(c) => {
                // Visibility changed: the new run starts where the old one ends, so the
                // line stays connected.
                c.1.push(sp);
                runs.extend(cur.replace((visible, vec![sp])));
                skipped = None;
            }
        }
    }
    if let Some(mut c) = cur {
        c.1.extend(skipped);
        runs.push(c);
    }
    runs
}

/// Far walls (polygons), their grid lines, and the axes.
pub(super) type BoxGeometry = (Vec<Vec<(f64, f64)>>, Vec<[(f64, f64); 2]>, Vec<AxisGeom>);

/// The far walls and floor of the box with their grid lines, and the three axes along the
/// box's silhouette edges nearest the viewer's left and bottom.
pub(super) fn box_geometry(
    cam: &Camera,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    [x0, x1, y0, y1]: [f64; 4],
    zr: Range,
    td: ToDisplay,
) -> BoxGeometry {
    let e = cam.eye_dir;
    // Data coordinates of the far and near sides.
    let (x_far, x_near) = if e.x < 0.0 { (x1, x0) } else { (x0, x1) };
    let (y_far, y_near) = if e.y < 0.0 { (y1, y0) } else { (y0, y1) };
    let (z_lo, z_hi) = (zr.lo, zr.hi);
    let sc = |x: f64, y: f64, z: f64| cam.screen(&td.map([x, y, z]));
    let walls = vec![
        vec![
            sc(x0, y0, z_lo),
            sc(x1, y0, z_lo),
            sc(x1, y1, z_lo),
            sc(x0, y1, z_lo),
        ],
        vec![
            sc(x_far, y0, z_lo),
            sc(x_far, y1, z_lo),
            sc(x_far, y1, z_hi),
            sc(x_far, y0, z_hi),
        ],
        vec![
            sc(x0, y_far, z_lo),
            sc(x1, y_far, z_lo),
            sc(x1, y_far, z_hi),
            sc(x0, y_far, z_hi),
        ],
    ];
    let xt = nice_ticks(Range { lo: x0, hi: x1 }, 6);
    let yt = nice_ticks(Range { lo: y0, hi: y1 }, 6);
    let zt = nice_ticks(zr, 5);
    let mut lines = Vec::new();
    for &x in &xt {
        lines.push([sc(x, y0, z_lo), sc(x, y1, z_lo)]);
        lines.push([sc(x, y_far, z_lo), sc(x, y_far, z_hi)]);
    }
    for &y in &yt {
        lines.push([sc(x0, y, z_lo), sc(x1, y, z_lo)]);
        lines.push([sc(x_far, y, z_lo), sc(x_far, y, z_hi)]);
    }
    for &z in &zt {
        lines.push([sc(x_far, y0, z), sc(x_far, y1, z)]);
        lines.push([sc(x0, y_far, z), sc(x1, y_far, z)]);
    }

    let centre = cam.screen(&(0.5 * (lo + hi)));
    let outward = |a: (f64, f64), b: (f64, f64)| {
        let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        // Perpendicular to the edge, pointing away from the box's centre.
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = dx.hypot(dy).max(1e-9);
        let mut n = (-dy / len, dx / len);
        if n.0 * (mid.0 - centre.0) + n.1 * (mid.1 - centre.1) < 0.0 {
            n = (-n.0, -n.1);
        }
        (mid, n)
    };
    let step = |t: &[f64]| if t.len() >= 2 { t[1] - t[0] } else { 1.0 };
    let mut axes = Vec::new();
    // x along the near y edge of the floor, y along the near x edge.
    let xe = [sc(x0, y_near, z_lo), sc(x1, y_near, z_lo)];
    let (mid, out) = outward(xe[0], xe[1]);
    axes.push(AxisGeom {
        title: "x (m)".into(),
        ticks: xt
            .iter()
            .map(|&x| (sc(x, y_near, z_lo), tick_label(x, step(&xt))))
            .collect(),
        out,
        mid,
        edge: xe,
    });
    let ye = [sc(x_near, y0, z_lo), sc(x_near, y1, z_lo)];
    let (mid, out) = outward(ye[0], ye[1]);
    axes.push(AxisGeom {
        title: "y (m)".into(),
        ticks: yt
            .iter()
            .map(|&y| (sc(x_near, y, z_lo), tick_label(y, step(&yt))))
            .collect(),
        out,
        mid,
        edge: ye,
    });
    // z on the vertical edge at the floor's leftmost screen corner.
    let floor = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let (zx, zy) = floor
        .iter()
        .copied()
        .min_by(|a, b| sc(a.0, a.1, z_lo).0.total_cmp(&sc(b.0, b.1, z_lo).0))
        .unwrap_or((x0, y0));
    let ze = [sc(zx, zy, z_lo), sc(zx, zy, z_hi)];
    let title = if td.k > 1.0 {
        format!("z (m), heights ×{}", td.k)
    } else {
        "z (m)".into()
    };
    axes.push(AxisGeom {
        title,
        ticks: zt
            .iter()
            .map(|&z| (sc(zx, zy, z), tick_label(z, step(&zt))))
            .collect(),
        out: (-1.0, 0.0),
        mid: (ze[0].0, 0.5 * (ze[0].1 + ze[1].1)),
        edge: ze,
    });
    (walls, lines, axes)
}
