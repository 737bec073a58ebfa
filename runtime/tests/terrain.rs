//! Terrain models (bicubic not-a-knot splines over elevation grids) under the dynamics: energy
//! is conserved undamped, the run stops where the contact point leaves the grid, a start off
//! the grid is refused; and the spline is C² across cell edges, its derivatives agree with
//! central differences, and evaluating it allocates nothing.

mod common;

use common::{Crater, Rng};
use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, HeightEval, HeightField};
use tumbleweed_runtime::{Finish, InitialState, Progress, Simulation, SimulationOptions, Surface};

/// A terrain model sampled from `height` on an `nx × ny` grid at spacing `d`, node `(i, j)`
/// at `(i d, j d)`.
fn model(
    nx: usize,
    ny: usize,
    d: f64,
    height: impl Fn(f64, f64) -> f64,
) -> HeightField<f64, Vec<f64>> {
    let mut c: Vec<f64> = (0..nx * ny)
        .map(|k| height((k % nx) as f64 * d, (k / nx) as f64 * d))
        .collect();
    fit_in_place(&mut c, nx, ny);
    HeightField::new(BicubicSpline::new(nx, ny, d, d, c).unwrap(), 1.0)
}

/// The crater of SPEC 7 sampled at 1 m over [−120, 120]², its centre at (120, 120) (the
/// undamped rover swings out to 70 m and more).
fn crater_model() -> HeightField<f64, Vec<f64>> {
    model(241, 241, 1.0, |x, y| Crater::height(x - 120.0, y - 120.0))
}

/// Undamped, without air, 40 s at 1e-10 on the sampled crater: |E − E0| < 1e-7 E0. (Undamped
/// the rover climbs out of the crater and leaves this grid at t ≈ 42.6 s.)
#[test]
fn energy_is_conserved_on_a_terrain_model() {
    let terrain = crater_model();
    let surface = &terrain;
    let dynamics = common::dynamics(surface, common::undamped_rover::<f64>(), false);
    let initial =
        InitialState::at_rest(80.0, 160.0).with_omega_s(common::crater_initial::<f64>().omega_s);
    let y0 = initial.build(&surface, 1.0).unwrap();
    let e0 = dynamics.energy(&y0.0).unwrap();
    let mut options = SimulationOptions::new(1e-10, 1e-10, 40.0);
    options.lost_contact = false;
    let mut sim = Simulation::new(dynamics, y0, &options).unwrap();
    let mut worst: f64 = 0.0;
    loop {
        let progress = sim.step().unwrap();
        let done = matches!(progress, Progress::Finished(_));
        if done {
            println!("{progress:?}");
        }
        let e = sim.dynamics().energy(&sim.state().0).unwrap();
        worst = worst.max((e - e0).abs());
        if done {
            break;
        }
    }
    println!(
        "E0 = {e0:.6} J, max |E − E0| = {worst:.3e} J, {:?}",
        sim.stats()
    );
    assert!(worst < 1e-7 * e0.abs(), "drift {worst:e} of {e0}");
    // The run stayed on the grid and ended at t_end.
    assert!((sim.t() - 40.0).abs() < 1e-12);
}

/// Down a 10 % slope towards −x the rover reaches the west edge of the grid: the run ends
/// with "left the terrain", the contact point on the edge.
#[test]
fn leaving_the_grid_stops_the_run_on_its_edge() {
    let terrain = model(31, 11, 1.0, |x, _| 0.1 * x);
    let surface = &terrain;
    let dynamics = common::dynamics(surface, common::paper_rover::<f64>(), true);
    let y0 = InitialState::at_rest(20.0, 5.0)
        .build(&surface, 1.0)
        .unwrap();
    let mut sim =
        Simulation::new(dynamics, y0, &SimulationOptions::new(1e-9, 1e-9, 120.0)).unwrap();
    let finish = sim.run_to_end().unwrap();
    let Finish::LeftTerrain { t, r_w } = finish else {
        panic!("expected to leave the terrain, got {finish:?}");
    };
    assert!(t > 1.0 && t < 100.0, "t = {t}");
    assert!(r_w.x.abs() < 1e-8, "on the west edge: r_w = {r_w}");
    assert_eq!(finish.t(), t);
}

/// A start off the grid is a state invalid at the start: the run ends there, at t = 0, as
/// "left the terrain" with the contact point where it was (issue 10, class 3).
#[test]
fn a_start_off_the_grid_ends_the_run_at_t0() {
    let terrain = model(11, 11, 1.0, |_, _| 0.0);
    let surface = &terrain;
    let dynamics = common::dynamics(surface, common::paper_rover::<f64>(), true);
    let y0 = InitialState::at_rest(12.0, 5.0)
        .build(&surface, 1.0)
        .unwrap();
    let mut sim = Simulation::new(dynamics, y0, &SimulationOptions::new(1e-9, 1e-9, 1.0)).unwrap();
    let finish = sim.run_to_end().unwrap();
    let Finish::LeftTerrain { t, r_w } = finish else {
        panic!("expected to leave the terrain at once, got {finish:?}");
    };
    assert_eq!(t, 0.0);
    assert_eq!((r_w.x, r_w.y), (12.0, 5.0));
    assert_eq!(sim.stats().n_accepted, 0, "no step taken");
}

fn rough_grid(nx: usize, ny: usize, dx: f64, dy: f64) -> BicubicSpline<f64, Vec<f64>> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut c: Vec<f64> = (0..nx * ny).map(|_| rng.uniform(-3.0, 3.0)).collect();
    fit_in_place(&mut c, nx, ny);
    BicubicSpline::new(nx, ny, dx, dy, c).unwrap()
}

/// The six outputs of two evaluations side by side, named: `(a.h, b.h, "h")`, ….
fn pairs(a: &HeightEval<f64>, b: &HeightEval<f64>) -> [(f64, f64, &'static str); 6] {
    [
        (a.h, b.h, "h"),
        (a.hx, b.hx, "hx"),
        (a.hy, b.hy, "hy"),
        (a.hxx, b.hxx, "hxx"),
        (a.hxy, b.hxy, "hxy"),
        (a.hyy, b.hyy, "hyy"),
    ]
}

/// Across every cell edge (in x and in y, ends included), h, ∇h and the Hessian are the same
/// on both sides to 1e-9: the spline is C² (random heights, so nothing is smooth by luck).
#[test]
fn second_derivatives_are_continuous_across_cell_edges() {
    let (nx, ny, dx, dy) = (12, 9, 0.8, 1.7);
    let s = rough_grid(nx, ny, dx, dy);
    let eps = 1e-11;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
    let check = |p: (f64, f64), q: (f64, f64), at: &str| {
        for (u, v, what) in pairs(&s.eval(p.0, p.1), &s.eval(q.0, q.1)) {
            assert!(close(u, v), "{what} jumps at {at}: {u} vs {v}");
        }
    };
    for i in 1..nx - 1 {
        for k in 0..7 {
            let y = k as f64 / 6.0 * (ny - 1) as f64 * dy;
            let x = i as f64 * dx;
            check((x - eps, y), (x + eps, y), &format!("x = {x}, y = {y}"));
        }
    }
    for j in 1..ny - 1 {
        for k in 0..7 {
            let x = k as f64 / 6.0 * (nx - 1) as f64 * dx;
            let y = j as f64 * dy;
            check((x, y - eps), (x, y + eps), &format!("x = {x}, y = {y}"));
        }
    }
}

/// ∇h and the Hessian against central differences of h and ∇h, at random points of a rough
/// grid (including the non-uniform end cells).
#[test]
fn derivatives_match_central_differences() {
    let (nx, ny, dx, dy) = (10, 8, 0.5, 0.75);
    let s = rough_grid(nx, ny, dx, dy);
    let mut rng = Rng(42);
    let d = 1e-6;
    for _ in 0..500 {
        let x = rng.uniform(d, (nx - 1) as f64 * dx - d);
        let y = rng.uniform(d, (ny - 1) as f64 * dy - d);
        let e = s.eval(x, y);
        assert!((e.h - s.value(x, y)).abs() < 1e-13);
        let (xp, xm, yp, ym) = (
            s.eval(x + d, y),
            s.eval(x - d, y),
            s.eval(x, y + d),
            s.eval(x, y - d),
        );
        let tol = |v: f64| 1e-5 * (1.0 + v.abs());
        assert!(((xp.h - xm.h) / (2.0 * d) - e.hx).abs() < tol(e.hx));
        assert!(((yp.h - ym.h) / (2.0 * d) - e.hy).abs() < tol(e.hy));
        assert!(((xp.hx - xm.hx) / (2.0 * d) - e.hxx).abs() < tol(e.hxx));
        assert!(((yp.hx - ym.hx) / (2.0 * d) - e.hxy).abs() < tol(e.hxy));
        assert!(((xp.hy - xm.hy) / (2.0 * d) - e.hxy).abs() < tol(e.hxy));
        assert!(((yp.hy - ym.hy) / (2.0 * d) - e.hyy).abs() < tol(e.hyy));
    }
}

/// The surface is `f = z − s h`: its gradient and Hessian are h's, scaled and signed, and its
/// domain is the grid.
#[test]
fn height_field_surface_and_domain() {
    let s = rough_grid(6, 7, 2.0, 3.0);
    let mut f = HeightField::new(s.clone(), 2.5);
    let p = tumbleweed_runtime::nalgebra::Vector3::new(3.1, 7.7, 0.4);
    let (e, h) = (f.eval(&p), s.eval(p.x, p.y));
    assert!((e.f - (0.4 - 2.5 * h.h)).abs() < 1e-14 && (f.value(&p) - e.f).abs() < 1e-14);
    // Equal up to rounding: the surface folds −s/dy into one factor, h_y is (·/dy) then ·s.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
    let want = [-2.5 * h.hx, -2.5 * h.hy, 1.0];
    assert!(
        (0..3).all(|k| close(e.grad[k], want[k])),
        "{:?} vs {want:?}",
        e.grad
    );
    assert!(close(e.hessian[(0, 1)], -2.5 * h.hxy));
    // A height field (`Surface::HEIGHT_FIELD`, which lets the right-hand side skip these
    // entries): ∂f/∂z = 1 and the Hessian's third row and column are zero, on and off the grid.
    const { assert!(<HeightField<f64, Vec<f64>> as Surface<f64>>::HEIGHT_FIELD) };
    for p in [p, p.map(|v| v * 3.0 - 8.0)] {
        let e = f.eval(&p);
        assert_eq!(e.grad.z, 1.0);
        assert!((0..3).all(|k| e.hessian[(2, k)] == 0.0 && e.hessian[(k, 2)] == 0.0));
    }
    let d = f.domain().unwrap();
    assert_eq!((d.x_min, d.x_max, d.y_min, d.y_max), (0.0, 10.0, 0.0, 18.0));
    use tumbleweed_runtime::SurfaceParams;
    assert_eq!(f.param_name(0), "relief");
    f.set_param_value(0, 1.0);
    assert_eq!(f.relief(), 1.0);
}

/// The `f64` kernel of the cells away from the ends (two-wide vectors) and the general path
/// every other cell and number type takes give the same h, ∇h and Hessian, bit for bit, on
/// and off the grid; most of the points land in such cells.
#[test]
fn the_f64_interior_kernel_matches_the_general_path() {
    let (nx, ny, dx, dy) = (23, 17, 0.7, 1.3);
    let s = rough_grid(nx, ny, dx, dy);
    let factors = s.factors(-1.7);
    let mut rng = Rng(7);
    let mut interior = 0;
    for _ in 0..4000 {
        let x = rng.uniform(-2.0, (nx - 1) as f64 * dx + 2.0);
        let y = rng.uniform(-2.0, (ny - 1) as f64 * dy + 2.0);
        let (i, u, j, v) = s.locate(x, y);
        let (a, b) = (
            s.eval_scaled(x, y, &factors),
            s.eval_cell(i, u, j, v, &factors),
        );
        for (got, want, what) in pairs(&a, &b) {
            assert_eq!(got, want, "{what} at ({x}, {y})");
        }
        if (1..=nx - 3).contains(&i) && (1..=ny - 3).contains(&j) {
            interior += 1;
        }
    }
    assert!(
        interior > 2000,
        "{interior} of 4000 points in interior cells"
    );
}
