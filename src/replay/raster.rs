//! A small depth-buffered rasterizer for video frames: flat triangles, lines and discs in
//! world coordinates through a nalgebra-glm camera, plus one line of text via plotters.

use nalgebra_glm as glm;
use plotters::prelude::*;

pub type Rgb = [u8; 3];

/// The camera: view and projection matrices and the viewport, for `glm::project`.
pub struct Camera {
    view: glm::Mat4,
    proj: glm::Mat4,
    viewport: glm::Vec4,
    height: f32,
}

impl Camera {
    pub fn new(view: glm::Mat4, proj: glm::Mat4, width: u32, height: u32) -> Camera {
        Camera {
            view,
            proj,
            viewport: glm::vec4(0.0, 0.0, width as f32, height as f32),
            height: height as f32,
        }
    }

    /// Screen position (pixels, y down) and depth in [0, 1]; `None` behind the camera.
    pub fn screen(&self, p: [f32; 3]) -> Option<(f32, f32, f32)> {
        let v = glm::vec3(p[0], p[1], p[2]);
        // In front of the camera: negative z in view space (beyond the near plane).
        let in_view = self.view * glm::vec4(v.x, v.y, v.z, 1.0);
        if in_view.z > -0.05 {
            return None;
        }
        let w = glm::project(&v, &self.view, &self.proj, self.viewport);
        Some((w.x, self.height - w.y, w.z))
    }

    /// Pixels a sphere of radius `r` at `p` covers on the screen (its projected radius).
    pub fn radius(&self, p: [f32; 3], r: f32) -> Option<f32> {
        let in_view = self.view * glm::vec4(p[0], p[1], p[2], 1.0);
        if in_view.z > -0.05 {
            return None;
        }
        let focal = self.proj[(1, 1)] * self.height / 2.0;
        Some(r * focal / -in_view.z)
    }
}

/// An RGB frame with a depth buffer.
pub struct Frame {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
    depth: Vec<f32>,
}

impl Frame {
    pub fn new(width: u32, height: u32, fill: Rgb) -> Frame {
        let (w, h) = (width as usize, height as usize);
        Frame {
            w,
            h,
            rgb: fill.iter().copied().cycle().take(w * h * 3).collect(),
            depth: vec![f32::INFINITY; w * h],
        }
    }

    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    fn plot(&mut self, x: i64, y: i64, z: f32, c: Rgb) {
        if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
            return;
        }
        let k = y as usize * self.w + x as usize;
        if z <= self.depth[k] {
            self.depth[k] = z;
            self.rgb[3 * k..3 * k + 3].copy_from_slice(&c);
        }
    }

    /// A flat triangle, depth-tested.
    pub fn triangle(&mut self, cam: &Camera, tri: &[[f32; 3]; 3], c: Rgb) {
        let (Some(a), Some(b), Some(d)) =
            (cam.screen(tri[0]), cam.screen(tri[1]), cam.screen(tri[2]))
        else {
            return;
        };
        let area = (b.0 - a.0) * (d.1 - a.1) - (b.1 - a.1) * (d.0 - a.0);
        if area.abs() < 1e-9 {
            return;
        }
        let (x0, x1) = (
            a.0.min(b.0).min(d.0).floor().max(0.0),
            a.0.max(b.0).max(d.0).ceil().min(self.w as f32 - 1.0),
        );
        let (y0, y1) = (
            a.1.min(b.1).min(d.1).floor().max(0.0),
            a.1.max(b.1).max(d.1).ceil().min(self.h as f32 - 1.0),
        );
        if x0 > x1 || y0 > y1 {
            return;
        }
        for y in y0 as i64..=y1 as i64 {
            for x in x0 as i64..=x1 as i64 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let w0 = ((b.0 - px) * (d.1 - py) - (b.1 - py) * (d.0 - px)) / area;
                let w1 = ((d.0 - px) * (a.1 - py) - (d.1 - py) * (a.0 - px)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 {
                    self.plot(x, y, w0 * a.2 + w1 * b.2 + w2 * d.2, c);
                }
            }
        }
    }

    /// A line `width` pixels wide, depth-tested with a small bias so it shows on surfaces.
    pub fn line(&mut self, cam: &Camera, p: [f32; 3], q: [f32; 3], c: Rgb, width: i64) {
        let (Some(a), Some(b)) = (cam.screen(p), cam.screen(q)) else {
            return;
        };
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).clamp(1, 4096);
        for k in 0..=n {
            let s = k as f32 / n as f32;
            let (x, y) = (a.0 + (b.0 - a.0) * s, a.1 + (b.1 - a.1) * s);
            let z = (a.2 + (b.2 - a.2) * s) - 2e-5;
            for dy in 0..width {
                for dx in 0..width {
                    self.plot(x as i64 + dx - width / 2, y as i64 + dy - width / 2, z, c);
                }
            }
        }
    }

    /// A filled disc: a ball of radius `r` (m) at `p` seen from the camera.
    pub fn disc(&mut self, cam: &Camera, p: [f32; 3], r: f32, c: Rgb) {
        let (Some((x, y, z)), Some(rad)) = (cam.screen(p), cam.radius(p, r)) else {
            return;
        };
        let rad = rad.max(1.5);
        let ri = rad.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f32) <= rad * rad {
                    self.plot(x as i64 + dx, y as i64 + dy, z - 1e-5, c);
                }
            }
        }
    }

    /// The sphere's translucent shell: `c` blended at `alpha` over the disc it covers (the
    /// shell is in front of the ground it stands on).
    pub fn shell(&mut self, cam: &Camera, p: [f32; 3], r: f32, c: Rgb, alpha: f32) {
        let (Some((x, y, _)), Some(rad)) = (cam.screen(p), cam.radius(p, r)) else {
            return;
        };
        let ri = rad.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let (px, py) = (x as i64 + dx, y as i64 + dy);
                if ((dx * dx + dy * dy) as f32) > rad * rad
                    || px < 0
                    || py < 0
                    || px >= self.w as i64
                    || py >= self.h as i64
                {
                    continue;
                }
                let k = py as usize * self.w + px as usize;
                for (old, new) in self.rgb[3 * k..3 * k + 3].iter_mut().zip(c) {
                    let o = f32::from(*old);
                    *old = (o + (f32::from(new) - o) * alpha) as u8;
                }
            }
        }
    }

    /// A line of text at the top left, on a dark band.
    pub fn text(&mut self, text: &str) {
        let (w, h) = (self.w as u32, self.h as u32);
        let size = (f64::from(h) / 22.0).max(10.0);
        for y in 0..(size * 1.6) as usize {
            for x in 0..self.w {
                let k = 3 * (y.min(self.h - 1) * self.w + x);
                for i in 0..3 {
                    self.rgb[k + i] = (f32::from(self.rgb[k + i]) * 0.45) as u8;
                }
            }
        }
        let root = BitMapBackend::with_buffer(&mut self.rgb, (w, h)).into_drawing_area();
        let style = TextStyle::from((crate::plot::FONT, size).into_font()).color(&WHITE);
        // Text that fails to draw leaves the frame without it: a video is still a video.
        let _ = root.draw_text(text, &style, ((size * 0.4) as i32, (size * 0.25) as i32));
        let _ = root.present();
    }
}

/// The page's height palette (a Martian one, dark rust low to pale sand high), `u` in [0, 1].
pub fn height_colour(u: f32) -> Rgb {
    const STOPS: [(f32, [f32; 3]); 5] = [
        (0.0, [0.32, 0.17, 0.11]),
        (0.3, [0.55, 0.29, 0.17]),
        (0.6, [0.76, 0.5, 0.3]),
        (0.85, [0.87, 0.7, 0.5]),
        (1.0, [0.95, 0.88, 0.76]),
    ];
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS.iter().position(|s| s.0 >= u).unwrap_or(4).max(1);
    let ((u0, c0), (u1, c1)) = (STOPS[k - 1], STOPS[k]);
    let s = ((u - u0) / (u1 - u0)).clamp(0.0, 1.0);
    [0, 1, 2].map(|i| ((c0[i] + (c1[i] - c0[i]) * s) * 255.0).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        let view = glm::look_at(
            &glm::vec3(0.0, -10.0, 0.0),
            &glm::vec3(0.0, 0.0, 0.0),
            &glm::vec3(0.0, 0.0, 1.0),
        );
        let proj = glm::perspective(1.0, std::f32::consts::FRAC_PI_4, 0.05, 100.0);
        Camera::new(view, proj, 100, 100)
    }

    #[test]
    fn the_target_projects_to_the_centre_and_behind_is_hidden() {
        let cam = camera();
        let (x, y, z) = cam.screen([0.0, 0.0, 0.0]).unwrap();
        assert!((x - 50.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3 && z > 0.0 && z < 1.0);
        // Up in the world is up on the screen (smaller y).
        assert!(cam.screen([0.0, 0.0, 1.0]).unwrap().1 < 50.0);
        assert!(cam.screen([0.0, -20.0, 0.0]).is_none());
    }

    #[test]
    fn nearer_triangles_win_the_depth_test() {
        let cam = camera();
        let mut f = Frame::new(100, 100, [0, 0, 0]);
        let quad = |y: f32| [[-1.0, y, -1.0], [1.0, y, -1.0], [0.0, y, 1.0]];
        f.triangle(&cam, &quad(0.0), [255, 0, 0]);
        f.triangle(&cam, &quad(2.0), [0, 255, 0]); // behind: hidden
        let centre = 3 * (50 * 100 + 50);
        assert_eq!(&f.rgb()[centre..centre + 3], &[255, 0, 0]);
        f.triangle(&cam, &quad(-2.0), [0, 0, 255]); // in front: drawn
        assert_eq!(&f.rgb()[centre..centre + 3], &[0, 0, 255]);
    }

    #[test]
    fn palette_runs_from_dark_to_light() {
        let sum = |c: Rgb| c.iter().map(|&v| u32::from(v)).sum::<u32>();
        assert!(sum(height_colour(0.0)) < sum(height_colour(0.5)));
        assert!(sum(height_colour(0.5)) < sum(height_colour(1.0)));
        assert_eq!(height_colour(f32::NAN), height_colour(0.0));
    }
}
