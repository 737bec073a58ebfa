//! Renders synthetic runs and checks the files: all written, valid PNG (signature, IHDR size,
//! decodable, not blank) and SVG (one root element, the expected labels), and odd input.

use std::path::{Path, PathBuf};

use super::*;

/// The crater of SPEC section 7, `f = z + exp(1.5 (1 − (x/30)² − (y/30)²))`.
fn crater(x: f64, y: f64) -> Option<f64> {
    Some(-(1.5 * (1.0 - (x * x + y * y) / 900.0)).exp())
}

fn crater_normal(x: f64, y: f64) -> [f64; 3] {
    let e = (1.5 * (1.0 - (x * x + y * y) / 900.0)).exp();
    let g = [-3.0 * x / 900.0 * e, -3.0 * y / 900.0 * e, 1.0];
    let n = (g[0] * g[0] + g[1] * g[1] + 1.0).sqrt();
    [g[0] / n, g[1] / n, g[2] / n]
}

fn paraboloid(x: f64, y: f64) -> Option<f64> {
    Some(0.01 * (x * x + y * y))
}

/// A sample on surface `h` with normal `n` at contact `(x, y)`, the lateral axis horizontal
/// and perpendicular to the heading `psi`.
fn sample(t: f64, x: f64, y: f64, z: f64, n: [f64; 3], psi: f64, r: f64) -> PlotSample {
    let r_w = [x, y, z];
    let r_s = [x + r * n[0], y + r * n[1], z + r * n[2]];
    let lat = [-psi.sin(), psi.cos(), 0.0];
    PlotSample {
        t,
        r_s,
        r_w,
        a: [r_s[0] + r * lat[0], r_s[1] + r * lat[1], r_s[2]],
        b: [r_s[0] - r * lat[0], r_s[1] - r * lat[1], r_s[2]],
        euler_deg: [
            (7.0 * t).to_degrees() % 360.0 - 180.0,
            20.0 * (0.9 * t).sin(),
            psi.to_degrees(),
        ],
        swing_deg: 40.0 * (1.3 * t).sin() * (-t / 30.0).exp(),
        hinge_deg: (7.0 * t).to_degrees(),
        omega_s: [
            0.5 * (0.9 * t).sin(),
            7.0 * (-t / 40.0).exp(),
            0.2 * (0.3 * t).cos(),
        ],
        theta_dot: 1.3 * (1.3 * t).cos() * (-t / 30.0).exp(),
        speed: 7.0 * (-t / 40.0).exp(),
        energy: 500.0 * (-t / 25.0).exp(),
        harvested: 100.0 * (1.0 - (-t / 25.0).exp()),
        dissipated: 400.0 * (1.0 - (-t / 25.0).exp()),
        wind_work: 0.0,
        motor_work: 0.0,
        normal_force: 980.0 + 50.0 * (2.0 * t).sin(),
        mu_req: 0.05 + 0.02 * (2.0 * t).cos(),
    }
}

/// A spiral from (−40, 40) into the crater's bottom, 60 s at 20 ms.
fn crater_run() -> Vec<PlotSample> {
    (0..3000)
        .map(|k| {
            let t = k as f64 * 0.02;
            let rho = 56.57 * (-t / 15.0).exp();
            let phi = 135f64.to_radians() - 0.12 * t;
            let (x, y) = (rho * phi.cos(), rho * phi.sin());
            let z = crater(x, y).unwrap_or(0.0);
            sample(
                t,
                x,
                y,
                z,
                crater_normal(x, y),
                phi - std::f64::consts::FRAC_PI_2,
                1.0,
            )
        })
        .collect()
}

/// A helix climbing a paraboloid `z = 0.01 (x² + y²)`.
fn helix_run() -> Vec<PlotSample> {
    (0..1200)
        .map(|k| {
            let t = k as f64 * 0.05;
            let rho = 10.0 + 0.3 * t;
            let phi = 0.4 * t;
            let (x, y) = (rho * phi.cos(), rho * phi.sin());
            let z = paraboloid(x, y).unwrap_or(0.0);
            let g = [-0.02 * x, -0.02 * y, 1.0];
            let m = (g[0] * g[0] + g[1] * g[1] + 1.0).sqrt();
            sample(
                t,
                x,
                y,
                z,
                [g[0] / m, g[1] / m, 1.0 / m],
                phi + std::f64::consts::FRAC_PI_2,
                0.5,
            )
        })
        .collect()
}

/// The hill and wave field of SPEC section 7.
fn wavefield(x: f64, y: f64) -> Option<f64> {
    let g1 = (40.0 - x) / 3.0;
    let g2 = 0.25 * ((x / 2.0).sin() + (2.0 * y).sin());
    let h1 = 0.5 * (1.0 + ((x - 40.0) / 8.0).tanh());
    let h2 = 0.5 * (1.0 + ((x - 80.0) / 8.0).tanh());
    Some((1.0 - h1) * g1 + (h1 - h2) * g2)
}

/// Rolling down the hill along x, weaving a little in the wave field (normal taken as up).
fn wavefield_run() -> Vec<PlotSample> {
    (0..3000)
        .map(|k| {
            let t = k as f64 * 0.02;
            let x = 110.0 * (1.0 - (-t / 20.0).exp());
            let y = -1.0 + 1.5 * (0.5 * t).sin() * (-(t - 20.0).powi(2) / 200.0).exp();
            let z = wavefield(x, y).unwrap_or(0.0);
            sample(t, x, y, z, [0.0, 0.0, 1.0], 0.05 * (0.5 * t).cos(), 1.0)
        })
        .collect()
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!("tw-plot-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The decoded RGB pixels of a PNG, after checking its signature and IHDR.
fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: PNG signature",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR", "{}: IHDR first", path.display());
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (w, h));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (w, h, buf)
}

/// Checks the SVG's shape: one `<svg …>` root closed at the end, balanced angle brackets.
fn read_svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let t = text.trim();
    assert!(
        t.starts_with("<svg"),
        "{}: starts with <svg",
        path.display()
    );
    assert!(
        t.ends_with("</svg>"),
        "{}: ends with </svg>",
        path.display()
    );
    assert_eq!(t.matches("<svg").count(), 1);
    assert_eq!(t.matches('<').count(), t.matches('>').count());
    text
}

/// How many pixels are within `tol` of `c` in each channel.
fn count_colour(rgb: &[u8], c: plotters::style::RGBColor, tol: i32) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| {
            (p[0] as i32 - c.0 as i32).abs() <= tol
                && (p[1] as i32 - c.1 as i32).abs() <= tol
                && (p[2] as i32 - c.2 as i32).abs() <= tol
        })
        .count()
}

fn check_all(dir: &Path, written: &[PathBuf]) {
    assert_eq!(written.len(), 2 * PLOT_NAMES.len());
    for name in PLOT_NAMES {
        let png = dir.join(format!("{name}.png"));
        let svg = dir.join(format!("{name}.svg"));
        assert!(written.contains(&png) && written.contains(&svg), "{name}");
        let (w, h, rgb) = read_png(&png);
        assert!(w >= 800 && h >= 600, "{name}: {w}×{h}");
        let non_white = rgb
            .chunks_exact(3)
            .filter(|p| p != &[255, 255, 255])
            .count();
        assert!(non_white > 1000, "{name}: PNG nearly blank");
        read_svg(&svg);
    }
    // Nothing but the plots: no temporary files left behind.
    let n = std::fs::read_dir(dir).unwrap().count();
    assert_eq!(n, written.len());
}

#[test]
fn crater_spiral_renders_every_plot() {
    let dir = TempDir::new("crater");
    let samples = crater_run();
    let input = PlotInput {
        title: "crater",
        samples: &samples,
        height: &crater,
        extent: Some([-60.0, 60.0, -60.0, 60.0]),
    };
    let t0 = std::time::Instant::now();
    let written = write_plots(&dir.0, &input).unwrap();
    eprintln!("crater plots rendered in {:?}", t0.elapsed());
    check_all(&dir.0, &written);

    // The tracks are drawn: pixels of the centre's and the contact point's colours.
    let (_, _, rgb) = read_png(&dir.0.join("trajectory_3d.png"));
    assert!(count_colour(&rgb, style::CENTRE, 8) > 500);
    assert!(count_colour(&rgb, style::CONTACT, 8) > 500);
    let svg = read_svg(&dir.0.join("trajectory_3d.svg"));
    for label in [
        "x (m)",
        "y (m)",
        "z (m)",
        "centre r_s",
        "contact point r_w",
        "lateral point A",
    ] {
        assert!(svg.contains(label), "3D view lacks {label:?}");
    }
    let svg = read_svg(&dir.0.join("attitude.svg"));
    for label in [
        "Euler angles (deg)",
        "time t (s)",
        "swing angle",
        "β roll",
        "ω_s (rad/s)",
    ] {
        assert!(svg.contains(label), "attitude lacks {label:?}");
    }
    let svg = read_svg(&dir.0.join("contact.svg"));
    assert!(svg.contains("normal force N (N)") && svg.contains("μ_req"));
    let svg = read_svg(&dir.0.join("energy.svg"));
    assert!(
        svg.contains("energy (J)")
            && svg.contains("harvested")
            && svg.contains("speed of the centre (m/s)")
    );
}

#[test]
fn helix_over_paraboloid_with_default_extent() {
    let dir = TempDir::new("helix");
    let samples = helix_run();
    let input = PlotInput {
        title: "helix",
        samples: &samples,
        height: &paraboloid,
        extent: None,
    };
    let written = write_plots(&dir.0, &input).unwrap();
    check_all(&dir.0, &written);
    let (_, _, rgb) = read_png(&dir.0.join("trajectory_3d.png"));
    assert!(count_colour(&rgb, style::CENTRE, 8) > 500);
}

#[test]
fn straight_run_over_wavefield_with_default_extent() {
    let dir = TempDir::new("wavefield");
    let samples = wavefield_run();
    let input = PlotInput {
        title: "wavefield",
        samples: &samples,
        height: &wavefield,
        extent: None,
    };
    let written = write_plots(&dir.0, &input).unwrap();
    check_all(&dir.0, &written);
}

#[test]
fn odd_input_never_panics() {
    let base = crater_run();
    let single = vec![base[0]];
    let mut nan = base[..400].to_vec();
    for (k, s) in nan.iter_mut().enumerate() {
        if k % 37 == 5 {
            s.r_s[0] = f64::NAN;
            s.euler_deg[1] = f64::NAN;
            s.energy = f64::INFINITY;
            s.mu_req = f64::NAN;
        }
    }
    let all_nan: Vec<PlotSample> = base[..10]
        .iter()
        .map(|s| PlotSample {
            t: f64::NAN,
            r_s: [f64::NAN; 3],
            r_w: [f64::NAN; 3],
            a: [f64::NAN; 3],
            b: [f64::NAN; 3],
            ..*s
        })
        .collect();
    let holes = |x: f64, y: f64| {
        if x > 0.0 {
            crater(x, y)
        } else if y > 0.0 {
            Some(f64::NAN)
        } else {
            None
        }
    };
    let undefined = |_: f64, _: f64| None;
    let flat = |_: f64, _: f64| Some(0.0);
    type Case<'a> = (
        &'a str,
        &'a [PlotSample],
        &'a dyn Fn(f64, f64) -> Option<f64>,
        Option<[f64; 4]>,
    );
    let cases: [Case; 7] = [
        ("empty", &[], &crater, None),
        ("single", &single, &crater, None),
        ("nan", &nan, &holes, None),
        ("all-nan", &all_nan, &crater, None),
        ("zero-extent", &single, &flat, Some([1.0, 1.0, 2.0, 2.0])),
        (
            "inverted-extent",
            &nan,
            &undefined,
            Some([5.0, -5.0, f64::NAN, 3.0]),
        ),
        ("flat", &base[..50], &flat, None),
    ];
    for (name, samples, height, extent) in cases {
        let dir = TempDir::new(name);
        let input = PlotInput {
            title: name,
            samples,
            height,
            extent,
        };
        let written = write_plots(&dir.0, &input).unwrap_or_else(|e| panic!("{name}: {e}"));
        for p in &written {
            if p.extension().is_some_and(|e| e == "png") {
                read_png(p);
            } else {
                read_svg(p);
            }
        }
        assert_eq!(written.len(), 10, "{name}");
    }
}

#[test]
fn unwritable_directory_is_an_io_error_with_the_path() {
    let dir = TempDir::new("blocked");
    std::fs::create_dir_all(&dir.0).unwrap();
    // A file where the output directory should be.
    let blocked = dir.0.join("not-a-dir");
    std::fs::write(&blocked, b"x").unwrap();
    let samples = crater_run();
    let input = PlotInput {
        title: "blocked",
        samples: &samples[..10],
        height: &crater,
        extent: None,
    };
    match write_plots(&blocked, &input) {
        Err(PlotError::Io { path, .. }) => assert!(path.starts_with(&blocked)),
        other => panic!("expected an IO error, got {other:?}"),
    }
}

/// 60 s sampled at 1 ms: curves are thinned (the SVGs stay small) and rendering stays quick.
#[test]
fn long_runs_are_thinned() {
    let dir = TempDir::new("long");
    let samples: Vec<PlotSample> = (0..60_000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let rho = 56.57 * (-t / 15.0).exp();
            let phi = 135f64.to_radians() - 0.12 * t;
            let (x, y) = (rho * phi.cos(), rho * phi.sin());
            let z = crater(x, y).unwrap_or(0.0);
            sample(t, x, y, z, crater_normal(x, y), phi, 1.0)
        })
        .collect();
    let input = PlotInput {
        title: "long",
        samples: &samples,
        height: &crater,
        extent: None,
    };
    let t0 = std::time::Instant::now();
    let written = write_plots(&dir.0, &input).unwrap();
    eprintln!("60 000 samples plotted in {:?}", t0.elapsed());
    check_all(&dir.0, &written);
    for name in [
        "attitude",
        "side_view",
        "energy",
        "contact",
        "trajectory_3d",
    ] {
        let len = std::fs::metadata(dir.0.join(format!("{name}.svg")))
            .unwrap()
            .len();
        // Unthinned, the attitude SVG alone would hold 8 × 60 000 points (≈ 6 MB).
        assert!(len < 1_500_000, "{name}.svg is {len} bytes");
    }
}

/// With a motor acting, the energy figure also draws the motor's work and the balance
/// `E + dissipated − wind − motor work` (flat at E(0) for consistent samples); a passive run's
/// figure has neither.
#[test]
fn energy_plot_shows_the_motor_work_when_a_motor_acts() {
    let passive = crater_run();
    let labels = |samples: &[PlotSample]| -> Vec<String> {
        let input = PlotInput {
            title: "crater",
            samples,
            height: &crater,
            extent: None,
        };
        super::series::energy(&input).panels[0]
            .lines
            .iter()
            .map(|l| l.label.clone())
            .collect()
    };
    assert!(!labels(&passive).iter().any(|l| l.contains("motor")));

    // A motor that put in 2 J/s: E grew by what the motor did beyond the losses.
    let e0 = passive[0].energy + passive[0].dissipated;
    let driven: Vec<PlotSample> = passive
        .iter()
        .map(|s| PlotSample {
            motor_work: 2.0 * s.t,
            wind_work: 0.5 * s.t,
            energy: e0 - s.dissipated + 2.5 * s.t,
            ..*s
        })
        .collect();
    let input = PlotInput {
        title: "crater",
        samples: &driven,
        height: &crater,
        extent: None,
    };
    let figure = super::series::energy(&input);
    let lines = &figure.panels[0].lines;
    let work = lines.iter().find(|l| l.label == "motor work").unwrap();
    assert_eq!(
        work.points.last().unwrap().1,
        2.0 * driven.last().unwrap().t
    );
    let balance = lines
        .iter()
        .find(|l| l.label == "E+diss−wind−motor")
        .unwrap();
    assert_eq!(balance.points.len(), driven.len());
    assert!(balance.points.iter().all(|&(_, b)| (b - e0).abs() < 1e-9));

    let dir = TempDir::new("driven");
    write_plots(&dir.0, &input).unwrap();
    let svg = read_svg(&dir.0.join("energy.svg"));
    assert!(
        svg.contains("motor work") && svg.contains("wind"),
        "energy.svg lacks the motor"
    );
}
