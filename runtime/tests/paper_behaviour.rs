//! SPEC section 7: what the paper reports, at rtol = atol = 1e-6 over 60 s with the paper's
//! rover and environment. Measured figures are printed (`--nocapture`); the assertions are
//! the reported behaviour, not tuned numbers.

mod common;

use common::{Crater, WaveField};
use tumbleweed_runtime::{
    Components, Dynamics, Finish, InitialState, Rover, Simulation, SimulationOptions, Surface,
};

/// One sample of a run.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    x: f64,
    y: f64,
    speed: f64,
    roll: f64,
    yaw: f64,
    swing: f64,
    normal: f64,
    mu: f64,
    margin: f64,
}

fn run<S: Surface<f64> + Copy>(
    surface: S,
    rover: Rover<f64>,
    initial: InitialState<f64>,
) -> Vec<Sample> {
    let dynamics = Dynamics::new(surface, rover, common::environment(true)).unwrap();
    let y0 = initial.build(&surface, rover.params().r).unwrap();
    let mut sim = Simulation::new(dynamics, y0, &SimulationOptions::new(1e-6, 1e-6, 60.0)).unwrap();
    let mut samples = Vec::new();
    let d = *sim.dynamics();
    let finish = sim
        .run(0.01, |t, s| {
            let g = d.diagnostics(&s.0).unwrap();
            samples.push(Sample {
                t,
                x: s.r_s().x,
                y: s.r_s().y,
                speed: g.speed,
                roll: g.euler.y.to_degrees(),
                yaw: g.euler.z.to_degrees(),
                swing: g.swing_angle.to_degrees(),
                normal: g.normal_force,
                mu: g.mu_required.unwrap_or(f64::INFINITY),
                margin: g.curvature_margin,
            })
        })
        .unwrap();
    assert_eq!(finish, Finish::ReachedEnd { t: 60.0 });
    println!("{:?}, max residuals {:?}", sim.stats(), sim.max_residuals());
    samples
}

/// Unwraps a sequence of angles in degrees (jumps over ±180° removed).
fn unwrap(angles: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for a in angles {
        match out.last() {
            None => out.push(a),
            Some(&prev) => {
                let mut d = a - prev;
                d -= 360.0 * (d / 360.0).round();
                out.push(prev + d);
            }
        }
    }
    out
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    })
}

fn window(s: &[Sample], t0: f64, t1: f64) -> impl Iterator<Item = &Sample> {
    s.iter().filter(move |p| p.t >= t0 && p.t <= t1)
}

#[test]
fn crater_rover_veers_to_the_centre_and_stays() {
    let s = run(Crater, common::paper_rover(), common::crater_initial());
    let last = s.last().unwrap();
    let end_dist = last.x.hypot(last.y);
    let swing = unwrap(s.iter().map(|p| p.swing));
    let (sw_lo, sw_hi) = range(swing.iter().copied());
    let (roll_lo, roll_hi) = range(s.iter().map(|p| p.roll));
    let yaw = unwrap(s.iter().map(|p| p.yaw));
    let yaw_at = |t: f64| yaw[(t / 0.01).round() as usize];
    let (n_lo, _) = range(s.iter().map(|p| p.normal));
    let (_, mu_hi) = range(s.iter().map(|p| p.mu));
    println!(
        "crater: end ({:.3}, {:.3}), {end_dist:.3} m from the centre, speed {:.3} m/s at 60 s",
        last.x, last.y, last.speed
    );
    println!(
        "  roll β in [{roll_lo:.2}, {roll_hi:.2}]°, unwrapped swing in [{sw_lo:.2}, {sw_hi:.2}]°"
    );
    println!(
        "  yaw γ at 5/10/20/30/60 s: {:.2} {:.2} {:.2} {:.2} {:.2}°",
        yaw_at(5.0),
        yaw_at(10.0),
        yaw_at(20.0),
        yaw_at(30.0),
        yaw_at(60.0)
    );
    for k in 0..6 {
        let (_, peak) = range(window(&s, 10.0 * k as f64, 10.0 * (k + 1) as f64).map(|p| p.speed));
        println!(
            "  speed peak in [{}, {}] s: {peak:.3} m/s",
            10 * k,
            10 * (k + 1)
        );
    }
    println!("  min normal force {n_lo:.2} N, max μ_req {mu_hi:.3}");
    // Veers towards the centre: the straight line would keep y = 40.
    let (min_y, _) = range(window(&s, 0.0, 20.0).map(|p| p.y));
    assert!(min_y < 35.0, "no veer: min y {min_y}");
    assert!(end_dist < 2.0, "ends {end_dist} m from the centre");
    assert!(
        roll_lo >= -25.0 && roll_hi <= 25.0,
        "roll [{roll_lo}, {roll_hi}]"
    );
    assert!(
        sw_lo > -180.0 && sw_hi < 180.0,
        "swing over the top: [{sw_lo}, {sw_hi}]"
    );
    assert!(n_lo > 0.0);
}

struct WaveSummary {
    roll_slope: f64,
    yaw_slope: f64,
    roll_field: f64,
    yaw_field: f64,
    roll_late: f64,
    yaw_late_swing: f64,
    /// Largest |β| in each 10-s window.
    roll_windows: [f64; 6],
}

fn wavefield(rover: Rover<f64>, label: &str) -> WaveSummary {
    let s = run(WaveField, rover, common::wavefield_initial());
    let amp = |t0: f64, t1: f64, f: fn(&Sample) -> f64| {
        let (lo, hi) = range(window(&s, t0, t1).map(f));
        lo.abs().max(hi.abs())
    };
    let yaw = unwrap(s.iter().map(|p| p.yaw));
    let yaw_swing = |t0: f64, t1: f64| {
        let (lo, hi) = range(
            yaw.iter()
                .zip(&s)
                .filter(|(_, p)| p.t >= t0 && p.t <= t1)
                .map(|(y, _)| *y),
        );
        hi - lo
    };
    let entry = s.iter().find(|p| p.x > 40.0).map_or(f64::NAN, |p| p.t);
    let w = WaveSummary {
        roll_slope: amp(0.0, 7.0, |p| p.roll),
        yaw_slope: yaw_swing(0.0, 7.0),
        roll_field: amp(7.0, 20.0, |p| p.roll),
        yaw_field: yaw_swing(7.0, 20.0),
        roll_late: amp(50.0, 60.0, |p| p.roll),
        yaw_late_swing: yaw_swing(50.0, 60.0),
        roll_windows: [0, 1, 2, 3, 4, 5]
            .map(|k| amp(10.0 * k as f64, 10.0 * (k + 1) as f64, |p| p.roll)),
    };
    let last = s.last().unwrap();
    let (margin, _) = range(s.iter().map(|p| p.margin));
    let (n_lo, _) = range(s.iter().map(|p| p.normal));
    let (_, mu_hi) = range(s.iter().map(|p| p.mu));
    println!(
        "wavefield {label}: smallest 1 + r κ_min {margin:.4}, min normal force {n_lo:.1} N, max μ_req {mu_hi:.3}"
    );
    println!(
        "wavefield {label}: centre passes x = 40 at {entry:.2} s, at 60 s ({:.2}, {:.2}) at {:.2} m/s",
        last.x, last.y, last.speed
    );
    for k in 0..6 {
        let (t0, t1) = (10.0 * k as f64, 10.0 * (k + 1) as f64);
        println!(
            "  [{t0:>2}, {t1:>2}] s: max |β| {:6.2}°, yaw excursion {:6.2}°",
            amp(t0, t1, |p| p.roll),
            yaw_swing(t0, t1)
        );
    }
    println!(
        "  slope (0–7 s): |β| ≤ {:.3}°, yaw {:.3}°; field (7–20 s): |β| ≤ {:.2}°, yaw {:.2}°; 50–60 s: |β| ≤ {:.2}°, yaw {:.2}°",
        w.roll_slope, w.yaw_slope, w.roll_field, w.yaw_field, w.roll_late, w.yaw_late_swing
    );
    w
}

#[test]
fn wavefield_roll_is_excited_then_damped_and_larger_without_annulus() {
    let with = wavefield(common::paper_rover(), "with annulus");
    let mut c = Components::paper();
    c.m_sa = 0.0;
    let without = wavefield(
        Rover::from_components(&c).unwrap(),
        "without annulus (m_SA = 0)",
    );
    // Little roll or yaw on the slope, excited in the wave field, damped out by 60 s.
    // "Little" is relative to what the wave field excites: below a tenth of it. (Measured:
    // roll 0.65° and yaw 2.2° over 0–7 s — the blend towards the waves starts before x = 40 —
    // against 19.5° and 26° in 7–20 s.)
    assert!(with.roll_slope < 1.0);
    assert!(with.roll_slope < 0.1 * with.roll_field);
    assert!(with.yaw_slope < 0.1 * with.yaw_field);
    assert!(with.roll_late < 0.5 * with.roll_field);
    // Clearly larger roll excursions without the annulus: the peak in the wave field and the
    // largest roll of every later 10-s window exceed those with the annulus by more than a
    // quarter. (Measured: 29° against 19.5° at the peak, 6.4° against 0.8° in 50–60 s; the
    // oscillation decays more slowly without the annulus but does not grow as the paper says
    // it would.)
    assert!(without.roll_field > 1.25 * with.roll_field);
    for k in 1..6 {
        assert!(
            without.roll_windows[k] > 1.25 * with.roll_windows[k],
            "window {k}: {} vs {}",
            without.roll_windows[k],
            with.roll_windows[k]
        );
    }
}
