//! Analytic and consistency checks of the kinematics and the right-hand side: the incline of
//! SPEC section 8, `Π` against the no-slip velocity, `Π̇ ω̂` against a finite difference of
//! `Π ω̂`, and `M̂` formed blockwise against `Πᵀ M Π`.

mod common;

use common::{Crater, Incline, Rng, WaveField};
use tumbleweed_runtime::dynamics::mass_matrix;
use tumbleweed_runtime::kinematics::{dcm, hinge_dcm, pi, pi_dot};
use tumbleweed_runtime::nalgebra::{Matrix3, SVector, Vector2, Vector3, Vector4};
use tumbleweed_runtime::{InitialState, Rover, State, Surface, STATE_LEN};

/// Rolling about s2 = e_y from rest down `f = z + x tan φ`, damping and air off, `c_p = 0`:
/// the centre accelerates along the slope at exactly `g sin φ / (1 + J_s,22/(m r²))`.
#[test]
fn incline_acceleration_is_exact() {
    for &phi in &[0.05_f64, 0.3, 0.7, 1.1] {
        let mut p = *common::undamped_rover::<f64>().params();
        p.c_p = Vector3::zeros();
        let rover = Rover::new(p).unwrap();
        let surface = Incline { tan_phi: phi.tan() };
        let dynamics = common::dynamics(surface, rover, false);
        for &speed in &[0.0, 2.5] {
            let y0 = InitialState::at_rest(3.0, -2.0)
                .with_omega_s(Vector3::new(0.0, speed, 0.0))
                .build(&surface, p.r)
                .unwrap();
            let mut dydt = SVector::zeros();
            dynamics.rhs(&y0.0, &mut dydt).unwrap();
            let k = dynamics.terms(&y0.0).unwrap();
            // r̈_s = Π̇ω̂ (block 1) + Π ω̂̇ (block 1).
            let w_dot = State(dydt).omega_hat().xyz();
            let r_s_ddot = k.a1 - k.n.cross(&(k.c_si.transpose() * w_dot)) * p.r;
            let m = p.m_s + p.m_p;
            let expected = 9.81 * phi.sin() / (1.0 + p.j_s[(1, 1)] / (m * p.r * p.r));
            let downhill = Vector3::new(phi.cos(), 0.0, -phi.sin());
            let along = r_s_ddot.dot(&downhill);
            assert!(
                (along - expected).abs() <= 1e-12 * expected,
                "φ = {phi}: {along} vs {expected}"
            );
            // No acceleration off the slope direction.
            assert!((r_s_ddot - downhill * along).norm() <= 1e-12 * expected);
            // ṙ_s from the state's rolling speed.
            assert!((k.r_s_dot.dot(&downhill) - speed * p.r).abs() < 1e-13 * (1.0 + speed));
        }
    }
}

fn random_states<S: Surface<f64>>(
    surface: &S,
    height: fn(f64, f64) -> f64,
    seed: u64,
    count: usize,
) -> Vec<SVector<f64, STATE_LEN>> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let (x, y) = (rng.uniform(-40.0, 100.0), rng.uniform(-5.0, 5.0));
            let r_w = Vector3::new(x, y, height(x, y));
            let n = surface.eval(&r_w).grad.normalize();
            let mut s = State(SVector::zeros());
            s.set_r_w(&r_w);
            s.set_r_s(&(r_w + n));
            let q = Vector4::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            );
            s.set_q_si(&q.normalize());
            let th = rng.uniform(-3.0, 3.0);
            s.set_q_ps(&Vector2::new((th / 2.0).sin(), (th / 2.0).cos()));
            s.set_omega_s(&Vector3::new(
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
            ));
            s.set_theta_dot(rng.uniform(-3.0, 3.0));
            s.0
        })
        .collect()
}

/// `Π ω̂` gives the no-slip velocity `ṙ_s = −r n× C_siᵀ ω_s` and `ω_p = C_ps ω_s + e2 θ̇`;
/// `M̂` of the right-hand side equals `Πᵀ M Π` formed from the 9×9 matrices.
#[test]
fn pi_is_consistent_with_the_rhs() {
    let rover = common::paper_rover::<f64>();
    let dynamics = common::dynamics(Crater, rover, true);
    for y in random_states(&Crater, Crater::height, 7, 50) {
        let s = State(y);
        let k = dynamics.terms(&y).unwrap();
        let (c_si, c_ps) = (dcm(&s.q_si()), hinge_dcm(&s.q_ps()));
        let nu = pi(1.0, &k.n, &c_si, &c_ps) * s.omega_hat();
        let r_s_dot = -k.n.cross(&(c_si.transpose() * s.omega_s()));
        assert!((nu.fixed_rows::<3>(0) - r_s_dot).norm() < 1e-14 * (1.0 + r_s_dot.norm()));
        assert!((nu.fixed_rows::<3>(0) - k.r_s_dot).norm() < 1e-13);
        assert_eq!(nu.fixed_rows::<3>(3).into_owned(), s.omega_s());
        assert!((nu.fixed_rows::<3>(6) - k.omega_p).norm() < 1e-13);

        let pim = pi(1.0, &k.n, &c_si, &c_ps);
        let full = pim.transpose() * mass_matrix(&rover, &c_si, &c_ps) * pim;
        let blockwise = dynamics.m_hat(&y).unwrap();
        assert!((full - blockwise).norm() < 1e-12 * full.norm());
        assert!((full - full.transpose()).norm() < 1e-12 * full.norm());
    }
}

/// `Π̇ ω̂` (from `pi_dot` and from the right-hand side's `a₁`, `a₃`) equals the central
/// difference of `Π(y(t)) ω̂` along the motion with `ω̂` held fixed.
#[test]
fn pi_dot_matches_finite_differences() {
    check_pi_dot(Crater, random_states(&Crater, Crater::height, 11, 40));
    check_pi_dot(
        WaveField,
        random_states(&WaveField, WaveField::height, 12, 40),
    );
}

fn check_pi_dot<S: Surface<f64> + Copy + std::fmt::Debug>(
    surface: S,
    states: Vec<SVector<f64, STATE_LEN>>,
) {
    let rover = common::paper_rover::<f64>();
    let dynamics = common::dynamics(surface, rover, true);
    let nu_at = |y: &SVector<f64, STATE_LEN>, omega_hat: &Vector4<f64>| {
        let s = State(*y);
        let e = surface.eval(&s.r_w());
        let n = e.grad / e.grad.norm();
        pi(1.0, &n, &dcm(&s.q_si()), &hinge_dcm(&s.q_ps())) * omega_hat
    };
    let mut checked = 0;
    for y in states {
        let Ok(k) = dynamics.terms(&y) else { continue }; // too curved: not a state
        let s = State(y);
        let pd = pi_dot(
            1.0,
            &k.n,
            &k.n_dot,
            &k.c_si,
            &k.c_ps,
            &s.omega_s(),
            s.theta_dot(),
        ) * s.omega_hat();
        // The right-hand side's blocks agree with the 9×4 matrix.
        assert!((pd.fixed_rows::<3>(0) - k.a1).norm() < 1e-12 * (1.0 + k.a1.norm()));
        assert!((pd.fixed_rows::<3>(6) - k.a3).norm() < 1e-12 * (1.0 + k.a3.norm()));
        let mut dydt = SVector::zeros();
        dynamics.rhs(&y, &mut dydt).unwrap();
        for i in 12..16 {
            dydt[i] = 0.0; // hold ω̂ fixed: d/dt (Π ω̂₀) = Π̇ ω̂₀
        }
        let h = 1e-5;
        let w = s.omega_hat();
        let fd = (nu_at(&(y + dydt * h), &w) - nu_at(&(y - dydt * h), &w)) / (2.0 * h);
        assert!(
            (fd - pd).norm() < 1e-7 * (1.0 + pd.norm()),
            "{surface:?}: fd {fd} vs Π̇ω̂ {pd}"
        );
        checked += 1;
    }
    assert!(checked >= 30, "only {checked} states checked");
}

/// The builder puts the contact point on the surface (also where the surface is a wall) and
/// the centre at `r_w + r n`.
#[test]
fn initial_state_builder() {
    let s = common::crater_initial::<f64>().build(&Crater, 1.0).unwrap();
    assert!(Crater.value(&s.r_w()).abs() < 1e-15);
    assert_eq!((s.r_w().x, s.r_w().y), (-40.0, 40.0));
    let n = Crater.eval(&s.r_w()).grad.normalize();
    assert!((s.r_s() - s.r_w() - n).norm() < 1e-13);
    let w = common::wavefield_initial::<f64>()
        .build(&WaveField, 1.0)
        .unwrap();
    assert!((w.r_w().z - 40.0 / 3.0).abs() < 1e-3, "{}", w.r_w());
    assert!(WaveField.value(&w.r_w()).abs() < 1e-13);

    // A sphere x² + y² + z² = 25 seen from (5, 0): the vertical through it is tangent, so
    // Newton steps along ∇f instead and lands on the surface.
    #[derive(Debug)]
    struct Ball;
    impl Surface<f64> for Ball {
        fn eval(&self, p: &Vector3<f64>) -> tumbleweed_runtime::SurfaceEval<f64> {
            tumbleweed_runtime::SurfaceEval {
                f: p.norm_squared() - 25.0,
                grad: p * 2.0,
                hessian: Matrix3::identity() * 2.0,
            }
        }
        fn value(&self, p: &Vector3<f64>) -> f64 {
            p.norm_squared() - 25.0
        }
    }
    let b = InitialState::at_rest(5.2, 0.0).build(&Ball, 1.0).unwrap();
    assert!(Ball.value(&b.r_w()).abs() < 1e-12);
    assert!((b.r_s().norm() - 6.0).abs() < 1e-12);
    // A bad quaternion is rejected by name.
    let mut bad = InitialState::at_rest(0.0, 0.0);
    bad.q_si = Vector4::zeros();
    assert!(matches!(
        bad.build(&Crater, 1.0),
        Err(tumbleweed_runtime::StateError::BadQuaternion { field: "q_si" })
    ));
}

/// Too tight a hollow for the sphere is an error naming the place, not a silent jump.
#[test]
fn too_curved_surface_is_reported() {
    // The bowl z = (x² + y²)/(2ρ) has curvature radius ρ at the bottom; ρ = 0.9 < r = 1.
    #[derive(Debug, Clone, Copy)]
    struct Bowl(f64);
    impl Surface<f64> for Bowl {
        fn eval(&self, p: &Vector3<f64>) -> tumbleweed_runtime::SurfaceEval<f64> {
            let k = 1.0 / self.0;
            tumbleweed_runtime::SurfaceEval {
                f: p.z - 0.5 * k * (p.x * p.x + p.y * p.y),
                grad: Vector3::new(-k * p.x, -k * p.y, 1.0),
                hessian: Matrix3::from_diagonal(&Vector3::new(-k, -k, 0.0)),
            }
        }
        fn value(&self, p: &Vector3<f64>) -> f64 {
            self.eval(p).f
        }
    }
    let rover = common::paper_rover::<f64>();
    for (rho, ok) in [(0.9, false), (1.0005, false), (1.05, true)] {
        let d = common::dynamics(Bowl(rho), rover, false);
        let y = InitialState::at_rest(0.0, 0.0)
            .build(&Bowl(rho), 1.0)
            .unwrap();
        let mut dydt = SVector::zeros();
        let res = d.rhs(&y.0, &mut dydt);
        assert_eq!(res.is_ok(), ok, "ρ = {rho}: {res:?}");
        if let Err(e) = res {
            let msg = e.to_string();
            assert!(
                msg.starts_with("surface too curved for radius r = 1 at (0, 0, 0)"),
                "{msg}"
            );
        } else {
            // 1 + r κ_min = 1 − 1/ρ at the bottom.
            let m = d.terms(&y.0).unwrap().margin;
            assert!((m - (1.0 - 1.0 / rho)).abs() < 1e-14);
        }
    }
}
