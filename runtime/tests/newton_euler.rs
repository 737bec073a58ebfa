//! SPEC section 8: the reduced equations agree with an independent formulation.
//!
//! The reference is Newton–Euler for the two bodies — the sphere (mass `m_S`, centre `r_s`,
//! `J_s` about the centre) and the pendulum (mass `m_P`, first moment `c_p` and second moment
//! `J_p` about the pivot at `r_s`) — with the contact force `F` at the contact point, the hinge
//! force `R` and the two hinge torque components `τ_h` (about p1 and p3) as unknowns, next to
//! the accelerations `r̈_s`, `ω̇_s` (F_s) and `ω̇_p` (F_p): 17 unknowns, 17 equations
//! (2 × 6 balance equations, 3 no-slip and 2 hinge constraints at acceleration level), solved
//! by dense LU. Attitudes come from nalgebra's `UnitQuaternion` / `Rotation3` (`C = Rᵀ`), not
//! from the runtime, and neither `Π` nor `M̂` appears. The hinge motor's torque `τ_m` enters
//! as `+τ_m e2` on the pendulum and `−τ_m e2` on the sphere, beside the generator's pair.

mod common;

use common::{Crater, Rng, WaveField};
use tumbleweed_runtime::integrate::{Dopri5, FnSystem, Options};
use tumbleweed_runtime::nalgebra::{
    DMatrix, DVector, Matrix3, Quaternion, Rotation3, SVector, UnitQuaternion, Vector3, Vector4,
};
use tumbleweed_runtime::{Dynamics, Environment, Rover, State, Surface, STATE_LEN};

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    a.cross_matrix()
}

/// `(ω̇_s, θ̈)` by Newton–Euler with constraint forces as unknowns.
fn newton_euler<S: Surface<f64>>(
    surface: &S,
    rover: &Rover<f64>,
    env: &Environment<f64>,
    tau_m: f64,
    y: &SVector<f64, STATE_LEN>,
) -> Vector4<f64> {
    newton_euler_full(surface, rover, env, tau_m, y).2
}

/// `(ṙ_s, ṙ_w, (ω̇_s, θ̈))` by Newton–Euler, with the motor torque `tau_m` on the hinge.
fn newton_euler_full<S: Surface<f64>>(
    surface: &S,
    rover: &Rover<f64>,
    env: &Environment<f64>,
    tau_m: f64,
    y: &SVector<f64, STATE_LEN>,
) -> (Vector3<f64>, Vector3<f64>, Vector4<f64>) {
    let p = rover.params();
    let s = State(*y);
    let (r, g) = (p.r, env.g);
    let q = s.q_si();
    let c_si = UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
        .to_rotation_matrix()
        .into_inner()
        .transpose();
    let qp = s.q_ps();
    let theta = 2.0 * qp.x.atan2(qp.y);
    let c_ps = Rotation3::from_axis_angle(&Vector3::y_axis(), theta)
        .into_inner()
        .transpose();
    let c_pi = c_ps * c_si;
    let w = s.omega_s();
    let th_d = s.theta_dot();
    let e2 = Vector3::y();
    let w_p = c_ps * w + e2 * th_d;

    // Contact geometry: r_s = r_w + r n(r_w) ⇒ ṙ_s = (1 + r Dn) ṙ_w, Dn = (1 − nnᵀ) H/‖∇f‖.
    let ev = surface.eval(&s.r_w());
    let gn = ev.grad.norm();
    let n = ev.grad / gn;
    let dn = (Matrix3::identity() - n * n.transpose()) * ev.hessian / gn;
    let w_i = c_si.transpose() * w;
    // No slip: the material point at r_s − r n has zero velocity.
    let r_s_dot = -w_i.cross(&(-n * r));
    let r_w_dot = (Matrix3::identity() + dn * r)
        .lu()
        .solve(&r_s_dot)
        .expect("1 + r Dn invertible");
    let n_dot = dn * r_w_dot;

    // External actions: damping and drag on the centre, spin damping, generator and motor
    // torques (an action–reaction pair about the hinge axis).
    let v_rel = env.wind - r_s_dot;
    let f_ext = v_rel
        * (0.5 * env.air_density * env.frontal_area * env.drag_coefficient * v_rel.norm())
        - r_s_dot * p.b_r;
    let n_s = c_si * n;
    let tau_spin = -n_s * (p.b_s * n_s.dot(&w));
    let tau_gen_s = e2 * (p.b_p * th_d - tau_m); // on the sphere
    let tau_gen_p = e2 * (tau_m - p.b_p * th_d); // on the pendulum

    // Unknowns: r̈_s 0..3, ω̇_s 3..6, ω̇_p 6..9, F 9..12, R 12..15, τ_h (p1, p3) 15..17.
    let mut a = DMatrix::<f64>::zeros(17, 17);
    let mut b = DVector::<f64>::zeros(17);
    let i3 = Matrix3::identity();
    let mut put = |row: usize, col: usize, m: &Matrix3<f64>| {
        a.view_mut((row, col), (3, 3)).copy_from(m);
    };
    // Sphere, translation (F_i): m_S r̈_s = F − R − m_S g e3 + f_ext.
    put(0, 0, &(i3 * p.m_s));
    put(0, 9, &-i3);
    put(0, 12, &i3);
    let rhs0 = -Vector3::z() * (p.m_s * g) + f_ext;
    // Sphere, rotation about its centre (F_s):
    // J_s ω̇_s + ω×J_s ω = (C_si r_c) × (C_si F) − C_psᵀ τ_h + τ_spin + τ_gen,s, r_c = −r n.
    let r_c_s = c_si * (-n * r);
    put(3, 3, &p.j_s);
    put(3, 9, &(-skew(&r_c_s) * c_si));
    let rhs3 = -w.cross(&(p.j_s * w)) + tau_spin + tau_gen_s;
    // Pendulum, translation (F_i): m_P r̈_s + C_piᵀ(ω̇_p × c_p + ω_p × (ω_p × c_p)) = R − m_P g e3.
    put(6, 0, &(i3 * p.m_p));
    put(6, 6, &(-c_pi.transpose() * skew(&p.c_p)));
    put(6, 12, &-i3);
    let rhs6 = -Vector3::z() * (p.m_p * g) - c_pi.transpose() * w_p.cross(&w_p.cross(&p.c_p));
    // Pendulum, rotation about the pivot (F_p):
    // J_p ω̇_p + ω_p×J_p ω_p + c_p × (C_pi r̈_s) = τ_h + c_p × (−g C_pi e3) + τ_gen,p.
    put(9, 6, &p.j_p);
    put(9, 0, &(skew(&p.c_p) * c_pi));
    let rhs9 = -w_p.cross(&(p.j_p * w_p)) - p.c_p.cross(&(c_pi * Vector3::z())) * g + tau_gen_p;
    // No slip at acceleration level: r̈_s = r (C_siᵀ ω̇_s) × n + r ω_i × ṅ.
    put(12, 0, &i3);
    put(12, 3, &(skew(&n) * c_si.transpose() * r));
    let rhs12 = w_i.cross(&n_dot) * r;
    for i in 0..3 {
        b[i] = rhs0[i];
        b[3 + i] = rhs3[i];
        b[6 + i] = rhs6[i];
        b[9 + i] = rhs9[i];
        b[12 + i] = rhs12[i];
    }
    // τ_h = τ1 p1 + τ3 p3 on the pendulum (F_p), −C_psᵀ τ_h on the sphere.
    for (k, axis) in [(15, 0usize), (16, 2usize)] {
        let mut e = Vector3::zeros();
        e[axis] = 1.0;
        let on_sphere = c_ps.transpose() * e;
        for i in 0..3 {
            a[(3 + i, k)] = on_sphere[i];
            a[(9 + i, k)] = -e[i];
        }
    }
    // Hinge at acceleration level: e_kᵀ(ω̇_p − C_ps ω̇_s + θ̇ e2 × C_ps ω_s) = 0, k = 1, 3.
    let hinge = e2.cross(&(c_ps * w)) * th_d;
    for (row, axis) in [(15, 0usize), (16, 2usize)] {
        a[(row, 6 + axis)] = 1.0;
        for j in 0..3 {
            a[(row, 3 + j)] = -c_ps[(axis, j)];
        }
        b[row] = -hinge[axis];
    }
    let x = a.lu().solve(&b).expect("Newton–Euler system is regular");
    let w_dot = Vector3::new(x[3], x[4], x[5]);
    let wp_dot = Vector3::new(x[6], x[7], x[8]);
    let th_dd = (wp_dot - c_ps * w_dot).y;
    (
        r_s_dot,
        r_w_dot,
        Vector4::new(w_dot.x, w_dot.y, w_dot.z, th_dd),
    )
}

/// A random consistent state with the contact point above `(x, y)` on a height field.
fn random_state<S: Surface<f64>>(
    rng: &mut Rng,
    surface: &S,
    x: f64,
    y: f64,
    h: f64,
    r: f64,
) -> SVector<f64, STATE_LEN> {
    let r_w = Vector3::new(x, y, h);
    let e = surface.eval(&r_w);
    assert!(e.f.abs() < 1e-12);
    let n = e.grad.normalize();
    let q = Vector4::new(
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
    )
    .normalize();
    let th = rng.uniform(-3.1, 3.1);
    let mut s = State(SVector::zeros());
    s.set_r_w(&r_w);
    s.set_r_s(&(r_w + n * r));
    s.set_q_si(&q);
    s.set_q_ps(&tumbleweed_runtime::nalgebra::Vector2::new(
        (th / 2.0).sin(),
        (th / 2.0).cos(),
    ));
    s.set_omega_s(&Vector3::new(
        rng.uniform(-8.0, 8.0),
        rng.uniform(-8.0, 8.0),
        rng.uniform(-8.0, 8.0),
    ));
    s.set_theta_dot(rng.uniform(-5.0, 5.0));
    s.0
}

fn compare<S: Surface<f64> + Copy>(
    surface: S,
    height: fn(f64, f64) -> f64,
    xr: (f64, f64),
    yr: (f64, f64),
    seed: u64,
) {
    let mut rng = Rng(seed);
    let mut worst: f64 = 0.0;
    // The last case is a rover without the paper's symmetry (the general form of the
    // right-hand side; the others take its axial form).
    let cases = [
        (false, false, false),
        (true, true, false),
        (true, false, false),
        (false, true, false),
        (true, true, true),
    ];
    for (damped, air, general) in cases {
        let rover = match (general, damped) {
            (true, _) => common::general_rover(),
            (false, true) => common::paper_rover(),
            (false, false) => common::undamped_rover(),
        };
        let env = common::environment(air);
        let dynamics = Dynamics::new(surface, rover, env).unwrap();
        let mut checked = 0;
        while checked < 60 {
            let (x, y) = (rng.uniform(xr.0, xr.1), rng.uniform(yr.0, yr.1));
            let yv = random_state(&mut rng, &surface, x, y, height(x, y), rover.params().r);
            let mut dydt = SVector::zeros();
            match dynamics.rhs(&yv, &mut dydt) {
                Ok(()) => {}
                // Points where the wavefield is too tight for the sphere are not states.
                Err(tumbleweed_runtime::DynamicsError::TooCurved { .. }) => continue,
                Err(e) => panic!("{e}"),
            }
            let reduced = State(dydt).omega_hat();
            let reference = newton_euler(&surface, &rover, &env, 0.0, &yv);
            let rel = (reduced - reference).norm() / reference.norm();
            assert!(
                rel < 1e-10,
                "damped {damped} air {air} general {general} at ({x}, {y}): reduced {reduced} vs Newton–Euler {reference}, rel {rel:e}"
            );
            worst = worst.max(rel);
            checked += 1;
        }
    }
    println!("worst relative difference: {worst:e}");
}

#[test]
fn reduced_equations_match_newton_euler_on_crater() {
    compare(
        Crater,
        Crater::height,
        (-50.0, 50.0),
        (-50.0, 50.0),
        0x1234_5678_9abc_def1,
    );
}

#[test]
fn reduced_equations_match_newton_euler_on_wavefield() {
    compare(
        WaveField,
        WaveField::height,
        (-5.0, 120.0),
        (-6.0, 6.0),
        0x0fed_cba9_8765_4321,
    );
}

/// The hinge motor: at 120 random states per surface (240 in all), each with its own
/// non-zero torque `τ_m` in ±60 N·m (two thirds of the pendulum's largest gravity torque
/// `g ‖c_p‖ ≈ 93 N·m`), the reduced `ω̂̇` equals Newton–Euler's to 1e-12 relative, and the
/// torque's own effect (the difference from the same state without it) to 1e-10 of itself.
#[test]
fn motor_torque_matches_newton_euler() {
    fn check<S: Surface<f64> + Copy>(
        surface: S,
        height: fn(f64, f64) -> f64,
        xr: (f64, f64),
        yr: (f64, f64),
        seed: u64,
    ) -> usize {
        let mut rng = Rng(seed);
        let rover = common::paper_rover();
        let env = common::environment(true);
        let passive = Dynamics::new(surface, rover, env).unwrap();
        let (mut worst, mut worst_effect): (f64, f64) = (0.0, 0.0);
        let mut checked = 0;
        while checked < 120 {
            let (x, y) = (rng.uniform(xr.0, xr.1), rng.uniform(yr.0, yr.1));
            let yv = random_state(&mut rng, &surface, x, y, height(x, y), rover.params().r);
            let mut tau_m = rng.uniform(-60.0, 60.0);
            if tau_m.abs() < 0.5 {
                tau_m = 0.5_f64.copysign(tau_m);
            }
            let mut driven = passive;
            driven.set_motor_torque(tau_m);
            assert_eq!(driven.motor_torque(), tau_m);
            let (mut d1, mut d0) = (SVector::zeros(), SVector::zeros());
            match driven.rhs(&yv, &mut d1) {
                Ok(()) => {}
                Err(tumbleweed_runtime::DynamicsError::TooCurved { .. }) => continue,
                Err(e) => panic!("{e}"),
            }
            passive.rhs(&yv, &mut d0).unwrap();
            let reduced = State(d1).omega_hat();
            let reference = newton_euler(&surface, &rover, &env, tau_m, &yv);
            let rel = (reduced - reference).norm() / reference.norm();
            assert!(
                rel <= 1e-12,
                "τ_m {tau_m} at ({x}, {y}): reduced {reduced} vs Newton–Euler {reference}, rel {rel:e}"
            );
            let effect = reduced - State(d0).omega_hat();
            let effect_ref = reference - newton_euler(&surface, &rover, &env, 0.0, &yv);
            let rel_effect = (effect - effect_ref).norm() / effect_ref.norm();
            assert!(
                rel_effect <= 1e-10,
                "τ_m {tau_m} at ({x}, {y}): effect {effect} vs {effect_ref}, rel {rel_effect:e}"
            );
            worst = worst.max(rel);
            worst_effect = worst_effect.max(rel_effect);
            checked += 1;
        }
        println!("worst relative difference {worst:e}, of the torque's effect {worst_effect:e}");
        checked
    }
    let n = check(
        Crater,
        Crater::height,
        (-50.0, 50.0),
        (-50.0, 50.0),
        0x6d6f_746f_7231,
    ) + check(
        WaveField,
        WaveField::height,
        (-5.0, 120.0),
        (-6.0, 6.0),
        0x6d6f_746f_7232,
    );
    assert!(n >= 200);
}

/// The hand-typed gradients and Hessians of the test surfaces equal central differences.
#[test]
fn test_surfaces_derivatives_match_finite_differences() {
    let mut rng = Rng(99);
    for _ in 0..100 {
        let p = Vector3::new(
            rng.uniform(-60.0, 120.0),
            rng.uniform(-40.0, 40.0),
            rng.uniform(-5.0, 15.0),
        );
        check_fd(&Crater, &p);
        check_fd(&WaveField, &p);
    }
}

fn check_fd<S: Surface<f64>>(s: &S, p: &Vector3<f64>) {
    let h = 1e-5;
    let e = s.eval(p);
    assert_eq!(e.f, s.value(p));
    for i in 0..3 {
        let mut d = Vector3::zeros();
        d[i] = h;
        let (ep, em) = (s.eval(&(p + d)), s.eval(&(p - d)));
        let fd = (ep.f - em.f) / (2.0 * h);
        assert!(
            (fd - e.grad[i]).abs() < 1e-8 * (1.0 + e.grad.norm()),
            "grad {i} at {p}"
        );
        let fdh = (ep.grad - em.grad) / (2.0 * h);
        for j in 0..3 {
            assert!((fdh[j] - e.hessian[(j, i)]).abs() < 1e-7, "H {j}{i} at {p}");
        }
    }
}

/// The whole state derivative from the Newton–Euler formulation: positions from its own
/// no-slip and contact relations, quaternion rates from nalgebra's quaternion product
/// (`q̇ = ½ q ⊗ (0, ω_s)` for `q = η + ε`, the body-to-inertial rotation), the hinge rate
/// from `θ̇`.
fn newton_euler_rhs<S: Surface<f64>>(
    surface: &S,
    rover: &Rover<f64>,
    env: &Environment<f64>,
    y: &SVector<f64, STATE_LEN>,
) -> SVector<f64, STATE_LEN> {
    let (r_s_dot, r_w_dot, acc) = newton_euler_full(surface, rover, env, 0.0, y);
    let s = State(*y);
    let q = s.q_si();
    let w = s.omega_s();
    let qd = Quaternion::new(q.w, q.x, q.y, q.z) * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;
    let qp = s.q_ps();
    let mut d = SVector::<f64, STATE_LEN>::zeros();
    d.fixed_rows_mut::<3>(0).copy_from(&r_s_dot);
    d.fixed_rows_mut::<3>(3).copy_from(&r_w_dot);
    d.fixed_rows_mut::<4>(6)
        .copy_from(&Vector4::new(qd.i, qd.j, qd.k, qd.w));
    let th_d = s.theta_dot();
    d[10] = 0.5 * qp.y * th_d;
    d[11] = -0.5 * qp.x * th_d;
    d.fixed_rows_mut::<4>(12).copy_from(&acc);
    d
}

/// SPEC 8: the two formulations agree on trajectories too. Both integrated at 1e-11 without
/// projection over 10 s of the paper's runs; the centres agree to 1e-7 m (measured: 3e-9 m on the crater, 8e-10 m on the wavefield).
#[test]
fn trajectories_match_newton_euler() {
    fn compare<S: Surface<f64> + Copy + std::fmt::Debug>(
        surface: S,
        initial: tumbleweed_runtime::InitialState<f64>,
        t_end: f64,
    ) -> f64 {
        let rover = common::paper_rover::<f64>();
        let env = common::environment::<f64>(true);
        let dynamics = Dynamics::new(surface, rover, env).unwrap();
        let y0 = initial.build(&surface, 1.0).unwrap().0;
        let opts = Options::new(1e-11, 1e-11);
        let mut reduced = Dopri5::new(
            FnSystem(
                |_t: f64, y: &SVector<f64, STATE_LEN>, d: &mut SVector<f64, STATE_LEN>| {
                    dynamics.rhs(y, d).unwrap()
                },
            ),
            0.0,
            y0,
            t_end,
            opts,
        )
        .unwrap();
        let mut reference = Dopri5::new(
            FnSystem(
                |_t: f64, y: &SVector<f64, STATE_LEN>, d: &mut SVector<f64, STATE_LEN>| {
                    *d = newton_euler_rhs(&surface, &rover, &env, y);
                },
            ),
            0.0,
            y0,
            t_end,
            opts,
        )
        .unwrap();
        reduced.solve().unwrap();
        reference.solve().unwrap();
        let a = State(*reduced.y());
        let b = State(*reference.y());
        let d = (a.r_s() - b.r_s()).norm();
        println!(
            "{surface:?} at {t_end} s: centres {d:.3e} m apart, ω̂ {:.3e} apart",
            (a.omega_hat() - b.omega_hat()).norm()
        );
        d
    }
    assert!(compare(Crater, common::crater_initial(), 10.0) < 1e-7);
    assert!(compare(WaveField, common::wavefield_initial(), 10.0) < 1e-7);
}
