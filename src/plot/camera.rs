//! The 3D view's camera: a look-at view matrix and an orthographic projection fitted to a
//! rectangle of the canvas, plus the occlusion test of a point against a height grid.

use nalgebra::{Matrix4, Point3, Vector3};

/// Orthographic camera looking at the origin of the display box from azimuth `φ` and
/// elevation `ε`: eye direction `e = (cos ε cos φ, cos ε sin φ, sin ε)`, up = +z.
#[derive(Debug, Clone)]
pub(crate) struct Camera {
    view: Matrix4<f64>,
    /// Unit vector from the scene towards the eye, in display coordinates.
    pub eye_dir: Vector3<f64>,
    scale: f64,
    offset: (f64, f64),
}

impl Camera {
    /// MATLAB's default 3D view (az = −37.5°, el = 30°) puts the eye at φ = −127.5° (from the
    /// −x, −y quadrant), as the paper's figures do; that is the default here.
    pub fn new(azimuth_deg: f64, elevation_deg: f64) -> Camera {
        let (phi, eps) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        let eye_dir = Vector3::new(eps.cos() * phi.cos(), eps.cos() * phi.sin(), eps.sin());
        let view = Matrix4::look_at_rh(
            &Point3::from(eye_dir * 10.0),
            &Point3::origin(),
            &Vector3::z(),
        );
        Camera {
            view,
            eye_dir,
            scale: 1.0,
            offset: (0.0, 0.0),
        }
    }

    /// View-space coordinates: x right, y up, z towards the eye (larger is nearer).
    pub fn view(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.view.transform_point(&Point3::from(*p)).coords
    }

    /// Scales and shifts the orthographic projection so the points fill the rectangle
    /// `(x, y, w, h)` of the canvas (pixels, y down) with their aspect kept.
    pub fn fit(&mut self, pts: &[Vector3<f64>], rect: (f64, f64, f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in pts {
            let v = self.view(p);
            x0 = x0.min(v.x);
            x1 = x1.max(v.x);
            y0 = y0.min(v.y);
            y1 = y1.max(v.y);
        }
        let (w, h) = ((x1 - x0).max(1e-9), (y1 - y0).max(1e-9));
        let scale = (rect.2 / w).min(rect.3 / h);
        self.scale = if scale.is_finite() { scale } else { 1.0 };
        // Centre of the points at the centre of the rectangle; screen y grows downwards.
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        self.offset = (
            rect.0 + 0.5 * rect.2 - self.scale * cx,
            rect.1 + 0.5 * rect.3 + self.scale * cy,
        );
    }

    /// Canvas position of a display-space point (orthographic: the view depth is dropped).
    pub fn screen(&self, p: &Vector3<f64>) -> (f64, f64) {
        let v = self.view(p);
        (
            self.offset.0 + self.scale * v.x,
            self.offset.1 - self.scale * v.y,
        )
    }

    /// Depth for the painter's algorithm: larger is nearer the eye.
    pub fn depth(&self, p: &Vector3<f64>) -> f64 {
        self.view(p).z
    }
}

/// Heights on a regular grid of display coordinates, for occlusion tests.
#[derive(Debug, Clone)]
pub(crate) struct HeightGrid {
    /// Node coordinates along X and Y (increasing).
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// `z[j * xs.len() + i]` at `(xs[i], ys[j])`, `None` in a hole.
    pub z: Vec<Option<f64>>,
    pub z_max: f64,
}

impl HeightGrid {
    pub fn at_node(&self, i: usize, j: usize) -> Option<f64> {
        self.z[j * self.xs.len() + i]
    }

    /// Bilinear interpolation; `None` outside the grid or next to a hole.
    pub fn height(&self, x: f64, y: f64) -> Option<f64> {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        if nx < 2 || ny < 2 {
            return None;
        }
        let (x0, x1, y0, y1) = (self.xs[0], self.xs[nx - 1], self.ys[0], self.ys[ny - 1]);
        if !(x >= x0 && x <= x1 && y >= y0 && y <= y1) {
            return None;
        }
        let fx = (x - x0) / (x1 - x0) * (nx - 1) as f64;
        let fy = (y - y0) / (y1 - y0) * (ny - 1) as f64;
        let i = (fx.floor() as usize).min(nx - 2);
        let j = (fy.floor() as usize).min(ny - 2);
        let (u, v) = (fx - i as f64, fy - j as f64);
        let h00 = self.at_node(i, j)?;
        let h10 = self.at_node(i + 1, j)?;
        let h01 = self.at_node(i, j + 1)?;
        let h11 = self.at_node(i + 1, j + 1)?;
        Some((1.0 - v) * ((1.0 - u) * h00 + u * h10) + v * ((1.0 - u) * h01 + u * h11))
    }

    /// Whether the surface hides display point `p` from an eye in direction `eye_dir`: march
    /// along the ray `p + s e` in steps of half a cell, starting one cell away (a contact
    /// point lies on the surface and must not hide itself), until the ray leaves the grid or
    /// rises above its highest node.
    pub fn hides(&self, p: &Vector3<f64>, eye_dir: &Vector3<f64>) -> bool {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        if nx < 2 || ny < 2 {
            return false;
        }
        let cell = ((self.xs[nx - 1] - self.xs[0]) / (nx - 1) as f64)
            .min((self.ys[ny - 1] - self.ys[0]) / (ny - 1) as f64);
        if cell.is_nan() || cell <= 0.0 {
            return false;
        }
        let step = 0.5 * cell;
        let tol = 1e-3 * cell;
        let mut s = 1.5 * cell;
        for _ in 0..10_000 {
            let q = p + eye_dir * s;
            if q.z > self.z_max {
                return false;
            }
            match self.height(q.x, q.y) {
                Some(h) if h > q.z + tol => return true,
                Some(_) => {}
                None => {
                    let outside = q.x < self.xs[0]
                        || q.x > self.xs[nx - 1]
                        || q.y < self.ys[0]
                        || q.y > self.ys[ny - 1];
                    if outside {
                        return false;
                    }
                }
            }
            s += step;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_camera_maps_into_rect_and_orders_depth() {
        let mut cam = Camera::new(-127.5, 30.0);
        let corners: Vec<_> = (0..8)
            .map(|k| {
                Vector3::new(
                    if k & 1 == 0 { -1.0 } else { 1.0 },
                    if k & 2 == 0 { -1.0 } else { 1.0 },
                    if k & 4 == 0 { -0.2 } else { 0.2 },
                )
            })
            .collect();
        cam.fit(&corners, (100.0, 50.0, 800.0, 600.0));
        for c in &corners {
            let (x, y) = cam.screen(c);
            assert!(
                (99.9..=900.1).contains(&x) && (49.9..=650.1).contains(&y),
                "{x} {y}"
            );
        }
        // The eye is in the −x, −y quadrant: (−1, −1) is nearer than (1, 1).
        let near = Vector3::new(-1.0, -1.0, 0.0);
        let far = Vector3::new(1.0, 1.0, 0.0);
        assert!(cam.depth(&near) > cam.depth(&far));
        // Up is up on the screen.
        assert!(cam.screen(&Vector3::new(0.0, 0.0, 0.2)).1 < cam.screen(&Vector3::zeros()).1);
    }

    #[test]
    fn wall_hides_what_is_behind_it() {
        // A wall of height 1 at X in [0.4, 0.6]; eye from −x above the horizon at 30°.
        let xs: Vec<f64> = (0..=20).map(|i| i as f64 * 0.05).collect();
        let ys = xs.clone();
        let z = ys
            .iter()
            .flat_map(|_| {
                xs.iter()
                    .map(|x| Some(if (0.4..=0.6).contains(x) { 1.0 } else { 0.0 }))
            })
            .collect();
        let g = HeightGrid {
            xs,
            ys,
            z,
            z_max: 1.0,
        };
        let cam = Camera::new(180.0, 30.0);
        // Behind the wall as seen from −x: hidden; in front: visible.
        assert!(g.hides(&Vector3::new(0.8, 0.5, 0.0), &cam.eye_dir));
        assert!(!g.hides(&Vector3::new(0.2, 0.5, 0.0), &cam.eye_dir));
        // High enough above the wall: visible.
        assert!(!g.hides(&Vector3::new(0.8, 0.5, 1.2), &cam.eye_dir));
    }
}
