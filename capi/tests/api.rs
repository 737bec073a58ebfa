//! The C interface called from Rust through its `extern "C"` functions: a model stepped
//! through it is bit for bit the runtime's own RK4 run (double and float), bad input comes
//! back as status codes with a message (never a panic), the message buffer is cut safely,
//! and stepping allocates nothing.
#![allow(unsafe_code)] // reason: calling the C interface is `unsafe` by nature

use std::ffi::{c_char, CStr};
use std::ptr;

use tumbleweed_capi::*;
use tumbleweed_runtime::integrate::Rk4;
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::simulation::RoverSystem;
use tumbleweed_runtime::{Components, Dynamics, Environment, InitialState, Rover};
use tumbleweed_testkit::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn last_error() -> String {
    let mut buf = [0 as c_char; 512];
    // SAFETY: the buffer holds 512 bytes.
    unsafe { tw_last_error(buf.as_mut_ptr(), buf.len()) };
    // SAFETY: tw_last_error NUL-terminates within the buffer.
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

fn paper() -> TwRover {
    let mut rover = std::mem::MaybeUninit::<TwRover>::uninit();
    // SAFETY: a writable TwRover.
    assert_eq!(unsafe { tw_rover_paper(rover.as_mut_ptr()) }, TwStatus::Ok);
    // SAFETY: initialised by tw_rover_paper.
    unsafe { rover.assume_init() }
}

fn crater_start() -> TwInitial {
    TwInitial {
        x: -40.0,
        y: 40.0,
        q_si: [0.0, 0.0, 0.0, 1.0],
        theta: 0.0,
        omega_s: [0.0, 7.0, 0.0],
        theta_dot: 0.0,
    }
}

fn new64(terrain: &CStr, rover: &TwRover, initial: &TwInitial, step: f64) -> *mut TwModel {
    let mut model = ptr::null_mut();
    // SAFETY: valid arguments.
    let s = unsafe { tw_model_new(terrain.as_ptr(), rover, initial, step, &mut model) };
    assert_eq!(s, TwStatus::Ok, "{}", last_error());
    model
}

/// 2 s of crater at 1 ms with a torque changed every 10 ms: the state read through the C
/// interface is the runtime's RK4 run exactly, and stepping allocates nothing.
#[test]
fn the_interface_is_the_runtime_bit_for_bit_and_allocation_free() {
    let rover = paper();
    let model = new64(c"crater", &rover, &crater_start(), 1e-3);

    let surface = tumbleweed_surfaces::Crater::<f64>::default();
    let components = Components::<f64>::paper();
    let dynamics = Dynamics::new(
        surface,
        Rover::from_components(&components).unwrap(),
        Environment::paper(components.r),
    )
    .unwrap();
    let y0 = InitialState::at_rest(-40.0, 40.0)
        .with_omega_s(Vector3::new(0.0, 7.0, 0.0))
        .build(&surface, 1.0)
        .unwrap();
    let mut rk4 = Rk4::new(RoverSystem::new(dynamics, true, 1e-10), 0.0, y0.0, 1e-3).unwrap();

    let (mut t, mut y) = (0.0f64, [0.0f64; 16]);
    let mut d = TwDiagnostics::default();
    let probe = allocations(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert_eq!(
        probe, 1,
        "the counting allocator is installed and sees this thread"
    );
    let n = allocations(|| {
        for k in 0..200 {
            let tau = -8.0 + 0.1 * f64::from(k % 7);
            // SAFETY: a live model; t and y are writable.
            unsafe {
                assert_eq!(tw_model_set_torque(model, tau), TwStatus::Ok);
                assert_eq!(tw_model_step(model, 10), TwStatus::Ok);
                assert_eq!(tw_model_state(model, &mut t, y.as_mut_ptr()), TwStatus::Ok);
            }
            rk4.system_mut().dynamics_mut().set_motor_torque(tau);
            for _ in 0..10 {
                rk4.step().unwrap();
            }
        }
        // SAFETY: a live model and a writable struct.
        assert_eq!(unsafe { tw_model_diagnostics(model, &mut d) }, TwStatus::Ok);
    });
    assert_eq!(n, 0, "stepping allocated");
    assert_eq!(t, rk4.t());
    assert_eq!(&y[..], rk4.y().as_slice());
    assert!((d.t - 2.0).abs() < 1e-12 && d.normal_force > 0.0 && d.power_motor != 0.0);
    // SAFETY: released once.
    unsafe { tw_model_free(model) };

    // Float: the same through the f32 functions.
    let mut m32 = ptr::null_mut();
    // SAFETY: valid arguments.
    let s = unsafe { tw_model_f32_new(c"plane".as_ptr(), &rover, &crater_start(), 1e-3, &mut m32) };
    assert_eq!(s, TwStatus::Ok, "{}", last_error());
    let (mut t32, mut y32) = (0.0f32, [0.0f32; 16]);
    // SAFETY: a live model and writable outputs.
    unsafe {
        assert_eq!(tw_model_f32_set_torque(m32, -5.0), TwStatus::Ok);
        assert_eq!(tw_model_f32_step(m32, 1000), TwStatus::Ok);
        assert_eq!(
            tw_model_f32_state(m32, &mut t32, y32.as_mut_ptr()),
            TwStatus::Ok
        );
        assert_eq!(tw_model_f32_diagnostics(m32, &mut d), TwStatus::Ok);
        tw_model_f32_free(m32);
    }
    assert!((t32 - 1.0).abs() < 1e-5, "{t32}");
    assert!(y32[0] > -40.0 + 5.0, "rolled forward along +x: {y32:?}");
    assert!(d.power_motor != 0.0);
}

/// Bad input: a status code and a message naming what is wrong; the out-pointer untouched.
#[test]
fn bad_input_is_a_status_and_a_message() {
    let rover = paper();
    let start = crater_start();
    let mut model: *mut TwModel = ptr::null_mut();
    // SAFETY: every pointer is valid or NULL, as the contract allows.
    unsafe {
        assert_eq!(tw_rover_paper(ptr::null_mut()), TwStatus::NullPointer);
        assert!(last_error().contains("`out`"), "{}", last_error());
        let s = tw_model_new(c"moon".as_ptr(), &rover, &start, 1e-3, &mut model);
        assert_eq!(s, TwStatus::UnknownTerrain);
        assert!(model.is_null());
        assert!(
            last_error().contains("unknown terrain `moon`"),
            "{}",
            last_error()
        );
        assert!(last_error().contains("crater"), "lists the shipped ones");
        let s = tw_model_new(ptr::null(), &rover, &start, 1e-3, &mut model);
        assert_eq!(s, TwStatus::NullPointer);
        let s = tw_model_new(c"crater".as_ptr(), &rover, &start, f64::NAN, &mut model);
        assert_eq!(s, TwStatus::InvalidArgument);
        assert!(last_error().contains("step"), "{}", last_error());
        let mut bad = rover;
        bad.radius = -1.0;
        let s = tw_model_new(c"crater".as_ptr(), &bad, &start, 1e-3, &mut model);
        assert_eq!(s, TwStatus::InvalidArgument);
        assert!(last_error().contains("rover.r"), "{}", last_error());
        let mut off = start;
        off.q_si = [0.0; 4];
        let s = tw_model_new(c"crater".as_ptr(), &rover, &off, 1e-3, &mut model);
        assert_eq!(s, TwStatus::InvalidArgument, "{}", last_error());
        assert!(model.is_null());
        assert_eq!(tw_model_step(ptr::null_mut(), 1), TwStatus::NullPointer);
        assert_eq!(
            tw_model_set_torque(ptr::null_mut(), 1.0),
            TwStatus::NullPointer
        );
        assert_eq!(
            tw_model_state(ptr::null(), ptr::null_mut(), ptr::null_mut()),
            TwStatus::NullPointer
        );
        tw_model_free(ptr::null_mut());
        tw_model_f32_free(ptr::null_mut());

        let model = new64(c"crater", &rover, &start, 1e-3);
        assert_eq!(
            tw_model_set_torque(model, f64::NAN),
            TwStatus::InvalidArgument
        );
        assert!(last_error().contains("torque"), "{}", last_error());
        assert_eq!(
            tw_model_diagnostics(model, ptr::null_mut()),
            TwStatus::NullPointer
        );
        tw_model_free(model);
    }
}

/// `tw_last_error` returns the full length and cuts the copy to the buffer, NUL-terminated.
#[test]
fn the_message_is_cut_to_the_buffer() {
    // SAFETY: NULL is allowed.
    assert_eq!(
        unsafe { tw_rover_paper(ptr::null_mut()) },
        TwStatus::NullPointer
    );
    // SAFETY: NULL with length 0 only measures.
    let n = unsafe { tw_last_error(ptr::null_mut(), 0) };
    assert_eq!(n, last_error().len());
    let mut small = [b'x' as c_char; 5];
    // SAFETY: the buffer holds 5 bytes.
    let m = unsafe { tw_last_error(small.as_mut_ptr(), small.len()) };
    assert_eq!(m, n);
    assert_eq!(small[4], 0, "NUL-terminated within the buffer");
    // SAFETY: NUL-terminated.
    let cut = unsafe { CStr::from_ptr(small.as_ptr()) }.to_str().unwrap();
    assert_eq!(cut, &last_error()[..4]);
}

/// A numerical failure (50 ms steps at 40 rad/s: the second fails) is `TW_STATUS_NUMERICAL`, and
/// the model keeps its last good state.
#[test]
fn a_numerical_failure_keeps_the_last_good_state() {
    let rover = paper();
    let mut start = crater_start();
    start.omega_s = [0.0, 40.0, 0.0];
    let model = new64(c"crater", &rover, &start, 0.05);
    let (mut t, mut y) = (0.0f64, [0.0f64; 16]);
    let (mut t_good, mut y_good) = (0.0f64, [0.0f64; 16]);
    let mut status = TwStatus::Ok;
    // SAFETY: a live model and writable outputs.
    unsafe {
        for _ in 0..200 {
            assert_eq!(
                tw_model_state(model, &mut t_good, y_good.as_mut_ptr()),
                TwStatus::Ok
            );
            status = tw_model_step(model, 1);
            if status != TwStatus::Ok {
                break;
            }
        }
        assert_eq!(tw_model_state(model, &mut t, y.as_mut_ptr()), TwStatus::Ok);
        // The model is still usable: the same step from the same state fails the same way,
        // and leaves the state alone again.
        assert_eq!(tw_model_step(model, 1), status);
        let (mut t2, mut y2) = (0.0f64, [0.0f64; 16]);
        assert_eq!(
            tw_model_state(model, &mut t2, y2.as_mut_ptr()),
            TwStatus::Ok
        );
        assert_eq!((t2, y2), (t, y));
        tw_model_free(model);
    }
    assert_eq!(
        status,
        TwStatus::Numerical,
        "50 ms steps at 40 rad/s never failed"
    );
    // The message says what failed, not only when (the integrator's error and its cause).
    let message = last_error();
    assert!(
        message.contains("failed at t = ") && message.matches(": ").count() >= 1,
        "{message}"
    );
    assert!(t > 0.0, "the first step already failed: nothing was kept");
    // Bit for bit the state before the failing step.
    assert_eq!((t, y), (t_good, y_good));
    assert!(y.iter().all(|v| v.is_finite()), "{y:?}");
    println!("failed after t = {t} s: {}", last_error());
}
