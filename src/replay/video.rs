//! `tumbleweed view --video`: the replay's follow-camera view rendered in Rust, frame by
//! frame, into a GIF (the `gif` crate, a NeuQuant palette per frame) or an MP4 (raw frames
//! piped to ffmpeg, when it is installed).
//!
//! The camera maths is nalgebra-glm's (`look_at`, `perspective`, `project`); the frames are
//! rasterized here with a depth buffer (`raster`): the terrain as flat-shaded
//! triangles, the track, the sphere's meridians and a translucent disc for its shell, the
//! rods, payload, contact point, A and B, and the wind arrow; a line of text (t, speed, roll)
//! is drawn with plotters' text over the frame.

use super::raster::{Frame, Rgb};
use super::{ReplayInput, ReplayRun, Terrain};
use nalgebra_glm as glm;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// How a video is made.
#[derive(Debug, Clone, Copy)]
pub struct VideoOptions {
    pub fps: u32,
    /// Simulated seconds per second of video.
    pub speed: f64,
    pub width: u32,
    pub height: u32,
}

#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[error("{}: the video must be .mp4 or .gif", path.display())]
    Format { path: PathBuf },
    #[error("{}: MP4 needs ffmpeg, which is not installed (apt-get install ffmpeg), or ask for a .gif", path.display())]
    NoFfmpeg { path: PathBuf },
    #[error("{}: ffmpeg failed: {message}", path.display())]
    Ffmpeg { path: PathBuf, message: String },
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Gif { path: PathBuf, message: String },
    #[error("the run has no samples to film")]
    Empty,
    #[error("bad video options: {0}")]
    Options(String),
}

enum Format {
    Gif,
    Mp4,
}

/// Renders the first run of `input` into `path` (`.gif` or `.mp4`), written whole or not at
/// all, and returns the path.
pub fn write_video(
    path: &Path,
    input: &ReplayInput,
    opts: &VideoOptions,
) -> Result<PathBuf, VideoError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("gif") => Format::Gif,
        Some("mp4") => Format::Mp4,
        _ => {
            return Err(VideoError::Format {
                path: path.to_owned(),
            })
        }
    };
    if !(opts.speed.is_finite() && opts.speed > 0.0) || opts.fps == 0 {
        return Err(VideoError::Options(format!(
            "speed {} and fps {} must be positive",
            opts.speed, opts.fps
        )));
    }
    if opts.width < 16 || opts.height < 16 || opts.width > 4096 || opts.height > 4096 {
        return Err(VideoError::Options(format!(
            "frame size {}x{} outside 16..4096",
            opts.width, opts.height
        )));
    }
    let run = input.runs.first().ok_or(VideoError::Empty)?;
    let (Some(first), Some(last)) = (run.samples.first(), run.samples.last()) else {
        return Err(VideoError::Empty);
    };
    crate::plot::ensure_font().map_err(|e| VideoError::Options(e.to_string()))?;
    let scene = Scene::new(input.terrain, run);
    let frames = (((last.t - first.t) / opts.speed * f64::from(opts.fps)).ceil() as usize).max(1);
    let times = (0..=frames).map(|k| first.t + (last.t - first.t) * k as f64 / frames as f64);
    let tmp = temp_path(path);
    let result = match format {
        Format::Gif => write_gif(&tmp, path, &scene, run, times, opts),
        Format::Mp4 => write_mp4(&tmp, path, &scene, run, times, opts),
    }
    .and_then(|()| {
        std::fs::rename(&tmp, path).map_err(|source| VideoError::Io {
            path: path.to_owned(),
            source,
        })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|()| path.to_owned())
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or("video".into(), |n| n.to_string_lossy());
    let ext = path.extension().map_or("".into(), |e| e.to_string_lossy());
    path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()))
}

fn write_gif(
    tmp: &Path,
    path: &Path,
    scene: &Scene,
    run: &ReplayRun,
    times: impl Iterator<Item = f64>,
    opts: &VideoOptions,
) -> Result<(), VideoError> {
    let io = |source| VideoError::Io {
        path: path.to_owned(),
        source,
    };
    let gif_err = |e: gif::EncodingError| VideoError::Gif {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let file = std::io::BufWriter::new(std::fs::File::create(tmp).map_err(io)?);
    let (w, h) = (opts.width as u16, opts.height as u16);
    let mut encoder = gif::Encoder::new(file, w, h, &[]).map_err(gif_err)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
    let delay = (100.0 / f64::from(opts.fps)).round() as u16;
    for t in times {
        let frame = scene.render(run, t, opts);
        // NeuQuant at speed 10: a good palette for the terrain's shades at a fair cost.
        let mut f = gif::Frame::from_rgb_speed(w, h, frame.rgb(), 10);
        f.delay = delay;
        encoder.write_frame(&f).map_err(gif_err)?;
    }
    let file = encoder.into_inner().map_err(io)?;
    file.into_inner()
        .map_err(|e| io(e.into_error()))?
        .sync_all()
        .map_err(io)
}

fn write_mp4(
    tmp: &Path,
    path: &Path,
    scene: &Scene,
    run: &ReplayRun,
    times: impl Iterator<Item = f64>,
    opts: &VideoOptions,
) -> Result<(), VideoError> {
    let spawned = Command::new("ffmpeg")
        .args([
            "-y",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
        ])
        .arg(format!("{}x{}", opts.width, opts.height))
        .args(["-r", &opts.fps.to_string(), "-i", "-"])
        .args([
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
        ])
        .arg(tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match spawned {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(VideoError::NoFfmpeg {
                path: path.to_owned(),
            })
        }
        Err(source) => {
            return Err(VideoError::Io {
                path: path.to_owned(),
                source,
            })
        }
    };
    let mut stdin = child.stdin.take().expect("stdin was piped");
    let mut broken = None;
    for t in times {
        let frame = scene.render(run, t, opts);
        if let Err(e) = stdin.write_all(frame.rgb()) {
            broken = Some(e);
            break;
        }
    }
    drop(stdin);
    let out = child.wait_with_output().map_err(|source| VideoError::Io {
        path: path.to_owned(),
        source,
    })?;
    if !out.status.success() || broken.is_some() {
        let stderr = String::from_utf8_lossy(&out.stderr).trim().to_owned();
        return Err(VideoError::Ffmpeg {
            path: path.to_owned(),
            message: if stderr.is_empty() {
                format!("{} ({:?})", out.status, broken)
            } else {
                stderr
            },
        });
    }
    Ok(())
}

/// What stays the same from frame to frame: the terrain's triangles and the track.
struct Scene {
    /// Triangles (three corners) and their flat-shaded colour.
    triangles: Vec<([[f32; 3]; 3], Rgb)>,
    /// The follow camera's azimuth (rad), as the page starts it.
    azimuth: f64,
}

/// Terrain nodes per side at most in a video frame (the page draws the full grid).
const VIDEO_GRID: usize = 140;

impl Scene {
    fn new(terrain: &Terrain, run: &ReplayRun) -> Scene {
        let [x0, x1, y0, y1] = terrain.extent;
        let stride = terrain.nx.max(terrain.ny).div_ceil(VIDEO_GRID).max(1);
        let (nx, ny) = ((terrain.nx - 1) / stride + 1, (terrain.ny - 1) / stride + 1);
        let node = |i: usize, j: usize| {
            let (gi, gj) = (i * stride, j * stride);
            let z = terrain.z[gj * terrain.nx + gi];
            let x = x0 + (x1 - x0) * gi as f64 / (terrain.nx - 1) as f64;
            let y = y0 + (y1 - y0) * gj as f64 / (terrain.ny - 1) as f64;
            [x as f32, y as f32, z]
        };
        let (lo, hi) = terrain
            .z
            .iter()
            .filter(|z| z.is_finite())
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &z| {
                (a.min(z), b.max(z))
            });
        let span = if hi > lo { hi - lo } else { 1.0 };
        let light = glm::normalize(&glm::vec3(-0.4f32, -0.5, 0.8));
        let mut triangles = Vec::new();
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                let (a, b, c, d) = (
                    node(i, j),
                    node(i + 1, j),
                    node(i, j + 1),
                    node(i + 1, j + 1),
                );
                for tri in [[a, b, d], [a, d, c]] {
                    if tri.iter().any(|p| !p[2].is_finite()) {
                        continue;
                    }
                    let v = |p: [f32; 3]| glm::vec3(p[0], p[1], p[2]);
                    let n =
                        glm::normalize(&(v(tri[1]) - v(tri[0])).cross(&(v(tri[2]) - v(tri[0]))));
                    let shade = 0.38 + 0.62 * n.dot(&light).abs();
                    let zc = (tri[0][2] + tri[1][2] + tri[2][2]) / 3.0;
                    let base = super::raster::height_colour((zc - lo) / span);
                    triangles.push((tri, base.map(|c| (f32::from(c) * shade).min(255.0) as u8)));
                }
            }
        }
        let azimuth = match (run.samples.first(), run.samples.last()) {
            (Some(a), Some(b)) => {
                let v = a.r_s_dot();
                let (hx, hy) = if v[0].hypot(v[1]) > 1e-6 {
                    (v[0], v[1])
                } else {
                    (b.r_s[0] - a.r_s[0], b.r_s[1] - a.r_s[1])
                };
                if hx.hypot(hy) > 1e-9 {
                    (-hy).atan2(-hx) + 0.5
                } else {
                    -std::f64::consts::FRAC_PI_2
                }
            }
            _ => -std::f64::consts::FRAC_PI_2,
        };
        Scene { triangles, azimuth }
    }

    /// One frame at time `t`.
    fn render(&self, run: &ReplayRun, t: f64, opts: &VideoOptions) -> Frame {
        let pose = super::pose::Pose::at(&run.samples, t);
        let g = &run.geometry;
        let target = glm::vec3(pose.r_s[0] as f32, pose.r_s[1] as f32, pose.r_s[2] as f32);
        let (el, dist) = (0.55f32, 10.0 * g.r as f32);
        let az = self.azimuth as f32;
        let eye = target + glm::vec3(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()) * dist;
        let view = glm::look_at(&eye, &target, &glm::vec3(0.0, 0.0, 1.0));
        let aspect = opts.width as f32 / opts.height as f32;
        let proj = glm::perspective(aspect, std::f32::consts::FRAC_PI_4, 0.05, 2000.0);
        let mut frame = Frame::new(opts.width, opts.height, [158, 179, 204]);
        let cam = super::raster::Camera::new(view, proj, opts.width, opts.height);

        for (tri, colour) in &self.triangles {
            frame.triangle(&cam, tri, *colour);
        }
        // The contact track: past solid.
        let lift = |p: [f64; 3]| [p[0] as f32, p[1] as f32, p[2] as f32 + 0.03];
        for w in run.samples.windows(2).take_while(|w| w[1].t <= t) {
            frame.line(&cam, lift(w[0].r_w), lift(w[1].r_w), [220, 30, 30], 2);
        }
        let f = |p: [f64; 3]| [p[0] as f32, p[1] as f32, p[2] as f32];
        // Rods, payload, markers.
        let along = |dir: [f64; 3], k: f64| {
            f([
                pose.r_s[0] + k * dir[0],
                pose.r_s[1] + k * dir[1],
                pose.r_s[2] + k * dir[2],
            ])
        };
        let (s2, p3) = (pose.s2(), pose.p3());
        frame.line(
            &cam,
            along(s2, -g.l_cr / 2.0),
            along(s2, g.l_cr / 2.0),
            [225, 225, 230],
            2,
        );
        let end = along(p3, -g.l_pr);
        frame.line(&cam, f(pose.r_s), end, [200, 200, 210], 2);
        frame.disc(&cam, end, 0.14 * g.r as f32, [240, 190, 50]);
        frame.disc(&cam, f(pose.r_w), 0.07 * g.r as f32, [230, 25, 25]);
        frame.disc(&cam, along(s2, g.r), 0.08 * g.r as f32, [40, 115, 240]);
        frame.disc(&cam, along(s2, -g.r), 0.08 * g.r as f32, [255, 140, 25]);
        // The shell: meridians and parallels, then a translucent disc over it.
        for seg in pose.meridians(g.r) {
            frame.line(&cam, f(seg[0]), f(seg[1]), [235, 242, 255], 1);
        }
        frame.shell(&cam, f(pose.r_s), g.r as f32, [190, 215, 255], 0.16);
        // The wind arrow above the rover.
        let w = run.wind;
        let speed = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        if speed > 0.0 {
            let len = (0.25 * speed).clamp(0.8, 4.0) * g.r;
            let d = [w[0] / speed, w[1] / speed, w[2] / speed];
            let mid = [pose.r_s[0], pose.r_s[1], pose.r_s[2] + 1.9 * g.r];
            let at = |k: f64| f([mid[0] + k * d[0], mid[1] + k * d[1], mid[2] + k * d[2]]);
            frame.line(&cam, at(-len / 2.0), at(len / 2.0), [140, 215, 255], 3);
            frame.disc(&cam, at(len / 2.0), 0.12 * g.r as f32, [140, 215, 255]);
        }
        frame.text(&format!(
            "t = {:6.2} s   speed {:5.2} m/s   roll {:6.1}°   swing {:6.1}°",
            t, pose.speed, pose.roll_deg, pose.swing_deg
        ));
        frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_file_is_beside_the_video() {
        let t = temp_path(Path::new("/a/b/replay.gif"));
        assert_eq!(t.parent(), Some(Path::new("/a/b")));
        assert!(t.to_string_lossy().ends_with(".gif"));
    }
}
